"""What produced a results file: package version, git commit, library versions."""

from __future__ import annotations

import datetime
import platform
import subprocess
from pathlib import Path

from auxbear.version import __version__


def git_commit() -> str:
    """Commit of the auxbear checkout (``+dirty`` if modified), or ``unknown`` outside git."""
    here = Path(__file__).resolve().parent.parent  # the package folder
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


# Version of the HDF5 layouts (run, map, orbit, branch files), written into every file.
# Files without the attribute were written before it existed (version 1). Version 2 adds
# the classes at a horizon (transient_rub, outcome_at_t_end, destination and the orbit
# metrics), map destination grids, and integration attributes that record the method as run.
# Version 3 adds the classes backward_whirl and bouncing (codes 7 and 8, after the others),
# the drop metrics, spin_speed and race_speed histories, and sample files.
FORMAT_VERSION = 3


def provenance() -> dict:
    import h5py
    import numba
    import numpy

    return {
        "format_version": FORMAT_VERSION,
        "auxbear_version": __version__,
        "git_commit": git_commit(),
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "python_version": platform.python_version(),
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
        "h5py_version": h5py.__version__,
    }


def file_root(kind: str, loaded, **extra) -> dict:
    """Root attributes of a results file of ``kind`` written from the study ``loaded``:
    what it is, the study as written, ``extra``, and what produced it."""
    return {"file_kind": kind, "study_name": loaded.study.name, "study_yaml": loaded.text,
            **extra, **provenance()}  # fmt: skip
