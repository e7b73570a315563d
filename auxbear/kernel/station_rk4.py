"""Fixed-step RK4 of the multi-station model (``station_rhs``), with the point-rotor kernel's
accumulators kept per auxiliary bearing.

At every step each auxiliary bearing gets a *station view*: a state in the point rotor's
layout (``layout.STATE``) holding the rotor's displacement and velocity at that station, the
bearing's own state, the constant speed and the work sums. The accumulators of
``accumulate`` (final-window sums, contact events, peaks, whirl) then run on each view
unchanged, so every bearing's metrics and class come from the same code as the paper's.
"""

import math

import numpy as np
from numba import literal_unroll, njit

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as S
from auxbear.kernel.accumulate import (
    N_REV,
    init_accumulators,
    keep_final,
    rev_add,
    rev_fraction,
    supervise,
    track,
    window,
)
from auxbear.kernel.runge_kutta import failed, rk_update
from auxbear.kernel.station_rhs import station_motion, station_rhs
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS


@njit(cache=True)
def station_views(y, off, SA, omega, view):
    """Fill ``view`` (na, N_STATE) from the multi-station state ``y``."""
    n, oq, ov, ob = off[S.O_N], off[S.O_Q], off[S.O_V], off[S.O_B]
    for b in range(off[S.O_NA]):
        xr, yr, vxr, vyr = station_motion(SA, b, y, oq, ov, n)
        o = ob + S.BEARING_STATE * b
        view[b, :] = 0.0
        view[b, L.XR], view[b, L.YR], view[b, L.VXR], view[b, L.VYR] = xr, yr, vxr, vyr
        view[b, L.XB], view[b, L.YB] = y[o], y[o + 1]
        view[b, L.VXB], view[b, L.VYB] = y[o + 2], y[o + 3]
        view[b, L.SPIN] = omega
        view[b, L.W_FRIC] = y[off[S.O_WF]]
        view[b, L.W_DAMP] = y[off[S.O_WD]]


@njit(cache=True)
def station_status(y, off, SM, MAG):
    """Non-finite state, or the rotor at a magnetic bearing's clearance (stator contact)."""
    for k in range(y.shape[0]):
        if not math.isfinite(y[k]):
            return L.STATUS_NONFINITE
    n, oq, ov = off[S.O_N], off[S.O_Q], off[S.O_V]
    for m in range(off[S.O_NM]):
        x, z, _, _ = station_motion(SM, m, y, oq, ov, n)
        if abs(x) >= MAG[m, S.MG_C_M] or abs(z) >= MAG[m, S.MG_C_M]:
            return L.STATUS_STATOR_CONTACT
    return L.STATUS_OK


@njit(cache=True, _nrt=False)
def station_stages(t, y, h, off, AK, AC, SA, BA, SS, SM, BM, UNB, GQ, GXY, AUX, MAG, MNT, MBS, act,
                   ctrl, omega, K, tmp, fc, diag):  # fmt: skip
    """RK4's stages 1 to 3 given ``K[0]`` (``runge_kutta.rk_stages`` over ``station_rhs``);
    returns the last stage's total contact force (negative or not finite: failed).

    A loop of its own, not ``rk_stages`` with the right-hand side passed in: Numba keys a
    function taking another jitted function by that function's identity, so it would
    recompile in every process instead of loading its cache (measured: a cache miss on
    every run)."""
    n = y.shape[0]
    f = 0.0
    for row in literal_unroll(RK4_ROWS):
        st = len(row)
        for k in range(n):
            a = 0.0
            for j in range(st):
                if row[j] != 0.0:
                    a += row[j] * K[j, k]
            tmp[k] = y[k] + h * a
        f = station_rhs(t + RK4_NODES[st] * h, tmp, off, AK, AC, SA, BA, SS, SM, BM, UNB, GQ,
                        GXY, AUX, MAG, MNT, MBS, act, ctrl, omega, K[st], fc, diag)  # fmt: skip
        if failed(f):
            return f
    return f


