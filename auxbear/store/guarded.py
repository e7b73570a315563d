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


def _quiet_crash() -> None:
    """In a child: a crash is the parent's to report, in one line; Python's fault handler
    (PYTHONFAULTHANDLER, -X faulthandler, pytest) would print a traceback first."""
    import faulthandler

    faulthandler.disable()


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
        _quiet_crash()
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


# --- reads -----------------------------------------------------------------------------------
# A results file damaged after it was written (a bad disk, a cut copy) can do more than fail
# to read: some damage sends the HDF5 library into an endless loop (seen here, by the fuzzer
# of tests/test_fuzz_results.py: a zeroed object header in the global heap, which holds the
# variable-length strings) and some could crash it. Before a file is read, a forked child
# therefore walks its structure: it opens the file, visits every object, opens every
# attribute and reads the variable-length ones (strings must be UTF-8), follows every object
# reference, reads the variable-length datasets and lists every chunk of the chunked ones.
# What it leaves unread is fixed-size data: reading that cannot loop, and fails cleanly where
# a checksum (runfile.CHECKSUMS) no longer matches. ``full`` reads that too (``--resume``
# before it calls a file complete). A child that crashes, or makes no progress for
# READ_STALL_SECONDS, ends there; the parent reports it in one line.
READ_STALL_SECONDS = 20.0
MAX_DATASET_BYTES = 2**40  # a dataset larger than this is damage (a flipped dimension)
_checked: set = set()  # files (by identity) walked without a problem in this process


class ReadError(Exception):
    """A file that cannot be read safely; ``opens`` is False when it does not even open as
    HDF5 (truncated, damaged in its superblock, or not HDF5)."""

    def __init__(self, reason: str, opens: bool = True):
        super().__init__(reason)
        self.reason, self.opens = reason, opens


def _walk(path: Path, tick: Callable[[], None], full: bool = False) -> None:
    """Visit everything in ``path`` that the HDF5 library parses (see above), and with
    ``full`` read every dataset too, chunk by chunk (which checks each chunk's checksum);
    raise what it raises."""
    import h5py
    import numpy as np

    size = path.stat().st_size

    def deref(f, value) -> None:
        """Open every object an attribute's or dataset's references point to (dimension
        scales: DIMENSION_LIST, REFERENCE_LIST), as a reader following them would."""
        if isinstance(value, h5py.Reference):
            if value:
                f[value]
        elif isinstance(value, (np.ndarray, np.void)) and value.dtype.names:
            for name in value.dtype.names:
                deref(f, value[name])
        elif isinstance(value, np.ndarray) and value.dtype == object:
            for item in value.reshape(-1):
                deref(f, item)

    def text(value, name: bool = False) -> None:
        """auxbear writes UTF-8: a string that does not decode (h5py keeps the bad bytes as
        lone surrogates, and gives a name that does not decode as bytes) is damage:
        UnicodeEncodeError."""
        if isinstance(value, str):
            value.encode()
        elif name:  # attribute and object names are text
            raise UnicodeEncodeError("utf-8", "", 0, 1, "a name that is not UTF-8")
        elif isinstance(value, np.ndarray) and value.dtype == object:
            for item in value.reshape(-1):
                text(item)

    def attributes(f, obj) -> None:
        attrs = obj.attrs
        for name in list(attrs):
            try:
                text(name, name=True)
                # opening an attribute parses its header message; a fixed-size value lies
                # in it, and only a variable-length one (the global heap) or a reference
                # (another object) needs reading to be parsed
                if attrs.get_id(name).dtype.hasobject:
                    value = attrs[name]
                    text(value)
                    deref(f, value)
            except UnicodeEncodeError:
                raise ValueError(
                    f"attribute {name!r} of {obj.name}: text that is not UTF-8"
                ) from None
            tick()

    with h5py.File(path, "r") as f:
        attributes(f, f)

        def visit(name, obj) -> None:
            try:
                text(name, name=True)
            except UnicodeEncodeError:
                raise ValueError(f"{name!r}: a name that is not UTF-8") from None
            attributes(f, obj)
            if not isinstance(obj, h5py.Dataset):
                return
            dtype = obj.dtype
            if obj.size * dtype.itemsize > MAX_DATASET_BYTES:
                raise OSError(f"dataset {obj.name} claims {obj.shape} elements")
            dsid = obj.id
            layout = dsid.get_create_plist().get_layout()
            if dtype.hasobject:  # variable-length: the elements live in the global heap
                value = obj[()]
                if h5py.check_string_dtype(dtype) is not None:
                    obj.asstr()[()]  # bytes that do not decode as UTF-8: UnicodeDecodeError
                deref(f, value)
            elif layout == h5py.h5d.CHUNKED:
                try:
                    dsid.chunk_iter(lambda info: tick())  # the chunk index, in one pass
                except (AttributeError, NotImplementedError):  # HDF5 before 1.12.3
                    for i in range(dsid.get_num_chunks()):
                        dsid.get_chunk_info(i)
                if full and obj.size:
                    for chunk in obj.iter_chunks():
                        obj[chunk]
                        tick()
            elif layout == h5py.h5d.CONTIGUOUS:
                offset = dsid.get_offset()
                if offset is not None and offset + dsid.get_storage_size() > size:
                    raise OSError(f"dataset {obj.name} lies past the end of the file")
                if full:
                    obj[()]
            tick()

        f.visititems(visit)


