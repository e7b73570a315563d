"""Right-hand side of the rotor / auxiliary bearing / magnetic bearing model (eqs. 1-7).

``rhs(t, y, P, mount, act, ctrl, dydt, diag)`` writes ``dy/dt`` into ``dydt`` and per-step
diagnostics into ``diag`` (``layout.D_*``), and returns the contact force [N] at ``(t, y)``,
or -1.0 when the penetration is beyond the contact law's limit (``dydt`` is then undefined).
It is integrator-agnostic. Layouts of ``y``, ``P``, ``mount``, ``act`` and ``ctrl`` are in
``layout``.

Every function here takes arrays and allocates none, so each is compiled with
``_nrt=False``: Numba otherwise increments and decrements the reference count of every array
argument on each call (seven for ``rhs``), with atomic instructions that stall the pipeline;
without them an RK4 step measured 30 % faster (``python -m benchmarks --what rhs``). A
function compiled so cannot allocate: an ``np.empty`` added here fails to compile, loudly.
"""

import math

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.forces import hertz_force, magnetic_force


@njit(cache=True, _nrt=False, inline="always")
def mount_at(t, mount):
    """Row index of the mount schedule in force at time ``t`` (rows sorted by t_from).
    Inlined: as a call, with the view a description passes, it cost 6 ns of a station
    right-hand side's 130."""
    row = 0
    for i in range(mount.shape[0]):
        if t >= mount[i, 0]:
            row = i
    return row


@njit(cache=True, _nrt=False)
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


@njit(cache=True, _nrt=False)
def _feedforward(t, omega, m_b, c_b, k_b, act, ctrl):
    """Actuator displacement and velocity that make the free bearing follow the prescribed
    orbit: each component A exp(i w t) times the mount's gain (k_b - m_b w^2 + i w c_b) /
    (k_b + i w c_b) (MODEL.md). The supervisor's orbit, while on, is one more component."""
    zp = 0j
    vp = 0j
    n = act.shape[0]
    for j in range(n + 1):
        if j < n:
            if not (act[j, 3] <= t < act[j, 4]):
                continue
            amp = complex(act[j, 0], act[j, 1])
            w = act[j, 2]
        else:
            if ctrl[L.C_SUP_ON] == 0.0:
                continue
            amp = ctrl[L.C_SUP_AMP] * complex(
                math.cos(ctrl[L.C_SUP_PHASE]), math.sin(ctrl[L.C_SUP_PHASE])
            )
            w = omega
        gain = complex(k_b - m_b * w * w, w * c_b) / complex(k_b, w * c_b)
        comp = gain * amp * complex(math.cos(w * t), math.sin(w * t))
        zp += comp
        vp += 1j * w * comp
    return zp, vp


@njit(cache=True, _nrt=False)
def _command(t, law, ctrl, zr, vr, zb, vb, zs, c_b, k_b):
    """Commanded actuator displacement of a closed-loop law (eq. 14), and its rate.

    ``zs`` is the actuator state; the actuator follows its command with time constant tau.
    Before the law's start time the command is zero.
    """
    tau = ctrl[L.C_TAU]
    if t < ctrl[L.C_LAW_START]:
        law = L.LAW_NONE
    g1, g2, g3 = ctrl[L.C_G1], ctrl[L.C_G2], ctrl[L.C_G3]
    cmd = 0j
    if law == L.LAW_BEARING:  # (i): the mount gains delta_stiffness and delta_damping
        cmd = -(g1 * zb + g2 * vb) / k_b
    elif law == L.LAW_RELATIVE:  # (ii): follow the rotor-bearing relative motion
        cmd = g1 * (zr - zb) + g2 * (vr - vb)
    elif law == L.LAW_ANTICIPATION:  # (iii): move towards where the rotor will be
        pred = zr + g2 * vr
        r = abs(pred)
        if r > g3:
            cmd = g1 * (r - g3) * pred / r
    elif law == L.LAW_FORCE:  # (iv): yield to the coupling force, cmd = -g1 F / k_b.
        # F = k_b (zs - zb) + c_b (zs' - zb') and zs' = (cmd - zs) / tau: solved exactly.
        rate = (-g1 * (zs - zb) + g1 * c_b * vb / k_b - zs) / (tau + g1 * c_b / k_b)
        cmd = zs + tau * rate
    stroke = ctrl[L.C_STROKE]
    saturated = abs(cmd) > stroke
    if saturated:
        cmd *= stroke / abs(cmd)
    return cmd, (cmd - zs) / tau, saturated