@njit(cache=True)
def integrate_stations_rk4(
    y0, off, AK, AC, SA, BA, SS, SM, BM, UNB, GQ, GXY, AUX, MAG, MNT, MBS, act, ctrl_in, omega, Pst,
    dt, n_steps, save_every, window_start, window_mid, out_t, out_y, out_fc, acc, final,
):  # fmt: skip
    """``n_steps`` RK4 steps of ``dt`` [s] from ``y0`` at t = 0. History every
    ``save_every`` steps into ``out_t``, ``out_y`` (n_save, N) and ``out_fc`` (n_save, na);
    accumulators per bearing into ``acc`` (na, N_ACCUM), with ``Pst`` (na, N_PARAMS) the
    point-layout parameters they read (the speed). ``final`` (N,) receives the last state.
    ``act`` (na, rows, 5) and ``ctrl_in`` (na, N_CTRL) are each bearing's orbits and control
    (``station_layout``); a supervisor decides per bearing at each revolution boundary, on
    that bearing's own contact, as in ``rk4``.
    Returns ``(status, n_saved)``."""
    n = y0.shape[0]
    na = off[S.O_NA]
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
    K = np.empty((len(RK4_WEIGHTS), n))
    tmp = np.empty(n)
    fc = np.empty(na)
    fc_tmp = np.empty(na)
    diag = np.zeros((na, L.N_DIAG))
    diag_tmp = np.zeros((na, L.N_DIAG))
    view = np.zeros((na, L.N_STATE))
    in_contact = np.zeros(na, dtype=np.bool_)
    for b in range(na):
        init_accumulators(acc[b])
        acc[b, L.A_WIN_START] = window_start
        acc[b, L.A_WIN_END] = n_steps * dt
    n_saved = 0
    status = station_status(y, off, SM, MAG)
    if status != L.STATUS_OK:
        for b in range(na):
            acc[b, L.A_STATUS_TIME] = 0.0
        return status, n_saved
    for i in range(n_steps + 1):
        t = i * dt
        if supervised and int(t / rev_period) > rev:
            rev = int(t / rev_period)
            for b in range(na):
                if ctrl[b, L.C_SUP] != 0.0:
                    persist[b], free[b] = supervise(ctrl[b], acc[b], t, rev_fraction(revs[b]),
                                                    persist[b], free[b])  # fmt: skip
                revs[b, :] = 0.0
        total = station_rhs(t, y, off, AK, AC, SA, BA, SS, SM, BM, UNB, GQ, GXY, AUX, MAG, MNT, MBS,
                            act, ctrl, omega, K[0], fc, diag)  # fmt: skip
        if total < 0.0:
            for b in range(na):
                acc[b, L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        station_views(y, off, SA, omega, view)
        for b in range(na):
            rev_add(revs[b], t, view[b], fc[b], 0j, omega, False)
            window(acc[b], t, view[b], fc[b], fc[b] > 0.0 and not in_contact[b],
                   window_start, window_mid, omega)  # fmt: skip
            in_contact[b] = track(acc[b], t, view[b], fc[b], in_contact[b], diag[b], dt, Pst[b])
        if i % save_every == 0:
            out_t[n_saved] = t
            out_y[n_saved, :] = y
            out_fc[n_saved, :] = fc
            n_saved += 1
        if i == n_steps:
            break
        f = station_stages(t, y, dt, off, AK, AC, SA, BA, SS, SM, BM, UNB, GQ, GXY, AUX, MAG, MNT,
                           MBS, act, ctrl, omega, K, tmp, fc_tmp, diag_tmp)  # fmt: skip
        if f < 0.0:
            for b in range(na):
                acc[b, L.A_STATUS_TIME] = t
            return L.STATUS_CONTACT_LAW_LIMIT, n_saved
        if failed(f):  # a non-finite stage: the step's end is not finite either (as rk4)
            for b in range(na):
                acc[b, L.A_STEPS] = i + 1
                acc[b, L.A_STATUS_TIME] = t + dt
            return L.STATUS_NONFINITE, n_saved
        rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        status = station_status(y, off, SM, MAG)
        for b in range(na):
            acc[b, L.A_STEPS] = i + 1
        if status != L.STATUS_OK:
            station_views(y, off, SA, omega, view)
            for b in range(na):
                acc[b, L.A_STATUS_TIME] = t + dt
                keep_final(acc[b], t + dt, view[b])
            final[:] = y
            return status, n_saved
    station_views(y, off, SA, omega, view)
    for b in range(na):
        keep_final(acc[b], n_steps * dt, view[b])
    final[:] = y
    return L.STATUS_OK, n_saved
