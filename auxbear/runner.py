"""Running many cases: in-process for one worker, a process pool otherwise.

Workers only simulate; results come back to the one parent process that writes HDF5. Each
case is deterministic and independent, so results are identical for any worker count.
Workers start with ``spawn`` (no inherited HDF5 or Numba state) and load the compiled
kernel from Numba's cache.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterable, Iterator

from auxbear.simulate import CaseResult, simulate
from auxbear.study import ResolvedCase


def _work(case: ResolvedCase) -> tuple[ResolvedCase, CaseResult]:
    return case, simulate(case)


def _worker_init() -> None:
    """Leave Ctrl-C to the parent (which saves what is done), and load the kernel once."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import auxbear.kernel.rk4  # noqa: F401


def run_cases(
    cases: list[ResolvedCase], workers: int = 1
) -> Iterator[tuple[ResolvedCase, CaseResult]]:
    """Yield ``(case, result)`` as cases finish (completion order when ``workers > 1``)."""
    if workers <= 1 or len(cases) <= 1:
        for case in cases:
            yield _work(case)
        return
    ctx = multiprocessing.get_context("spawn")
    chunksize = max(1, len(cases) // (workers * 16))
    with ctx.Pool(min(workers, len(cases)), initializer=_worker_init) as pool:
        yield from pool.imap_unordered(_work, cases, chunksize=chunksize)


def progress_bar(total: int, description: str, enabled: bool = True):
    """A rich progress bar on stderr: count, rate, elapsed and remaining time."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("eta"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
        transient=False,
    )


def iterate_with_progress(
    results: Iterable, total: int, description: str, enabled: bool = True, completed: int = 0
) -> Iterator:
    """Yield from ``results`` while showing progress; ``completed`` were done before."""
    import time

    start = time.perf_counter()
    with progress_bar(total, description, enabled) as bar:
        task = bar.add_task(description, total=total, completed=completed, rate="")
        for i, item in enumerate(results, 1):
            rate = i / max(time.perf_counter() - start, 1e-9)
            bar.update(task, advance=1, rate=f"{rate:.1f} traj/s")
            yield item
