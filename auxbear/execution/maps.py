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
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from auxbear.errors import StudyError
from auxbear.study import check_path


@dataclass(frozen=True)
class Axis:
    path: str  # study path, e.g. "initial.beta_deg"
    values: tuple[float, ...]

    @property
    def label(self) -> str:
        return self.path.rsplit(".", 1)[-1]


MAX_AXIS_POINTS = 10**7  # a map holds at most mapping.MAX_CELLS points in all


def parse_values(text: str, what: str) -> tuple[float, ...]:
    """``start:stop:num`` (both ends included) or ``v1,v2,...``."""
    try:
        if ":" in text:
            start, stop, num = text.split(":")
            n = int(num)
            if n > MAX_AXIS_POINTS:
                raise StudyError(f"{what}: {n:,} points, more than an axis takes "
                                 f"({MAX_AXIS_POINTS:,}); coarsen it")  # fmt: skip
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


def flat_index(idx: tuple[int, ...], shape: tuple[int, ...]) -> int:
    return int(np.ravel_multi_index(idx, shape))


# --- refinement ------------------------------------------------------------------------------
# The planner works on the class grid as an array of integer labels (-1: not known yet), so
# its cost per level is a few numpy passes over the grid, whatever its size, and the parent
# holds a few bytes per cell. Labels are opaque codes: the caller maps them to classes.
UNKNOWN = -1
COARSE_TARGET = 2500  # the automatic depth aims at a coarse grid of about this many points
MIN_LEVELS = 2  # ... and refines at least this deep (small grids: the validated default)


def level_points(n: int, stride: int) -> np.ndarray:
    return np.union1d(np.arange(0, n, stride), [n - 1])


def _brackets(fine: np.ndarray, coarse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each fine index, the nearest coarse indices at or below and at or above it."""
    hi = coarse[np.searchsorted(coarse, fine, side="left")]
    lo = coarse[np.searchsorted(coarse, fine, side="right") - 1]
    return lo, hi


def levels_for(shape: tuple[int, ...], target: int = COARSE_TARGET) -> int:
    """Refinement depth whose coarse grid has at most ``target`` points (at least
    ``MIN_LEVELS``), so the coarse grid does not grow with the grid."""
    levels = MIN_LEVELS
    while math.prod(len(level_points(n, 2**levels)) for n in shape) > target and any(
        2**levels < n for n in shape
    ):
        levels += 1
    return levels


def refine(
    shape: tuple[int, ...],
    levels: int,
    simulate: Callable[[np.ndarray], np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Labels for every grid point (an int32 array of ``shape``), and where they were
    simulated (a bool array).

    ``simulate(points)`` gets an (k, ndim) array of grid indices and returns their k integer
    labels (e.g. codes of class and whirl); it is called once per level, and once per
    boundary-tracing round, with all the points that step needs.
    """
    labels = np.full(shape, UNKNOWN, dtype=np.int32)
    simulated = np.zeros(shape, dtype=bool)

    def run(mask: np.ndarray) -> None:
        points = np.argwhere(mask)
        if len(points):
            labels[tuple(points.T)] = simulate(points)
            simulated[tuple(points.T)] = True

    stride = 2**levels
    coarse = [level_points(n, stride) for n in shape]
    first = np.zeros(shape, dtype=bool)
    first[np.ix_(*coarse)] = True
    run(first)
    while stride > 1:
        stride //= 2
        fine = [level_points(n, stride) for n in shape]
        brackets = [_brackets(f, c) for f, c in zip(fine, coarse, strict=True)]
        sub = labels[np.ix_(*fine)]  # the fine grid's points (a copy)
        # every corner of each fine point's coarse cell: lo or hi along each axis
        corners = [
            labels[np.ix_(*(b[side] for b, side in zip(brackets, sides, strict=True)))]
            for sides in itertools.product((0, 1), repeat=len(shape))
        ]
        agree = np.all([c == corners[0] for c in corners[1:]], axis=0)
        new = sub == UNKNOWN
        sub[new & agree] = corners[0][new & agree]
        labels[np.ix_(*fine)] = sub
        todo = np.zeros(shape, dtype=bool)
        todo[np.ix_(*fine)] = new & ~agree
        run(todo)
        coarse = fine
    while True:  # boundary tracing: filled points next to another label get simulated
        differs = np.zeros(shape, dtype=bool)
        for d in range(len(shape)):
            a = [slice(None)] * len(shape)
            b = [slice(None)] * len(shape)
            a[d], b[d] = slice(1, None), slice(None, -1)
            step = labels[tuple(a)] != labels[tuple(b)]
            differs[tuple(a)] |= step
            differs[tuple(b)] |= step
        todo = differs & ~simulated
        if not todo.any():
            return labels, simulated
        run(todo)


def class_fractions(codes: np.ndarray, n_classes: int) -> tuple[np.ndarray, np.ndarray]:
    """Fraction of grid cells per class code (0 .. n_classes - 1) with its binomial standard
    error sqrt(p(1-p)/N).

    The error treats the cells as independent samples of the disturbance space: an estimate
    of how well the grid resolves the fraction, not of any physical uncertainty.
    """
    codes = np.asarray(codes).ravel()
    p = np.bincount(codes, minlength=n_classes)[:n_classes] / max(codes.size, 1)
    return p, np.sqrt(p * (1 - p) / max(codes.size, 1))
