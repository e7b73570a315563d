"""Pseudo-arclength continuation of periodic orbits, with bifurcation detection.

The algorithm knows nothing about rotors: a ``MapProblem`` gives the stroboscopic map
``Phi(x, p)`` of some periodically forced system with its Jacobians, and ``continue_branch``
traces the curve ``Phi(x, p) = x`` through folds (as in AUTO-07p and NLvib: Keller's
pseudo-arclength condition, a secant predictor, Newton on the bordered system). Unknowns
and the parameter are measured in scales (``MapProblem.scales``, ``p_scale``), so one step
length means the same in every direction.

Bifurcations are detected between consecutive points from the multipliers (the eigenvalues
of the monodromy dPhi/dx) and the tangent:

- ``fold``: the tangent's parameter component changes sign (a real multiplier crosses +1);
- ``period_doubling``: a real multiplier crosses -1;
- ``neimark_sacker``: a complex pair crosses the unit circle.

Each is reported with the index of the point after it. Period doublings and Neimark-Sacker
points are located by regula falsi on their test functions (mu + 1, |mu| - 1), the orbit
solved at each trial parameter; folds by linear interpolation of the tangent's dp (at
fixed p the orbit's Jacobian is singular at a fold).
A problem may also end a branch (``MapProblem.stop_reason``), e.g. where an orbit grazes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

NEWTON_TOLERANCE = 1e-9  # [scales]: the corrector's step
LOCATE_TOLERANCE = 1e-10  # [p scales]: period-doubling and Neimark-Sacker locations
MAX_CORRECTOR_ITERATIONS = 8
GROW, SHRINK = 1.5, 0.5  # step length after an easy (<= 3 iterations) or failed correction


@dataclass
class MapPoint:
    """What a problem reports at one evaluation."""

    phi: np.ndarray  # Phi(x, p)
    jac_x: np.ndarray | None  # dPhi/dx (n, n)
    jac_p: np.ndarray | None  # dPhi/dp (n,)
    info: dict = field(default_factory=dict)  # scalars to store with the point


class MapProblem:
    """Interface: ``n`` unknowns with ``scales``; ``evaluate(x, p, jacobian)`` returns a
    ``MapPoint`` (``None`` if the map cannot be evaluated there); ``stop_reason(prev, this)``
    returns a reason to end the branch between two points' infos, or ""."""

    scales: np.ndarray
    p_scale: float

    def evaluate(self, x: np.ndarray, p: float, jacobian: bool = True) -> MapPoint | None:
        raise NotImplementedError

    def stop_reason(self, prev: dict, this: dict) -> str:
        return ""

    def failure(self) -> str:
        """Why the last ``evaluate`` returned None, if the problem knows."""
        return ""


@dataclass
class Branch:
    p: list = field(default_factory=list)
    x: list = field(default_factory=list)
    multipliers: list = field(default_factory=list)
    info: list = field(default_factory=list)
    bifurcations: list = field(default_factory=list)  # dicts: kind, p, index, detail
    stop: str = ""

    @property
    def stable(self) -> np.ndarray:
        return np.array([np.max(np.abs(m)) < 1.0 for m in self.multipliers])


def _bordered(pt: MapPoint, tangent: np.ndarray, s: np.ndarray, ps: float) -> np.ndarray:
    """Jacobian of [Phi(x, p) - x; tangent . (u - u_pred)] in scaled unknowns u."""
    n = len(s)
    J = np.empty((n + 1, n + 1))
    J[:n, :n] = (pt.jac_x - np.eye(n)) * s[None, :] / s[:, None]
    J[:n, n] = pt.jac_p * ps / s
    J[n, :] = tangent
    return J


def _correct(problem, u_pred, tangent, s, ps):
    """Newton on the bordered system from the predicted point; ``(u, point, iterations)``
    or ``(None, None, iterations)``."""
    u = u_pred.copy()
    n = len(s)
    for it in range(1, MAX_CORRECTOR_ITERATIONS + 1):
        x, p = u[:n] * s, u[n] * ps
        pt = problem.evaluate(x, p)
        if pt is None:
            return None, None, it
        r = np.empty(n + 1)
        r[:n] = (pt.phi - x) / s
        r[n] = tangent @ (u - u_pred)
        du = np.linalg.solve(_bordered(pt, tangent, s, ps), -r)
        u = u + du
        if np.max(np.abs(du)) < NEWTON_TOLERANCE:
            return u, pt, it
    return None, None, MAX_CORRECTOR_ITERATIONS


