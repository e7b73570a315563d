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
from auxbear.kernel.systems import next_sample, system_rhs, take_controller_samples
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS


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


@njit(cache=True, _nrt=False)
def rk4_sampled_step(system, t, y, dt, t_sample, ctrl, K, tmp, fcv, diag):
    """One classical RK4 step of ``dt`` from ``(t, y)`` in place, given ``K[0] = f(t, y)``
    (``fcv`` and ``diag``: the stages' contact forces and diagnostics), that reaches a
    digital controller's sample instant ``t_sample`` (``systems.next_sample``): an instant
    inside the step splits it there (``kernel.digital``: the held voltage jumps), and its
    sample map is applied there and at an instant the step ends on. The drivers call it only
    for such a step, and the stage loop directly otherwise (a call per step measured 5 % of
    the paper rotor's RK4 run). Returns ``(fc, t_sample)``: the last stage's total contact
    force (``failed``: the step failed, ``y`` not advanced past the failing part) and the
    next instant after the step."""
    t_end = t + dt
    while t_sample < t_end - 1e-9 * dt:  # an instant inside the step: end a part there
        h = t_sample - t
        _, fs, _, _ = rk_stages(system, t, y, h, RK4_ROWS, RK4_NODES, t_sample, ctrl, K, tmp,
                                fcv, diag, fcv, diag)  # fmt: skip
        if failed(fs):
            return fs, t_sample
        rk_update(y, h, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
        take_controller_samples(system, t_sample, y, tmp)
        t = t_sample
        fs = system_rhs(system, t, y, ctrl, K[0], fcv, diag)
        if failed(fs):
            return fs, t_sample
        t_sample = next_sample(system, t)
    _, fs, _, _ = rk_stages(system, t, y, t_end - t, RK4_ROWS, RK4_NODES, t_end, ctrl, K, tmp,
                            fcv, diag, fcv, diag)  # fmt: skip
    if failed(fs):
        return fs, t_sample
    rk_update(y, t_end - t, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
    if t_sample <= t_end + 1e-9 * dt:  # the step ends on an instant
        take_controller_samples(system, t_sample, y, tmp)
        t_sample = next_sample(system, t_sample)
    return fs, t_sample


@njit(cache=True, inline="always")
def reaches(t_sample, t, dt):
    """Whether a step of ``dt`` from ``t`` reaches the sample instant ``t_sample``."""
    return t_sample <= t + dt * (1.0 + 1e-9)
