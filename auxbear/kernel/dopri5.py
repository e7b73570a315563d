"""Dormand-Prince 5(4): a trial step (the generic stage loop ``runge_kutta.rk_stages`` over
the tableau in ``tableaux``, then the error estimate and the contact checks), with its dense
output; the step loop is ``adaptive.integrate_adaptive``.

- Error control per step: the RMS over the states of the embedded error estimate, in units
  of ``atol_k + rtol max(|y_k|, |y_new,k|)`` (``atol`` is a vector of per-state absolute
  tolerances), with the standard 0.9 err^(-1/5) step update, limited to [0.2, 5].
- Contact onset is never stepped over: a trial step whose start, end, stages or interpolated
  gap (cubic Hermite, at 1/4, 1/2, 3/4 of the step) disagree about any bearing's contact is
  rejected (``T_CROSSING``), down to ``EVENT_STEP``.
- Dense output: Shampine's 4th-order continuous extension (one more combination of the
  stages; f at both ends is free: FSAL).
"""

import math

import numpy as np
from numba import njit

from auxbear.kernel.per_bearing import bearing_count
from auxbear.kernel.runge_kutta import failed, rk_stages
from auxbear.kernel.systems import gap_mask
from auxbear.kernel.tableaux import (
    DOPRI5_C,
    DOPRI5_DENSE,
    DOPRI5_E,
    DOPRI5_ERROR_ORDER,
    DOPRI5_NODES,
    DOPRI5_ROWS,
)
from auxbear.kernel.vec import copy_into

EVENT_STEP = 1.0e-6  # [s] a step crossing a contact boundary is accepted at this size
MIN_STEP = 1.0e-10  # [s] below this a failing step ends the run
EXPONENT = -1.0 / (DOPRI5_ERROR_ORDER + 1)  # step update: h_new = h * 0.9 err^EXPONENT
S_ACCEPTED, S_REJECTED, S_CONTACT_REJECTED, S_RHS_CALLS = range(4)
N_STATS = 4
# Verdicts of a trial step (``trial``).
T_OK = 0  # accept
T_CROSSED = 1  # accept; a contact boundary lies inside this event-sized step
T_ERROR = 2  # reject: error estimate above tolerance
T_CROSSING = 3  # reject: a contact boundary lies inside; shrink toward EVENT_STEP
T_FAILED = 4  # reject: a stage past the contact law's limit, or non-finite


@njit(cache=True, _nrt=False)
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
    n = y.shape[0]
    stages = DOPRI5_C.shape[0]
    calls, fs, union, common = rk_stages(
        system, t, y, h, DOPRI5_ROWS, DOPRI5_NODES, t_eval, ctrl, K, tmp, fc_new, diag_new,
        fc_scratch, scratch,
    )  # fmt: skip
    stats[S_RHS_CALLS] += calls
    if failed(fs):
        return T_FAILED, math.inf, fs
    copy_into(ynew, tmp)  # the last stage is at the new point (FSAL)
    union |= mask
    common &= mask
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
    if common == (1 << bearing_count(diag_new)) - 1:  # every bearing in contact throughout
        return T_OK, err, fs
    crossing = union != common  # a bearing's contact changed at a stage
    if not crossing:  # or between them, at a bearing apart at every stage
        for q in range(1, 4):
            hermite(y, ynew, K[0], K[stages - 1], h, 0.25 * q, ys)
            if gap_mask(system, ys) & ~union != 0:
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
