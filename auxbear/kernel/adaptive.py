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
from auxbear.kernel.adams import (
    FIRST_GROWTH,
    FIRST_STEP,
    GAP_CHECKS,
    GROWTH,
    MAX_CORRECTOR,
    TOLERANCE_SCALE,
    _interpolate,
    _norm,
    _predict,
    _rescale,
    _restart,
)
from auxbear.kernel.dopri5 import (
    EVENT_STEP,
    EXPONENT,
    MIN_STEP,
    S_ACCEPTED,
    S_CONTACT_REJECTED,
    S_REJECTED,
    S_RHS_CALLS,
    T_CROSSED,
    T_CROSSING,
    T_ERROR,
    T_FAILED,
    dense,
    dense_term,
    step_end,
    step_factor,
    trial,
)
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
from auxbear.kernel.systems import (
    PointSystem,
    bearing_views,
    contact_forces,
    corrected_gap_mask,
    keep_finals,
    next_sample,
    state_status,
    system_rhs,
    take_controller_samples,
)
from auxbear.kernel.tableaux import ADAMS_L, ADAMS_MAX_ORDER, ADAMS_TEST, DOPRI5_C
from auxbear.kernel.vec import copy_into, copy_rows
from auxbear.kernel.watch import EVERY, report

MODE_DOPRI5, MODE_ADAMS, MODE_AUTO = range(3)
MODES = {"dopri5": MODE_DOPRI5, "adams": MODE_ADAMS, "auto": MODE_AUTO}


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
    ``kernel.watch.EVERY`` accepted steps it reports to ``watch``, and stops if asked."""
    n = y0.shape[0]
    nb = bearing_count(Pb)
    maxq = max_order
    z = np.zeros((maxq + 1, n))  # Nordsieck array; row maxq keeps the last correction
    z_start = np.empty((maxq + 1, n))  # the array before prediction, to retract exactly
    last = DOPRI5_C.shape[0] - 1
    K = np.empty((last + 1, n))  # Dormand-Prince stages; K[0] is f at the current point
    y = y0.copy()
    ynew = np.empty(n)
    yi = np.empty(n)  # corrector iterate
    acor = np.empty(n)  # accumulated correction
    ewt = np.empty(n)  # inverse error weights
    tmp = np.empty(n)
    ys = np.empty(n)
    r5 = np.empty(n)
    ctrl = ctrl_in.copy()
    fcv = np.empty(nb)  # each bearing's contact force at y, ...
    fcv_new = np.empty(nb)  # ... at the step's end, ...
    fcv_scratch = np.empty(nb)  # ... at the other stages ...
    fcv_sample = np.empty(nb)  # ... and at a sample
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
    t = 0.0
    fc = system_rhs(system, t, y, ctrl, K[0], fcv, diag)
    stats[S_RHS_CALLS] += 1
    if fc < 0.0:
        set_slot(acc, L.A_STATUS_TIME, 0.0)
        return L.STATUS_CONTACT_LAW_LIMIT, 0
    mask = contact_mask(fcv, nb)  # the bearings in contact at y
    full = (1 << nb) - 1
    take_sample(smp, 0.0, system, y, room, fcv_sample, Pb, acc, revs, memory, out_t, out_y,
                out_fc)  # fmt: skip
    tracked = 0  # the contact mask the accumulators saw last
    bp = 0
    while bp < breakpoints.shape[0] and breakpoints[bp] <= 0.0:
        bp += 1
    # the supervisors: revolution boundaries, and each bearing's time in contact in this one
    supervised = False
    for b in range(nb):
        supervised = supervised or row(ctrl, b)[L.C_SUP] != 0.0
    rev_period = 2.0 * math.pi / row(Pb, 0)[L.P_OMEGA]
    rev = 0
    rev_end = rev_period if supervised else math.inf
    rev_contact = np.zeros(nb)
    persist = np.zeros(nb, dtype=np.int64)
    free = np.zeros(nb, dtype=np.int64)

    t_sample = next_sample(system, 0.0)  # a digital controller's next instant (inf: none)
    until = row(Pb, 0)[L.P_UNTIL] != 0.0  # the run ends where the spin falls to P_RUNDOWN_SPEED
    rk = mode == MODE_DOPRI5 or (mode == MODE_AUTO and mask == 0)  # Dormand-Prince now
    h = FIRST_STEP
    _restart(z, y, K[0], h)
    q = 1
    el = ADAMS_L[0]
    wait = 2  # steps until the next step-size and order decision (LSODE's ialth)
    growth = FIRST_GROWTH
    crate = 0.7  # corrector convergence rate estimate
    failures = 0  # consecutive error-test failures of this step
    dsm = 0.0
    h_next = h
    accepted = 0  # steps, for the watch's reports
    while t < smp[S_T_END] * (1 - 1e-15):
        t_break = breakpoints[bp] if bp < breakpoints.shape[0] else math.inf
        t_break = min(t_break, rev_end, t_sample)
        limit = min(smp[S_T_END], t_break) - t  # the end moves in when the run ends early
        if rk:
            # --- a Dormand-Prince step ---------------------------------------------------
            h = min(h, limit)
            t_new, t_eval = step_end(t, h, t_break)
            verdict, err, fc_new = trial(
                system, t, y, mask, h, t_eval, ctrl, K, ynew, tmp, ys, fcv_new, diag_new,
                fcv_scratch, scratch, rtol, atol, stats,
            )  # fmt: skip
            if verdict == T_FAILED:
                stats[S_REJECTED] += 1
                if h <= MIN_STEP:
                    set_slot(acc, L.A_STATUS_TIME, t)
                    return L.STATUS_CONTACT_LAW_LIMIT, int(smp[S_SAVED])
                h *= 0.25
                continue
            if verdict == T_ERROR:
                stats[S_REJECTED] += 1
                h *= max(0.2, 0.9 * err**EXPONENT)
                continue
            if verdict == T_CROSSING:
                stats[S_CONTACT_REJECTED] += 1
                h = max(0.25 * h, EVENT_STEP)
                continue
            ts = next_sample_time(smp, sample_dt, t_new)
            if ts >= 0.0:
                dense_term(K, h, r5)
            while ts >= 0.0:
                dense(y, ynew, K[0], K[last], r5, h, (ts - t) / h, ys)
                take_sample(smp, ts, system, ys, room, fcv_sample, Pb, acc, revs, memory, out_t,
                            out_y, out_fc)  # fmt: skip
                ts = next_sample_time(smp, sample_dt, t_new)
            crossed = verdict == T_CROSSED
            fc_end = fc_new  # the last stage is at ynew
            h_next = h * step_factor(err)
        else:
            # --- an Adams step -----------------------------------------------------------
            if h > limit:
                _rescale(z, q, limit / h)
                h = limit
                wait = q + 1
            for k in range(n):
                ewt[k] = 1.0 / (TOLERANCE_SCALE * (atol[k] + rtol * abs(z[0, k])))
            copy_rows(z_start, z, q + 1)
            _predict(z, q)
            t_new, t_eval = step_end(t, h, t_break)
            converged, law_failed, dcor, m, union, common, crate, fs = _adams_correct(
                system, t_eval, ctrl, z, el, h, q, ewt, mask, nb, crate, yi, acor, tmp, fcv_new,
                diag_new, stats,
            )  # fmt: skip
            if not converged:  # past the contact law's limit, or no convergence: shrink
                copy_rows(z, z_start, q + 1)
                stats[S_REJECTED] += 1
                if h <= MIN_STEP:
                    set_slot(acc, L.A_STATUS_TIME, t)
                    code = L.STATUS_CONTACT_LAW_LIMIT if law_failed else L.STATUS_NONFINITE
                    return code, int(smp[S_SAVED])
                _rescale(z, q, 0.25)
                h *= 0.25
                growth = 2.0
                wait = q + 1
                continue
            dsm = (dcor if m == 0 else _norm(acor, ewt)) / ADAMS_TEST[q - 1, 1]
            if dsm > 1.0:  # error test failed: retry smaller, and perhaps at a lower order
                copy_rows(z, z_start, q + 1)
                stats[S_REJECTED] += 1
                failures += 1
                growth = 2.0
                if h <= MIN_STEP:
                    set_slot(acc, L.A_STATUS_TIME, t)
                    return L.STATUS_NONFINITE, int(smp[S_SAVED])
                if failures >= 3:  # the history is of no use: order 1, a tenth of the step
                    h *= 0.1
                    system_rhs(system, t, y, ctrl, K[0], fcv_scratch, scratch)
                    stats[S_RHS_CALLS] += 1
                    _restart(z, y, K[0], h)
                    q, el, wait = 1, ADAMS_L[0], 5
                    continue
                q, h = _retry_after_error(z, q, h, dsm, ewt, failures)
                el = ADAMS_L[q - 1]
                wait = q + 1
                continue
            # contact onset or separation inside the step?
            crossing, union, common, end_mask = _crossing_inside(
                system, z, el, acor, q, ys, union, common, full, h
            )
            if crossing:
                copy_rows(z, z_start, q + 1)
                stats[S_CONTACT_REJECTED] += 1
                rh = max(0.25, EVENT_STEP / h)
                _rescale(z, q, rh)
                h *= rh
                wait = q + 1
                continue
            for j in range(q + 1):
                for k in range(n):
                    z[j, k] += el[j] * acor[k]
            failures = 0
            ts = next_sample_time(smp, sample_dt, t_new)
            while ts >= 0.0:
                _interpolate(z, q, (ts - t_new) / h, ys)
                take_sample(smp, ts, system, ys, room, fcv_sample, Pb, acc, revs, memory, out_t,
                            out_y, out_fc)  # fmt: skip
                ts = next_sample_time(smp, sample_dt, t_new)
            crossed = union != common
            # the forces at the new point: the corrector's last call, within the tolerance
            if contact_mask(fcv_new, nb) == end_mask:
                fc_end = fs
            else:
                contact_forces(system, z[0], fcv_new)
                fc_end = 0.0
                for b in range(nb):
                    fc_end += fcv_new[b]
            copy_into(ynew, z[0])
        # --- accepted, either method -----------------------------------------------------------
        tracked = _track(system, acc, Pb, room, t, y, fcv, tracked, diag, h)
        for b in range(nb):
            if fcv[b] > 0.0:
                rev_contact[b] += t_new - t
        t = t_new
        copy_into(y, ynew)
        fc = fc_end
        for b in range(nb):
            fcv[b] = fcv_new[b]
        mask = contact_mask(fcv, nb)
        copy_rows_of(diag, diag_new)
        stats[S_ACCEPTED] += 1
        set_slot(acc, L.A_STEPS, stats[S_ACCEPTED])
        accepted += 1
        if accepted % EVERY == 0 and report(watch, system, t, y):  # asked to stop
            set_slot(acc, L.A_STATUS_TIME, t)
            keep_finals(system, acc, t, y, room, final)
            return L.STATUS_INTERRUPTED, int(smp[S_SAVED])
        if until and smp[S_STOP] == n_samples and row(acc, 0)[L.A_RUNDOWN] >= 0.0:
            _until_reached(smp, acc, t, sample_dt, n_samples, window_start, window_mid)
        status = state_status(system, y)
        if status != L.STATUS_OK:
            set_slot(acc, L.A_STATUS_TIME, t)
            keep_finals(system, acc, t, y, room, final)  # where it failed: the work done until then
            return status, int(smp[S_SAVED])
        at_breakpoint = bp < breakpoints.shape[0] and t >= breakpoints[bp] * (1 - 1e-15)
        if at_breakpoint:
            bp += 1
        if t >= t_sample * (1 - 1e-15):  # a digital controller samples: its hold jumps
            take_controller_samples(system, t_sample, y, tmp)
            t_sample = next_sample(system, t)
            at_breakpoint = True
        if t >= rev_end * (1 - 1e-15):  # a revolution boundary (supervised only)
            switched = _supervise_all(ctrl, acc, t, rev_contact, rev_period, persist, free, nb)
            rev += 1
            rev_end = (rev + 1) * rev_period
            # a switched orbit is a jump in the right-hand side, handled as a breakpoint's
            at_breakpoint = at_breakpoint or switched
        if rk:
            copy_into(K[0], K[last])
            h = h_next
            if at_breakpoint:  # the right-hand side jumped
                fc = system_rhs(system, t, y, ctrl, K[0], fcv, diag)
                mask = contact_mask(fcv, nb)
                stats[S_RHS_CALLS] += 1
            if mode == MODE_AUTO and mask != 0:  # into contact: Adams from order 1
                rk = False
                h = min(h, FIRST_STEP)
                _restart(z, y, K[0], h)
                q, el, wait, growth = 1, ADAMS_L[0], 2, FIRST_GROWTH
            continue
        if at_breakpoint or crossed:  # the right-hand side is not smooth here: restart
            fc = system_rhs(system, t, y, ctrl, K[0], fcv, diag)
            mask = contact_mask(fcv, nb)
            stats[S_RHS_CALLS] += 1
            rk = mode == MODE_AUTO and mask == 0
            if not rk:
                h = min(h, FIRST_STEP)
                _restart(z, y, K[0], h)
                q, el, wait, growth = 1, ADAMS_L[0], 2, FIRST_GROWTH
            continue
        # --- next Adams step size and order (STODE) -------------------------------------------
        q, wait, h, growth = _adams_next(z, q, maxq, acor, ewt, tmp, dsm, wait, growth, h)
        el = ADAMS_L[q - 1]
    _track(system, acc, Pb, room, t, y, fcv, tracked, diag, 0.0)
    keep_finals(system, acc, t, y, room, final)
    return L.STATUS_OK, int(smp[S_SAVED])


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _adams_correct(
    system, t_eval, ctrl, z, el, h, q, ewt, mask, nb, crate, yi, acor, tmp, fcv_new, diag_new,
    stats,
):  # fmt: skip
    """The Adams corrector by functional iteration from the prediction ``z[0]`` at
    ``t_eval``: ``yi`` the iterate, ``acor`` the accumulated correction. Returns
    ``(converged, law_failed, dcor, iterations, union, common, crate, fs)``: whether it
    converged or met the contact law's limit, the last correction's norm, the bearings in
    contact at any / every iterate (from ``mask`` at the step's start), the convergence
    rate estimate, and the force sum of the last right-hand side call."""
    n = yi.shape[0]
    copy_into(yi, z[0])
    acor[:] = 0.0
    union = mask
    common = mask
    converged = False
    law_failed = False
    dcor = 0.0
    dcor_prev = 0.0
    fs = 0.0
    m = 0
    while True:
        fs = system_rhs(system, t_eval, yi, ctrl, tmp, fcv_new, diag_new)
        stats[S_RHS_CALLS] += 1
        if fs < 0.0 or not math.isfinite(fs):
            law_failed = True
            break
        union |= contact_mask(fcv_new, nb)
        common &= contact_mask(fcv_new, nb)
        dcor = 0.0
        for k in range(n):
            corr = h * tmp[k] - z[1, k]
            dcor += ((corr - acor[k]) * ewt[k]) ** 2
            yi[k] = z[0, k] + el[0] * corr
            acor[k] = corr
        dcor = math.sqrt(dcor / n)
        if not math.isfinite(dcor):
            break
        if m > 0:
            crate = max(0.2 * crate, dcor / dcor_prev)
        if dcor * min(1.0, 1.5 * crate) * (q + 2) <= 0.5 * ADAMS_TEST[q - 1, 1]:
            converged = True
            break
        m += 1
        if m == MAX_CORRECTOR or (m >= 2 and dcor > 2.0 * dcor_prev):
            break
        dcor_prev = dcor
    return converged, law_failed, dcor, m, union, common, crate, fs


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _retry_after_error(z, q, h, dsm, ewt, failures):
    """After a failed error test (``dsm`` > 1): the smaller step and perhaps lower order to
    retry at (LSODE's rules); ``z`` rescaled to it. Returns ``(q, h)``."""
    rh = 1.0 / (1.2 * dsm ** (1.0 / (q + 1)) + 1.2e-6)
    if q > 1:
        rhdn = 1.0 / (1.3 * (_norm(z[q], ewt) / ADAMS_TEST[q - 1, 0]) ** (1.0 / q) + 1.3e-6)
        if rhdn > rh:
            q, rh = q - 1, min(rhdn, 1.0)
    if failures >= 2:
        rh = min(rh, 0.2)
    _rescale(z, q, rh)
    return q, h * rh


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _crossing_inside(system, z, el, acor, q, ys, union, common, full, h):
    """Whether a contact onset or separation lies inside the corrected step: a bearing's
    contact differs between its points, or a bearing apart at every point touches between
    them (GAP_CHECKS interpolated gaps). Steps at EVENT_STEP, or in contact at every bearing,
    are accepted. Returns ``(crossing, union, common, end_mask)`` with the step's end."""
    end_mask = corrected_gap_mask(system, z, el, acor, q, 0.0, ys)
    union |= end_mask
    common &= end_mask
    if common == full or h <= EVENT_STEP:
        return False, union, common, end_mask
    if union != common:  # a bearing's contact changed at a point
        return True, union, common, end_mask
    for i in range(1, GAP_CHECKS + 1):  # or between them, at a bearing apart at every point
        s = -i / (GAP_CHECKS + 1)
        if corrected_gap_mask(system, z, el, acor, q, s, ys) & ~union != 0:
            return True, union, common, end_mask
    return False, union, common, end_mask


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


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _adams_next(z, q, maxq, acor, ewt, tmp, dsm, wait, growth, h):
    """After an accepted Adams step: count down to the next step-size and order decision,
    and there choose among orders q - 1, q, q + 1 the one that allows the longest step
    (LSODE's STODE). Returns ``(q, wait, h, growth)``; ``z`` rescaled to the new step."""
    n = acor.shape[0]
    wait -= 1
    if wait == 1 and q < maxq:
        copy_into(z[maxq], acor)  # for the order q+1 estimate at the next decision
    if wait > 0:
        return q, wait, h, growth
    rhup = 0.0
    if q < maxq:
        for k in range(n):
            tmp[k] = acor[k] - z[maxq, k]
        rhup = 1.0 / (1.4 * (_norm(tmp, ewt) / ADAMS_TEST[q - 1, 2]) ** (1.0 / (q + 2)) + 1.4e-6)
    rhsm = 1.0 / (1.2 * dsm ** (1.0 / (q + 1)) + 1.2e-6)
    rhdn = 0.0
    if q > 1:
        rhdn = 1.0 / (1.3 * (_norm(z[q], ewt) / ADAMS_TEST[q - 1, 0]) ** (1.0 / q) + 1.3e-6)
    new_q, rh = q, rhsm
    if rhup > rhsm and rhup > rhdn:
        new_q, rh = q + 1, rhup
    elif rhdn > rhsm:
        new_q, rh = q - 1, rhdn
    if rh < 1.1:
        return q, 3, h, growth
    if new_q == q + 1:
        for k in range(n):
            z[q + 1, k] = acor[k] * ADAMS_L[q - 1][q] / (q + 1)
    q = new_q
    rh = min(rh, growth)
    _rescale(z, q, rh)
    return q, q + 1, h * rh, GROWTH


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
