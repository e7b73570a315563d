"""Fixed-step RK4 of the multi-station model (``station_rhs``), with the point-rotor kernel's
accumulators kept per auxiliary bearing.

At every step each auxiliary bearing gets a *station view* (``systems.bearing_views``): a
state in the point rotor's layout (``layout.STATE``) holding the rotor's displacement and
velocity at that station, the bearing's own state, the constant speed and the work sums.
The accumulators of ``accumulate`` (final-window sums, contact events, peaks, whirl) then
run on each view unchanged, so every bearing's metrics and class come from the same code as
the paper's. The adaptive methods do the same (``adaptive.adaptive_run``).
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as S
from auxbear.kernel.accumulate import (
    N_REV,
    N_STEADY,
    init_accumulators,
    keep_final,
    rev_add,
    rev_fraction,
    settle,
    steady_all,
    supervise,
    track,
    window,
)
from auxbear.kernel.runge_kutta import failed, rk_stages, rk_update
from auxbear.kernel.systems import bearing_views, state_status, system_rhs
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS


@njit(cache=True)
def integrate_stations_rk4(system, y0, ctrl_in, Pst, dt, n_steps, save_every, window_start,
                           window_mid, out_t, out_y, out_fc, acc, final):  # fmt: skip
    """``n_steps`` RK4 steps of ``dt`` [s] of ``system`` (a ``systems.StationSystem``) from
    ``y0`` at t = 0. History every ``save_every`` steps into ``out_t``, ``out_y`` (n_save, N)
    and ``out_fc`` (n_save, na); accumulators per bearing into ``acc`` (na, N_ACCUM), with
    ``Pst`` (na, N_PARAMS) the point-layout parameters they read (speed, clearance, steady
    orbit, early exit). ``final`` (N,) receives the last state. ``ctrl_in`` (na, N_CTRL) are
    each bearing's control rows (``station_layout``); a supervisor decides per bearing at
    each revolution boundary, on that bearing's own contact, as in ``rk4``; the steady-state
    detector decides on every bearing's (``accumulate.steady_all``), as in ``rk4``.
    Returns ``(status, n_saved)``."""
    n = y0.shape[0]
    na = system.off[S.O_NA]
    omega = system.omega
    y = y0.copy()
    ctrl = ctrl_in.copy()  # the supervisors' runtime slots change; the caller's do not
    rev_period = 2.0 * math.pi / omega
    rev = 0
    revs = np.zeros((na, N_REV))
    persist = np.zeros(na, dtype=np.int64)
    free = np.zeros(na, dtype=np.int64)
    supervised = False
    for b in range(na):
        supervised = supervised or ctrl[b, L.C_SUP] != 0.0
    early = Pst[0, L.P_EARLY_AFTER] < math.inf
    memory = np.zeros((na, N_STEADY))
    win_start = window_start
    win_mid = window_mid
    n_stop = n_steps
    K = np.empty((len(RK4_WEIGHTS), n))
    tmp = np.empty(n)
    fc = np.empty(na)
    fc_tmp = np.empty(na)
    diag = np.zeros((na, L.N_DIAG))
    diag_tmp = np.zeros((na, L.N_DIAG))
    room = np.zeros((na, L.N_STATE))
    in_contact = np.zeros(na, dtype=np.bool_)
    for b in range(na):
        init_accumulators(acc[b])
        acc[b, L.A_WIN_START] = window_start
        acc[b, L.A_WIN_END] = n_steps * dt
    n_saved = 0
    status = state_status(system, y)
    if status != L.STATUS_OK:
        acc[:, L.A_STATUS_TIME] = 0.0
        return status, n_saved
    for i in range(n_steps + 1):
        t = i * dt
        if (early or supervised) and int(t / rev_period) > rev:
            rev = int(t / rev_period)
            for b in range(na):
                if ctrl[b, L.C_SUP] != 0.0:
                    persist[b], free[b] = supervise(ctrl[b], acc[b], t, rev_fraction(revs[b]),
                                                    persist[b], free[b])  # fmt: skip
            if early and n_stop == n_steps and t >= Pst[0, L.P_EARLY_AFTER]:
                code = steady_all(Pst, revs, memory)
                if code == L.EARLY_RUB and t > Pst[0, L.P_EARLY_RUB]:
                    code = L.EARLY_NONE
                span = n_steps - round(window_start / dt)
                if code != L.EARLY_NONE and i + span < n_steps:
                    # the class is settled at every bearing: one final window from now, then stop
                    n_stop = i + span
                    for b in range(na):
                        win_start, win_mid = settle(acc[b], t, code, window_start, window_mid,
                                                    n_stop * dt)  # fmt: skip
            revs[:, :] = 0.0
        total = system_rhs(system, t, y, ctrl, K[0], fc, diag)
        if total < 0.0:
            acc[:, L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        view = bearing_views(system, y, room)
        for b in range(na):
            xss = complex(Pst[b, L.P_XSS_RE], Pst[b, L.P_XSS_IM])
            rev_add(revs[b], t, view[b], fc[b], xss, omega, early)
            window(acc[b], t, view[b], fc[b], fc[b] > 0.0 and not in_contact[b], win_start,
                   win_mid, omega)  # fmt: skip
            in_contact[b] = track(acc[b], t, view[b], fc[b], in_contact[b], diag[b], dt, Pst[b])
        if i % save_every == 0:
            out_t[n_saved] = t
            out_y[n_saved, :] = y
            out_fc[n_saved, :] = fc
            n_saved += 1
        if i == n_stop:
            break
        _, f, _, _ = rk_stages(system, t, y, dt, RK4_ROWS, RK4_NODES, t + dt, ctrl, K, tmp,
                               fc_tmp, diag_tmp, fc_tmp, diag_tmp)  # fmt: skip
        if f < 0.0:
            acc[:, L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        if failed(f):  # a non-finite stage: the step's end is not finite either (as rk4)
            acc[:, L.A_STEPS] = i + 1
            acc[:, L.A_STATUS_TIME] = t + dt
            return L.STATUS_NONFINITE, n_saved
        rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        status = state_status(system, y)
        acc[:, L.A_STEPS] = i + 1
        if status != L.STATUS_OK:
            view = bearing_views(system, y, room)
            for b in range(na):
                acc[b, L.A_STATUS_TIME] = t + dt
                keep_final(acc[b], t + dt, view[b])
            final[:] = y
            return status, n_saved
    view = bearing_views(system, y, room)
    for b in range(na):
        keep_final(acc[b], n_stop * dt, view[b])
    final[:] = y
    return L.STATUS_OK, n_saved
