"""What produced a results file: package version, git commit, library versions."""

from __future__ import annotations

import datetime
import platform
import subprocess
from pathlib import Path

import auxbear


def git_commit() -> str:
    """Commit of the auxbear checkout (``+dirty`` if modified), or ``unknown`` outside git."""
    here = Path(auxbear.__file__).resolve().parent
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        )
        if sha.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
        )
        return sha.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance() -> dict:
    import h5py
    import numba
    import numpy

    return {
        "auxbear_version": auxbear.__version__,
        "git_commit": git_commit(),
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "python_version": platform.python_version(),
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
        "h5py_version": h5py.__version__,
    }
