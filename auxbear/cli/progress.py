"""The command line's progress bar (rich, on stderr): count, trajectories per second,
elapsed, remaining; notes print above it."""

from __future__ import annotations

import time

from auxbear.execution.progress import Progress


class RichProgress(Progress):
    def __init__(self, enabled: bool = True):
        self.enabled = enabled
        self.bar = None
        self.count = 0

    def _console(self):
        from rich.console import Console

        return Console(stderr=True)

    def start(self, description: str, total: int, completed: int = 0) -> None:
        if not self.enabled:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.progress import Progress as Bar

        self.bar = Bar(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[rate]}"),
            TextColumn("{task.fields[within]}"),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            console=self._console(),
        )
        self.bar.start()
        self.task = self.bar.add_task(description, total=total, completed=completed, rate="",
                                      within="")  # fmt: skip
        self.started = time.perf_counter()

    def advance(self) -> None:
        if self.bar is None:
            return
        self.count += 1
        rate = self.count / max(time.perf_counter() - self.started, 1e-9)
        self.bar.update(self.task, advance=1, rate=f"{rate:.1f} traj/s", within="")

    def trajectory(self, t: float, t_end: float, spin: float) -> None:
        bar = self.bar  # read once: a watching thread calls this while close() may run
        if bar is not None:  # the trajectory running now, within the count
            bar.update(self.task, within=f"t {t:.4g} of {t_end:.4g} s, spin {spin:.0f} rad/s")

    def set_total(self, total: int) -> None:
        if self.bar is not None:
            self.bar.update(self.task, total=total)

    def note(self, message: str) -> None:  # shown with --quiet too: -q hides only the bar
        if self.bar is not None:
            self.bar.console.print(message)
        else:
            self._console().print(message)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None
