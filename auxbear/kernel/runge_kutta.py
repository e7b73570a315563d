"""The explicit Runge-Kutta step as data plus one loop: ``rk_stages`` runs the stages of any
explicit tableau (``tableaux``) on either model's right-hand side (``systems``), ``rk_update`` takes the weighted sum of them.
Fixed-step RK4 (``rk4``, ``flow``) and the Dormand-Prince trial step (``dopri5``) are both
this loop over their own tableau; neither has its stages written out by hand.

How it is compiled matters as much as what it computes (``python -m benchmarks --what
rhs``, row "RK4 step", measures it against a hand-written step):

- The tableau comes as tuples (``tableaux.RK4_ROWS``: row s is the tuple ``A[s, :s]``), and
  the loop over the rows is ``literal_unroll``: each stage is compiled with its own constant
  length, so the sum over j is unrolled and the k loop around it is straight-line code. A
  plain loop over the rows of an array, where that length is a run-time value, measured
  1.5 to 2.2 times the time of the hand-written RK4 step.
- ``_nrt=False`` (as in ``rhs``): the function never allocates, and without it Numba would
  increment and decrement the reference count of each array argument on every call, with
  atomic instructions that stall the pipeline (measured: 5 % of a step here).
"""

import math

from numba import literal_unroll, njit

from auxbear.kernel.per_bearing import bearing_count, contact_mask
from auxbear.kernel.systems import system_rhs


@njit(cache=True, _nrt=False)
def rk_stages(system, t, y, h, rows, nodes, t_last, ctrl, K, tmp, fc_last, diag_last, fc_scratch,
              scratch):  # fmt: skip
    """Stages 1 to s-1 of an explicit Runge-Kutta step of size ``h`` [s] from ``(t, y)`` of
    ``system`` (``systems``), given ``K[0] = f(t, y)``: ``K[i] = f(t + c_i h, y + h sum_{j<i}
    A[i, j] K[j])``, with ``rows[i-1] = A[i, :i]`` and ``nodes = c`` as tuples
    (``tableaux.stage_rows``), except that the last stage is taken at ``t_last`` (a step that
    ends at a breakpoint takes it at the left limit: ``dopri5.step_end``).

    ``K`` (s, n) receives the stages; ``tmp`` (n,) is left holding the last stage's state,
    ``fc_last`` and ``diag_last`` its contact forces and diagnostics per bearing,
    ``fc_scratch`` and ``scratch`` the others'. Zero entries of A are skipped (RK4 has six
    of its ten): ``0 * K`` would add nothing for finite ``K``.

    Returns ``(calls, fc, union, common)``: the right-hand-side calls made, the total contact
    force at the last stage called (negative past a contact law's limit, or not finite;
    either ends the loop: ``failed(fc)``), and the contact masks (``per_bearing.contact_mask``)
    of the bearings in contact at any / at every stage called.
    """
    n = y.shape[0]
    nb = bearing_count(diag_last)
    last = len(rows)
    calls = 0
    fc = 0.0
    union = 0
    common = -1  # every bit: no stage called yet
    for row in literal_unroll(rows):
        s = len(row)  # this stage's index, a compile-time constant
        calls += 1
        for k in range(n):
            acc = 0.0
            for j in range(s):
                if row[j] != 0.0:
                    acc += row[j] * K[j, k]
            tmp[k] = y[k] + h * acc
        if s == last:
            fc = system_rhs(system, t_last, tmp, ctrl, K[s], fc_last, diag_last)
            mask = contact_mask(fc_last, nb)
        else:
            fc = system_rhs(system, t + nodes[s] * h, tmp, ctrl, K[s], fc_scratch, scratch)
            mask = contact_mask(fc_scratch, nb)
        if failed(fc):
            return calls, fc, union, common
        union |= mask
        common &= mask
    return calls, fc, union, common


@njit(cache=True, inline="always")
def failed(fc):
    """Whether a stage's contact force says the step failed: negative (past the contact
    law's limit) or not finite."""
    return fc < 0.0 or not math.isfinite(fc)


@njit(cache=True, inline="always")
def rk_update(y, h, weights, denominator, K):
    """``y += h / denominator * sum_j weights[j] K[j]`` in place: the step's solution, its
    weights given as a tuple of whole numbers over one denominator (``tableaux.RK4_WEIGHTS``)."""
    for k in range(y.shape[0]):
        acc = 0.0
        for j in range(len(weights)):
            acc += weights[j] * K[j, k]
        y[k] += h / denominator * acc
