"""Newton shooting for periodic orbits, with the monodromy matrix by finite differences.

The orbit through ``x`` at period boundary ``t0`` is a zero of ``F(x) = Phi(x) - x``, with
``Phi`` the stroboscopic map (``periodic``). Newton's method needs ``dPhi/dx``, the
monodromy matrix. It is taken by forward differences of the kernel's own flow, one
perturbed copy per active state, all integrated in one kernel call with the base point.
Why finite differences and not the variational equations: the map is fixed-step RK4, so
the differences differentiate exactly the map whose fixed point is solved (no mismatch
between a discretised flow and a separately discretised variational system), and the
right-hand side needs no hand-written Jacobian of the tanh bearing, the inverted Hertz law
and the friction. Accuracy: with steps of ``FD_STEP`` state scales the truncation error of a
multiplier is about FD_STEP times the map's curvature, the rounding error about 1e-16 /
FD_STEP; ``tests/test_orbit.py`` measures the result against exp(lambda T) of the linearised
system to 1e-6. RK4's own error in the multipliers falls as dt^4 (also tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.analysis.metrics import wrap_deg
from auxbear.attractors.floquet import Floquet, floquet
from auxbear.attractors.periodic import PeriodicSystem
from auxbear.kernel import layout as L
from auxbear.kernel.flow import (
    F_CONTACT_STEPS,
    F_FORCE_SUM,
    F_MAX_FORCE,
    F_MAX_RADIUS,
    F_REL_ANGMOM,
    F_STEPS,
    F_SYNC_IM,
    F_SYNC_RE,
)

FD_STEP = 1e-7  # finite-difference step [state scales]
TOLERANCE = 1e-9  # converged: the Newton step is below this many state scales in every state
MAX_ITERATIONS = 12
MAX_NEWTON_STEP = 0.2  # [state scales]: a longer Newton step is shortened to this
CHORD_BELOW = 1e-3  # [state scales]: below this step the monodromy is reused
BORROWED_RATE = 0.5  # a borrowed Jacobian is kept while each step is below this x the last


@dataclass(frozen=True)
class PeriodicOrbit:
    """A fixed point of the stroboscopic map and its statistics over one period."""

    system: PeriodicSystem
    t0: float  # the period boundary where ``state`` lies [s]
    state: np.ndarray  # (n,): the case's state layout
    converged: bool
    residual: float  # max |Phi(x) - x| in state scales at ``state``
    distance: float  # the last Newton step, max over states [state scales]: the error
    iterations: int
    monodromy: np.ndarray | None  # (n_active, n_active), physical units
    floquet: Floquet | None  # None where the map failed (``status``)
    stats: np.ndarray  # (bearings, N_FLOW_STATS): kernel.flow statistics over one period
    rk4_steps: int  # cost: RK4 steps taken by the solve, perturbed copies included
    status: int  # layout.STATUS_* of the last map evaluation

    @property
    def period(self) -> float:
        return self.system.period

    @property
    def statistics(self) -> dict:
        return orbit_statistics(self.stats, self.system)

    @property
    def mean_contact_force(self) -> float:
        return self.statistics["mean_contact_force"]

    @property
    def contact_fraction(self) -> float:
        return self.statistics["contact_fraction"]

    @property
    def sync_vector(self) -> complex:
        """The synchronous vector (eq. 8) at the governing bearing."""
        st = self.stats[governing(self.stats)]
        return complex(st[F_SYNC_RE], st[F_SYNC_IM]) / st[F_STEPS]

    @property
    def sync_phase_lag_deg(self) -> float:
        return self.statistics["sync_phase_lag_deg"]

    @property
    def whirl(self) -> str:
        return self.statistics["whirl"]

    def scaled_deviation(self, y: np.ndarray) -> np.ndarray:
        """``y - state`` in state scales."""
        return (np.asarray(y) - self.state) / self.system.scales

    def summary(self) -> dict:
        """The JSON-ready description ``auxbear orbit`` prints."""
        fl = self.floquet
        out = {
            "status": L.STATUS_NAMES[self.status],
            "case": self.system.case.name,
            "converged": self.converged,
            "residual": self.residual,
            "newton_step": self.distance,
            "iterations": self.iterations,
            "t0": self.t0,
            "period": self.period,
            "periods": self.system.periods,
            "step": self.system.dt,
            **self.statistics,
            "rk4_steps": self.rk4_steps,
            "state": [float(v) for v in self.state],
        }
        if fl is not None:
            out |= {
                "floquet_multipliers": [[m.real, m.imag] for m in fl.multipliers],
                "trivial_multipliers": [bool(b) for b in fl.trivial],
                "max_multiplier": fl.max_multiplier,
                "stable": fl.stable and self.converged,
                "growth_rate": fl.growth_rate,
            }
        return out


def governing(stats: np.ndarray) -> int:
    """The bearing whose statistics are the orbit's: the one of largest mean contact force
    (the first where none touches), as a description's trajectory metrics have it."""
    return int(np.argmax(stats[:, F_FORCE_SUM]))


