"""The model's right-hand side in plain Python (no Numba), for comparisons with other
integrators (``auxbear bench``: scipy ``solve_ivp``). Same equations as ``kernel.rhs`` for
open-loop actuation without actuator limits (no closed-loop law, no supervisor), the rotor
at constant speed on a fixed race, the paper's friction law; the contact law is inverted
with scipy's Lambert W."""

from __future__ import annotations

import math

import numpy as np
from scipy.special import lambertw

from auxbear.kernel import layout as L


def make_python_rhs(P: np.ndarray, mount: np.ndarray, act: np.ndarray):
    """``f(t, y) -> dy/dt`` for scipy.

    Past the contact law's limit delta* it returns NaNs: scipy's error norm then fails its
    acceptance test, so an adaptive trial step that overshoots into the forbidden region is
    rejected and shrunk (an accepted step never holds a NaN; a solution that truly goes past
    delta* ends with scipy's step-size failure).
    """
    m_r, unb, phi, omega = P[L.P_M_R], P[L.P_UNB], P[L.P_PHI], P[L.P_OMEGA]
    m_b, c_r, mu, r_r = P[L.P_M_B], P[L.P_C_R], P[L.P_MU], P[L.P_R_R]
    gx, gy = P[L.P_GX], P[L.P_GY]
    hz_k, hz_c, delta_star = P[L.P_HZ_K], P[L.P_HZ_C], P[L.P_DELTA_STAR]
    c_m, f_max, k_f, v0 = P[L.P_C_M], P[L.P_F_MAX], P[L.P_K_F], P[L.P_V0]
    kp, kd, ki = P[L.P_KP], P[L.P_KD], P[L.P_KI]
    mounts = [tuple(row) for row in mount]
    comps = [tuple(row) for row in act]
    e23 = math.exp(-2.0 / 3.0)

    def magnetic(z, v, i):
        vc = kp * z + kd * v + ki * i
        g = (v0 + vc) ** 2 / (c_m + z) ** 2 - (v0 - vc) ** 2 / (c_m - z) ** 2
        return -f_max * math.tanh(k_f * g)

    def f(t, y):
        xr, yr, vxr, vyr, xb, yb, vxb, vyb, ix, iy = y[: L.XP]
        friction_work = 0.0
        fmx, fmy = magnetic(xr, vxr, ix), magnetic(yr, vyr, iy)
        dx, dy = xr - xb, yr - yb
        dr = math.hypot(dx, dy)
        fcx = fcy = 0.0
        if dr > c_r:
            delta = dr - c_r
            if delta >= delta_star:
                return np.full(L.N_STATE, np.nan)
            fc = hz_c * math.exp(2.0 / 3.0 + lambertw(-hz_k * delta / hz_c * e23, -1).real)
            nx, ny = dx / dr, dy / dr
            fcx, fcy = fc * (nx - mu * ny), fc * (ny + mu * nx)
            slip = omega * r_r + (-ny * (vxr - vxb) + nx * (vyr - vyb))
            friction_work = mu * fc * slip
        ph = omega * t + phi
        c_b, k_b = next((c, k) for t0, c, k, *_ in reversed(mounts) if t >= t0)
        fbx = fby = 0.0
        vp = 0j  # the actuator's velocity, for the damper's power
        for are, aim, w, t_on, t_off in comps:
            if t_on <= t < t_off:
                zr_, zi_ = k_b - m_b * w * w, w * c_b
                ar, ai = zr_ * are - zi_ * aim, zr_ * aim + zi_ * are
                cs, sn = math.cos(w * t), math.sin(w * t)
                fbx += ar * cs - ai * sn
                fby += ar * sn + ai * cs
                gain = complex(zr_, zi_) / complex(k_b, w * c_b)
                vp += 1j * w * gain * complex(are, aim) * complex(cs, sn)
        return np.array(
            [
                vxr,
                vyr,
                (fmx - fcx + unb * math.cos(ph)) / m_r + gx,
                (fmy - fcy + unb * math.sin(ph)) / m_r + gy,
                vxb,
                vyb,
                (fbx - c_b * vxb - k_b * xb + fcx) / m_b + gx,
                (fby - c_b * vyb - k_b * yb + fcy) / m_b + gy,
                xr,
                yr,
                0.0,  # actuator state: no closed-loop law here
                0.0,
                0.0,  # rotation angle, spin and race speeds: constant here
                0.0,
                0.0,
                friction_work,
                c_b * abs(vp - complex(vxb, vyb)) ** 2,
            ]
        )

    return f
