"""Running many cases: in-process for one worker, a process pool otherwise.

Workers only simulate; results come back to the one parent process that writes HDF5. Each
case is deterministic and independent, so results are identical for any worker count.
Workers ignore Ctrl-C (the parent saves what is done).

How workers start decides the parallel efficiency of short maps: a spawned worker imports
numpy, Numba and auxbear and loads the compiled kernel from Numba's cache, about 0.8 s of
a core each. Given a ``warm_case``, the parent simulates it (loading the kernel once) and
then forks the workers on Linux, so they inherit the loaded kernel and start at once. They
close the parent's descriptors they must not hold (the run's lock), and take back the
default SIGTERM so that ``terminate`` stops them. Elsewhere (fork is unsafe with macOS
system libraries), or without a warm case, workers are spawned.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import sys
from collections.abc import Iterator

from auxbear.execution.simulate import CaseResult, simulate
from auxbear.study import ResolvedCase


def _work(item: tuple[int, ResolvedCase]) -> tuple[int, CaseResult]:
    # Only the result travels back: the parent has the case (less pickling on its core).
    position, case = item
    return position, simulate(case)


def short_case(case: ResolvedCase, **changes) -> ResolvedCase:
    """Ten steps of ``case`` (with ``changes``): the same kernel and argument types, for
    loading or compiling the code."""
    n = 10
    return dataclasses.replace(
        case,
        **changes,
        n_steps=n,
        t_end=n * case.dt,
        save_every=1,
        window_start=0.0,
        window_mid=n * case.dt / 2,
        window_revolutions=0,
        early_exit=False,
        horizon="t_end",
        supervisor=None,
    )


def _worker_init(parent_fds: tuple[int, ...] = (), board=None) -> None:
    import os
    import signal

    if board is not None:  # this worker's row of the pool's watch board
        from auxbear.execution.watch import claim

        claim(*board)

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # the parent's handler sets a flag only
    for fd in parent_fds:  # a forked worker must not keep the run's lock alive
        try:
            os.close(fd)
        except OSError:
            pass
    import auxbear.kernel.rk4  # noqa: F401


class CaseRunner:
    """A pool kept open across several batches of cases (e.g. a map's refinement levels)."""

    def __init__(
        self,
        workers: int = 1,
        warm_case: ResolvedCase | None = None,
        parent_fds: tuple[int, ...] = (),
        watcher=None,
    ):
        self.workers = workers
        self.warm_case = warm_case
        self.parent_fds = parent_fds
        self.watcher = watcher  # callback(t, t_end, spin) for the trajectories running
        self.pool = None
        self._watching = None  # the board's reader: (thread, stop event)

    def __enter__(self):
        if self.workers > 1:
            method = "spawn"
            if self.warm_case is not None and sys.platform.startswith("linux"):
                simulate(short_case(self.warm_case))  # loads the kernel, for the workers to inherit
                method = "fork"
            ctx = multiprocessing.get_context(method)
            board = None
            if self.watcher is not None:  # the workers' kernels report to the parent
                from auxbear.execution.watch import WatchBoard

                board = WatchBoard(ctx, self.workers)
            shared = None if board is None else (board.raw, board.counter)
            self.pool = ctx.Pool(
                self.workers, initializer=_worker_init, initargs=(self.parent_fds, shared)
            )
            if board is not None:  # its reader, started after the fork
                import threading

                from auxbear.execution.watch import poll_board

                stop = threading.Event()
                thread = threading.Thread(target=poll_board, args=(board, self.watcher, stop),
                                          name="auxbear-watch", daemon=True)  # fmt: skip
                thread.start()
                self._watching = (thread, stop)
        return self

    def __exit__(self, exc_type, exc, tb):
        if self._watching is not None:
            thread, stop = self._watching
            stop.set()
            thread.join()
        if self.pool is not None:
            if exc_type is None:
                self.pool.close()
            else:
                self.pool.terminate()
            self.pool.join()
        return False

    def map(self, fn, items: list) -> list:
        """``[fn(x) for x in items]``, over the pool where there is one (``fn`` picklable)."""
        if self.pool is None or len(items) <= 1:
            return [fn(x) for x in items]
        return self.pool.map(fn, items, chunksize=1)

    def run(self, cases: list[ResolvedCase]) -> Iterator[tuple[ResolvedCase, CaseResult]]:
        """Yield ``(case, result)`` as cases finish (completion order with a pool)."""
        if self.pool is None or len(cases) <= 1:
            for case in cases:
                yield case, simulate(case)
            return
        chunksize = max(1, min(8, len(cases) // (self.workers * 16)))
        for position, result in self.pool.imap_unordered(
            _work, enumerate(cases), chunksize=chunksize
        ):
            yield cases[position], result
