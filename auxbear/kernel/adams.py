"""Variable-step, variable-order Adams-Moulton (orders 1 to 12) in Nordsieck form with
functional iteration, the non-stiff method of LSODE/LSODA: its constants and array
operations. The step itself runs in ``adaptive.integrate_adaptive``.

- Each step predicts the Nordsieck array z_j = h^j y^(j) / j! (Pascal-triangle shift),
  iterates the corrector to convergence (at most ``MAX_CORRECTOR`` calls) and accepts the
  step when the RMS local error estimate, in units of ``TOLERANCE_SCALE (atol_k + rtol
  |y_k|)``, is at most one. Step size and order follow Hindmarsh's rules (subroutine STODE):
  after q+1 steps at one order, the step is rescaled by the largest of the factors the error
  estimates at orders q-1, q and q+1 allow, and only when that gains at least 10 %.
- The force law is not smooth at contact onset or separation, so the method restarts at
  order 1 after a crossing, and after every breakpoint (where the right-hand side jumps).
- Dense output is the Nordsieck polynomial itself, y(t_n + s h) = sum_j z_j s^j, of the
  method's own order; the contact gaps are checked on it at ``GAP_CHECKS`` interior points
  (``systems.corrected_gap_mask``).
- The whole-run quantities use the diagnostics and the force of the corrector's last call,
  at a state within the tolerance of the accepted one.
"""

import math

from numba import njit

from auxbear.kernel.vec import copy_into

FIRST_STEP = 1.0e-6  # [s] the first step, and the step after a restart at most
MAX_CORRECTOR = 3  # corrector iterations (right-hand-side calls) per step attempt
FIRST_GROWTH = 1.0e4  # largest step growth after a (re)start, as in LSODE ...
GROWTH = 10.0  # ... and later; 2 after a failure
# Adams steps run at this fraction of the tolerances. Dormand-Prince controls the error of a
# lower-order companion and keeps the 5th-order solution (local extrapolation); Adams
# controls the error of the solution it keeps. At one rtol, Adams' global error is therefore
# about ten times Dormand-Prince's (measured on Figures 3 and 4 and the smooth case), and
# with this factor one rtol means about one accuracy for every method.
TOLERANCE_SCALE = 0.1
# Interior points of an Adams step at which the gap is checked for a contact between the
# evaluations: more than Dormand-Prince's three, which has six stages inside the step too.
GAP_CHECKS = 7


@njit(cache=True, _nrt=False)
def _predict(z, q):
    """z <- z times the Pascal triangle: the Taylor shift of the Nordsieck array by one step."""
    for jb in range(q):
        for j in range(q - 1 - jb, q):
            for k in range(z.shape[1]):
                z[j, k] += z[j + 1, k]


@njit(cache=True, _nrt=False)
def _rescale(z, q, rh):
    """The Nordsieck array for the step h * rh."""
    r = 1.0
    for j in range(1, q + 1):
        r *= rh
        for k in range(z.shape[1]):
            z[j, k] *= r


@njit(cache=True, _nrt=False)
def _norm(v, ewt):
    s = 0.0
    for k in range(v.shape[0]):
        s += (v[k] * ewt[k]) ** 2
    return math.sqrt(s / v.shape[0])


@njit(cache=True, _nrt=False)
def _interpolate(z, q, s, out):
    """y(t_n + s h) from the Nordsieck array at t_n, by Horner's rule."""
    copy_into(out, z[q])
    for j in range(q - 1, -1, -1):
        for k in range(out.shape[0]):
            out[k] = out[k] * s + z[j, k]


@njit(cache=True, _nrt=False)
def _restart(z, y, f, h):
    """Order 1 from the state y with derivative f: the Nordsieck array [y, h f]."""
    for k in range(y.shape[0]):
        z[0, k] = y[k]
        z[1, k] = h * f[k]
