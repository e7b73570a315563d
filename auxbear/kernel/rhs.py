"""Right-hand side of the rotor / auxiliary bearing / magnetic bearing model (eqs. 1-7).

``rhs(t, y, P, mount, act, dydt)`` writes ``dy/dt`` into ``dydt`` and returns the contact
force [N] at ``(t, y)``, or -1.0 when the penetration is beyond the contact law's limit
(``dydt`` is then undefined). It is integrator-agnostic: fixed-step and adaptive steppers
call it the same way. Layouts of ``y``, ``P``, ``mount`` and ``act`` are in ``layout``.
"""

import math

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.forces import hertz_force, magnetic_force


@njit(cache=True)
def mount_at(t, mount):
    """Row index of the mount schedule in force at time ``t`` (rows sorted by t_from)."""
    row = 0
    for i in range(mount.shape[0]):
        if t >= mount[i, 0]:
            row = i
    return row


@njit(cache=True)
def contact_force(y, P):
    """Contact force [N] of state ``y``: 0 without contact, -1.0 beyond the law's limit."""
    dx = y[L.XR] - y[L.XB]
    dy = y[L.YR] - y[L.YB]
    delta = math.sqrt(dx * dx + dy * dy) - P[L.P_C_R]
    if delta <= 0.0:
        return 0.0
    if delta >= P[L.P_DELTA_STAR]:
        return -1.0
    return hertz_force(delta, P[L.P_HZ_K], P[L.P_HZ_C])


@njit(cache=True)
def rhs(t, y, P, mount, act, dydt):
    xr, yr, vxr, vyr = y[L.XR], y[L.YR], y[L.VXR], y[L.VYR]
    xb, yb, vxb, vyb = y[L.XB], y[L.YB], y[L.VXB], y[L.VYB]

    # Magnetic bearing, each axis independently (eq. 3).
    c_m, f_max, k_f, v0 = P[L.P_C_M], P[L.P_F_MAX], P[L.P_K_F], P[L.P_V0]
    kp, kd, ki = P[L.P_KP], P[L.P_KD], P[L.P_KI]
    fmx = magnetic_force(xr, vxr, y[L.IX], c_m, f_max, k_f, v0, kp, kd, ki)
    fmy = magnetic_force(yr, vyr, y[L.IY], c_m, f_max, k_f, v0, kp, kd, ki)

    # Contact (eqs. 4-7): (1 + i mu) f_c n acts on the bearing, its opposite on the rotor.
    fcx = 0.0
    fcy = 0.0
    dx = xr - xb
    dy = yr - yb
    dr = math.sqrt(dx * dx + dy * dy)
    delta = dr - P[L.P_C_R]
    fc = 0.0
    if delta > 0.0:
        if delta >= P[L.P_DELTA_STAR]:
            return -1.0
        fc = hertz_force(delta, P[L.P_HZ_K], P[L.P_HZ_C])
        nx = dx / dr
        ny = dy / dr
        mu = P[L.P_MU]
        fcx = fc * (nx - mu * ny)
        fcy = fc * (ny + mu * nx)

    # Unbalance m_r e Omega^2 exp(i (Omega t + phi)) (eq. 2, erratum fixed).
    ph = P[L.P_OMEGA] * t + P[L.P_PHI]
    fux = P[L.P_UNB] * math.cos(ph)
    fuy = P[L.P_UNB] * math.sin(ph)

    # Mount in force now, and the actuator's force k_b z_p + c_b z_p'. For a target
    # component A exp(i w t) of the bearing orbit this is (k_b - m_b w^2 + i w c_b) A exp(i w t).
    row = mount_at(t, mount)
    c_b = mount[row, 1]
    k_b = mount[row, 2]
    m_b = P[L.P_M_B]
    fbx = 0.0
    fby = 0.0
    for j in range(act.shape[0]):
        if act[j, 3] <= t < act[j, 4]:
            w = act[j, 2]
            zr_ = k_b - m_b * w * w
            zi_ = w * c_b
            ar = zr_ * act[j, 0] - zi_ * act[j, 1]
            ai = zr_ * act[j, 1] + zi_ * act[j, 0]
            c = math.cos(w * t)
            s = math.sin(w * t)
            fbx += ar * c - ai * s
            fby += ar * s + ai * c

    m_r = P[L.P_M_R]
    dydt[L.XR] = vxr
    dydt[L.YR] = vyr
    dydt[L.VXR] = (fmx - fcx + fux) / m_r
    dydt[L.VYR] = (fmy - fcy + fuy) / m_r
    dydt[L.XB] = vxb
    dydt[L.YB] = vyb
    dydt[L.VXB] = (fbx - c_b * vxb - k_b * xb + fcx) / m_b
    dydt[L.VYB] = (fby - c_b * vyb - k_b * yb + fcy) / m_b
    dydt[L.IX] = xr
    dydt[L.IY] = yr
    return fc
