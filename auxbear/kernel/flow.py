"""The flow map: fixed-step RK4 from any start time, for periodic-orbit shooting.

``propagate`` advances a state in place over ``n_steps`` steps of ``dt`` from ``t0`` and sums
per-step statistics of the orbit it traces (``F_*`` below). Shooting differentiates this
map by finite differences, so it must be a smooth function of the start state: a fixed step
grid (no step-size control, no contact-onset retraction) gives exactly that, and the
Hertz law is C^1 at contact onset (its tangent stiffness falls to zero there), so the map
stays differentiable where a period crosses onset or loss of contact.

The sums use the left point of each step: for a periodic integrand over a whole period that
is the trapezoidal rule, spectrally accurate.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.accumulate import check_state
from auxbear.kernel.rhs import rhs
from auxbear.kernel.runge_kutta import failed, rk_stages, rk_update
from auxbear.kernel.systems import PointSystem
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS

(
    F_STEPS,  # steps summed
    F_FORCE_SUM,  # sum of contact force [N]
    F_CONTACT_STEPS,  # steps in contact
    F_SYNC_RE,  # sum of z_r exp(-i Omega t) [m] (eq. 8)
    F_SYNC_IM,
    F_MAX_FORCE,  # largest contact force [N]
    F_MAX_RADIUS,  # largest |z_r| [m]
    F_REL_ANGMOM,  # sum of Im(conj(r) r'), r = z_r - z_b: whirl direction [m^2/s]
) = range(8)
N_FLOW_STATS = 8


@njit(cache=True)
def propagate(y, t0, dt, n_steps, P, mount, act, ctrl, stats, K, tmp, diag, fc_stage):
    """Advance ``y`` (N_STATE,) in place by ``n_steps`` RK4 steps of ``dt`` [s] from ``t0``
    (``runge_kutta.rk_stages`` over ``tableaux.RK4_*``), adding to ``stats``
    (N_FLOW_STATS,). ``K`` (4, N_STATE), ``tmp`` (N_STATE,), ``diag`` (N_DIAG,) and
    ``fc_stage`` (1,) are workspace. Returns a ``layout.STATUS_*`` code."""
    omega = P[L.P_OMEGA]
    system = PointSystem(P, mount, act)
    for i in range(n_steps):
        t = t0 + i * dt
        fc = rhs(t, y, P, mount, act, ctrl, K[0], diag)
        if fc < 0.0:
            return L.STATUS_CONTACT_LAW_LIMIT
        stats[F_STEPS] += 1.0
        if fc > 0.0:
            stats[F_FORCE_SUM] += fc
            stats[F_CONTACT_STEPS] += 1.0
            if fc > stats[F_MAX_FORCE]:
                stats[F_MAX_FORCE] = fc
        c, s = math.cos(omega * t), math.sin(omega * t)
        stats[F_SYNC_RE] += y[L.XR] * c + y[L.YR] * s
        stats[F_SYNC_IM] += y[L.YR] * c - y[L.XR] * s
        radius = math.sqrt(y[L.XR] ** 2 + y[L.YR] ** 2)
        if radius > stats[F_MAX_RADIUS]:
            stats[F_MAX_RADIUS] = radius
        rx, ry = y[L.XR] - y[L.XB], y[L.YR] - y[L.YB]
        stats[F_REL_ANGMOM] += rx * (y[L.VYR] - y[L.VYB]) - ry * (y[L.VXR] - y[L.VXB])
        _, fs, _, _ = rk_stages(
            system, t, y, dt, RK4_ROWS, RK4_NODES, t + dt, ctrl, K, tmp, fc_stage, diag, fc_stage,
            diag,
        )  # fmt: skip
        if fs < 0.0:
            return L.STATUS_CONTACT_LAW_LIMIT
        if failed(fs):  # a non-finite stage: the step's end state is not finite either
            return L.STATUS_NONFINITE
        rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        status = check_state(y, P)
        if status != L.STATUS_OK:
            return status
    return L.STATUS_OK


@njit(cache=True)
def propagate_columns(Y, t0, dt, n_steps, P, mount, act, ctrl, stats):
    """``propagate`` each row of ``Y`` (m, N_STATE) in place (the shooting method's base
    point and its finite-difference perturbations in one call); ``stats`` (m, N_FLOW_STATS).
    Returns the worst status."""
    n = Y.shape[1]
    K = np.empty((len(RK4_WEIGHTS), n))
    tmp = np.empty(n)
    diag = np.empty(L.N_DIAG)
    fc_stage = np.empty(1)
    worst = L.STATUS_OK
    for j in range(Y.shape[0]):
        status = propagate(Y[j], t0, dt, n_steps, P, mount, act, ctrl, stats[j], K, tmp, diag,
                           fc_stage)  # fmt: skip
        if status != L.STATUS_OK:
            worst = status
    return worst
