"""Classical fixed-step fourth-order Runge-Kutta integration of ``rhs``.

The paper-figure studies use it at dt = 2 us (MODEL.md: converged there). Besides the saved
history it fills per-trajectory accumulators (``layout.A_*``) at every step, so metrics do not
depend on how sparsely the history is saved.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.rhs import contact_force, rhs


@njit(cache=True)
def _accumulate(acc, t, y, fc, in_contact_before, window_start, omega):
    """Update the accumulators with the state ``y`` at time ``t`` (contact force ``fc``)."""
    in_contact = fc > 0.0
    if in_contact:
        if fc > acc[L.A_PEAK_FORCE]:
            acc[L.A_PEAK_FORCE] = fc
            acc[L.A_PEAK_TIME] = t
        if acc[L.A_FIRST_CONTACT] < 0.0:
            acc[L.A_FIRST_CONTACT] = t
        acc[L.A_LAST_CONTACT] = t
        if not in_contact_before:
            acc[L.A_N_CONTACT_EVENTS] += 1.0
    rb = math.sqrt(y[L.XB] ** 2 + y[L.YB] ** 2)
    if rb > acc[L.A_MAX_BEARING]:
        acc[L.A_MAX_BEARING] = rb
    if t >= window_start:
        acc[L.A_WIN_STEPS] += 1.0
        if in_contact:
            acc[L.A_WIN_CONTACT_STEPS] += 1.0
            acc[L.A_WIN_FORCE_SUM] += fc
        c = math.cos(omega * t)
        s = math.sin(omega * t)
        # z_r exp(-i Omega t): the rotor in the synchronously rotating frame (eq. 8).
        acc[L.A_WIN_SYNC_RE] += y[L.XR] * c + y[L.YR] * s
        acc[L.A_WIN_SYNC_IM] += y[L.YR] * c - y[L.XR] * s
    return in_contact


@njit(cache=True)
def init_accumulators(acc):
    acc[:] = 0.0
    acc[L.A_FIRST_CONTACT] = -1.0
    acc[L.A_LAST_CONTACT] = -1.0
    acc[L.A_STATUS_TIME] = -1.0


@njit(cache=True)
def _check(y, P):
    for k in range(y.shape[0]):
        if not math.isfinite(y[k]):
            return L.STATUS_NONFINITE
    c_m = P[L.P_C_M]
    if abs(y[L.XR]) >= c_m or abs(y[L.YR]) >= c_m:
        return L.STATUS_STATOR_CONTACT
    return L.STATUS_OK


@njit(cache=True)
def integrate_rk4(
    y0, P, mount, act, dt, n_steps, save_every, window_start, out_t, out_y, out_fc, acc
):
    """Integrate ``n_steps`` RK4 steps of size ``dt`` [s] from ``y0`` at t = 0.

    Every ``save_every`` steps (and at step 0) the time, the full state and the contact force
    go to row ``k`` of ``out_t`` (n_save,), ``out_y`` (n_save, 10) and ``out_fc`` (n_save,),
    with ``n_save = n_steps // save_every + 1``. ``acc`` (N_ACCUM,) receives the accumulators.

    Returns ``(status, n_saved)``; on failure the history holds the rows saved before it and
    ``acc[A_STATUS_TIME]`` the time at which the failure was detected.
    """
    n = y0.shape[0]
    y = y0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    init_accumulators(acc)
    omega = P[L.P_OMEGA]
    in_contact = False
    n_saved = 0
    status = _check(y, P)
    if status != L.STATUS_OK:
        acc[L.A_STATUS_TIME] = 0.0
        return status, n_saved
    for i in range(n_steps + 1):
        t = i * dt
        fc = rhs(t, y, P, mount, act, k1)
        if fc < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        in_contact = _accumulate(acc, t, y, fc, in_contact, window_start, omega)
        if i % save_every == 0:
            out_t[n_saved] = t
            out_y[n_saved, :] = y
            out_fc[n_saved] = fc
            n_saved += 1
        if i == n_steps:
            break
        for k in range(n):
            tmp[k] = y[k] + 0.5 * dt * k1[k]
        if rhs(t + 0.5 * dt, tmp, P, mount, act, k2) < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        for k in range(n):
            tmp[k] = y[k] + 0.5 * dt * k2[k]
        if rhs(t + 0.5 * dt, tmp, P, mount, act, k3) < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        for k in range(n):
            tmp[k] = y[k] + dt * k3[k]
        if rhs(t + dt, tmp, P, mount, act, k4) < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        for k in range(n):
            y[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
        acc[L.A_STEPS] = i + 1
        status = _check(y, P)
        if status != L.STATUS_OK:
            acc[L.A_STATUS_TIME] = t + dt
            return status, n_saved
    return L.STATUS_OK, n_saved


__all__ = ["integrate_rk4", "contact_force", "init_accumulators"]
