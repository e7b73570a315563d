"""Dormand-Prince 5(4): a trial step (the generic stage loop ``runge_kutta.rk_stages`` over
the tableau in ``tableaux``, then its error estimate, ``step_control``, and its contact
checks, ``events``), the adaptive driver's step (``dopri_step``: accept, or shrink and
retry), and its dense output: Shampine's 4th-order continuous extension (one more
combination of the stages; f at both ends is free: FSAL). The step loop is
``adaptive.adaptive_run``.
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel.events import EVENT_STEP, rk_crossing
from auxbear.kernel.runge_kutta import failed, rk_stages
from auxbear.kernel.step_control import (
    EXPONENT,
    M_H,
    M_H_NEXT,
    MIN_STEP,
    STEP_ACCEPTED,
    STEP_LAW_LIMIT,
    STEP_RETRY,
    rk_error,
    step_factor,
)
from auxbear.kernel.tableaux import DOPRI5_DENSE, DOPRI5_NODES, DOPRI5_ROWS
from auxbear.kernel.vec import copy_into

S_ACCEPTED, S_REJECTED, S_CONTACT_REJECTED, S_RHS_CALLS = range(4)
N_STATS = 4
# Verdicts of a trial step (``trial``).
T_OK = 0  # accept
T_CROSSED = 1  # accept; a contact boundary lies inside this event-sized step
T_ERROR = 2  # reject: error estimate above tolerance
T_CROSSING = 3  # reject: a contact boundary lies inside; shrink toward EVENT_STEP
T_FAILED = 4  # reject: a stage past the contact law's limit, or non-finite


@njit(cache=True, _nrt=False)
def dense_term(K, h, r5):
    """The step's own term of the continuous extension: r5 = h sum_j d_j K_j."""
    for k in range(K.shape[1]):
        acc = 0.0
        for j in range(K.shape[0]):
            acc += DOPRI5_DENSE[j] * K[j, k]
        r5[k] = h * acc


@njit(cache=True, _nrt=False)
def dense(y0, y1, f0, f1, r5, h, theta, out):
    """The 4th-order continuous extension at fraction ``theta`` of an accepted step:
    y0 + th (r2 + (1-th) (r3 + th (r4 + (1-th) r5))) with r2 = y1 - y0, r3 = h f0 - r2,
    r4 = r2 - h f1 - r3."""
    for k in range(y0.shape[0]):
        r2 = y1[k] - y0[k]
        r3 = h * f0[k] - r2
        r4 = r2 - h * f1[k] - r3
        out[k] = y0[k] + theta * (r2 + (1 - theta) * (r3 + theta * (r4 + (1 - theta) * r5[k])))


@njit(cache=True, inline="always")
def step_end(t, h, t_break):
    """``(t_new, t_eval)`` of a step of size ``h`` from ``t``: a step that reaches the next
    breakpoint ``t_break`` (inf: none) ends exactly there, and the right-hand side at its end
    is evaluated just before it (the left limit: the step must not see the jump it ends at)."""
    if t + h >= t_break * (1 - 1e-15):
        return t_break, np.nextafter(t_break, -np.inf)
    return t + h, t + h


@njit(cache=True, inline="always")
def trial(
    system, t, y, mask, h, t_eval, ctrl, K, ynew, tmp, ys, fc_new, diag_new, fc_scratch, scratch,
    rtol, atol, stats,
):  # fmt: skip
    """One trial step of size ``h`` from ``(t, y)`` of ``system`` (``systems``), whose
    bearings in contact there are the bits of ``mask``, with ``K[0] = f(t, y)`` and the last
    stage at ``t_eval`` (``step_end``). Fills the stages ``K`` (the last is f at ``ynew``),
    and ``fc_new`` and ``diag_new`` at ``ynew``.
    Returns ``(verdict, err, fc)``: a ``T_*`` code, the scaled error estimate and the total
    contact force at ``ynew``."""
    calls, fs, union, common = rk_stages(
        system, t, y, h, DOPRI5_ROWS, DOPRI5_NODES, t_eval, ctrl, K, tmp, fc_new, diag_new,
        fc_scratch, scratch,
    )  # fmt: skip
    stats[S_RHS_CALLS] += calls
    if failed(fs):
        return T_FAILED, math.inf, fs
    copy_into(ynew, tmp)  # the last stage is at the new point (FSAL)
    err = rk_error(K, y, ynew, h, rtol, atol)
    if not math.isfinite(err):
        return T_FAILED, err, fs
    if err > 1.0:
        return T_ERROR, err, fs
    if not rk_crossing(system, y, ynew, K[0], K[K.shape[0] - 1], h, union | mask,
                       common & mask, diag_new, ys):  # fmt: skip
        return T_OK, err, fs
    return (T_CROSSING if h > EVENT_STEP else T_CROSSED), err, fs


@njit(cache=True, inline="always")  # a call would pass its arrays by value, every step
def dopri_step(
    system, t, y, mask, ms, limit, t_break, ctrl, K, ynew, tmp, ys, fc_new, diag_new,
    fc_scratch, scratch, rtol, atol, stats,
):  # fmt: skip
    """One Dormand-Prince step of the adaptive driver, at most ``limit`` long and ending at
    ``t_break`` if it reaches it: tried at ``ms[M_H]``, then accepted (``ms[M_H_NEXT]`` the
    step to try next) or rejected with ``ms[M_H]`` shrunk. Returns ``(outcome, t_new,
    fc_new, crossed)``: a ``STEP_*`` code, the new time, the total contact force there, and
    whether this event-sized step crossed a contact boundary."""
    h = min(ms[M_H], limit)
    ms[M_H] = h
    t_new, t_eval = step_end(t, h, t_break)
    verdict, err, fc = trial(system, t, y, mask, h, t_eval, ctrl, K, ynew, tmp, ys, fc_new,
                             diag_new, fc_scratch, scratch, rtol, atol, stats)  # fmt: skip
    if verdict == T_FAILED:
        stats[S_REJECTED] += 1
        if h <= MIN_STEP:
            return STEP_LAW_LIMIT, t_new, fc, False
        ms[M_H] = h * 0.25
        return STEP_RETRY, t_new, fc, False
    if verdict == T_ERROR:
        stats[S_REJECTED] += 1
        ms[M_H] = h * max(0.2, 0.9 * err**EXPONENT)
        return STEP_RETRY, t_new, fc, False
    if verdict == T_CROSSING:
        stats[S_CONTACT_REJECTED] += 1
        ms[M_H] = max(0.25 * h, EVENT_STEP)
        return STEP_RETRY, t_new, fc, False
    ms[M_H_NEXT] = h * step_factor(err)
    return STEP_ACCEPTED, t_new, fc, verdict == T_CROSSED
