"""Every path a user names goes through here: an input file to read, or an output to write.

Each problem is one ``StudyError`` line naming the path, what it was meant to be and the
fix: too long for the file system, missing, a directory, unreadable, or too large. The
checks run before anything is read or written (an ``OSError`` from deep inside h5py or
pathlib would otherwise surface as a traceback: ``File name too long`` from ``exists()``).
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from auxbear.errors import StudyError

# POSIX's limits where the OS does not say (Linux: 255 bytes a name, 4096 a path)
NAME_MAX = 255
PATH_MAX = 4096


def _too_long(path: Path) -> str | None:
    raw = os.fsencode(path)
    if len(raw) >= PATH_MAX:
        return f"the path is {len(raw)} bytes, the file system takes at most {PATH_MAX - 1}"
    longest = max((len(os.fsencode(p)) for p in path.parts), default=0)
    if longest > NAME_MAX:
        return f"a name in it is {longest} bytes, the file system takes at most {NAME_MAX}"
    return None


def _stat(path: Path, what: str):
    """``os.stat(path)``, or None where nothing is there; other problems are one line."""
    why = _too_long(path)
    if why is not None:
        raise StudyError(f"{what} {_shown(path)}: {why}; shorten it")
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None
    except OSError as e:
        if e.errno in (errno.ENOTDIR, errno.ENOENT):
            return None
        raise StudyError(f"{what} {_shown(path)}: {e.strerror or e}; check the path") from None


def _shown(path: Path) -> str:
    text = str(path)
    return text if len(text) <= 120 else f"{text[:60]}...{text[-40:]} ({len(text)} characters)"


def input_file(path, what: str = "file") -> Path:
    """``path`` as a ``Path`` once it names a regular file this process may read."""
    path = Path(path)
    info = _stat(path, what)
    if info is None:
        raise StudyError(f"{what} {_shown(path)}: no such file; check the path")
    if stat.S_ISDIR(info.st_mode):
        raise StudyError(f"{what} {_shown(path)}: is a directory, not a {what}; name the file")
    if not os.access(path, os.R_OK):
        raise StudyError(f"{what} {_shown(path)}: cannot read it (permission denied)")
    return path


def read_bytes(path, what: str = "file", max_bytes: int | None = None) -> bytes:
    """The bytes of the file ``path``, refused above ``max_bytes``."""
    path = input_file(path, what)
    size = path.stat().st_size
    if max_bytes is not None and size > max_bytes:
        raise StudyError(
            f"{what} {_shown(path)}: {size / 2**20:.0f} MiB, more than a {what} can be "
            f"({max_bytes // 2**20} MiB); check that this is the right file"
        )
    try:
        return path.read_bytes()
    except OSError as e:
        raise StudyError(f"{what} {_shown(path)}: cannot read ({e.strerror or e})") from None


def read_text(path, what: str = "file", max_bytes: int | None = None) -> str:
    """The UTF-8 text of the file ``path``."""
    data = read_bytes(path, what, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise StudyError(
            f"{what} {_shown(Path(path))}: cannot read (not UTF-8 text: byte {e.start}); "
            f"is it a {what}?"
        ) from None


def output_file(path, what: str = "output") -> Path:
    """``path`` as a ``Path`` once a file can be created there: a name the file system
    takes, in a folder that exists, and not itself a folder."""
    path = Path(path)
    info = _stat(path, what)
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise StudyError(f"{what} {_shown(path)}: is a directory; name a file in it (-o)")
    parent = path.parent
    folder = _stat(parent, what)
    if folder is None or not stat.S_ISDIR(folder.st_mode):
        raise StudyError(f"{what} {_shown(path)}: folder {_shown(parent)} does not exist; "
                         "create it, or write elsewhere (-o)")  # fmt: skip
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StudyError(f"{what} {_shown(path)}: cannot write in {_shown(parent)} "
                         "(permission denied); write elsewhere (-o)")  # fmt: skip
    return path
