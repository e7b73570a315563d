"""The refinement planner as first written (dict of labels, point by point): the reference
the vectorised planner in ``auxbear.execution.maps`` is tested against."""

import itertools
from collections.abc import Callable

Index = tuple[int, ...]


def _level_points(n: int, stride: int) -> list[int]:
    return sorted(set(range(0, n, stride)) | {n - 1})


def _brackets(i: int, coarse: list[int]) -> tuple[int, ...]:
    if i in coarse:
        return (i,)
    lo = max(c for c in coarse if c < i)
    hi = min(c for c in coarse if c > i)
    return (lo, hi)


def reference_refine(
    shape: tuple[int, ...],
    levels: int,
    simulate: Callable[[list[Index]], dict[Index, str]],
) -> tuple[dict[Index, str], set[Index]]:
    """Labels for every grid point, and the set of points that were simulated.

    ``simulate(points)`` returns a label (e.g. class and whirl) for each point; it is called
    once per level, and once per boundary-tracing round, with all the points that step needs.
    """
    stride = 2**levels
    coarse = [_level_points(n, stride) for n in shape]
    labels: dict[Index, str] = {}
    simulated: set[Index] = set()
    first = list(itertools.product(*coarse))
    labels.update(simulate(first))
    simulated.update(first)
    while stride > 1:
        fine_stride = stride // 2
        fine = [_level_points(n, fine_stride) for n in shape]
        to_run: list[Index] = []
        for point in itertools.product(*fine):
            if point in labels:
                continue
            corners = itertools.product(
                *(_brackets(i, c) for i, c in zip(point, coarse, strict=True))
            )
            found = {labels[c] for c in corners}
            if len(found) == 1:
                labels[point] = found.pop()
            else:
                to_run.append(point)
        if to_run:
            labels.update(simulate(to_run))
            simulated.update(to_run)
        stride, coarse = fine_stride, fine
    while True:  # boundary tracing
        to_run = [
            p
            for p in labels
            if p not in simulated and any(labels[q] != labels[p] for q in _neighbours(p, shape))
        ]
        if not to_run:
            return labels, simulated
        labels.update(simulate(to_run))
        simulated.update(to_run)


def _neighbours(point: Index, shape: tuple[int, ...]):
    for d in range(len(shape)):
        for step in (-1, 1):
            i = point[d] + step
            if 0 <= i < shape[d]:
                yield point[:d] + (i,) + point[d + 1 :]
