"""Event location at contact changes, for the adaptive methods (``adaptive``): contact onset
and separation are never stepped over.

A step is a crossing when its points (start, stages or corrector iterates, end) disagree
about any bearing's contact, or when a bearing apart at every point touches between them
(its gap at a few interpolated states). A crossing step is rejected and shrunk, down to
``EVENT_STEP``, at which size it is accepted: onsets and separations are located to within
1 us. A step in contact at every bearing throughout has nothing to locate.
"""

from numba import njit

from auxbear.kernel.adams import GAP_CHECKS
from auxbear.kernel.per_bearing import bearing_count
from auxbear.kernel.systems import corrected_gap_mask, gap_mask

EVENT_STEP = 1.0e-6  # [s] a step crossing a contact boundary is accepted at this size
HERMITE_CHECKS = 3  # a Runge-Kutta step's gaps checked at 1/4, 1/2 and 3/4 of it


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


@njit(cache=True, inline="always")
def rk_crossing(system, y, ynew, f0, f1, h, union, common, diag, ys):
    """Whether a Runge-Kutta step from ``y`` to ``ynew`` (``f0``, ``f1`` the slopes at its
    ends) crosses a contact boundary: ``union`` and ``common`` are the bearings in contact at
    any and at every point (stages included), and the gaps between them are checked on the
    cubic Hermite interpolant, in ``ys``."""
    if common == (1 << bearing_count(diag)) - 1:  # every bearing in contact throughout
        return False
    if union != common:  # a bearing's contact changed at a stage
        return True
    for i in range(1, HERMITE_CHECKS + 1):  # or between them, at a bearing apart at every stage
        hermite(y, ynew, f0, f1, h, 0.25 * i, ys)
        if gap_mask(system, ys) & ~union != 0:
            return True
    return False


@njit(cache=True, _nrt=False)  # per step: no reference counting of its arrays
def adams_crossing(system, z, el, acor, q, ys, union, common, full, h):
    """Whether a contact onset or separation lies inside the corrected Adams step: a bearing's
    contact differs between its points, or a bearing apart at every point touches between
    them (GAP_CHECKS interpolated gaps). Steps at EVENT_STEP, or in contact at every bearing,
    are accepted. Returns ``(crossing, union, common, end_mask)`` with the step's end."""
    end_mask = corrected_gap_mask(system, z, el, acor, q, 0.0, ys)
    union |= end_mask
    common &= end_mask
    if common == full or h <= EVENT_STEP:
        return False, union, common, end_mask
    if union != common:  # a bearing's contact changed at a point
        return True, union, common, end_mask
    for i in range(1, GAP_CHECKS + 1):  # or between them, at a bearing apart at every point
        s = -i / (GAP_CHECKS + 1)
        if corrected_gap_mask(system, z, el, acor, q, s, ys) & ~union != 0:
            return True, union, common, end_mask
    return False, union, common, end_mask