@njit(cache=True, _nrt=False)
def actuator(t, omega, m_b, c_b, k_b, act, ctrl, zr, vr, zb, vb, zs):
    """The actuator of one auxiliary bearing: fed-forward orbits (``act``, and the
    supervisor's) plus a closed-loop law (``ctrl``, its state ``zs``), within the stroke and
    force limits. Returns ``(coupling, z_p, z_p', zs', saturated)``: the coupling's force on
    the bearing, the actuator's displacement and rate, the law state's rate."""
    zp, vp = _feedforward(t, omega, m_b, c_b, k_b, act, ctrl)
    saturated = False
    stroke = ctrl[L.C_STROKE]
    if abs(zp) > stroke:
        scale = stroke / abs(zp)
        zp *= scale
        vp *= scale
        saturated = True
    law = int(ctrl[L.C_LAW])
    state_rate = 0j
    if law != L.LAW_NONE:
        _, state_rate, sat = _command(t, law, ctrl, zr, vr, zb, vb, zs, c_b, k_b)
        saturated = saturated or sat
        zp += zs
        vp += state_rate
    f_act = k_b * zp + c_b * vp
    f_limit = ctrl[L.C_FORCE_LIMIT]
    if abs(f_act) > f_limit:
        f_act *= f_limit / abs(f_act)
        saturated = True
    return f_act - k_b * zb - c_b * vb, zp, vp, state_rate, saturated


@njit(cache=True, _nrt=False)
def friction_coefficient(mu, slip, law, v_eps):
    """The friction coefficient acting at slip speed ``slip`` [m/s] (rotor surface over the
    bearing bore, along i n). The paper's law: mu, always in the direction of forward slip.
    The regularised law: mu tanh(slip / v_eps), odd, smooth, zero at zero slip, with slope
    mu / v_eps there and |mu_eff| < mu, tending to +-mu once |slip| >> v_eps."""
    if law == L.FRICTION_PAPER:
        return mu
    return mu * math.tanh(slip / v_eps)


