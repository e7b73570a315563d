"""Classical fixed-step fourth-order Runge-Kutta integration of either model (``systems``:
the paper's rotor or a rotor description): the generic stage loop ``runge_kutta.rk_stages``
over the tableau ``tableaux.RK4_*``, and one driver, ``rk4_run``, for both.

The paper-figure studies use it at dt = 2 us (MODEL.md: converged there). Besides the saved
history it fills per-trajectory accumulators (``layout.A_*``) at every step, so metrics do not
depend on how sparsely the history is saved. On a description every auxiliary bearing has
its own, filled on its *view* of the state (``systems.bearing_views``: the rotor at that
station, its ring, in the point layout), so every bearing's metrics and class come from the
paper's code; the per-bearing arrays are 1-D for the paper's rotor (``per_bearing``).
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.accumulate import (
    N_REV,
    N_STEADY,
    init_accumulators,
    rev_add,
    rev_fraction,
    settle,
    steady_all,
    supervise,
    track,
    window,
)
from auxbear.kernel.per_bearing import (
    bearing_count,
    halve_history,
    row,
    rows_like,
    save_forces,
    set_slot,
)
from auxbear.kernel.rhs import contact_force
from auxbear.kernel.runge_kutta import failed, reaches, rk4_sampled_step, rk_stages, rk_update
from auxbear.kernel.systems import (
    PointSystem,
    bearing_views,
    keep_finals,
    next_sample,
    state_status,
    system_rhs,
)
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS
from auxbear.kernel.watch import EVERY, report


@njit(cache=True, nogil=True)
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
    watch=None,
):
    """Integrate the paper's rotor ``n_steps`` RK4 steps of size ``dt`` [s] from ``y0`` at
    t = 0 (``rk4_run`` on a ``PointSystem``).

    Every ``save_every`` steps (and at step 0) the time, the full state and the contact force
    go to row ``k`` of ``out_t`` (n_save,), ``out_y`` (n_save, N_STATE) and ``out_fc`` (n_save,),
    with ``n_save = n_steps // save_every + 1``. ``acc`` (N_ACCUM,) receives the accumulators
    over the final window ``[window_start, t_end]``, split at ``window_mid``.

    Returns ``(status, n_saved)``; on failure the history holds the rows saved before it and
    ``acc[A_STATUS_TIME]`` the time at which the failure was detected. ``watch``: the
    ``kernel.watch`` array a watcher reads (none: a private one).
    """
    final = np.empty(y0.shape[0])
    w = np.zeros(L.N_WATCH) if watch is None else watch
    return rk4_run(PointSystem(P, mount, act), y0, ctrl_in, P, dt, n_steps, save_every,
                   window_start, window_mid, out_t, out_y, out_fc, acc, final, w)  # fmt: skip


@njit(cache=True, nogil=True)
def rk4_run(system, y0, ctrl_in, Pb, dt, n_steps, save_every, window_start, window_mid, out_t,
            out_y, out_fc, acc, final, watch):  # fmt: skip
    """``integrate_rk4`` for either model: ``ctrl_in``, ``Pb`` (each bearing's point-layout
    parameters: speed, clearance, steady orbit, early exit) and ``acc`` are per-bearing
    arrays (``per_bearing``), ``out_fc`` (n_save,) for one bearing or (n_save, na); ``final``
    receives the state where the run ended. A supervisor decides per bearing at each
    revolution boundary, on that bearing's own contact; the steady-state detector decides on
    every bearing's (``accumulate.steady_all``). Every ``kernel.watch.EVERY`` steps it reports
    to ``watch``, and stops there if asked. Returns ``(status, n_saved)``."""
    n = y0.shape[0]
    nb = bearing_count(Pb)
    y = y0.copy()
    ctrl = ctrl_in.copy()  # the supervisors' runtime slots change; the caller's do not
    P0 = row(Pb, 0)
    omega = P0[L.P_OMEGA]
    rev_period = 2.0 * math.pi / omega
    rev = 0
    revs = rows_like(Pb, N_REV)  # the current revolution's statistics
    persist = np.zeros(nb, dtype=np.int64)
    free = np.zeros(nb, dtype=np.int64)
    supervised = False
    for b in range(nb):
        supervised = supervised or row(ctrl, b)[L.C_SUP] != 0.0
    early = P0[L.P_EARLY_AFTER] < math.inf
    until = P0[L.P_UNTIL] != 0.0  # the run ends where the spin falls to P_RUNDOWN_SPEED
    every = save_every  # doubles each time the history fills (per_bearing.halve_history)
    memory = rows_like(Pb, N_STEADY)
    win_start = window_start
    win_mid = window_mid
    n_stop = n_steps
    K = np.empty((len(RK4_WEIGHTS), n))  # the stages ...
    f0 = K[0]  # ... of which the first, f at the step's start (one view, made once)
    tmp = np.empty(n)
    fcv = np.empty(nb)
    fc_stage = np.empty(nb)
    diag = rows_like(Pb, L.N_DIAG)
    scratch = rows_like(Pb, L.N_DIAG)
    room = rows_like(Pb, L.N_STATE)  # the bearings' views (systems.bearing_views)
    in_contact = np.zeros(nb, dtype=np.bool_)
    xss = np.empty(nb, dtype=np.complex128)  # each bearing's steady orbit (the early exit's)
    for b in range(nb):
        init_accumulators(row(acc, b))
        row(acc, b)[L.A_SUP_ON] = row(ctrl, b)[L.C_SUP_ON]  # a supervisor's orbit may start on
        xss[b] = complex(row(Pb, b)[L.P_XSS_RE], row(Pb, b)[L.P_XSS_IM])
    set_slot(acc, L.A_WIN_START, window_start)
    set_slot(acc, L.A_WIN_END, n_steps * dt)
    n_saved = 0
    status = state_status(system, y)
    if status != L.STATUS_OK:
        set_slot(acc, L.A_STATUS_TIME, 0.0)
        return status, n_saved
    t_sample = next_sample(system, 0.0)  # a digital controller's next instant (inf: none)
    for i in range(n_steps + 1):
        t = i * dt
        if (early or supervised) and int(t / rev_period) > rev:
            rev = int(t / rev_period)
            for b in range(nb):
                c = row(ctrl, b)
                if c[L.C_SUP] != 0.0:
                    persist[b], free[b] = supervise(c, row(acc, b), t, rev_fraction(row(revs, b)),
                                                    persist[b], free[b])  # fmt: skip
            if early and n_stop == n_steps and t >= P0[L.P_EARLY_AFTER]:
                code = steady_all(Pb, revs, memory)
                if code == L.EARLY_RUB and t > P0[L.P_EARLY_RUB]:
                    code = L.EARLY_NONE
                span = n_steps - round(window_start / dt)
                if code != L.EARLY_NONE and i + span < n_steps:
                    # the class is settled at every bearing: one final window from now, then stop
                    n_stop = i + span
                    for b in range(nb):
                        win_start, win_mid = settle(row(acc, b), t, code, window_start,
                                                    window_mid, n_stop * dt)  # fmt: skip
            _clear(revs)
        fc = system_rhs(system, t, y, ctrl, f0, fcv, diag)
        if fc < 0.0:
            set_slot(acc, L.A_STATUS_TIME, t)
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        _accumulate(system, acc, revs, Pb, room, xss, in_contact, t, y, fcv, diag, dt, omega,
                    early, win_start, win_mid)  # fmt: skip
        if until and n_stop == n_steps and row(acc, 0)[L.A_RUNDOWN] >= 0.0:
            span = n_steps - round(window_start / dt)  # the spin reached it: a final window on
            if i + span < n_steps:
                n_stop = i + span
                for b in range(nb):
                    win_start, win_mid = settle(row(acc, b), t, L.EARLY_UNTIL, window_start,
                                                window_mid, n_stop * dt)  # fmt: skip
        if i % every == 0:
            if n_saved == out_t.shape[0]:  # full: keep every other row, save half as often
                n_saved = halve_history(out_t, out_y, out_fc, n_saved)
                every *= 2
            if i % every == 0:
                out_t[n_saved] = t
                out_y[n_saved, :] = y
                save_forces(out_fc, n_saved, fcv)
                n_saved += 1
        if i == n_stop:
            break
        if i % EVERY == 0 and report(watch, system, t, y):  # asked to stop: keep the work
            set_slot(acc, L.A_STATUS_TIME, t)
            keep_finals(system, acc, t, y, room, final)
            return L.STATUS_INTERRUPTED, n_saved
        if reaches(t_sample, t, dt):  # a digital controller samples in the step
            fs, t_sample = rk4_sampled_step(
                system, t, y, dt, t_sample, ctrl, K, tmp, fc_stage, scratch
            )
        else:
            _, fs, _, _ = rk_stages(system, t, y, dt, RK4_ROWS, RK4_NODES, t + dt, ctrl, K, tmp,
                                    fc_stage, scratch, fc_stage, scratch)  # fmt: skip
            if not failed(fs):
                rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        if fs < 0.0:
            set_slot(acc, L.A_STATUS_TIME, t)
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        if failed(fs):  # a non-finite stage: the step's end state is not finite either
            set_slot(acc, L.A_STEPS, i + 1)
            set_slot(acc, L.A_STATUS_TIME, t + dt)
            return L.STATUS_NONFINITE, n_saved
        set_slot(acc, L.A_STEPS, i + 1)
        status = state_status(system, y)
        if status != L.STATUS_OK:
            set_slot(acc, L.A_STATUS_TIME, t + dt)
            keep_finals(system, acc, t + dt, y, room, final)  # the work done until then
            return status, n_saved
    keep_finals(system, acc, n_stop * dt, y, room, final)
    return L.STATUS_OK, n_saved


@njit(cache=True, _nrt=False)
def _accumulate(system, acc, revs, Pb, room, xss, in_contact, t, y, fcv, diag, dt, omega, early,
                win_start, win_mid):  # fmt: skip
    """One step's accumulators at every bearing, on its view of ``y`` (``rev_add``,
    ``window``, ``track``). Without reference counting: it runs at every step, and each
    array it hands on would otherwise be counted in and out of every call."""
    views = bearing_views(system, y, room)
    for b in range(bearing_count(acc)):
        view, a, f = row(views, b), row(acc, b), fcv[b]
        rev_add(row(revs, b), t, view, f, xss[b], omega, early)
        window(a, t, view, f, f > 0.0 and not in_contact[b], win_start, win_mid, omega)
        in_contact[b] = track(a, t, view, f, in_contact[b], row(diag, b), dt, row(Pb, b))


@njit(cache=True, inline="always")
def _clear(a):
    """Every slot of a per-bearing array to zero (a new revolution's statistics)."""
    for b in range(bearing_count(a)):
        r = row(a, b)
        for k in range(r.shape[0]):
            r[k] = 0.0


__all__ = ["integrate_rk4", "rk4_run", "contact_force", "init_accumulators"]
