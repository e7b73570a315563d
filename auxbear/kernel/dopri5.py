"""Adaptive Dormand-Prince 5(4) integration of ``rhs``: one generic embedded-RK stepper
driven by the tableau in ``tableaux``.

- Error control per accepted step: the RMS over the states of the embedded error estimate,
  in units of ``atol_k + rtol max(|y_k|, |y_new,k|)`` (``atol`` is a vector of per-state
  absolute tolerances), with the standard 0.9 err^(-1/5) step update, limited to [0.2, 5].
- Contact onset is never stepped over. A trial step whose start, end, stages or interpolated
  gap (at 1/4, 1/2, 3/4 of the step) disagree about contact is rejected and shrunk, down to
  ``EVENT_STEP``, at which size a crossing step is accepted: onsets and separations are
  located to within 1 us. A trial stage past the contact law's limit also shrinks the step;
  only a step below ``MIN_STEP`` that still reaches there ends the run with that status.
- Steps end exactly at ``breakpoints`` (mount changes, actuation switching), where the
  right-hand side jumps.
- Dense output: Shampine's 4th-order continuous extension (one more combination of the
  stages; f at both ends is free: FSAL). The history and the final-window sums are sampled
  on the uniform grid ``k * sample_dt``; the whole-run quantities (peaks, contact times,
  energies) are tracked at every accepted step. The contact check inside a trial step uses
  the cheaper cubic Hermite interpolant.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.accumulate import N_REV, N_STEADY, check_state, init_accumulators, track
from auxbear.kernel.rhs import contact_force, rhs
from auxbear.kernel.sampling import (
    N_SAMPLER,
    S_SAVED,
    S_T_END,
    init_sampler,
    next_sample_time,
    take_sample,
)
from auxbear.kernel.tableaux import (
    DOPRI5_A,
    DOPRI5_C,
    DOPRI5_DENSE,
    DOPRI5_E,
    DOPRI5_ERROR_ORDER,
)
from auxbear.kernel.vec import copy_into

EVENT_STEP = 1.0e-6  # [s] a step crossing a contact boundary is accepted at this size
MIN_STEP = 1.0e-10  # [s] below this a failing step ends the run
EXPONENT = -1.0 / (DOPRI5_ERROR_ORDER + 1)  # step update: h_new = h * 0.9 err^EXPONENT
FIRST_STEP = 1.0e-6  # [s]
S_ACCEPTED, S_REJECTED, S_CONTACT_REJECTED, S_RHS_CALLS = range(4)
N_STATS = 4
# Verdicts of a trial step (``trial``).
T_OK = 0  # accept
T_CROSSED = 1  # accept; a contact boundary lies inside this event-sized step
T_ERROR = 2  # reject: error estimate above tolerance
T_CROSSING = 3  # reject: a contact boundary lies inside; shrink toward EVENT_STEP
T_FAILED = 4  # reject: a stage past the contact law's limit, or non-finite


@njit(cache=True)
def hermite(y0, y1, f0, f1, h, theta, out):
    """Cubic Hermite interpolant on (y, f) at both ends of a step, at fraction ``theta``."""
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + theta
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    for k in range(y0.shape[0]):
        out[k] = h00 * y0[k] + h10 * h * f0[k] + h01 * y1[k] + h11 * h * f1[k]


@njit(cache=True)
def dense_term(K, h, r5):
    """The step's own term of the continuous extension: r5 = h sum_j d_j K_j."""
    for k in range(K.shape[1]):
        acc = 0.0
        for j in range(K.shape[0]):
            acc += DOPRI5_DENSE[j] * K[j, k]
        r5[k] = h * acc


@njit(cache=True)
def dense(y0, y1, f0, f1, r5, h, theta, out):
    """The 4th-order continuous extension at fraction ``theta`` of an accepted step:
    y0 + th (r2 + (1-th) (r3 + th (r4 + (1-th) r5))) with r2 = y1 - y0, r3 = h f0 - r2,
    r4 = r2 - h f1 - r3."""
    for k in range(y0.shape[0]):
        r2 = y1[k] - y0[k]
        r3 = h * f0[k] - r2
        r4 = r2 - h * f1[k] - r3
        out[k] = y0[k] + theta * (r2 + (1 - theta) * (r3 + theta * (r4 + (1 - theta) * r5[k])))


