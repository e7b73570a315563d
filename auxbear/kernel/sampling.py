"""The uniform sampling grid of the adaptive integrators.

An adaptive method's steps are uneven, so the final-window sums, the steady-state detector's
per-revolution statistics and the saved history are taken on the grid ``k * sample_dt``
from the method's dense output: window means then weigh time uniformly, as with fixed-step
RK4. Each integrator interpolates onto the grid points of an accepted step and hands every
sample to ``take_sample``; the sampler's own state (next grid point, where the run now ends,
the final window, the detector's revolution) lives in one small array, ``smp``.
"""

import math

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.accumulate import rev_add, settle, steady_all, window
from auxbear.kernel.per_bearing import bearing_count, contact_mask, halve_history, row, save_forces
from auxbear.kernel.systems import bearing_views, contact_forces

# Sampler state slots.
(
    S_NEXT,  # index k of the next grid point to sample
    S_STOP,  # last grid index of the run (moves in on an early exit)
    S_T_END,  # S_STOP * sample_dt [s]
    S_WIN_START,  # final window [s] (moves with an early exit)
    S_WIN_MID,
    S_REV,  # revolution of the last sample (early exit)
    S_CONTACT,  # the last sample's contact mask (per_bearing.contact_mask)
    S_SAVED,  # rows of history written
    S_SAVE_IN,  # samples until the next saved row (a countdown: cheaper than k % save_every)
    # The run's constants, read only off the per-sample fast path (early-exit decisions,
    # saved rows) so that take_sample needs no extra arguments. next_sample_time still
    # takes sample_dt as an argument: reading it from here there measured 13 % slower.
    S_DT,  # sample_dt [s], ...
    S_N,  # ... n_samples, ...
    S_WIN0,  # ... the final window as set before any early exit [s], ...
    S_WIN_MID0,
    S_SAVE_EVERY,  # ... and save_every
) = range(14)
N_SAMPLER = 14


@njit(cache=True)
def init_sampler(smp, n_samples, sample_dt, window_start, window_mid, save_every):
    smp[S_DT] = sample_dt
    smp[S_N] = n_samples
    smp[S_WIN0] = window_start
    smp[S_WIN_MID0] = window_mid
    smp[S_SAVE_EVERY] = save_every
    smp[S_NEXT] = 0.0
    smp[S_STOP] = n_samples
    smp[S_T_END] = n_samples * sample_dt
    smp[S_WIN_START] = window_start
    smp[S_WIN_MID] = window_mid
    smp[S_REV] = 0.0
    smp[S_CONTACT] = 0.0
    smp[S_SAVED] = 0.0
    smp[S_SAVE_IN] = 1.0


@njit(cache=True, inline="always")
def next_sample_time(smp, sample_dt, t_new):
    """The next grid time if it lies in the step ending at ``t_new``, else -1."""
    k = smp[S_NEXT]
    if k <= smp[S_STOP] and k * sample_dt <= t_new * (1 + 1e-14):
        return k * sample_dt
    return -1.0


@njit(cache=True, _nrt=False)
def _detect(smp, k, ts, views, fcv, Pb, acc, revs, memory, sample_dt, n_samples, window_start,
            window_mid):  # fmt: skip
    """The steady-state detector's share of a sample: per-revolution statistics, and at each
    new revolution its decision (every bearing's, ``accumulate.steady_all``), which may end
    the run one final window from now."""
    P0 = row(Pb, 0)
    omega = P0[L.P_OMEGA]
    rev = int(ts / (2.0 * math.pi / omega))
    nb = bearing_count(acc)
    if rev > smp[S_REV]:
        smp[S_REV] = rev
        span = n_samples - round(window_start / sample_dt)
        if smp[S_STOP] == n_samples and ts >= P0[L.P_EARLY_AFTER]:
            code = steady_all(Pb, revs, memory)
            if code == L.EARLY_RUB and ts > P0[L.P_EARLY_RUB]:
                code = L.EARLY_NONE
            if code != L.EARLY_NONE and k + span < n_samples:
                smp[S_STOP] = k + span
                smp[S_T_END] = (k + span) * sample_dt
                for b in range(nb):
                    smp[S_WIN_START], smp[S_WIN_MID] = settle(
                        row(acc, b), ts, code, window_start, window_mid, smp[S_T_END]
                    )
        for b in range(nb):
            row(revs, b)[:] = 0.0
    for b in range(nb):
        Pj = row(Pb, b)
        xss = complex(Pj[L.P_XSS_RE], Pj[L.P_XSS_IM])
        rev_add(row(revs, b), ts, row(views, b), fcv[b], xss, omega, True)


@njit(cache=True, _nrt=False)
def take_sample(smp, ts, system, ys, room, fcv, Pb, acc, revs, memory, out_t, out_y, out_fc):
    """Add the grid sample ``(ts, ys)`` of ``system`` (``systems``) at index ``smp[S_NEXT]``
    to the window sums, the steady-state detector (early exit) and the history: each
    bearing's contact force into ``fcv`` and its view of ``ys`` into ``room``
    (``systems.bearing_views``). Per-bearing arrays as ``per_bearing`` has them (``Pb``: each
    bearing's point-layout parameters). Without reference counting (``_nrt=False``): it
    runs at every sample."""
    contact_forces(system, ys, fcv)
    views = bearing_views(system, ys, room)
    k = int(smp[S_NEXT])
    nb = bearing_count(acc)
    for b in range(nb):
        if fcv[b] < 0.0:  # the interpolant overshoots where the steps did not: no force
            fcv[b] = 0.0
    P0 = row(Pb, 0)
    if P0[L.P_EARLY_AFTER] < math.inf:
        n_samples = int(smp[S_N])
        _detect(smp, k, ts, views, fcv, Pb, acc, revs, memory, smp[S_DT], n_samples, smp[S_WIN0],
                smp[S_WIN_MID0])  # fmt: skip
    mask = contact_mask(fcv, nb)
    before = int(smp[S_CONTACT])
    for b in range(nb):
        starts = fcv[b] > 0.0 and before & (1 << b) == 0
        window(row(acc, b), ts, row(views, b), fcv[b], starts, smp[S_WIN_START], smp[S_WIN_MID],
               P0[L.P_OMEGA])  # fmt: skip
    smp[S_CONTACT] = mask
    smp[S_SAVE_IN] -= 1.0
    if smp[S_SAVE_IN] <= 0.0:
        n = int(smp[S_SAVED])
        if n == out_t.shape[0]:  # full: keep every other row, save half as often
            n = halve_history(out_t, out_y, out_fc, n)
            smp[S_SAVE_EVERY] *= 2.0
        smp[S_SAVE_IN] = smp[S_SAVE_EVERY]
        out_t[n] = ts
        for j in range(ys.shape[0]):
            out_y[n, j] = ys[j]
        save_forces(out_fc, n, fcv)
        smp[S_SAVED] = n + 1
    smp[S_NEXT] = k + 1
