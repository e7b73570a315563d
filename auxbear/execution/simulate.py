"""One case: its levitated start where it asks for one, its trajectory, and its class at
the case's horizon (the orbit check of a rub, ``attractors.asymptotic``). The layer above
the trajectory (``execution.trajectory``) and the orbit solver."""

from __future__ import annotations

from auxbear.execution.result import CaseResult
from auxbear.execution.trajectory import (
    breakpoints,
    early_exit_after,
    run,
    state_scales,
    supervisor_reference,
)
from auxbear.study import ResolvedCase

__all__ = [
    "CaseResult",
    "breakpoints",
    "early_exit_after",
    "integrate",
    "simulate",
    "state_scales",
    "supervisor_reference",
]


def simulate(case: ResolvedCase) -> CaseResult:
    """One trajectory with its metrics and its class at the case's horizon: a rub at t_end
    is checked against its periodic orbit (``attractors.asymptotic``) where the horizon is
    asymptotic or where the early exit stopped at it."""
    from auxbear.attractors.asymptotic import settle  # numba's flow: only when simulating
    from auxbear.execution.levitated import with_levitated_start

    case = with_levitated_start(case)
    return settle(case, run(case))


def integrate(case: ResolvedCase) -> CaseResult:
    """The trajectory to t_end (or its early exit), classed by its final window, from the
    levitated orbit where the case starts levitated."""
    from auxbear.execution.levitated import with_levitated_start

    return run(with_levitated_start(case))
