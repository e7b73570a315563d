"""Watching one trajectory while the kernel runs it (``kernel.watch``): where a run is
watched (``watching``), the kernel runs in a thread of its own (the drivers release the GIL)
and this thread reads its time and spin speed every ``POLL`` seconds for the watcher, the
progress of an hour-long drop. Ctrl-C or SIGTERM (a KeyboardInterrupt here) asks the kernel
to stop at its next report, waits for it, and goes on with the KeyboardInterrupt, so that a
long trajectory stops within milliseconds, not when it ends.

In a pool's worker the kernel runs in the worker's thread and reports into the worker's
row of the pool's ``WatchBoard`` (shared memory), which a thread of the parent reads for
the watcher (``poll_board``): the least advanced trajectory running, the one the run waits
for. A pool's workers are stopped by the parent (``terminate``), not through the board.
Unwatched (a notebook), the kernel runs in the caller's thread. The numbers are the same
every way: the watch changes nothing the kernel computes.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from contextlib import contextmanager

import numpy as np

from auxbear.kernel.layout import N_WATCH, W_SPIN, W_STOP, W_TIME

POLL = 0.25  # [s] between the watcher's looks
_watchers: list[Callable[[float, float, float], None]] = []  # innermost last
T_END, RUNNING = N_WATCH, N_WATCH + 1  # a board row: the watch array, the horizon, running
ROW = N_WATCH + 2
_row: np.ndarray | None = None  # this worker's row of its pool's board (``claim``)


class WatchBoard:
    """One row per worker of a pool, in shared memory (``multiprocessing`` context ``ctx``):
    each worker's kernel reports into its own, and the parent reads them all."""

    def __init__(self, ctx, workers: int):
        self.raw = ctx.RawArray("d", workers * ROW)
        self.counter = ctx.Value("i", 0)

    def rows(self) -> np.ndarray:
        return np.frombuffer(self.raw, dtype=np.float64).reshape(-1, ROW)


def claim(raw, counter) -> None:
    """In a worker (its pool's initializer): take the next row of the board."""
    global _row
    with counter.get_lock():
        k = counter.value
        counter.value += 1
    rows = np.frombuffer(raw, dtype=np.float64).reshape(-1, ROW)
    _row = rows[k] if k < len(rows) else None  # a worker the pool replaced: unwatched


def poll_board(board: WatchBoard, callback, stop: threading.Event) -> None:
    """The parent's thread: every ``POLL`` seconds, ``callback(t, t_end, spin)`` of the
    least advanced trajectory running in the pool, until ``stop`` is set."""
    while not stop.wait(POLL):
        rows = [r for r in board.rows() if r[RUNNING] != 0.0]
        if rows:
            r = min(rows, key=lambda r: r[W_TIME] / r[T_END])
            callback(float(r[W_TIME]), float(r[T_END]), float(r[W_SPIN]))


@contextmanager
def watching(callback: Callable[[float, float, float], None]):
    """Inside, every trajectory this process runs calls ``callback(t, t_end, spin)`` (its
    time and horizon [s], its spin speed [rad/s]) every ``POLL`` seconds while it runs, and
    stops on Ctrl-C."""
    _watchers.append(callback)
    try:
        yield
    finally:
        _watchers.pop()


def run_watched(call: Callable[[np.ndarray], object], t_end: float):
    """``call(watch)``, a kernel driver given its watch array, integrating to ``t_end`` [s];
    watched where ``watching``."""
    if not _watchers:
        if _row is None:
            return call(np.zeros(N_WATCH))
        _row[:] = 0.0  # a pool's worker: its row of the board, read by the parent
        _row[T_END], _row[RUNNING] = t_end, 1.0
        try:
            return call(_row[:N_WATCH])
        finally:
            _row[RUNNING] = 0.0
    watch = np.zeros(N_WATCH)
    callback = _watchers[-1]
    out: dict = {}

    def target():
        try:
            out["result"] = call(watch)
        except BaseException as e:  # noqa: BLE001 (handed back to the caller's thread)
            out["error"] = e

    worker = threading.Thread(target=target, name="auxbear-kernel", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(POLL)
            if worker.is_alive():
                callback(float(watch[W_TIME]), t_end, float(watch[W_SPIN]))
    except BaseException:  # Ctrl-C, SIGTERM: the kernel stops at its next report
        watch[W_STOP] = 1.0
        worker.join()
        raise
    if "error" in out:
        raise out["error"]
    return out["result"]