@njit(cache=True, _nrt=False)
def rhs(t, y, P, mount, act, ctrl, dydt, diag):
    xr, yr, vxr, vyr = y[L.XR], y[L.YR], y[L.VXR], y[L.VYR]
    xb, yb, vxb, vyb = y[L.XB], y[L.YB], y[L.VXB], y[L.VYB]
    row = mount_at(t, mount)
    c_b = mount[row, L.M_C_B]
    k_b = mount[row, L.M_K_B]

    # Magnetic bearing, each axis independently (eq. 3); a failed bearing gives no force.
    fmx = 0.0
    fmy = 0.0
    if mount[row, L.M_MB_ON] != 0.0:
        c_m, f_max, k_f, v0 = P[L.P_C_M], mount[row, L.M_F_MAX], mount[row, L.M_K_F], P[L.P_V0]
        kp, kd, ki = P[L.P_KP], P[L.P_KD], P[L.P_KI]
        fmx = magnetic_force(xr, vxr, y[L.IX], c_m, f_max, k_f, v0, kp, kd, ki)
        fmy = magnetic_force(yr, vyr, y[L.IY], c_m, f_max, k_f, v0, kp, kd, ki)

    spin_mode = P[L.P_SPIN_MODE]
    omega = P[L.P_OMEGA] if spin_mode == L.SPIN_CONSTANT else y[L.SPIN]

    # Contact (eqs. 4-7): (1 + i mu) f_c n acts on the bearing, its opposite on the rotor.
    fcx = 0.0
    fcy = 0.0
    dx = xr - xb
    dy = yr - yb
    dr = math.sqrt(dx * dx + dy * dy)
    delta = dr - P[L.P_C_R]
    fc = 0.0
    mu = P[L.P_MU]
    friction_power = 0.0
    friction_work = 0.0  # rate of work against friction, all sliding included [W]
    torque_rotor = 0.0
    torque_race = 0.0
    if delta > 0.0:
        if delta >= P[L.P_DELTA_STAR]:
            return -1.0
        fc = hertz_force(delta, P[L.P_HZ_K], P[L.P_HZ_C])
        nx = dx / dr
        ny = dy / dr
        # slip of the rotor surface over the bearing bore, along i n: Omega R_r, less the
        # race's surface speed, plus the tangential relative velocity of the centres
        slip = (omega * P[L.P_R_R] - y[L.RACE] * P[L.P_R_B]
                + (-ny * (vxr - vxb) + nx * (vyr - vyb)))  # fmt: skip
        mu_eff = friction_coefficient(mu, slip, P[L.P_FRICTION_LAW], P[L.P_V_EPS])
        fcx = fc * (nx - mu_eff * ny)
        fcy = fc * (ny + mu_eff * nx)
        friction_work = mu_eff * fc * slip
        friction_power = (
            mu * fc * abs(slip) if P[L.P_FRICTION_LAW] == L.FRICTION_PAPER else friction_work
        )
        torque_rotor = -mu_eff * fc * P[L.P_R_R]
        torque_race = mu_eff * fc * P[L.P_R_B]

    if spin_mode == L.SPIN_CONSTANT:
        # Unbalance m_r e Omega^2 exp(i (Omega t + phi)) (eq. 2, erratum fixed).
        ph = P[L.P_OMEGA] * t + P[L.P_PHI]
        fux = P[L.P_UNB] * math.cos(ph)
        fuy = P[L.P_UNB] * math.sin(ph)
        spin_rate = 0.0
        angle_rate = 0.0
    else:
        # I_p Omega' = T_drive - mu f_c R_r; the unbalance follows the rotation angle th:
        # m_r e (th'^2 - i th'') exp(i (th + phi)) (MODEL.md, Spin)
        spin_rate = (P[L.P_DRIVE_TORQUE] + torque_rotor) / P[L.P_I_P]
        angle_rate = omega
        ph = y[L.TH] + P[L.P_PHI]
        f_u = P[L.P_ME] * complex(omega * omega, -spin_rate) * complex(math.cos(ph), math.sin(ph))
        fux = f_u.real
        fuy = f_u.imag
    race_rate = 0.0
    drag_power = 0.0
    if P[L.P_RACE_INERTIA] > 0.0:
        drag = P[L.P_RACE_DRAG] * y[L.RACE]
        race_rate = (torque_race - drag) / P[L.P_RACE_INERTIA]
        drag_power = drag * y[L.RACE]

    # Actuator: fed-forward orbits plus a closed-loop law, within stroke and force limits.
    m_b = P[L.P_M_B]
    zb = complex(xb, yb)
    vb = complex(vxb, vyb)
    coupling, zp, vp, state_rate, saturated = actuator(
        t, P[L.P_OMEGA], m_b, c_b, k_b, act, ctrl, complex(xr, yr), complex(vxr, vyr), zb, vb,
        complex(y[L.XP], y[L.YP]),
    )  # fmt: skip
    slide = vp - vb
    damper_power = c_b * (slide.real * slide.real + slide.imag * slide.imag)

    # Base shock: coordinates are relative to the housing, so its acceleration a_h is the
    # inertial force -m a_h on each mass (model.disturbance). Gravity acts on both masses.
    ahx = -P[L.P_GX]
    ahy = -P[L.P_GY]
    tau = P[L.P_SHOCK_DURATION]
    if tau > 0.0:
        s = t - P[L.P_SHOCK_START]
        if 0.0 <= s <= tau:
            pulse = math.sin(math.pi * s / tau)
            ahx += P[L.P_SHOCK_AX] * pulse
            ahy += P[L.P_SHOCK_AY] * pulse

    m_r = P[L.P_M_R]
    dydt[L.XR] = vxr
    dydt[L.YR] = vyr
    dydt[L.VXR] = (fmx - fcx + fux) / m_r - ahx
    dydt[L.VYR] = (fmy - fcy + fuy) / m_r - ahy
    dydt[L.XB] = vxb
    dydt[L.YB] = vyb
    dydt[L.VXB] = (coupling.real + fcx) / m_b - ahx
    dydt[L.VYB] = (coupling.imag + fcy) / m_b - ahy
    dydt[L.IX] = xr
    dydt[L.IY] = yr
    dydt[L.XP] = state_rate.real
    dydt[L.YP] = state_rate.imag
    dydt[L.TH] = angle_rate
    dydt[L.SPIN] = spin_rate
    dydt[L.RACE] = race_rate
    dydt[L.W_FRIC] = friction_work
    dydt[L.W_DAMP] = damper_power + drag_power
    diag[L.D_STROKE] = abs(zp)
    diag[L.D_ACT_POWER] = (coupling.conjugate() * vp).real
    diag[L.D_FRICTION_POWER] = friction_power
    diag[L.D_SATURATED] = 1.0 if saturated else 0.0
    diag[L.D_BALL_LOAD] = 0.0  # the paper's ring, without a thermal network
    diag[L.D_TEMP] = 0.0
    return fc
