"""One variable-order Adams-Moulton step of the adaptive driver (``adaptive``), on its
Nordsieck array ``z`` (``adams``): predict, correct by functional iteration, test the error
(``step_control``), locate contact changes (``events``), and apply the correction.

Its state between steps is in ``ms`` (``step_control.M_*``): the step, the order q, the steps to
its next decision, the largest growth, the corrector's convergence rate and the consecutive
error-test failures.
"""

import math

from numba import njit

from auxbear.kernel.adams import (
    MAX_CORRECTOR,
    TOLERANCE_SCALE,
    _predict,
    _rescale,
    _restart,
)
from auxbear.kernel.dopri5 import S_CONTACT_REJECTED, S_REJECTED, S_RHS_CALLS, step_end
from auxbear.kernel.events import EVENT_STEP, adams_crossing
from auxbear.kernel.per_bearing import contact_mask
from auxbear.kernel.step_control import (
    M_CRATE,
    M_DSM,
    M_FAILURES,
    M_GROWTH,
    M_H,
    M_Q,
    M_WAIT,
    MIN_STEP,
    STEP_ACCEPTED,
    STEP_LAW_LIMIT,
    STEP_NONFINITE,
    STEP_RETRY,
    adams_error,
    retry_after_error,
)
from auxbear.kernel.systems import contact_forces, system_rhs
from auxbear.kernel.tableaux import ADAMS_L, ADAMS_TEST
from auxbear.kernel.vec import copy_into, copy_rows


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def adams_correct(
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


@njit(cache=True, inline="always")  # a call would pass its arrays by value, every step
def adams_step(
    system, t, y, f0, mask, full, ms, limit, t_break, ctrl, z, z_start, yi, acor, ewt, tmp, ys,
    ynew, fcv_new, diag_new, fcv_scratch, scratch, rtol, atol, stats,
):  # fmt: skip
    """One Adams step from ``(t, y)`` (``f0`` the slope there, for a restart), at most
    ``limit`` long and ending at ``t_break`` if it reaches it. Accepted, ``z`` is corrected,
    ``ynew``, ``fcv_new`` and ``diag_new`` are at its end; rejected, ``z`` is as before the
    step and ``ms`` holds the step (and order) to retry at. Returns ``(outcome, t_new,
    fc_new, crossed)`` as ``dopri5.dopri_step``; crossed: a contact boundary lies inside."""
    n, nb = y.shape[0], fcv_new.shape[0]
    h, q = ms[M_H], int(ms[M_Q])
    if h > limit:
        _rescale(z, q, limit / h)
        h = limit
        ms[M_WAIT] = q + 1
    ms[M_H] = h
    el = ADAMS_L[q - 1]
    for k in range(n):
        ewt[k] = 1.0 / (TOLERANCE_SCALE * (atol[k] + rtol * abs(z[0, k])))
    copy_rows(z_start, z, q + 1)
    _predict(z, q)
    t_new, t_eval = step_end(t, h, t_break)
    converged, law_failed, dcor, m, union, common, crate, fs = adams_correct(
        system, t_eval, ctrl, z, el, h, q, ewt, mask, nb, ms[M_CRATE], yi, acor, tmp, fcv_new,
        diag_new, stats,
    )  # fmt: skip
    ms[M_CRATE] = crate
    if not converged:  # past the contact law's limit, or no convergence: shrink
        copy_rows(z, z_start, q + 1)
        stats[S_REJECTED] += 1
        if h <= MIN_STEP:
            return (STEP_LAW_LIMIT if law_failed else STEP_NONFINITE), t_new, fs, False
        _rescale(z, q, 0.25)
        ms[M_H], ms[M_GROWTH], ms[M_WAIT] = h * 0.25, 2.0, q + 1
        return STEP_RETRY, t_new, fs, False
    dsm = adams_error(dcor, m, acor, ewt, q)
    ms[M_DSM] = dsm
    if dsm > 1.0:  # error test failed: retry smaller, and perhaps at a lower order
        _after_error(system, t, y, f0, ctrl, z, z_start, q, h, dsm, ewt, ms, fcv_scratch,
                     scratch, stats)  # fmt: skip
        return (STEP_NONFINITE if h <= MIN_STEP else STEP_RETRY), t_new, fs, False
    crossing, union, common, end_mask = adams_crossing(system, z, el, acor, q, ys, union,
                                                       common, full, h)  # fmt: skip
    if crossing:  # contact onset or separation inside the step: shrink towards it
        copy_rows(z, z_start, q + 1)
        stats[S_CONTACT_REJECTED] += 1
        rh = max(0.25, EVENT_STEP / h)
        _rescale(z, q, rh)
        ms[M_H], ms[M_WAIT] = h * rh, q + 1
        return STEP_RETRY, t_new, fs, False
    for j in range(q + 1):
        for k in range(n):
            z[j, k] += el[j] * acor[k]
    ms[M_FAILURES] = 0
    # the forces at the new point: the corrector's last call, within the tolerance
    fc_new = fs
    if contact_mask(fcv_new, nb) != end_mask:
        contact_forces(system, z[0], fcv_new)
        fc_new = 0.0
        for b in range(nb):
            fc_new += fcv_new[b]
    copy_into(ynew, z[0])
    return STEP_ACCEPTED, t_new, fc_new, union != common


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def _after_error(system, t, y, f0, ctrl, z, z_start, q, h, dsm, ewt, ms, fcv_scratch, scratch,
                 stats):  # fmt: skip
    """A failed error test: ``z`` back as it was, and ``ms`` the step and order to retry
    at. After three failures in a row the history is of no use: order 1, a tenth of the
    step, from the slope at ``y`` evaluated anew."""
    copy_rows(z, z_start, q + 1)
    stats[S_REJECTED] += 1
    failures = int(ms[M_FAILURES]) + 1
    ms[M_FAILURES], ms[M_GROWTH] = failures, 2.0
    if h <= MIN_STEP:
        return
    if failures >= 3:
        h *= 0.1
        system_rhs(system, t, y, ctrl, f0, fcv_scratch, scratch)
        stats[S_RHS_CALLS] += 1
        _restart(z, y, f0, h)
        ms[M_H], ms[M_Q], ms[M_WAIT] = h, 1, 5
        return
    q, h = retry_after_error(z, q, h, dsm, ewt, failures)
    ms[M_H], ms[M_Q], ms[M_WAIT] = h, q, q + 1