@njit(cache=True)
def gap(y, c_r):
    """Contact gap |z_r - z_b| - c_r: positive in contact."""
    dx = y[L.XR] - y[L.XB]
    dy = y[L.YR] - y[L.YB]
    return math.sqrt(dx * dx + dy * dy) - c_r


@njit(cache=True, inline="always")
def step_end(t, h, breakpoints, bp):
    """``(t_new, t_eval)`` of a step of size ``h`` from ``t``: a step that reaches the next
    breakpoint ends exactly there, and the right-hand side at its end is evaluated just
    before it (the left limit: the step must not see the jump it ends at)."""
    if bp < breakpoints.shape[0] and t + h >= breakpoints[bp] * (1 - 1e-15):
        return breakpoints[bp], np.nextafter(breakpoints[bp], -np.inf)
    return t + h, t + h


@njit(cache=True, inline="always")
def trial(
    t, y, fc, h, t_eval, P, mount, act, ctrl, K, ynew, tmp, ys, diag_new, scratch, rtol, atol,
    stats,
):  # fmt: skip
    """One trial step of size ``h`` from ``(t, y)``, in contact when ``fc > 0``, with
    ``K[0] = f(t, y)`` and the last stage at ``t_eval`` (``step_end``). Fills the stages
    ``K`` (the last is f at ``ynew``) and ``diag_new``.
    Returns ``(verdict, err, fc_new)``: a ``T_*`` code, the scaled error estimate and the
    contact force at ``ynew``."""
    n = y.shape[0]
    stages = DOPRI5_C.shape[0]
    any_contact = fc > 0.0
    all_contact = fc > 0.0
    for s in range(1, stages):
        for k in range(n):
            acc_k = 0.0
            for j in range(s):
                acc_k += DOPRI5_A[s, j] * K[j, k]
            tmp[k] = y[k] + h * acc_k
        if s == stages - 1:
            copy_into(ynew, tmp)
            fs = rhs(t_eval, tmp, P, mount, act, ctrl, K[s], diag_new)
        else:
            fs = rhs(t + DOPRI5_C[s] * h, tmp, P, mount, act, ctrl, K[s], scratch)
        stats[S_RHS_CALLS] += 1
        if fs < 0.0 or not math.isfinite(fs):
            return T_FAILED, math.inf, fs
        any_contact = any_contact or fs > 0.0
        all_contact = all_contact and fs > 0.0
    err = 0.0
    for k in range(n):
        e = 0.0
        for j in range(stages):
            e += DOPRI5_E[j] * K[j, k]
        sc = atol[k] + rtol * max(abs(y[k]), abs(ynew[k]))
        err += (h * e / sc) ** 2
    err = math.sqrt(err / n)
    if not math.isfinite(err):
        return T_FAILED, err, fs
    if err > 1.0:
        return T_ERROR, err, fs
    if all_contact:
        return T_OK, err, fs
    crossing = any_contact
    if not crossing:
        for q in range(1, 4):
            hermite(y, ynew, K[0], K[stages - 1], h, 0.25 * q, ys)
            if gap(ys, P[L.P_C_R]) > 0.0:
                crossing = True
                break
    if not crossing:
        return T_OK, err, fs
    return (T_CROSSING if h > EVENT_STEP else T_CROSSED), err, fs


@njit(cache=True)
def step_factor(err):
    """The next step over this one after an accepted or error-rejected step."""
    if err == 0.0:
        return 5.0
    return min(5.0, max(0.2, 0.9 * err**EXPONENT))