def _walk_and_report(path: Path, fd: int, full: bool) -> None:
    """The child's part: walk ``path``, writing a dot to ``fd`` every 0.2 s of progress,
    then ``ok`` or ``<stage>:<why>`` (stage ``open`` when the file does not open)."""
    last = [0.0]

    def tick():
        now = time.monotonic()
        if now - last[0] > 0.2:
            os.write(fd, b".")
            last[0] = now

    stage = "open"
    try:
        import h5py

        with h5py.File(path, "r"):
            pass
        stage = "walk"
        _walk(path, tick, full)
        os.write(fd, b"ok")
    except BaseException as e:  # noqa: BLE001 - everything goes back to the parent
        why = reason_of(e).strip(" '\"") or type(e).__name__
        if not isinstance(e, (OSError, RuntimeError, KeyError)):  # not HDF5's own words
            why = f"{type(e).__name__}: {why}"
        os.write(fd, f"{stage}:{why}"[:2000].encode(errors="replace"))


def check_readable(path: Path, full: bool = False) -> None:
    """Raise ``ReadError`` if walking ``path``'s structure (``_walk``; with ``full``, and
    reading all its data) fails, crashes or stalls, in a forked child on Linux. A file
    walked once in this process, unchanged since, is not walked again."""
    path = Path(path)
    st = path.stat()
    key = (str(path.resolve()), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, full)
    if key in _checked or not sys.platform.startswith("linux"):
        return
    read_end, write_end = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid, noted = _fork_noting_signals()
    if pid == 0:  # the child: walk, report, leave without running the parent's exits
        try:
            _quiet_crash()
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.close(read_end)
            _walk_and_report(path, write_end, full)
        finally:
            os._exit(0)
    os.close(write_end)
    if noted:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(read_end)
        raise KeyboardInterrupt
    chunks, status, stalled = [], None, False
    try:
        with os.fdopen(read_end, "rb") as pipe:
            while True:
                ready, _, _ = select.select([pipe], [], [], READ_STALL_SECONDS)
                if not ready:
                    stalled = True
                    break
                chunk = os.read(pipe.fileno(), 65536)
                if not chunk:
                    break
                chunks.append(chunk)
        if not stalled:
            _, status = os.waitpid(pid, 0)
    finally:
        if status is None:  # stalled or interrupted: the child must not outlive us
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except (ProcessLookupError, ChildProcessError):
                pass
    message = b"".join(chunks).decode(errors="replace").lstrip(".")
    if stalled:
        raise ReadError(
            f"the HDF5 library made no progress reading it for {READ_STALL_SECONDS:g} s"
        )
    if os.WIFSIGNALED(status):
        raise ReadError(f"reading it crashed the HDF5 library (signal {os.WTERMSIG(status)})")
    if message == "ok":
        _checked.update({key, key[:-1] + (False,)})  # a full walk is a structural one too
        return
    stage, _, why = message.partition(":")
    raise ReadError(why.strip() or "unknown read failure", opens=stage != "open")
