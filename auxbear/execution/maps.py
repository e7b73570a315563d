"""Basin-of-attraction maps: axes, grids and adaptive boundary refinement.

A map runs one base case over the grid of one or two study paths (e.g. ``initial.beta_deg``
x ``initial.V``, or ``mount.damping`` x ``initial.beta_deg``). With refinement, a coarse grid
(every ``2**levels``-th point of each axis, and the last) is simulated first; at each finer
level a new point is simulated only where the known points around it (the corners of its
coarse cell) disagree on the class, and otherwise takes their shared class without being
simulated. A final boundary-tracing pass then simulates every filled point that has a
neighbour of another class, until none is left: filled points lie only inside regions of one
class, and every boundary of the map is drawn from simulated points on both sides. What
refinement can still miss is a region no simulated point touches (smaller than a coarse
cell). ``levels = 0`` simulates the full grid.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from auxbear.errors import StudyError
from auxbear.study import check_path

Index = tuple[int, ...]


@dataclass(frozen=True)
class Axis:
    path: str  # study path, e.g. "initial.beta_deg"
    values: tuple[float, ...]

    @property
    def label(self) -> str:
        return self.path.rsplit(".", 1)[-1]


def parse_values(text: str, what: str) -> tuple[float, ...]:
    """``start:stop:num`` (both ends included) or ``v1,v2,...``."""
    try:
        if ":" in text:
            start, stop, num = text.split(":")
            n = int(num)
            if n < 1:
                raise ValueError
            return tuple(float(v) for v in np.linspace(float(start), float(stop), n))
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise StudyError(
            f"{what}: '{text}' is not a range; write start:stop:num (num >= 1, both ends "
            "included) or a list v1,v2,..."
        ) from None
    if not all(np.isfinite(values)):
        raise StudyError(f"{what}: values must be finite numbers")
    return values


def parse_axis(spec: str) -> Axis:
    """``path=start:stop:num`` or ``path=v1,v2,...``."""
    path, sep, rng = spec.partition("=")
    if not sep or not path:
        raise StudyError(
            f"--axis '{spec}': write PATH=start:stop:num, e.g. mount.damping=2500:20000:8"
        )
    try:
        check_path(path)
    except ValueError as e:
        raise StudyError(f"--axis: {e}") from None
    return Axis(path, parse_values(rng, f"--axis {path}"))


def check_axes(axes: list[Axis]) -> None:
    if not 1 <= len(axes) <= 2:
        raise StudyError(f"a map takes one or two axes, got {len(axes)}")
    paths = [a.path for a in axes]
    if len(set(paths)) != len(paths):
        raise StudyError(f"map axes repeat a path: {paths}")
    for a in axes:
        if len(set(a.values)) != len(a.values):
            raise StudyError(f"axis {a.path}: values repeat; give distinct values")


def shape_of(axes: list[Axis]) -> tuple[int, ...]:
    return tuple(len(a.values) for a in axes)


def flat_index(idx: Index, shape: tuple[int, ...]) -> int:
    return int(np.ravel_multi_index(idx, shape))


# --- refinement ------------------------------------------------------------------------------
def _level_points(n: int, stride: int) -> list[int]:
    return sorted(set(range(0, n, stride)) | {n - 1})


def _brackets(i: int, coarse: list[int]) -> tuple[int, ...]:
    if i in coarse:
        return (i,)
    lo = max(c for c in coarse if c < i)
    hi = min(c for c in coarse if c > i)
    return (lo, hi)


def refine(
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


def class_fractions(classes: Iterable[str], names: tuple[str, ...]):
    """Fraction of grid cells per class with its binomial standard error sqrt(p(1-p)/N).

    The error treats the cells as independent samples of the disturbance space: an estimate
    of how well the grid resolves the fraction, not of any physical uncertainty.
    """
    classes = list(classes)
    n = len(classes)
    p = np.array([classes.count(c) / n for c in names])
    return p, np.sqrt(p * (1 - p) / n)
