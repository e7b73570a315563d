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
- Dense output: cubic Hermite on (y, f) at both ends of the step (f is free: FSAL). The
  history and the final-window sums are sampled on the uniform grid ``k * sample_dt``; the
  whole-run quantities (peaks, contact times, energies) are tracked at every accepted step.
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
    rev_add,
    settle,
    steady,
    track,
    window,
)
from auxbear.kernel.rhs import contact_force, rhs
from auxbear.kernel.tableaux import DOPRI5_A, DOPRI5_C, DOPRI5_E, DOPRI5_ERROR_ORDER

EVENT_STEP = 1.0e-6  # [s] a step crossing a contact boundary is accepted at this size
MIN_STEP = 1.0e-10  # [s] below this a failing step ends the run
EXPONENT = -1.0 / (DOPRI5_ERROR_ORDER + 1)  # step update: h_new = h * 0.9 err^EXPONENT
FIRST_STEP = 1.0e-6  # [s]
S_ACCEPTED, S_REJECTED, S_CONTACT_REJECTED, S_RHS_CALLS = range(4)
N_STATS = 4


@njit(cache=True)
def _hermite(y0, y1, f0, f1, h, theta, out):
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + theta
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    for k in range(y0.shape[0]):
        out[k] = h00 * y0[k] + h10 * h * f0[k] + h01 * y1[k] + h11 * h * f1[k]


