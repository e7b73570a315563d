"""The flow map: fixed-step RK4 from any start time, for periodic-orbit shooting, on either
model (``systems``: the paper's rotor or a rotor description).

``propagate`` advances a state in place over ``n_steps`` steps of ``dt`` from ``t0`` and sums
per-step statistics of the orbit it traces (``F_*`` below), per auxiliary bearing, on each
bearing's view of the state (``systems.bearing_views``: the rotor at that station and the
bearing's ring). Shooting differentiates this map by finite differences, so it must be a
smooth function of the start state: a fixed step grid (no step-size control, no
contact-onset retraction) gives exactly that, and the Hertz law is C^1 at contact onset (its
tangent stiffness falls to zero there), so the map stays differentiable where a period
crosses onset or loss of contact.

The sums use the left point of each step: for a periodic integrand over a whole period that
is the trapezoidal rule, spectrally accurate.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.per_bearing import bearing_count, row, rows_like
from auxbear.kernel.runge_kutta import failed, reaches, rk4_sampled_step, rk_stages, rk_update
from auxbear.kernel.systems import (
    bearing_views,
    forcing_speed,
    next_sample,
    state_status,
    system_rhs,
)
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


@njit(cache=True, _nrt=False)
def _add_stats(stats, t, view, fc, omega):
    """One step's left-point terms of bearing ``view``'s statistics (``F_*``)."""
    stats[F_STEPS] += 1.0
    if fc > 0.0:
        stats[F_FORCE_SUM] += fc
        stats[F_CONTACT_STEPS] += 1.0
        if fc > stats[F_MAX_FORCE]:
            stats[F_MAX_FORCE] = fc
    c, s = math.cos(omega * t), math.sin(omega * t)
    stats[F_SYNC_RE] += view[L.XR] * c + view[L.YR] * s
    stats[F_SYNC_IM] += view[L.YR] * c - view[L.XR] * s
    radius = math.sqrt(view[L.XR] ** 2 + view[L.YR] ** 2)
    if radius > stats[F_MAX_RADIUS]:
        stats[F_MAX_RADIUS] = radius
    rx, ry = view[L.XR] - view[L.XB], view[L.YR] - view[L.YB]
    stats[F_REL_ANGMOM] += rx * (view[L.VYR] - view[L.VYB]) - ry * (view[L.VXR] - view[L.VXB])


@njit(cache=True)
def propagate(system, y, t0, dt, n_steps, ctrl, stats, K, tmp, fcv, diag, room):
    """Advance ``y`` in place by ``n_steps`` RK4 steps of ``dt`` [s] from ``t0``
    (``runge_kutta.rk_stages`` over ``tableaux.RK4_*``), adding each bearing's terms to
    its row of ``stats`` (bearings, N_FLOW_STATS). ``ctrl`` is the control row (one per
    bearing for a description); ``K`` (4, n), ``tmp`` (n,), ``fcv`` (bearings,), ``diag``
    and ``room`` (per bearing, ``per_bearing``) are workspace. Returns a
    ``layout.STATUS_*`` code."""
    omega = forcing_speed(system)
    t_sample = next_sample(system, t0)  # a digital controller's next instant (inf: none)
    for i in range(n_steps):
        t = t0 + i * dt
        fc = system_rhs(system, t, y, ctrl, K[0], fcv, diag)
        if fc < 0.0:
            return L.STATUS_CONTACT_LAW_LIMIT
        view = bearing_views(system, y, room)
        for b in range(stats.shape[0]):
            _add_stats(stats[b], t, row(view, b), fcv[b], omega)
        if reaches(t_sample, t, dt):  # a digital controller samples in the step
            fs, t_sample = rk4_sampled_step(system, t, y, dt, t_sample, ctrl, K, tmp, fcv, diag)
        else:
            _, fs, _, _ = rk_stages(system, t, y, dt, RK4_ROWS, RK4_NODES, t + dt, ctrl, K, tmp,
                                    fcv, diag, fcv, diag)  # fmt: skip
            if not failed(fs):
                rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        if fs < 0.0:
            return L.STATUS_CONTACT_LAW_LIMIT
        if failed(fs):  # a non-finite stage: the step's end state is not finite either
            return L.STATUS_NONFINITE
        status = state_status(system, y)
        if status != L.STATUS_OK:
            return status
    return L.STATUS_OK


@njit(cache=True)
def propagate_columns(system, Y, t0, dt, n_steps, ctrl, stats):
    """``propagate`` each row of ``Y`` (m, n) in place (the shooting method's base point and
    its finite-difference perturbations in one call); ``stats`` (m, bearings,
    N_FLOW_STATS). Returns the worst status."""
    n = Y.shape[1]
    K = np.empty((len(RK4_WEIGHTS), n))
    tmp = np.empty(n)
    fcv = np.empty(bearing_count(ctrl))
    diag = rows_like(ctrl, L.N_DIAG)
    room = rows_like(ctrl, L.N_STATE)
    worst = L.STATUS_OK
    for j in range(Y.shape[0]):
        status = propagate(system, Y[j], t0, dt, n_steps, ctrl, stats[j], K, tmp, fcv, diag,
                           room)  # fmt: skip
        if status != L.STATUS_OK:
            worst = status
    return worst