def bearing_statistics(stats: np.ndarray, phase_deg: float) -> dict:
    """One bearing's period of ``kernel.flow`` sums as statistics (MODEL.md conventions)."""
    n = stats[F_STEPS]
    sync = complex(stats[F_SYNC_RE], stats[F_SYNC_IM]) / n
    phi = math.radians(phase_deg)
    contact = stats[F_CONTACT_STEPS] / n
    return {
        "mean_contact_force": float(stats[F_FORCE_SUM] / n),
        "peak_contact_force": float(stats[F_MAX_FORCE]),
        "contact_fraction": float(contact),
        "max_rotor_radius": float(stats[F_MAX_RADIUS]),
        "whirl": "" if contact == 0 else ("forward" if stats[F_REL_ANGMOM] > 0 else "backward"),
        "sync_amplitude": abs(sync),
        "sync_phase_lag_deg": wrap_deg(math.degrees(phi - math.atan2(sync.imag, sync.real))),
    }


def orbit_statistics(stats: np.ndarray, ps: PeriodicSystem) -> dict:
    """The orbit's statistics: the governing bearing's (``governing``), and on a rotor
    description every bearing's as ``<name>.<statistic>`` with ``governing_bearing``."""
    m = ps.model
    per = [bearing_statistics(stats[b], m.phases_deg[b]) for b in range(len(m.bearings))]
    g = governing(stats)
    out = dict(per[g])
    if ps.case.stations is not None:
        out["governing_bearing"] = m.bearings[g]
        for name, values in zip(m.bearings, per, strict=True):
            out |= {f"{name}.{k}": v for k, v in values.items()}
    return out


def monodromy(ps: PeriodicSystem, x: np.ndarray, t0: float):
    """``(dPhi/dx over the active states at x, the coarse map's Phi(x))``, or ``(None,
    None)`` if the map fails there. It differences a coarser map (``jacobian_steps``):
    Newton then converges to the fixed point of the fine map at a slightly lower rate, for
    a fraction of the cost."""
    act = ps.active
    h = FD_STEP * ps.scales[act]
    rows = np.repeat(np.asarray(x, dtype=np.float64)[None, :], len(act) + 1, axis=0)
    rows[1 + np.arange(len(act)), act] += h
    Yc, _, status = ps.flow(rows, t0, coarse=True)
    if status != L.STATUS_OK:
        return None, None
    return ((Yc[1:, act] - Yc[0, act]) / h[:, None]).T, Yc[0]  # column j: d Phi / d x_j


def find_orbit(
    ps: PeriodicSystem,
    x_start: np.ndarray,
    t0: float,
    jacobian: np.ndarray | None = None,
    multipliers: bool = True,
) -> PeriodicOrbit:
    """Newton shooting from ``x_start`` at period boundary ``t0``.

    Far from the orbit each iteration takes a fresh monodromy (n_active + 1 copies in one
    kernel call). Once a step is below CHORD_BELOW the monodromy is kept (chord iterations:
    one period of the map each) for as long as the steps keep shrinking. A ``jacobian``
    given (a neighbouring system's monodromy: continuation) is used from the first
    iteration on, updated by Broyden's rule after each step, for as long as each step is
    below BORROWED_RATE times the last; then fresh monodromies take over. The multipliers
    are always those of a monodromy taken at the returned state; ``multipliers=False``
    leaves them out of a converged orbit (``floquet`` and ``monodromy`` None) where only its
    state is wanted.
    """
    act = ps.active
    s = ps.scales[act]
    x = np.array(x_start, dtype=np.float64)
    n_jac = (len(act) + 1) * ps.jacobian_steps
    steps = 0
    residual = step = math.inf
    M, fresh, chord = jacobian, False, jacobian is not None
    borrowed = jacobian is not None
    last = None  # (F, dx) of the last borrowed step, for Broyden's update
    for it in range(MAX_ITERATIONS + 1):
        Y, stats, status = ps.flow(x, t0)
        steps += ps.n_steps
        if status != L.STATUS_OK:
            break
        stats = stats[0]
        F = Y[0, act] - x[act]
        residual = float(np.max(np.abs(F) / s))
        fresh = not chord or M is None
        if borrowed and not fresh and last is not None:  # Broyden: M learns from the step
            dF, dx0 = F - last[0], last[1]
            M = M + np.outer(dF - (M - np.eye(len(act))) @ dx0, dx0) / (dx0 @ dx0)
        if fresh:
            borrowed = False
            M, _ = monodromy(ps, x, t0)
            steps += n_jac
            if M is None:
                status = L.STATUS_NONFINITE
                break
        # A small residual alone is not convergence: along a multiplier near 1 it is
        # (mu - 1) times the distance. The Newton step is the distance.
        dx = np.linalg.solve(M - np.eye(len(act)), -F)
        previous, step = step, float(np.max(np.abs(dx) / s))
        if step < TOLERANCE or it == MAX_ITERATIONS:
            break
        if borrowed:  # a borrowed Jacobian: kept only while it converges fast
            chord = step < BORROWED_RATE * previous
        else:
            chord = step < CHORD_BELOW and (fresh or step < 0.5 * previous)
        if step > MAX_NEWTON_STEP:
            dx *= MAX_NEWTON_STEP / step
        x[act] += dx
        last = (F, dx)
    converged = status == L.STATUS_OK and step < TOLERANCE
    if converged and not multipliers:
        M = None
    elif converged and not fresh:
        M, _ = monodromy(ps, x, t0)
        steps += n_jac
    fl = floquet(M, act, ps.model.size, ps.scales, ps.period) if M is not None else None
    return PeriodicOrbit(ps, t0, x, converged, residual, step, it, M, fl, stats, steps, status)