def _tangent(pt: MapPoint, s, ps, previous=None):
    """Unit null vector of [dPhi/dx - I, dPhi/dp] in scaled unknowns, oriented along
    ``previous`` (or towards increasing p)."""
    n = len(s)
    A = np.empty((n, n + 1))
    A[:, :n] = (pt.jac_x - np.eye(n)) * s[None, :] / s[:, None]
    A[:, n] = pt.jac_p * ps / s
    t = np.linalg.svd(A)[2][-1]
    ref = previous if previous is not None else np.eye(n + 1)[n]
    return t if t @ ref >= 0 else -t


def _multipliers(pt: MapPoint) -> np.ndarray:
    m = np.linalg.eigvals(pt.jac_x)
    return m[np.argsort(-np.abs(m), kind="stable")]


def _pd_test(m: np.ndarray) -> float:
    """Period doubling: the smallest real multiplier plus 1 (inf without real ones)."""
    real = m[np.abs(m.imag) < 1e-9].real
    return float((real + 1.0).min(initial=np.inf))


def _ns_test(m: np.ndarray) -> float:
    """Neimark-Sacker: the largest modulus of a complex pair minus 1 (inf without one)."""
    pair = m[m.imag > 1e-9]
    return float(np.abs(pair).max() - 1.0) if len(pair) else np.inf


TESTS = {"period_doubling": _pd_test, "neimark_sacker": _ns_test}


def _crossings(i, p0, p1, m0, m1, t0, t1) -> list[dict]:
    """Bifurcations between points i-1 and i (parameters p0, p1), located by linear
    interpolation of their test functions."""
    found = []

    def at(f0, f1):
        return p0 + (p1 - p0) * f0 / (f0 - f1)

    if t0[-1] * t1[-1] < 0:
        found.append({"kind": "fold", "p": at(t0[-1], t1[-1]), "index": i})
    for kind, test in TESTS.items():
        f0, f1 = test(m0), test(m1)
        if np.isfinite(f0) and np.isfinite(f1) and f0 * f1 < 0:
            found.append({"kind": kind, "p": at(f0, f1), "index": i})
    return found


def _locate(problem, kind, pa, pb, xa, xb, s, ps):
    """A period doubling or Neimark-Sacker point between two branch points, by regula falsi
    (Illinois) on its test function, the orbit solved at each trial parameter. Folds stay
    interpolated: at fixed p the orbit's Jacobian is singular there. None if it fails."""
    test = TESTS[kind]
    n = len(s)

    def solve(p, x_guess):
        u, pt, _ = _correct_at_p(problem, np.concatenate([x_guess / s, [p / ps]]), s, ps, p)
        return (None, None) if u is None else (u[:n] * s, test(_multipliers(pt)))

    xa, ga = solve(pa, xa)
    xb, gb = solve(pb, xb)
    if xa is None or xb is None or not np.isfinite(ga * gb) or ga * gb >= 0:
        return None
    side = 0
    for _ in range(40):
        p = (pa * gb - pb * ga) / (gb - ga)
        w = (p - pa) / (pb - pa)
        x, g = solve(p, (1 - w) * xa + w * xb)
        if x is None or not np.isfinite(g):
            return None
        if abs(p - pa) < LOCATE_TOLERANCE * ps or abs(p - pb) < LOCATE_TOLERANCE * ps:
            return p
        if g * gb < 0:
            pa, xa, ga = pb, xb, gb
            side = 0
        else:
            ga = ga / 2 if side == 1 else ga  # Illinois: halve the stale end's value
            side = 1
        pb, xb, gb = p, x, g
    return p


