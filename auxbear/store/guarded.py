"""HDF5 writes that fail cleanly when the disk is full or a file-size limit is reached.

Two things make this necessary. HDF5 caches writes and flushes them when objects close, so
a full disk often shows only then, in a destructor, where h5py can report nothing and the
library may crash the process (seen here: a segmentation fault after EFBIG). So:

1. before writing, the bytes a file will need are compared with the space free on its disk
   and with the process's file-size limit (``ulimit -f``), and a write that cannot fit is
   refused with one line before it starts;
2. on Linux, the write itself runs in a forked child process: whatever the library does
   when a write fails (an exception, a crash) ends the child only, and the parent reports
   it in one line. The caller keeps its completed work either way. The child only writes
   HDF5 and reports through a pipe; the parent's other threads (a progress bar's, a pool's
   result handlers) touch no HDF5 state, so the fork cannot inherit a held HDF5 lock. A
   child that outlives a Ctrl-C or a time limit in the parent is killed and reaped.
"""

from __future__ import annotations

import os
import resource
import select
import shutil
import signal
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path

WRITE_ERRORS = (OSError, RuntimeError)  # h5py reports a failed write as either
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class WriteError(Exception):
    """A guarded write did not complete; ``reason`` says why in a few words."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def reason_of(error: BaseException) -> str:
    text = str(error)
    for code, why in ((28, "no space left on the device"), (27, "file size limit reached"),
                      (122, "disk quota exceeded")):  # fmt: skip
        if getattr(error, "errno", None) == code or f"errno = {code}" in text:
            return why
    return text.splitlines()[0] if text else type(error).__name__


def _mib(n: float) -> str:
    return f"{n / 2**20:.1f} MiB"


def check_room(path: Path, need: int) -> None:
    """Raise ``WriteError`` if ``need`` bytes cannot be written to ``path``."""
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    if soft != resource.RLIM_INFINITY and need > soft:
        raise WriteError(
            f"file size limit reached: it needs about {_mib(need)}, the limit is "
            f"{_mib(soft)} (ulimit -f)"
        )
    try:
        free = shutil.disk_usage(path.parent).free
    except OSError:
        return
    if need > free:
        raise WriteError(
            f"no space left on the device: it needs about {_mib(need)}, {_mib(free)} is free"
        )


def _fork_noting_signals() -> tuple[int, bool]:
    """``os.fork()`` with SIGINT and SIGTERM only noted while it runs. Returns the pid and
    whether one came. (Python runs signal handlers in the main thread only; from another
    thread this is a plain fork.)"""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return os.fork(), False
    noted = []
    previous = {s: signal.signal(s, lambda n, f: noted.append(n)) for s in STOP_SIGNALS}

    def restore():
        for s, handler in previous.items():
            signal.signal(s, handler)

    try:
        pid = os.fork()
    except BaseException:
        restore()
        raise
    if pid != 0:  # the child sets its own handlers
        restore()
    return pid, bool(noted)


def write_guarded(path: Path, need: int, write: Callable[[], None]) -> None:
    """Run ``write()`` (which writes ``path``) if ``need`` bytes fit, in a child process on
    Linux. Raises ``WriteError``; ``path`` may then be partly written (the caller removes it)."""
    check_room(path, need)
    if not sys.platform.startswith("linux"):
        try:
            write()
        except WRITE_ERRORS as e:
            raise WriteError(reason_of(e)) from None
        return
    read_end, write_end = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    # No KeyboardInterrupt inside fork itself: raised in its at-fork hooks it is printed and
    # swallowed (Python's logging lock). During the fork a signal is only noted, and raised
    # in the parent just after.
    pid, noted = _fork_noting_signals()
    if pid == 0:  # the child: write, report, and leave without running the parent's exits
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.close(read_end)
        code, message = 0, b""
        try:
            write()
        except WRITE_ERRORS as e:
            code, message = 1, reason_of(e).encode()
        except BaseException:  # noqa: BLE001 - everything goes back to the parent
            code, message = 2, traceback.format_exc().encode()
        os.write(write_end, message)
        os._exit(code)
    os.close(write_end)
    status = None
    if noted:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(read_end)
        raise KeyboardInterrupt
    # a generous limit: at 1 MiB/s, and never under 10 minutes; a writer stuck longer is
    # killed, and the write reported as failed
    deadline = time.monotonic() + max(600.0, need / 2**20)
    chunks = []
    try:
        with os.fdopen(read_end, "rb") as pipe:
            while True:
                left = deadline - time.monotonic()
                ready, _, _ = select.select([pipe], [], [], max(left, 0.0))
                if not ready:
                    raise WriteError("the write did not finish in time (a hung disk?)")
                chunk = os.read(pipe.fileno(), 65536)
                if not chunk:
                    break
                chunks.append(chunk)
        _, status = os.waitpid(pid, 0)
    finally:
        if status is None:  # interrupted or timed out: the child must not outlive us
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except (ProcessLookupError, ChildProcessError):
                pass
    message = b"".join(chunks).decode(errors="replace")
    if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0:
        return
    if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 2:
        raise RuntimeError(f"writing {path} failed in its child process:\n{message}")
    if os.WIFSIGNALED(status):
        message = f"the HDF5 library crashed (signal {os.WTERMSIG(status)})"
        soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
        size = path.stat().st_size if path.exists() else 0
        if soft != resource.RLIM_INFINITY and size >= soft:
            message = f"file size limit reached ({message} on it)"
        elif shutil.disk_usage(path.parent).free < 2**20:
            message = f"no space left on the device ({message} on it)"
    raise WriteError(message or "unknown write failure")
