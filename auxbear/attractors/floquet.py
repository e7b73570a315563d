"""Floquet multipliers of a periodic orbit and what follows from them (MODEL.md).

The multipliers are the eigenvalues of the monodromy matrix (the stroboscopic map's
Jacobian). States that nothing feeds back (the PID integral with w_I = 0, the actuator lag
without a closed-loop law) contribute multipliers of exactly 1: they are trivial and left
out of the verdict. Stable: every non-trivial multiplier inside the unit circle. Growth
rate: ln|mu_max| / T.

The escape time of a state near an unstable orbit is how long its deviation along the
leading unstable direction takes to grow to ``ESCAPE_RADIUS``: ln(ESCAPE_RADIUS / d0) /
growth rate, with d0 the deviation's component along that direction. Deviations are
measured in units of each state's scale (c_r for positions, c_r Omega for velocities), so
the radius is 10 % of the clearance: beyond it the linearisation no longer describes the
motion. The estimate depends on the radius only logarithmically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ESCAPE_RADIUS = 0.1  # [state scales]: the linear neighbourhood of an orbit


@dataclass(frozen=True)
class Floquet:
    multipliers: np.ndarray  # (N_STATE,) complex; trivial ones included, largest first
    trivial: np.ndarray  # (N_STATE,) bool
    period: float  # [s]
    right: np.ndarray  # (N_STATE,) complex: leading non-trivial eigenvector, scaled states,
    left: np.ndarray  # its left eigenvector, normalised so that left^H right = 1

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers[~self.trivial])))

    @property
    def stable(self) -> bool:
        return self.max_multiplier < 1.0

    @property
    def growth_rate(self) -> float:
        """ln|mu_max| / T [1/s]: negative for a stable orbit."""
        return math.log(self.max_multiplier) / self.period

    @property
    def leading(self) -> complex:
        return complex(self.multipliers[~self.trivial][0])

    def deviation(self, d_scaled: np.ndarray) -> complex:
        """Component of a deviation from the orbit (in state scales) along ``right``."""
        return complex(np.vdot(self.left, d_scaled))

    def escape_time(self, d_scaled: np.ndarray) -> float:
        """Expected time [s] for a deviation ``d_scaled`` (state scales) to leave the
        orbit's neighbourhood; inf for a stable orbit, 0 once it is outside already."""
        if self.stable:
            return math.inf
        d0 = abs(self.deviation(d_scaled))
        if d0 >= ESCAPE_RADIUS:
            return 0.0
        if d0 == 0.0:
            return math.inf
        return math.log(ESCAPE_RADIUS / d0) / self.growth_rate


def floquet(
    monodromy: np.ndarray, active: np.ndarray, n_state: int, scales: np.ndarray, period: float
) -> Floquet:
    """Multipliers of the map whose Jacobian over the ``active`` states is ``monodromy``
    (physical units); the inactive states add trivial multipliers 1."""
    s = scales[active]
    M = monodromy / s[:, None] * s[None, :]  # in state scales: balanced for eig
    vals, right = np.linalg.eig(M)
    order = np.argsort(-np.abs(vals), kind="stable")
    vals, right = vals[order], right[:, order]
    v = right[:, 0]
    v = v / v[np.argmax(np.abs(v))]  # largest component 1: a sign convention for branches
    lvals, lvecs = np.linalg.eig(M.T)
    w = lvecs[:, np.argmin(np.abs(lvals - vals[0]))].conj()
    w = w / np.vdot(w, v).conjugate()  # so that vdot(w, v) = w^H v = 1
    n_trivial = n_state - len(active)
    full_right = np.zeros(n_state, dtype=complex)
    full_left = np.zeros(n_state, dtype=complex)
    full_right[active], full_left[active] = v, w
    mults = np.concatenate([vals, np.ones(n_trivial, dtype=complex)])
    trivial = np.concatenate([np.zeros(len(vals), bool), np.ones(n_trivial, bool)])
    return Floquet(mults, trivial, period, full_right, full_left)
