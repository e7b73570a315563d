"""Classical fixed-step fourth-order Runge-Kutta integration of ``rhs``: the generic stage
loop ``runge_kutta.rk_stages`` over the tableau ``tableaux.RK4_*``.

The paper-figure studies use it at dt = 2 us (MODEL.md: converged there). Besides the saved
history it fills per-trajectory accumulators (``layout.A_*``) at every step, so metrics do not
depend on how sparsely the history is saved.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.accumulate import (
    N_REV,
    N_STEADY,
    check_state,
    init_accumulators,
    keep_final,
    rev_add,
    rev_fraction,
    settle,
    steady,
    supervise,
    track,
    window,
)
from auxbear.kernel.rhs import contact_force, rhs
from auxbear.kernel.runge_kutta import failed, rk_stages, rk_update
from auxbear.kernel.systems import PointSystem
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS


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
    go to row ``k`` of ``out_t`` (n_save,), ``out_y`` (n_save, N_STATE) and ``out_fc`` (n_save,),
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
    fc_stage = np.empty(1)
    system = PointSystem(P, mount, act)
    rev_period = 2.0 * math.pi / P[L.P_OMEGA]
    rev = 0
    revs = np.zeros(N_REV)  # the current revolution's statistics
    persist = 0
    free = 0
    early = P[L.P_EARLY_AFTER] < math.inf
    memory = np.zeros(N_STEADY)
    win_start = window_start
    win_mid = window_mid
    n_stop = n_steps
    K = np.empty((len(RK4_WEIGHTS), n))  # the stages ...
    f0 = K[0]  # ... of which the first, f at the step's start (one view, made once)
    tmp = np.empty(n)
    init_accumulators(acc)
    acc[L.A_WIN_START] = window_start
    acc[L.A_WIN_END] = n_steps * dt
    omega = P[L.P_OMEGA]
    xss = complex(P[L.P_XSS_RE], P[L.P_XSS_IM])
    in_contact = False
    n_saved = 0
    status = check_state(y, P)
    if status != L.STATUS_OK:
        acc[L.A_STATUS_TIME] = 0.0
        return status, n_saved
    for i in range(n_steps + 1):
        t = i * dt
        if (early or ctrl[L.C_SUP] != 0.0) and int(t / rev_period) > rev:
            rev = int(t / rev_period)
            if ctrl[L.C_SUP] != 0.0:
                persist, free = supervise(ctrl, acc, t, rev_fraction(revs), persist, free)
            if early and n_stop == n_steps and t >= P[L.P_EARLY_AFTER]:
                code = steady(P, revs, memory)
                if code == L.EARLY_RUB and t > P[L.P_EARLY_RUB]:
                    code = L.EARLY_NONE
                span = n_steps - round(window_start / dt)
                if code != L.EARLY_NONE and i + span < n_steps:
                    # the class is settled: one final window from now, then stop
                    n_stop = i + span
                    win_start, win_mid = settle(acc, t, code, window_start, window_mid, n_stop * dt)
            revs[:] = 0.0
        fc = rhs(t, y, P, mount, act, ctrl, f0, diag)
        if fc < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        rev_add(revs, t, y, fc, xss, omega, early)
        window(acc, t, y, fc, fc > 0.0 and not in_contact, win_start, win_mid, omega)
        in_contact = track(acc, t, y, fc, in_contact, diag, dt, P)
        if i % save_every == 0:
            out_t[n_saved] = t
            out_y[n_saved, :] = y
            out_fc[n_saved] = fc
            n_saved += 1
        if i == n_stop:
            acc[L.A_FINAL_T] = t
            for k in range(n):
                acc[L.A_FINAL_STATE + k] = y[k]
            break
        _, fs, _, _ = rk_stages(
            system, t, y, dt, RK4_ROWS, RK4_NODES, t + dt, ctrl, K, tmp, fc_stage, scratch,
            fc_stage, scratch,
        )  # fmt: skip
        if fs < 0.0:
            acc[L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        if failed(fs):  # a non-finite stage: the step's end state is not finite either
            acc[L.A_STEPS] = i + 1
            acc[L.A_STATUS_TIME] = t + dt
            return L.STATUS_NONFINITE, n_saved
        rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        acc[L.A_STEPS] = i + 1
        status = check_state(y, P)
        if status != L.STATUS_OK:
            acc[L.A_STATUS_TIME] = t + dt
            keep_final(acc, t + dt, y)  # where it failed: the work done until then
            return status, n_saved
    return L.STATUS_OK, n_saved


__all__ = ["integrate_rk4", "contact_force", "init_accumulators"]