@njit(cache=True)
def _gap(y, c_r):
    dx = y[L.XR] - y[L.XB]
    dy = y[L.YR] - y[L.YB]
    return math.sqrt(dx * dx + dy * dy) - c_r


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
    stages = DOPRI5_C.shape[0]
    K = np.empty((stages, n))
    y = y0.copy()
    ynew = np.empty(n)
    tmp = np.empty(n)
    ys = np.empty(n)
    ctrl = ctrl_in.copy()
    diag = np.empty(L.N_DIAG)
    diag_new = np.empty(L.N_DIAG)
    scratch = np.empty(L.N_DIAG)
    init_accumulators(acc)
    stats[:] = 0.0
    omega = P[L.P_OMEGA]
    c_r = P[L.P_C_R]
    t_end = n_samples * sample_dt
    acc[L.A_WIN_START] = window_start
    acc[L.A_WIN_END] = t_end
    win_start = window_start
    win_mid = window_mid
    early = P[L.P_EARLY_AFTER] < math.inf
    memory = np.zeros(N_STEADY)
    xss = complex(P[L.P_XSS_RE], P[L.P_XSS_IM])
    rev_period = 2.0 * math.pi / omega
    rev = 0
    revs = np.zeros(N_REV)  # the current revolution's statistics
    span = n_samples - round(window_start / sample_dt)
    n_stop = n_samples
    n_saved = 0
    status = check_state(y, P)
    if status != L.STATUS_OK:
        acc[L.A_STATUS_TIME] = 0.0
        return status, n_saved
    t = 0.0
    fc = rhs(t, y, P, mount, act, ctrl, K[0], diag)
    stats[S_RHS_CALLS] += 1
    if fc < 0.0:
        acc[L.A_STATUS_TIME] = 0.0
        return L.STATUS_CONTACT_LAW_LIMIT, n_saved
    # sample 0
    window(acc, 0.0, y, fc, fc > 0.0, window_start, window_mid, omega)
    sample_contact = fc > 0.0
    out_t[0] = 0.0
    out_y[0, :] = y
    out_fc[0] = fc
    n_saved = 1
    k_sample = 1
    in_contact = False
    bp = 0
    while bp < breakpoints.shape[0] and breakpoints[bp] <= 0.0:
        bp += 1
    h = FIRST_STEP
    while t < t_end * (1 - 1e-15):
        limit = t_end - t  # t_end moves in when the run ends early
        if bp < breakpoints.shape[0]:
            limit = min(limit, breakpoints[bp] - t)
        h = min(h, limit)
        # --- trial step ---------------------------------------------------------------------
        failed = False
        stage_contact = fc > 0.0
        all_contact = fc > 0.0
        for s in range(1, stages):
            for k in range(n):
                acc_k = 0.0
                for j in range(s):
                    acc_k += DOPRI5_A[s, j] * K[j, k]
                tmp[k] = y[k] + h * acc_k
            if s == stages - 1:
                ynew[:] = tmp
                fs = rhs(t + h, tmp, P, mount, act, ctrl, K[s], diag_new)
            else:
                fs = rhs(t + DOPRI5_C[s] * h, tmp, P, mount, act, ctrl, K[s], scratch)
            stats[S_RHS_CALLS] += 1
            if fs < 0.0 or not math.isfinite(fs):
                failed = True
                break
            stage_contact = stage_contact or fs > 0.0
            all_contact = all_contact and fs > 0.0
        if not failed:
            err = 0.0
            for k in range(n):
                e = 0.0
                for j in range(stages):
                    e += DOPRI5_E[j] * K[j, k]
                sc = atol[k] + rtol * max(abs(y[k]), abs(ynew[k]))
                err += (h * e / sc) ** 2
            err = math.sqrt(err / n)
            failed = not math.isfinite(err)
        if failed:  # past the contact law's limit, or non-finite: shrink and retry
            stats[S_REJECTED] += 1
            if h <= MIN_STEP:
                acc[L.A_STATUS_TIME] = t
                return L.STATUS_CONTACT_LAW_LIMIT, n_saved
            h *= 0.25
            continue
        if err > 1.0:
            stats[S_REJECTED] += 1
            h *= max(0.2, 0.9 * err**EXPONENT)
            continue
        # --- contact onset or separation inside the step? ----------------------------------
        if not all_contact and h > EVENT_STEP:
            crossing = stage_contact
            if not crossing:
                for q in range(1, 4):
                    _hermite(y, ynew, K[0], K[stages - 1], h, 0.25 * q, ys)
                    if _gap(ys, c_r) > 0.0:
                        crossing = True
                        break
            if crossing:
                stats[S_CONTACT_REJECTED] += 1
                h = max(0.25 * h, EVENT_STEP)
                continue
        # --- accepted: samples in (t, t + h] ----------------------------------------------
        t_new = t + h
        while k_sample <= n_stop and k_sample * sample_dt <= t_new * (1 + 1e-14):
            ts = k_sample * sample_dt
            _hermite(y, ynew, K[0], K[stages - 1], h, (ts - t) / h, ys)
            fcs = contact_force(ys, P)
            if fcs < 0.0:  # the interpolant overshoots where the steps did not: no force
                fcs = 0.0
            if early and int(ts / rev_period) > rev:
                rev = int(ts / rev_period)
                if n_stop == n_samples and ts >= P[L.P_EARLY_AFTER]:
                    code = steady(P, revs, memory)
                    if code != L.EARLY_NONE and k_sample + span < n_samples:
                        # the class is settled: one final window from now, then stop
                        n_stop = k_sample + span
                        t_end = n_stop * sample_dt
                        win_start, win_mid = settle(acc, ts, code, window_start, window_mid, t_end)
                revs[:] = 0.0
            if early:
                rev_add(revs, ts, ys, fcs, xss, omega, True)
            window(acc, ts, ys, fcs, fcs > 0.0 and not sample_contact, win_start, win_mid, omega)
            sample_contact = fcs > 0.0
            if k_sample % save_every == 0:
                out_t[n_saved] = ts
                out_y[n_saved, :] = ys
                out_fc[n_saved] = fcs
                n_saved += 1
            k_sample += 1
        in_contact = track(acc, t, y, fc, in_contact, diag, h)
        t = t_new
        y[:] = ynew
        K[0, :] = K[stages - 1]
        fc = contact_force(y, P)
        diag[:] = diag_new
        stats[S_ACCEPTED] += 1
        acc[L.A_STEPS] = stats[S_ACCEPTED]
        status = check_state(y, P)
        if status != L.STATUS_OK:
            acc[L.A_STATUS_TIME] = t
            return status, n_saved
        h *= 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err**EXPONENT))
        if bp < breakpoints.shape[0] and t >= breakpoints[bp] * (1 - 1e-15):
            bp += 1
            fc = rhs(t, y, P, mount, act, ctrl, K[0], diag)  # the right-hand side jumped
            stats[S_RHS_CALLS] += 1
    track(acc, t, y, fc, in_contact, diag, 0.0)
    return L.STATUS_OK, n_saved
