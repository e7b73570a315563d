"""Force laws of the model (MODEL.md), compiled with Numba.

All functions take SI scalars and return SI scalars; the right-hand side composes them.
"""

import math

from numba import njit

_EXP_M23 = math.exp(-2.0 / 3.0)
_INV_E = math.exp(-1.0)


@njit(cache=True)
def lambertw_m1(x):
    """Lower branch ``W_{-1}(x)`` of the Lambert W function for ``-1/e <= x < 0``.

    Halley iteration from the branch-point series (near ``-1/e``) or the asymptotic
    series (near 0); converges to machine precision in a few iterations. Returns -1 at
    (and, defensively, below) the branch point.
    """
    q = 1.0 + math.e * x
    if q <= 0.0:
        return -1.0
    if x < -0.25:
        p = -math.sqrt(2.0 * q)
        w = -1.0 + p - p * p / 3.0 + 11.0 / 72.0 * p * p * p
    else:
        l1 = math.log(-x)
        l2 = math.log(-l1)
        w = l1 - l2 + l2 / l1
    for _ in range(50):
        ew = math.exp(w)
        f = w * ew - x
        wp1 = w + 1.0
        if wp1 == 0.0:
            break
        dw = f / (ew * wp1 - 0.5 * (w + 2.0) * f / wp1)
        w -= dw
        if abs(dw) <= 4e-16 * abs(w):
            break
    return w


@njit(cache=True)
def hertz_force(delta, hz_k, hz_c):
    """Normal contact force [N] for a penetration ``delta`` [m] (eqs. 5-7, inverted exactly).

    Eq. 7 reads ``delta = (f/K) (2/3 + ln(C/f))`` with ``K = pi E* l_b`` and
    ``C = R_r R_b K / R*``. With ``s = K delta / C`` its inverse on the monotonic branch is
    ``f = C exp(2/3 + W_{-1}(-s e^{-2/3}))``. The caller must keep ``0 < delta < delta*``
    (``s < e^{-1/3}``); beyond ``delta*`` the law has no solution.
    """
    s = hz_k * delta / hz_c
    return hz_c * math.exp(2.0 / 3.0 + lambertw_m1(-s * _EXP_M23))


@njit(cache=True)
def magnetic_force(z, v, integral, c_m, f_max, k_f, v0, kp, kd, ki):
    """Force [N] of one axis of the differential magnetic bearing (eq. 3) under PID control.

    ``z`` [m], ``v`` [m/s] and ``integral`` [m s] are the rotor's displacement, velocity and
    displacement integral along the axis; ``Vc = kp z + kd v + ki integral``.
    """
    return magnetic_force_gap(z, kp * z + kd * v + ki * integral, c_m, f_max, k_f, v0)


@njit(cache=True)
def magnetic_force_gap(z, vc, c_m, f_max, k_f, v0):
    """Eq. 3's force [N] at rotor displacement ``z`` [m] in the gap under control voltage
    ``vc`` [V] (a sensor elsewhere than the actuator measures the displacement that sets
    ``vc``)."""
    g = (v0 + vc) ** 2 / (c_m + z) ** 2 - (v0 - vc) ** 2 / (c_m - z) ** 2
    return -f_max * math.tanh(k_f * g)
