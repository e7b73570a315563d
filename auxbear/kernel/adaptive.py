"""The adaptive driver: Dormand-Prince 5(4) (``dopri5``), variable-order Adams-Moulton
(``adams``), or both, switching at contact onset and separation (``auto``), in one loop that
shares the contact-onset handling, breakpoints, sampling and accumulators. It runs either
model (``systems``: the paper's rotor, or a rotor on several bearings); "contact" below is
any bearing's, and a crossing is a change at any bearing (``per_bearing.contact_mask``).

Why switch: an Adams step costs about one right-hand-side call where a Dormand-Prince step
costs six. In contact, where both methods need small steps, that wins (about four times
fewer calls at the same accuracy). Out of contact, Adams steps are held back by its small
stability region along the imaginary axis (lightly damped modes) while Dormand-Prince takes
steps ten times longer. Contact onset and separation are where the Adams history must
restart anyway, so switching there costs nothing extra.

- Contact onset is never stepped over: a step whose start, end, stages or corrector
  iterates, or interpolated gap, disagree about contact is rejected and shrunk, down to
  ``EVENT_STEP``, at which size a crossing step is accepted: onsets and separations are
  located to within 1 us. A stage past the contact law's limit also shrinks the step; only
  a step below ``MIN_STEP`` that still fails ends the run with a status.
- Steps end exactly at ``breakpoints`` (mount changes, actuation switching), evaluating the
  right-hand side there at its left limit; after one the right-hand side is evaluated anew
  and Adams restarts at order 1. A digital controller's sample instants (``kernel.digital``)
  are breakpoints the driver finds itself: its sample map is applied there, and the held
  voltage's jump restarts the step as any breakpoint's. A history row that falls on an
  instant is taken from the step before it, so it holds the state just before that sample
  (RK4's rows hold the state just after).
- The supervisor (``accumulate.supervise``), when enabled, decides at each revolution
  boundary k 2 pi / Omega, as in fixed-step RK4 but exactly there: the boundaries are
  breakpoints too, and when the decision switches the supervisor's orbit the step after
  starts from the switched right-hand side (evaluated anew, Adams from order 1). A
  revolution's contact fraction is its time in contact over its length, summed over the
  accepted steps by their start points: contact onsets and separations are located to within
  ``EVENT_STEP`` (1 us), so the fraction is accurate to about 1 us per contact interval
  whatever the sampling interval, where the uniform samples (20 us apart on the fast path)
  would quantise it to their spacing and make the control depend on how often the history
  is saved.
- History and final-window sums are sampled on the uniform grid ``k * sample_dt`` through
  each method's dense output (``sampling``); the whole-run quantities (peaks, contact times,
  energies) are tracked at every accepted step.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.accumulate import (
    N_REV,
    N_STEADY,
    init_accumulators,
    settle,
    supervise,
    track,
)
from auxbear.kernel.adams import FIRST_GROWTH, FIRST_STEP, _interpolate, _restart
from auxbear.kernel.adams_step import adams_step
from auxbear.kernel.dopri5 import S_ACCEPTED, S_RHS_CALLS, dense, dense_term, dopri_step
from auxbear.kernel.per_bearing import (
    bearing_count,
    contact_mask,
    copy_rows_of,
    row,
    rows_like,
    set_slot,
)
from auxbear.kernel.sampling import (
    N_SAMPLER,
    S_NEXT,
    S_SAVED,
    S_STOP,
    S_T_END,
    S_WIN_MID,
    S_WIN_START,
    init_sampler,
    next_sample_time,
    take_sample,
)
from auxbear.kernel.step_control import (
    M_CRATE,
    M_DSM,
    M_FAILURES,
    M_GROWTH,
    M_H,
    M_H_NEXT,
    M_Q,
    M_WAIT,
    N_METHOD,
    STEP_ACCEPTED,
    STEP_LAW_LIMIT,
    STEP_RETRY,
    adams_next,
)
from auxbear.kernel.systems import (
    PointSystem,
    bearing_views,
    keep_finals,
    next_sample,
    state_status,
    system_rhs,
    take_controller_samples,
)
from auxbear.kernel.tableaux import ADAMS_MAX_ORDER, DOPRI5_C
from auxbear.kernel.vec import copy_into
from auxbear.kernel.watch import EVERY, report

MODE_DOPRI5, MODE_ADAMS, MODE_AUTO = range(3)
MODES = {"dopri5": MODE_DOPRI5, "adams": MODE_ADAMS, "auto": MODE_AUTO}


# Where the run is, between steps (``marks``): the contact mask the accumulators saw last, the
# next breakpoint's index, the revolutions completed (supervised runs); and the next
# revolution boundary [s] (inf: not supervised), digital sample instant and the revolution's
# period (``instants``). A call inlined takes at most 30 arguments (beyond, Python passes
# them as *args, which Numba cannot inline).
K_TRACKED, K_BREAKPOINT, K_REVOLUTION = range(3)
N_MARKS = 3
I_REV_END, I_SAMPLE, I_REV_PERIOD = range(3)
# The step's work vectors (rows of ``vectors``): the new point, the corrector's iterate, its
# accumulated correction, the inverse error weights, scratch, an interpolated state and the
# dense output's own term; and each bearing's contact forces (rows of ``forces``) at the
# current point, at a step's end, at its other stages, and at a sample.
V_NEW, V_ITERATE, V_CORRECTION, V_WEIGHTS, V_TMP, V_INTERPOLATED, V_DENSE = range(7)
N_VECTORS = 7
F_AT, F_NEW, F_STAGES, F_SAMPLE = range(4)
N_FORCES = 4


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _restart_adams(z, y, f, ms):
    """Adams from order 1 at ``y`` (slope ``f``), at the step ``ms[M_H]``, at most
    FIRST_STEP."""
    ms[M_H] = min(ms[M_H], FIRST_STEP)
    _restart(z, y, f, ms[M_H])
    ms[M_Q], ms[M_WAIT], ms[M_GROWTH] = 1, 2, FIRST_GROWTH


@njit(cache=True, inline="always")  # a call would pass its arrays, every step
def _dopri_samples(smp, sample_dt, t, t_new, h, y, ynew, K, r5, ys, system, room, fcv_sample,
                   Pb, acc, revs, memory, out_t, out_y, out_fc):  # fmt: skip
    """The grid samples inside an accepted Dormand-Prince step of size ``h`` (its end
    ``t_new`` may be a breakpoint's), from its dense output."""
    ts = next_sample_time(smp, sample_dt, t_new)
    if ts < 0.0:
        return
    last = K.shape[0] - 1
    dense_term(K, h, r5)
    while ts >= 0.0:
        dense(y, ynew, K[0], K[last], r5, h, (ts - t) / h, ys)
        take_sample(smp, ts, system, ys, room, fcv_sample, Pb, acc, revs, memory, out_t, out_y,
                    out_fc)  # fmt: skip
        ts = next_sample_time(smp, sample_dt, t_new)


@njit(cache=True, inline="always")  # a call would pass its arrays, every step
def _adams_samples(smp, sample_dt, t_new, z, q, h, ys, system, room, fcv_sample, Pb, acc, revs,
                   memory, out_t, out_y, out_fc):  # fmt: skip
    """The grid samples inside an accepted Adams step, on its corrected polynomial."""
    ts = next_sample_time(smp, sample_dt, t_new)
    while ts >= 0.0:
        _interpolate(z, q, (ts - t_new) / h, ys)
        take_sample(smp, ts, system, ys, room, fcv_sample, Pb, acc, revs, memory, out_t, out_y,
                    out_fc)  # fmt: skip
        ts = next_sample_time(smp, sample_dt, t_new)


@njit(cache=True, inline="always")  # a call would pass its arrays, every step
def _accepted(
    system, acc, Pb, room, t, t_new, h, y, ynew, fcv, fcv_new, diag, diag_new, ctrl, tmp, stats,
    smp, marks, instants, breakpoints, rev_contact, persist, free, until, window, watch, final,
):  # fmt: skip
    """An accepted step from ``t`` to ``t_new``: the whole-run quantities at its start, the
    new point made current, the watch, the rundown, the state's status, and what happens at
    the new point: a breakpoint, a digital sample, a revolution boundary. Returns
    ``(status, at_breakpoint)``: the run's status (not OK: it ends, the work done until then
    kept) and whether the right-hand side jumps here."""
    nb = fcv.shape[0]
    marks[K_TRACKED] = _track(system, acc, Pb, room, t, y, fcv, marks[K_TRACKED], diag, h)
    for b in range(nb):
        if fcv[b] > 0.0:
            rev_contact[b] += t_new - t
    t = t_new
    copy_into(y, ynew)
    for b in range(nb):
        fcv[b] = fcv_new[b]
    copy_rows_of(diag, diag_new)
    stats[S_ACCEPTED] += 1
    set_slot(acc, L.A_STEPS, stats[S_ACCEPTED])
    if int(stats[S_ACCEPTED]) % EVERY == 0 and report(watch, system, t, y):  # asked to stop
        status = L.STATUS_INTERRUPTED
    else:
        if until and smp[S_STOP] == window[1] and row(acc, 0)[L.A_RUNDOWN] >= 0.0:
            _until_reached(smp, acc, t, *window)
        status = state_status(system, y)
    if status != L.STATUS_OK:
        set_slot(acc, L.A_STATUS_TIME, t)
        keep_finals(system, acc, t, y, room, final)  # where it ended: the work done until then
        return status, False
    bp = marks[K_BREAKPOINT]
    at_breakpoint = bp < breakpoints.shape[0] and t >= breakpoints[bp] * (1 - 1e-15)
    if at_breakpoint:
        marks[K_BREAKPOINT] = bp + 1
    if t >= instants[I_SAMPLE] * (1 - 1e-15):  # a digital controller samples: its hold jumps
        take_controller_samples(system, instants[I_SAMPLE], y, tmp)
        instants[I_SAMPLE] = next_sample(system, t)
        at_breakpoint = True
    if t >= instants[I_REV_END] * (1 - 1e-15):  # a revolution boundary (supervised only)
        period = instants[I_REV_PERIOD]
        switched = _supervise_all(ctrl, acc, t, rev_contact, period, persist, free, nb)
        marks[K_REVOLUTION] += 1
        instants[I_REV_END] = (marks[K_REVOLUTION] + 1) * period
        # a switched orbit is a jump in the right-hand side, handled as a breakpoint's
        at_breakpoint = at_breakpoint or switched
    return status, at_breakpoint


@njit(cache=True, inline="always")  # a call would pass its arrays, every step
def _next_step(system, t, y, ctrl, K, fcv, diag, ms, z, acor, ewt, tmp, rk, mode, max_order,
               at_breakpoint, crossed, mask, stats):  # fmt: skip
    """After an accepted step: the method and step to go on with. Where the right-hand side
    jumps (a breakpoint) or contact changed (an Adams step across a boundary) it is evaluated
    anew; ``auto`` switches to Adams, from order 1, once any bearing is in contact, and back
    to Dormand-Prince once none is. Returns ``(rk, mask)``: the method and the contact at
    the current point."""
    nb = fcv.shape[0]
    if rk:
        copy_into(K[0], K[K.shape[0] - 1])  # FSAL: the last stage is f at the new point
        ms[M_H] = ms[M_H_NEXT]
        if at_breakpoint:  # the right-hand side jumped
            system_rhs(system, t, y, ctrl, K[0], fcv, diag)
            mask = contact_mask(fcv, nb)
            stats[S_RHS_CALLS] += 1
        if mode == MODE_AUTO and mask != 0:  # into contact: Adams from order 1
            rk = False
            _restart_adams(z, y, K[0], ms)
        return rk, mask
    if at_breakpoint or crossed:  # the right-hand side is not smooth here: restart
        system_rhs(system, t, y, ctrl, K[0], fcv, diag)
        mask = contact_mask(fcv, nb)
        stats[S_RHS_CALLS] += 1
        rk = mode == MODE_AUTO and mask == 0
        if not rk:
            _restart_adams(z, y, K[0], ms)
        return rk, mask
    q, wait, h, growth = adams_next(z, int(ms[M_Q]), max_order, acor, ewt, tmp, ms[M_DSM],
                                    int(ms[M_WAIT]), ms[M_GROWTH], ms[M_H])  # fmt: skip
    ms[M_Q], ms[M_WAIT], ms[M_H], ms[M_GROWTH] = q, wait, h, growth
    return rk, mask


@njit(cache=True, nogil=True)
def integrate_adaptive(
    y0,
    P,
    mount,
    act,
    ctrl_in,
    sample_dt,
    n_samples,
    save_every,
    window_start,
    window_mid,
    rtol,
    atol,
    breakpoints,
    out_t,
    out_y,
    out_fc,
    acc,
    stats,
    mode=MODE_AUTO,
    max_order=ADAMS_MAX_ORDER,
    watch=None,
):
    """Integrate the paper's rotor from ``y0`` at t = 0 to ``n_samples * sample_dt`` with the
    ``MODE_*`` method, at Adams orders up to ``max_order`` (``adaptive_run`` on a
    ``PointSystem``).

    Rows ``k`` of the history (``out_t``, ``out_y``, ``out_fc``) hold the samples at
    ``k * save_every * sample_dt``; ``acc`` receives the accumulators, ``stats`` (N_STATS,)
    step counts and RHS calls; ``atol`` is a vector of per-state absolute tolerances.
    Returns ``(status, n_saved)`` like ``integrate_rk4``, and reports to ``watch`` as it.
    """
    final = np.empty(y0.shape[0])
    w = np.zeros(L.N_WATCH) if watch is None else watch
    return adaptive_run(
        PointSystem(P, mount, act), y0, ctrl_in, P, sample_dt, n_samples, save_every,
        window_start, window_mid, rtol, atol, breakpoints, out_t, out_y, out_fc, acc, stats,
        final, mode, max_order, w,
    )  # fmt: skip


@njit(cache=True, nogil=True)
def adaptive_run(
    system, y0, ctrl_in, Pb, sample_dt, n_samples, save_every, window_start, window_mid, rtol,
    atol, breakpoints, out_t, out_y, out_fc, acc, stats, final, mode, max_order, watch,
):  # fmt: skip
    """``integrate_adaptive`` for either model (``systems``): ``ctrl_in``, ``Pb`` (each
    bearing's point-layout parameters: speed, clearance, steady orbit, early exit) and
    ``acc`` are per-bearing arrays (``per_bearing``), ``out_fc`` is (n_save,) for one
    bearing or (n_save, na); ``final`` receives the state where the run ended. Every
    ``kernel.watch.EVERY`` accepted steps it reports to ``watch``, and stops if asked.
    Here the arrays are made and the start is checked; ``_loop`` integrates."""
    n = y0.shape[0]
    nb = bearing_count(Pb)
    z = np.zeros((max_order + 1, n))  # Nordsieck array; row max_order keeps the last correction
    z_start = np.empty((max_order + 1, n))  # the array before prediction, to retract exactly
    K = np.empty((DOPRI5_C.shape[0], n))  # Dormand-Prince stages; K[0] is f at the current point
    y = y0.copy()
    vectors = np.empty((N_VECTORS, n))  # the step's work vectors (V_* rows)
    ctrl = ctrl_in.copy()
    forces = np.empty((N_FORCES, nb))  # each bearing's contact force (F_* rows)
    diag = rows_like(Pb, L.N_DIAG)
    diag_new = rows_like(Pb, L.N_DIAG)
    scratch = rows_like(Pb, L.N_DIAG)
    room = rows_like(Pb, L.N_STATE)  # the bearings' views (systems.bearing_views)
    for b in range(nb):
        init_accumulators(row(acc, b))
        row(acc, b)[L.A_SUP_ON] = row(ctrl, b)[L.C_SUP_ON]  # a supervisor's orbit may start on
    stats[:] = 0.0
    set_slot(acc, L.A_WIN_START, window_start)
    set_slot(acc, L.A_WIN_END, n_samples * sample_dt)
    memory = rows_like(Pb, N_STEADY)
    revs = rows_like(Pb, N_REV)
    smp = np.empty(N_SAMPLER)
    init_sampler(smp, n_samples, sample_dt, window_start, window_mid, save_every)
    status = state_status(system, y)
    if status != L.STATUS_OK:
        set_slot(acc, L.A_STATUS_TIME, 0.0)
        return status, 0
    fc = system_rhs(system, 0.0, y, ctrl, K[0], forces[F_AT], diag)
    stats[S_RHS_CALLS] += 1
    if fc < 0.0:
        set_slot(acc, L.A_STATUS_TIME, 0.0)
        return L.STATUS_CONTACT_LAW_LIMIT, 0
    take_sample(smp, 0.0, system, y, room, forces[F_SAMPLE], Pb, acc, revs, memory, out_t,
                out_y, out_fc)  # fmt: skip
    marks = np.zeros(N_MARKS, dtype=np.int64)  # where the run is (the K_* slots)
    while marks[K_BREAKPOINT] < breakpoints.shape[0] and breakpoints[marks[K_BREAKPOINT]] <= 0.0:
        marks[K_BREAKPOINT] += 1
    # the supervisors: revolution boundaries, and each bearing's time in contact in this one
    supervised = False
    for b in range(nb):
        supervised = supervised or row(ctrl, b)[L.C_SUP] != 0.0
    rev_period = 2.0 * math.pi / row(Pb, 0)[L.P_OMEGA]
    instants = np.array([rev_period if supervised else math.inf, next_sample(system, 0.0),
                         rev_period])  # fmt: skip
    ms = np.empty(N_METHOD)
    ms[M_H] = ms[M_H_NEXT] = FIRST_STEP
    ms[M_CRATE], ms[M_FAILURES], ms[M_DSM] = 0.7, 0, 0.0  # LSODE's starting values
    _restart_adams(z, y, K[0], ms)
    counters = (ms, marks, instants, np.zeros(nb), np.zeros(nb, dtype=np.int64),
                np.zeros(nb, dtype=np.int64))  # fmt: skip
    return _loop(
        system, y, ctrl, Pb, (sample_dt, n_samples, window_start, window_mid), rtol, atol,
        breakpoints, out_t, out_y, out_fc, acc, stats, final, mode, max_order, watch, z,
        z_start, K, vectors, forces, diag, diag_new, scratch, room, memory, revs, smp, counters,
    )  # fmt: skip


@njit(cache=True, _nrt=False, nogil=True)  # without reference counting: the steps inlined
def _loop(
    system, y, ctrl, Pb, grid, rtol, atol, breakpoints, out_t, out_y, out_fc, acc, stats,
    final, mode, max_order, watch, z, z_start, K, vectors, forces, diag, diag_new, scratch,
    room, memory, revs, smp, counters,
):  # fmt: skip
    """The adaptive driver's loop from t = 0: a step of the method in use
    (``dopri5.dopri_step`` or ``adams_step.adams_step``), retried until accepted; its
    samples; the accepted point's bookkeeping (``_accepted``); then the next step
    (``_next_step``). Each is inlined into this function, compiled without reference
    counting: as calls they would pass their arrays at every step (measured: 1.7 times the
    whole loop's time for Figure 4 under auto), and inlined into a reference-counted
    function each array they take would be counted in and out."""
    ms, marks, instants, rev_contact, persist, free = counters
    ynew, yi, acor, ewt = (
        vectors[V_NEW],
        vectors[V_ITERATE],
        vectors[V_CORRECTION],
        vectors[V_WEIGHTS],
    )
    tmp, ys, r5 = vectors[V_TMP], vectors[V_INTERPOLATED], vectors[V_DENSE]
    fcv, fcv_new = forces[F_AT], forces[F_NEW]
    fcv_scratch, fcv_sample = forces[F_STAGES], forces[F_SAMPLE]
    sample_dt = grid[0]
    nb = fcv.shape[0]
    full = (1 << nb) - 1
    mask = contact_mask(fcv, nb)  # the bearings in contact at y
    until = row(Pb, 0)[L.P_UNTIL] != 0.0  # the run ends where the spin falls to P_RUNDOWN_SPEED
    rk = mode == MODE_DOPRI5 or (mode == MODE_AUTO and mask == 0)  # Dormand-Prince now
    t = 0.0
    while t < smp[S_T_END] * (1 - 1e-15):
        t_break = (
            breakpoints[marks[K_BREAKPOINT]]
            if marks[K_BREAKPOINT] < breakpoints.shape[0]
            else math.inf
        )
        t_break = min(t_break, instants[I_REV_END], instants[I_SAMPLE])
        limit = min(smp[S_T_END], t_break) - t  # the end moves in when the run ends early
        if rk:
            outcome, t_new, _, crossed = dopri_step(
                system, t, y, mask, ms, limit, t_break, ctrl, K, ynew, tmp, ys, fcv_new,
                diag_new, fcv_scratch, scratch, rtol, atol, stats,
            )  # fmt: skip
        else:
            outcome, t_new, _, crossed = adams_step(
                system, t, y, K[0], mask, full, ms, limit, t_break, ctrl, z, z_start, yi, acor,
                ewt, tmp, ys, ynew, fcv_new, diag_new, fcv_scratch, scratch, rtol, atol, stats,
            )  # fmt: skip
        if outcome == STEP_RETRY:
            continue
        if outcome != STEP_ACCEPTED:
            set_slot(acc, L.A_STATUS_TIME, t)
            code = L.STATUS_CONTACT_LAW_LIMIT if outcome == STEP_LAW_LIMIT else L.STATUS_NONFINITE
            return code, int(smp[S_SAVED])
        if rk:
            _dopri_samples(smp, sample_dt, t, t_new, ms[M_H], y, ynew, K, r5, ys, system, room,
                           fcv_sample, Pb, acc, revs, memory, out_t, out_y, out_fc)  # fmt: skip
        else:
            _adams_samples(smp, sample_dt, t_new, z, int(ms[M_Q]), ms[M_H], ys, system, room,
                           fcv_sample, Pb, acc, revs, memory, out_t, out_y, out_fc)  # fmt: skip
        status, at_breakpoint = _accepted(
            system, acc, Pb, room, t, t_new, ms[M_H], y, ynew, fcv, fcv_new, diag, diag_new,
            ctrl, tmp, stats, smp, marks, instants, breakpoints, rev_contact, persist, free,
            until, grid, watch, final,
        )  # fmt: skip
        t = t_new
        mask = contact_mask(fcv, nb)
        if status != L.STATUS_OK:
            return status, int(smp[S_SAVED])
        rk, mask = _next_step(system, t, y, ctrl, K, fcv, diag, ms, z, acor, ewt, tmp, rk, mode,
                              max_order, at_breakpoint, crossed, mask, stats)  # fmt: skip
    _track(system, acc, Pb, room, t, y, fcv, marks[K_TRACKED], diag, 0.0)
    keep_finals(system, acc, t, y, room, final)
    return L.STATUS_OK, int(smp[S_SAVED])


@njit(cache=True, _nrt=False)
def _until_reached(smp, acc, t, sample_dt, n_samples, window_start, window_mid):
    """The spin reached ``integration.until`` at ``t``: the run ends one final window on
    (``accumulate.settle``), unless the window would end past t_end."""
    k = smp[S_NEXT]
    span = n_samples - round(window_start / sample_dt)
    if k + span < n_samples:
        smp[S_STOP] = k + span
        smp[S_T_END] = (k + span) * sample_dt
        for b in range(bearing_count(acc)):
            smp[S_WIN_START], smp[S_WIN_MID] = settle(
                row(acc, b), t, L.EARLY_UNTIL, window_start, window_mid, smp[S_T_END]
            )


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _supervise_all(ctrl, acc, t, rev_contact, rev_period, persist, free, nb):
    """Each supervised bearing's decision at a revolution boundary (``accumulate.supervise``)
    from its contact fraction over the revolution; returns whether any orbit switched."""
    switched = False
    for b in range(nb):
        cb = row(ctrl, b)
        if cb[L.C_SUP] == 0.0:
            continue
        was_on = cb[L.C_SUP_ON]
        persist[b], free[b] = supervise(cb, row(acc, b), t, rev_contact[b] / rev_period,
                                        persist[b], free[b])  # fmt: skip
        switched = switched or cb[L.C_SUP_ON] != was_on
        rev_contact[b] = 0.0
    return switched


@njit(cache=True, _nrt=False)
def _track(system, acc, Pb, room, t, y, fcv, tracked, diag, h):
    """Each bearing's whole-run quantities at an accepted point (``accumulate.track`` on its
    view); ``tracked`` and the result: the contact masks before and at it. Without
    reference counting: it runs at every step."""
    views = bearing_views(system, y, room)
    seen = 0
    for b in range(bearing_count(acc)):
        before = tracked & (1 << b) != 0
        if track(row(acc, b), t, row(views, b), fcv[b], before, row(diag, b), h, row(Pb, b)):
            seen |= 1 << b
    return seen
