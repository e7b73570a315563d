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
def _add(acc, k, z):
    acc[k] += z.real
    acc[k + 1] += z.imag


@njit(cache=True)
def _accumulate(acc, t, y, fc, in_contact_before, window_start, window_mid, omega, diag, dt):
    """Update the accumulators with the state ``y`` at time ``t`` (contact force ``fc``)."""
    in_contact = fc > 0.0
    acc[L.A_ACT_ENERGY] += abs(diag[L.D_ACT_POWER]) * dt
    acc[L.A_ACT_NET_ENERGY] += diag[L.D_ACT_POWER] * dt
    acc[L.A_FRICTION_ENERGY] += diag[L.D_FRICTION_POWER] * dt
    if diag[L.D_STROKE] > acc[L.A_STROKE_PEAK]:
        acc[L.A_STROKE_PEAK] = diag[L.D_STROKE]
    if diag[L.D_SATURATED] > 0.0:
        acc[L.A_SAT_STEPS] += 1.0
    starts = in_contact and not in_contact_before
    if in_contact:
        if fc > acc[L.A_PEAK_FORCE]:
            acc[L.A_PEAK_FORCE] = fc
            acc[L.A_PEAK_TIME] = t
        if acc[L.A_FIRST_CONTACT] < 0.0:
            acc[L.A_FIRST_CONTACT] = t
        acc[L.A_LAST_CONTACT] = t
        if starts:
            acc[L.A_N_CONTACT_EVENTS] += 1.0
    rb = math.sqrt(y[L.XB] ** 2 + y[L.YB] ** 2)
    if rb > acc[L.A_MAX_BEARING]:
        acc[L.A_MAX_BEARING] = rb
    if t >= window_start:
        acc[L.A_WIN_STEPS] += 1.0
        if t < window_mid:
            acc[L.A_H1_STEPS] += 1.0
        if in_contact:
            acc[L.A_WIN_CONTACT_STEPS] += 1.0
            acc[L.A_WIN_FORCE_SUM] += fc
            if t < window_mid:
                acc[L.A_H1_CONTACT_STEPS] += 1.0
                acc[L.A_H1_FORCE_SUM] += fc
            if starts:
                acc[L.A_WIN_EVENTS] += 1.0
        e1 = complex(math.cos(omega * t), -math.sin(omega * t))  # exp(-i Omega t)
        e1c = e1.conjugate()
        zr = complex(y[L.XR], y[L.YR])
        rel = zr - complex(y[L.XB], y[L.YB])
        rel_dot = complex(y[L.VXR] - y[L.VXB], y[L.VYR] - y[L.VYB])
        acc[L.A_WIN_REL_ANGMOM] += (rel.conjugate() * rel_dot).imag
        _add(acc, L.A_WIN_SYNC, zr * e1)
        _add(acc, L.A_WIN_ANTI, zr * e1c)
        e2 = e1 * e1
        _add(acc, L.A_WIN_P5, zr * e2 * e2 * e1)
        _add(acc, L.A_WIN_M3, zr * e1c * e1c * e1c)
        _add(acc, L.A_WIN_REL_FWD, rel * e1)
        _add(acc, L.A_WIN_REL_BWD, rel * e1c)
        _add(acc, L.A_WIN_FORCE_4X, fc * e2 * e2)
    return in_contact


@njit(cache=True)
def init_accumulators(acc):
    acc[:] = 0.0
    acc[L.A_FIRST_CONTACT] = -1.0
    acc[L.A_LAST_CONTACT] = -1.0
    acc[L.A_STATUS_TIME] = -1.0
    acc[L.A_SUP_DETECT] = -1.0
    acc[L.A_SUP_STOP] = -1.0


@njit(cache=True)
def _supervise(ctrl, acc, t, rev_fraction, persist, free):
    """The recovery procedure of the paper's conclusion 3, once per revolution: start the
    synchronous bearing orbit after ``detect_revs`` revolutions of persistent contact, stop it
    after ``stop_revs`` contact-free ones. Returns the updated run counters."""
    persist = persist + 1 if rev_fraction >= ctrl[L.C_SUP_DETECT_FRAC] else 0
    free = free + 1 if rev_fraction == 0.0 else 0
    if ctrl[L.C_SUP_ON] == 0.0 and persist >= ctrl[L.C_SUP_DETECT_REVS]:
        ctrl[L.C_SUP_ON] = 1.0
        acc[L.A_SUP_STARTS] += 1.0
        if acc[L.A_SUP_DETECT] < 0.0:
            acc[L.A_SUP_DETECT] = t
        free = 0
    elif ctrl[L.C_SUP_ON] != 0.0 and free >= ctrl[L.C_SUP_STOP_REVS]:
        ctrl[L.C_SUP_ON] = 0.0
        acc[L.A_SUP_STOP] = t
        persist = 0
    return persist, free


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
    y0,
    P,
    mount,
    act,
    ctrl_in,
    dt,
    n_steps,
    save_every,
    window_start,
    window_mid,
    out_t,
    out_y,
    out_fc,
    acc,
):
    """Integrate ``n_steps`` RK4 steps of size ``dt`` [s] from ``y0`` at t = 0.

    Every ``save_every`` steps (and at step 0) the time, the full state and the contact force
    go to row ``k`` of ``out_t`` (n_save,), ``out_y`` (n_save, 10) and ``out_fc`` (n_save,),
    with ``n_save = n_steps // save_every + 1``. ``acc`` (N_ACCUM,) receives the accumulators
    over the final window ``[window_start, t_end]``, split at ``window_mid``.

    Returns ``(status, n_saved)``; on failure the history holds the rows saved before it and
    ``acc[A_STATUS_TIME]`` the time at which the failure was detected.
    """
    n = y0.shape[0]
    y = y0.copy()
    ctrl = ctrl_in.copy()  # the supervisor's runtime slots change; the caller's do not
    diag = np.empty(L.N_DIAG)
    scratch = np.empty(L.N_DIAG)
    rev_period = 2.0 * math.pi / P[L.P_OMEGA]
    rev = 0
    rev_steps = 0
    rev_contact = 0
    persist = 0
    free = 0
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
        if ctrl[L.C_SUP] != 0.0 and int(t / rev_period) > rev:
            rev = int(t / rev_period)
            persist, free = _supervise(ctrl, acc, t, rev_contact / max(rev_steps, 1), persist, free)
            rev_steps = 0
            rev_contact = 0
        fc = rhs(t, y, P, mount, act, ctrl, k1, diag)
        if fc < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        rev_steps += 1
        if fc > 0.0:
            rev_contact += 1
        in_contact = _accumulate(
            acc, t, y, fc, in_contact, window_start, window_mid, omega, diag, dt
        )
        if i % save_every == 0:
            out_t[n_saved] = t
            out_y[n_saved, :] = y
            out_fc[n_saved] = fc
            n_saved += 1
        if i == n_steps:
            break
        for k in range(n):
            tmp[k] = y[k] + 0.5 * dt * k1[k]
        if rhs(t + 0.5 * dt, tmp, P, mount, act, ctrl, k2, scratch) < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        for k in range(n):
            tmp[k] = y[k] + 0.5 * dt * k2[k]
        if rhs(t + 0.5 * dt, tmp, P, mount, act, ctrl, k3, scratch) < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        for k in range(n):
            tmp[k] = y[k] + dt * k3[k]
        if rhs(t + dt, tmp, P, mount, act, ctrl, k4, scratch) < 0.0:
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
