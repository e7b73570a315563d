"""Error control of the adaptive methods (``adaptive``): each step's error estimate, and
the size (and, for Adams, the order) of the next step or of a retry.

- Dormand-Prince: the RMS over the states of the embedded error estimate, in units of
  ``atol_k + rtol max(|y_k|, |y_new,k|)`` (``atol`` is a vector of per-state absolute
  tolerances), with the standard 0.9 err^(-1/5) step update, limited to [0.2, 5].
- Adams: LSODE's rules (STODE): the corrector's accumulated correction against the order's
  test constant; after a failed test a smaller step and perhaps a lower order; after
  accepted steps, every q + 1 of them, the order among q - 1, q, q + 1 allowing the longest
  step.

It also names what both methods' steps share with the loop: the outcome of a step and the
slots of the method's state between steps (``ms``).
"""

import math

from numba import njit

from auxbear.kernel.adams import GROWTH, _norm, _rescale
from auxbear.kernel.tableaux import ADAMS_L, ADAMS_TEST, DOPRI5_E, DOPRI5_ERROR_ORDER
from auxbear.kernel.vec import copy_into

MIN_STEP = 1.0e-10  # [s] below this a failing step ends the run
EXPONENT = -1.0 / (DOPRI5_ERROR_ORDER + 1)  # step update: h_new = h * 0.9 err^EXPONENT
# Outcomes of a step of either adaptive method (``dopri5.dopri_step``, ``adams_step.adams_step``).
STEP_ACCEPTED = 0
STEP_RETRY = 1  # rejected: try again from the same point, smaller (or at a lower order)
STEP_LAW_LIMIT = 2  # failed below MIN_STEP: past the contact law's limit
STEP_NONFINITE = 3  # ... or without a finite result
# The method's state between steps (``ms``): the step to try, the step after an accepted
# Dormand-Prince one, and Adams's order, steps to its next decision, largest growth,
# corrector convergence rate, consecutive error-test failures and last error test value.
M_H, M_H_NEXT, M_Q, M_WAIT, M_GROWTH, M_CRATE, M_FAILURES, M_DSM = range(8)
N_METHOD = 8


@njit(cache=True, inline="always")
def rk_error(K, y, ynew, h, rtol, atol):
    """The scaled error estimate of a Dormand-Prince step from ``y`` to ``ynew`` (stages
    ``K``): accept at most 1."""
    n = y.shape[0]
    err = 0.0
    for k in range(n):
        e = 0.0
        for j in range(K.shape[0]):
            e += DOPRI5_E[j] * K[j, k]
        sc = atol[k] + rtol * max(abs(y[k]), abs(ynew[k]))
        err += (h * e / sc) ** 2
    return math.sqrt(err / n)


@njit(cache=True)
def step_factor(err):
    """The next step over this one after an accepted or error-rejected step."""
    if err == 0.0:
        return 5.0
    return min(5.0, max(0.2, 0.9 * err**EXPONENT))


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def adams_error(dcor, iterations, acor, ewt, q):
    """An Adams step's error test value: its last correction's norm (its accumulated
    correction's, after more than one corrector iteration) over the order's test constant;
    the step passes at most 1."""
    return (dcor if iterations == 0 else _norm(acor, ewt)) / ADAMS_TEST[q - 1, 1]


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def retry_after_error(z, q, h, dsm, ewt, failures):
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
def adams_next(z, q, maxq, acor, ewt, tmp, dsm, wait, growth, h):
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
