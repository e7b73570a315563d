"""The structure of a basin map, as Attractors.jl and the basin literature measure it.

- **Basin entropy** (Daza et al., Sci. Rep. 6, 31416, 2016): the grid is tiled into boxes of
  ``box`` x ``box`` cells; a box whose cells fall in classes with fractions p_j has entropy
  ``S = -sum p_j ln p_j``. ``S_b`` is the mean over all boxes, ``S_bb`` the mean over the
  boxes that hold more than one class (boundary boxes). ``S_bb > ln 2`` is a sufficient
  condition for a fractal boundary (the "ln 2 criterion"): two classes separated by a smooth
  curve never give a box more than ln 2.
- **Uncertainty exponent** (Grebogi, McDonald, Ott and Yorke, Phys. Lett. A 99, 415, 1983):
  the fraction f(eps) of cells whose class changes within eps (here: the cells eps grid
  steps away along either axis) scales as eps^alpha. A smooth boundary has alpha = 1; a
  fractal one alpha = D - d < 1, with d its box-counting dimension in the D-dimensional map
  (D = 2 for a two-axis map). alpha is the slope of log f against log eps.
- **Finite-time recovery**: the fraction of simulated cells back to contact-free levitation
  by time T (no contact at all; recovered at the last contact; a transient rub at its
  end), with its binomial error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BasinEntropy:
    S_b: float
    S_bb: float
    boxes: int
    boundary_boxes: int
    box: int

    @property
    def fractal(self) -> bool:
        """The ln 2 criterion: sufficient (not necessary) for a fractal boundary."""
        return self.S_bb > math.log(2)


def _as_2d(classes: np.ndarray) -> np.ndarray:
    c = np.asarray(classes)
    return c[:, None] if c.ndim == 1 else c


def basin_entropy(classes: np.ndarray, box: int = 5) -> BasinEntropy:
    """Basin and boundary basin entropy of a class grid (1-D or 2-D) in ``box``-cell boxes
    (whole boxes only; a ragged edge is left out). Cells < 0 (unknown) are left out."""
    c = _as_2d(classes)
    b0, b1 = box, box if c.shape[1] > 1 else 1
    n0, n1 = c.shape[0] // b0, c.shape[1] // b1
    if n0 == 0 or n1 == 0:
        raise ValueError(f"a {c.shape} grid holds no whole box of {box} cells")
    tiles = c[: n0 * b0, : n1 * b1].reshape(n0, b0, n1, b1).swapaxes(1, 2).reshape(n0 * n1, -1)
    entropies = []
    for t in tiles:
        t = t[t >= 0]
        if not t.size:
            continue
        p = np.bincount(t) / t.size
        p = p[p > 0]
        entropies.append(float(-(p * np.log(p)).sum()))
    s = np.array(entropies)
    boundary = s[s > 0]
    return BasinEntropy(
        S_b=float(s.mean()) if s.size else 0.0,
        S_bb=float(boundary.mean()) if boundary.size else 0.0,
        boxes=int(s.size),
        boundary_boxes=int(boundary.size),
        box=box,
    )


def uncertain_fraction(classes: np.ndarray, eps: int) -> float:
    """Fraction of cells whose class differs from a cell ``eps`` steps away along either
    axis (of the cells that have such a neighbour inside the grid)."""
    c = _as_2d(classes)
    uncertain = np.zeros(c.shape, dtype=bool)
    counted = np.zeros(c.shape, dtype=bool)
    for axis in (0, 1):
        if c.shape[axis] <= eps:
            continue
        lo = [slice(None)] * 2
        hi = [slice(None)] * 2
        lo[axis], hi[axis] = slice(0, -eps), slice(eps, None)
        a, b = c[tuple(lo)], c[tuple(hi)]
        diff = (a != b) & (a >= 0) & (b >= 0)
        known = (a >= 0) & (b >= 0)
        uncertain[tuple(lo)] |= diff
        uncertain[tuple(hi)] |= diff
        counted[tuple(lo)] |= known
        counted[tuple(hi)] |= known
    return float(uncertain[counted].mean()) if counted.any() else 0.0


@dataclass(frozen=True)
class UncertaintyExponent:
    alpha: float
    eps: tuple[int, ...]  # [grid steps]
    fraction: tuple[float, ...]
    dimension: int  # of the map

    @property
    def boundary_dimension(self) -> float:
        return self.dimension - self.alpha


def uncertainty_exponent(classes: np.ndarray, eps=None) -> UncertaintyExponent:
    """alpha from a least-squares fit of log f(eps) against log eps, over ``eps`` (grid
    steps; default 1, 2, 4, ... up to an eighth of the longer axis: an axis shorter than
    eps is left out at that eps)."""
    c = _as_2d(classes)
    dim = 2 if min(c.shape) > 1 else 1
    if eps is None:
        top = max(1, max(c.shape) // 8)
        eps = [2**k for k in range(int(math.log2(top)) + 1)]
    f = [uncertain_fraction(c, int(e)) for e in eps]
    keep = [(e, v) for e, v in zip(eps, f, strict=True) if v > 0]
    if len(keep) < 2:
        return UncertaintyExponent(float("nan"), tuple(eps), tuple(f), dim)
    x = np.log([e for e, _ in keep])
    y = np.log([v for _, v in keep])
    alpha = float(np.polyfit(x, y, 1)[0])
    return UncertaintyExponent(alpha, tuple(int(e) for e in eps), tuple(f), dim)


def recovery_times(classes: np.ndarray, last_contact: np.ndarray, rub_end: np.ndarray,
                   codes: dict) -> np.ndarray:  # fmt: skip
    """Per cell, when the rotor is back to contact-free levitation [s]: 0 without
    contact, the last contact for a recovery, the rub's end for a transient rub; inf where
    it never is; NaN where unknown (a cell filled by refinement has no metrics)."""
    c = np.asarray(classes)
    t = np.full(c.shape, np.inf)
    t[c == codes["no_contact"]] = 0.0
    rec = c == codes["recovered"]
    t[rec] = np.asarray(last_contact)[rec]
    rub = c == codes["transient_rub"]
    t[rub] = np.asarray(rub_end)[rub]
    return t


def recovered_within(times: np.ndarray, T_values) -> tuple[np.ndarray, np.ndarray, int]:
    """Fraction of the cells with a known recovery time recovered by each T, its binomial
    standard error, and how many cells that is."""
    t = np.asarray(times, dtype=float).ravel()
    t = t[~np.isnan(t)]
    n = t.size
    frac = np.array([(t <= T).mean() if n else np.nan for T in T_values])
    err = np.sqrt(frac * (1 - frac) / max(n, 1))
    return frac, err, n
