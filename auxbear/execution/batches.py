"""A batch of cases on a runner, with the follow-ons its transient rubs leave to the parent.

Where many cases share one system (a map's initial-condition axes, a Monte Carlo sample over
the disturbance), a transient rub's destination comes from its orbit's unstable manifold
(``attractors.manifold``). The cases then leave their follow-on to the caller
(``defer_follow_on``), and ``run_batch`` completes them in the parent: each new orbit's
manifold built once, its samples and the follow-ons it does not cover spread over the
runner's workers. So each manifold is built once per map or sample, not once per worker, and
the numbers do not depend on the worker count.
"""

from __future__ import annotations

import dataclasses

MANIFOLD_MIN_POINTS = 100  # a manifold's samples pay only where this many cases share a system
# Paths that change where a case starts or how it is knocked, not the system it then runs
# as: every case along them meets the same periodic system once its disturbance is over
# (a base shock is over before the orbit check: ``attractors.periodic.shifted``).
SAME_SYSTEM_PATHS = ("initial.", "disturbance.")


def keeps_the_system(path: str) -> bool:
    """Whether cases along study path ``path`` share their system (SAME_SYSTEM_PATHS)."""
    return path.startswith(SAME_SYSTEM_PATHS)


def sharing_manifolds(case, shared: bool):
    """``case`` with its transient rubs' ends from their orbit's manifold, built by the
    parent (``run_batch``), where ``shared`` (enough cases share its system)."""
    return dataclasses.replace(case, manifold_reuse=shared, defer_follow_on=shared)


def storing(sink, records: dict, progress, history: bool = False):
    """A ``keep`` for ``run_batch``: each finished case's record into ``sink`` (with its
    history and description where ``history``), its attributes into ``records`` (by case
    index), then the interrupt check and a step of ``progress``."""
    from auxbear.execution import interrupt
    from auxbear.store.runfile import CaseRecord

    def keep(case, result) -> None:
        rec = CaseRecord.from_result(case, result, history=history, describe=history)
        records[case.index] = rec.attrs
        sink.add(rec)
        interrupt.check()
        progress.advance()

    return keep


def run_batch(runner, cases: list, keep) -> None:
    """Run ``cases`` on ``runner``; ``keep(case, result)`` each as it is complete, the
    transient rubs owed a follow-on after it (``attractors.asymptotic.follow_on``)."""
    from auxbear.attractors.asymptotic import follow_item, follow_on

    owed = []
    for case, result in runner.run(cases):
        if result.follow_on is None:
            keep(case, result)
        else:
            owed.append((case, result))
    if owed:
        follow_on(owed, lambda items: runner.map(follow_item, items))
        for case, result in owed:
            keep(case, result)