@njit(cache=True)
def integrate_dopri5(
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
):
    """Integrate from ``y0`` at t = 0 to ``n_samples * sample_dt``.

    Rows ``k`` of the history (``out_t``, ``out_y``, ``out_fc``) hold the samples at
    ``k * save_every * sample_dt``. ``stats`` (N_STATS,) receives step counts and RHS calls.
    Returns ``(status, n_saved)`` like ``integrate_rk4``.
    """
    n = y0.shape[0]
    last = DOPRI5_C.shape[0] - 1
    K = np.empty((last + 1, n))
    y = y0.copy()
    ynew = np.empty(n)
    tmp = np.empty(n)
    ys = np.empty(n)
    r5 = np.empty(n)
    ctrl = ctrl_in.copy()
    diag = np.empty(L.N_DIAG)
    diag_new = np.empty(L.N_DIAG)
    scratch = np.empty(L.N_DIAG)
    init_accumulators(acc)
    stats[:] = 0.0
    acc[L.A_WIN_START] = window_start
    acc[L.A_WIN_END] = n_samples * sample_dt
    memory = np.zeros(N_STEADY)
    revs = np.zeros(N_REV)  # the current revolution's statistics
    smp = np.empty(N_SAMPLER)
    init_sampler(smp, n_samples, sample_dt, window_start, window_mid)
    status = check_state(y, P)
    if status != L.STATUS_OK:
        acc[L.A_STATUS_TIME] = 0.0
        return status, 0
    t = 0.0
    fc = rhs(t, y, P, mount, act, ctrl, K[0], diag)
    stats[S_RHS_CALLS] += 1
    if fc < 0.0:
        acc[L.A_STATUS_TIME] = 0.0
        return L.STATUS_CONTACT_LAW_LIMIT, 0
    take_sample(
        smp,
        0.0,
        y,
        fc,
        P,
        acc,
        revs,
        memory,
        sample_dt,
        n_samples,
        window_start,
        window_mid,
        save_every,
        out_t,
        out_y,
        out_fc,
    )
    in_contact = False
    bp = 0
    while bp < breakpoints.shape[0] and breakpoints[bp] <= 0.0:
        bp += 1
    h = FIRST_STEP
    while t < smp[S_T_END] * (1 - 1e-15):
        limit = smp[S_T_END] - t  # the end moves in when the run ends early
        if bp < breakpoints.shape[0]:
            limit = min(limit, breakpoints[bp] - t)
        h = min(h, limit)
        t_new, t_eval = step_end(t, h, breakpoints, bp)
        verdict, err, fc_new = trial(
            t,
            y,
            fc,
            h,
            t_eval,
            P,
            mount,
            act,
            ctrl,
            K,
            ynew,
            tmp,
            ys,
            diag_new,
            scratch,
            rtol,
            atol,
            stats,
        )
        if verdict == T_FAILED:  # past the contact law's limit, or non-finite: shrink, retry
            stats[S_REJECTED] += 1
            if h <= MIN_STEP:
                acc[L.A_STATUS_TIME] = t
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
        # --- accepted: samples in (t, t + h] ----------------------------------------------
        ts = next_sample_time(smp, sample_dt, t_new)
        if ts >= 0.0:
            dense_term(K, h, r5)
        while ts >= 0.0:
            dense(y, ynew, K[0], K[last], r5, h, (ts - t) / h, ys)
            take_sample(
                smp,
                ts,
                ys,
                contact_force(ys, P),
                P,
                acc,
                revs,
                memory,
                sample_dt,
                n_samples,
                window_start,
                window_mid,
                save_every,
                out_t,
                out_y,
                out_fc,
            )
            ts = next_sample_time(smp, sample_dt, t_new)
        in_contact = track(acc, t, y, fc, in_contact, diag, h)
        t = t_new
        copy_into(y, ynew)
        copy_into(K[0], K[last])
        fc = fc_new  # the last stage is at ynew
        copy_into(diag, diag_new)
        stats[S_ACCEPTED] += 1
        acc[L.A_STEPS] = stats[S_ACCEPTED]
        status = check_state(y, P)
        if status != L.STATUS_OK:
            acc[L.A_STATUS_TIME] = t
            return status, int(smp[S_SAVED])
        h *= step_factor(err)
        if bp < breakpoints.shape[0] and t >= breakpoints[bp] * (1 - 1e-15):
            bp += 1
            fc = rhs(t, y, P, mount, act, ctrl, K[0], diag)  # the right-hand side jumped
            stats[S_RHS_CALLS] += 1
    track(acc, t, y, fc, in_contact, diag, 0.0)
    return L.STATUS_OK, int(smp[S_SAVED])