def continue_branch(
    problem: MapProblem,
    x0: np.ndarray,
    p0: float,
    p_stop: float,
    step: float = 0.02,
    max_step: float = 0.1,
    min_step: float = 1e-5,
    max_points: int = 400,
) -> Branch:
    """Trace the branch through the solution ``x0`` at ``p0`` (a converged orbit) towards
    ``p_stop``. ``step``, ``max_step`` and ``min_step`` are arclengths in scales. Ends at
    ``p_stop`` (the last point lands on it), after ``max_points``, where the corrector fails
    at ``min_step``, or where the problem says stop."""
    s, ps = problem.scales, problem.p_scale
    n = len(s)
    pt = problem.evaluate(x0, p0)
    if pt is None:
        raise ValueError("the start point cannot be evaluated")
    branch = Branch()
    direction = math.copysign(1.0, p_stop - p0)
    tangent = _tangent(pt, s, ps, np.eye(n + 1)[n] * direction)
    u = np.concatenate([x0 / s, [p0 / ps]])

    def add(u, pt, tangent):
        branch.p.append(float(u[n] * ps))
        branch.x.append(u[:n] * s)
        branch.multipliers.append(_multipliers(pt))
        branch.info.append(pt.info)
        branches_t.append(tangent)

    branches_t: list = []
    add(u, pt, tangent)
    h = step
    while len(branch.p) < max_points:
        u_pred = u + h * tangent
        if (u_pred[n] * ps - p_stop) * direction > 0:  # land on p_stop: a natural step in p
            frac = (p_stop / ps - u[n]) / (u_pred[n] - u[n])
            u_pred = u + frac * h * tangent
            u_new, pt_new, its = _correct_at_p(problem, u_pred, s, ps, p_stop)
            if u_new is not None:
                add(u_new, pt_new, _tangent(pt_new, s, ps, tangent))
                _check(problem, branch, branches_t)
                reason = problem.stop_reason(branch.info[-2], branch.info[-1])
                branch.stop = reason or f"reached {p_stop:g}"  # the last point is checked too
                return branch
        else:
            u_new, pt_new, its = _correct(problem, u_pred, tangent, s, ps)
        if u_new is None:
            h *= SHRINK
            if h < min_step:
                why = problem.failure()
                branch.stop = why or "the corrector failed at the smallest step"
                return branch
            continue
        t_new = _tangent(pt_new, s, ps, tangent)
        add(u_new, pt_new, t_new)
        _check(problem, branch, branches_t)
        reason = problem.stop_reason(branch.info[-2], branch.info[-1])
        if reason:
            branch.stop = reason
            return branch
        u, tangent = u_new, t_new
        h = min(h * GROW, max_step) if its <= 3 else h
    branch.stop = f"{max_points} points"
    return branch


def _correct_at_p(problem, u_pred, s, ps, p):
    """Newton in x alone at fixed ``p`` (the last point, landing on the stop value)."""
    n = len(s)
    x = u_pred[:n] * s
    for it in range(1, MAX_CORRECTOR_ITERATIONS + 1):
        pt = problem.evaluate(x, p)
        if pt is None:
            return None, None, it
        dx = np.linalg.solve(pt.jac_x - np.eye(n), -(pt.phi - x))
        x = x + dx
        if np.max(np.abs(dx / s)) < NEWTON_TOLERANCE:
            return np.concatenate([x / s, [p / ps]]), pt, it
    return None, None, MAX_CORRECTOR_ITERATIONS


def _check(problem, branch: Branch, tangents: list) -> None:
    i = len(branch.p) - 1
    if i < 1:
        return
    found = _crossings(
        i,
        branch.p[i - 1],
        branch.p[i],
        branch.multipliers[i - 1],
        branch.multipliers[i],
        tangents[i - 1],
        tangents[i],
    )
    s, ps = problem.scales, problem.p_scale
    for b in found:
        if b["kind"] in TESTS:
            p = _locate(problem, b["kind"], branch.p[i - 1], branch.p[i], branch.x[i - 1],
                        branch.x[i], s, ps)  # fmt: skip
            if p is not None:
                b["p"], b["located"] = float(p), "regula falsi"
            else:
                b["located"] = "interpolation"
        else:
            b["located"] = "interpolation"
    branch.bifurcations += found
