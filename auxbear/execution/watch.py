"""Watching one trajectory while the kernel runs it (``kernel.watch``): where a run is
watched (``watching``), the kernel runs in a thread of its own (the drivers release the GIL)
and this thread reads its time and spin speed every ``POLL`` seconds for the watcher, the
progress of an hour-long drop. Ctrl-C or SIGTERM (a KeyboardInterrupt here) asks the kernel
to stop at its next report, waits for it, and goes on with the KeyboardInterrupt, so that a
long trajectory stops within milliseconds, not when it ends.

Unwatched (a worker of a pool, a notebook), the kernel runs in the caller's thread. The
numbers are the same either way: the watch changes nothing the kernel computes.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from contextlib import contextmanager

import numpy as np

from auxbear.kernel.layout import N_WATCH, W_SPIN, W_STOP, W_TIME

POLL = 0.25  # [s] between the watcher's looks
_watchers: list[Callable[[float, float, float], None]] = []  # innermost last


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
    watch = np.zeros(N_WATCH)
    if not _watchers:
        return call(watch)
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
