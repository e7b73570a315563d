"""How long runs report progress: through a ``Progress`` object the caller passes in.

The library only calls these methods; this base class does nothing, so a notebook or a test
runs silently. The command line passes ``auxbear.cli.progress.RichProgress`` (a bar on
stderr); anyone can pass their own subclass (a log line, a widget).
"""

from __future__ import annotations


class Progress:
    """Progress of one run: ``start`` once, ``advance`` per finished trajectory."""

    def start(self, description: str, total: int, completed: int = 0) -> None:
        """A run of ``total`` trajectories begins; ``completed`` were done before (resume)."""

    def advance(self) -> None:
        """One more trajectory finished."""

    def set_total(self, total: int) -> None:
        """The total grew (a map's refinement planned more points)."""

    def trajectory(self, t: float, t_end: float, spin: float) -> None:
        """A long trajectory in this process is at time ``t`` of ``t_end`` [s], its rotor
        spinning at ``spin`` [rad/s] (called about four times a second while it runs)."""

    def note(self, message: str) -> None:
        """A one-line message worth showing while it happens (e.g. compiling the kernel)."""

    def close(self) -> None:
        """The run ended, completed or not."""


SILENT = Progress()
