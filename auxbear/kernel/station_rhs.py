"""Right-hand side of a rotor on several magnetic and auxiliary bearings (``auxbear.rotors``).

The rotor is linear in its (reduced) coordinates q, ``M q'' + (C + Omega G) q' + K q = f``,
passed premultiplied by ``M^-1`` (``AK = M^-1 K``, ``AC = M^-1 (C + Omega G)`` at the
constant speed). Each station j sees the displacement ``S_j q`` (S: (2, n)), and its force f
(x, y) enters q'' as ``B_j f`` with ``B_j = M^-1 S_j^T``. At each station the paper's laws act
unchanged: eq. 3 per magnetic bearing (its sensor's displacement sets the voltage, its
actuator's sets the gap), eqs. 4-7 per auxiliary bearing with its own ring, mount and
actuator (``rhs.actuator``: orbits, closed-loop law, limits, supervisor). Events are
schedules in the point kernel's ``layout.MOUNT`` rows: ``MNT[b]`` each auxiliary bearing's
mount (``M_C_B``, ``M_K_B``), ``MBS[k]`` each magnetic bearing's state (``M_MB_ON``,
``M_F_MAX``, ``M_K_F``). Gravity is ``GQ`` in q'' and ``GXY`` on every ring. The
unbalance is ``UNB[0] cos(Omega t) + UNB[1] sin(Omega t)`` in q''. A base shock, the
housing's half-sine acceleration ``a_h(t)`` (``SHK``: ``station_layout.SHOCK``; as the
point kernel's, ``model.disturbance``), is the inertial force ``-m a_h`` on every mass:
``-(a_hx TQ[0] + a_hy TQ[1])`` in q'' (``TQ``: q'' of a unit housing acceleration in x and
in y, the whole rotor's mass translated) and ``-a_h`` on every ring.

A spin state (``SPN``, where the layout has one) is the point kernel's, for the whole rotor:
``I_p Omega' = T_drive + sum_b T_b``, each bearing's friction torque ``-mu_eff f_c R_r``;
the gyroscopic term is ``AC0 + Omega AG`` at the spin of the moment, and the unbalance
``UNB1 Re/Im((th'^2 - i th'') exp(i th))``. A race with inertia at a bearing turns under its
friction torque ``mu_eff f_c R_b`` and drag, and the slip is the journal's surface speed
less the race's, as in ``rhs`` (friction law ``rhs.friction_coefficient`` per bearing).

An amplifier (``MG_AMP_RATE`` > 0, states at ``O_AMP``) stands between the clipped command
and eq. 3: its output follows the command as a first-order lag of that bandwidth, its rate
at most ``MG_SLEW``.

A ball bearing at an auxiliary bearing (``AX_BALLS`` > 0) carries its ring, the inner race,
on its balls (``ball_set``) in place of the mount's spring; the mount's damping stays.

Tones injected at a magnetic bearing's controller output (``INJ``: ``station_layout.INJECTION``
rows, none in a study's run) add to its control voltage: what ``rotors.sensitivity_measure``
injects to measure the loop's sensitivity in the time domain, as at commissioning.

Layouts: ``station_layout``. ``system`` is the ``systems.StationSystem``, its arrays
``s = packed.unpack(system)``. Like ``rhs.rhs``, it
allocates nothing (``_nrt=False``), writes ``dy/dt`` into ``dydt``, each bearing's contact
force into ``fc`` (na,) and its diagnostics into ``diag`` (na, N_DIAG), and returns the
total contact force, or -1.0 past a contact law's limit.
"""

import math

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as S
from auxbear.kernel.forces import hertz_force, magnetic_force_gap
from auxbear.kernel.packed import unpack
from auxbear.kernel.rhs import actuator, friction_coefficient, mount_at
from auxbear.kernel.thermal import N_NODES as NODES
from auxbear.kernel.thermal import clearance, heat_rates


@njit(cache=True, _nrt=False, inline="always")
def station_motion(out, k, y, oq, ov, n):
    """``(x, y, x', y')`` at station ``k`` of the output matrices ``out`` (stations, 2, n)."""
    x = z = vx = vz = 0.0
    for j in range(n):
        qj, vj = y[oq + j], y[ov + j]
        x += out[k, 0, j] * qj
        z += out[k, 1, j] * qj
        vx += out[k, 0, j] * vj
        vz += out[k, 1, j] * vj
    return x, z, vx, vz


@njit(cache=True, _nrt=False, inline="always")
def housing_acceleration(t, SHK):
    """The base shock's housing acceleration ``(a_hx, a_hy)`` [m/s^2] at ``t``: a half-sine
    pulse (``model.disturbance.BaseShock.acceleration``); zero outside it or without one."""
    tau = SHK[S.SH_DURATION]
    if tau > 0.0:
        u = t - SHK[S.SH_START]
        if 0.0 <= u <= tau:
            pulse = math.sin(math.pi * u / tau)
            return SHK[S.SH_AX] * pulse, SHK[S.SH_AY] * pulse
    return 0.0, 0.0


# Its three parts are inlined into it: called as functions, each took the whole system
# tuple as arguments, and the one-station rotor's right-hand side measured 1.7 times its
# inlined time (free flight; 1.4 times in contact).
@njit(cache=True, _nrt=False)
def station_rhs(system, t, y, ctrl, dydt, fc, diag):
    s = unpack(system)  # the arrays, as views: the system passes as three values
    off = s.off
    n, ov, ot = off[S.O_N], off[S.O_V], off[S.O_TH]
    spin_state = ot >= 0
    omega = y[ot + 1] if spin_state else s.omega
    ahx, ahy = housing_acceleration(t, s.SHK)
    _rotor(s, t, y, omega, spin_state, ahx, ahy, dydt)
    _magnetic(s, t, y, dydt)
    total, torque = _contacts(s, t, y, omega, ahx, ahy, ctrl, dydt, fc, diag)
    if total < 0.0:
        return -1.0
    if spin_state:  # the spin's rate, then the unbalance it drives (rhs: Spin)
        spin_rate = (s.SPN[S.SP_DRIVE] + torque) / s.SPN[S.SP_I_P]
        dydt[ot] = omega
        dydt[ot + 1] = spin_rate
        th = y[ot]
        re = omega * omega * math.cos(th) + spin_rate * math.sin(th)
        im = omega * omega * math.sin(th) - spin_rate * math.cos(th)
        for i in range(n):
            dydt[ov + i] += s.UNB1[0, i] * re + s.UNB1[1, i] * im
    return total


@njit(cache=True, _nrt=False, inline="always")
def _rotor(s, t, y, omega, spin_state, ahx, ahy, dydt):
    """q' and the rotor's own q'': stiffness, damping and gyroscopics, gravity, the housing's
    acceleration ``(ahx, ahy)``, and the unbalance at constant speed."""
    n, oq, ov = s.off[S.O_N], s.off[S.O_Q], s.off[S.O_V]
    c = math.cos(omega * t)
    sn = math.sin(omega * t)
    for i in range(n):
        a = s.GQ[i] - ahx * s.TQ[0, i] - ahy * s.TQ[1, i]
        if spin_state:
            for j in range(n):
                a -= (s.AK[i, j] * y[oq + j]
                      + (s.AC0[i, j] + omega * s.AG[i, j]) * y[ov + j])  # fmt: skip
        else:
            a += s.UNB[0, i] * c + s.UNB[1, i] * sn
            for j in range(n):
                a -= s.AK[i, j] * y[oq + j] + s.AC[i, j] * y[ov + j]
        dydt[oq + i] = y[ov + i]
        dydt[ov + i] = a


@njit(cache=True, _nrt=False, inline="always")
def _magnetic(s, t, y, dydt):
    """Eq. 3 per magnetic bearing (its sensor's displacement sets the voltage, its
    actuator's the gap) and the rates of its controller's states."""
    n, nm, nc = s.off[S.O_N], s.off[S.O_NM], s.off[S.O_NC]
    oq, ov, oi, oa = s.off[S.O_Q], s.off[S.O_V], s.off[S.O_I], s.off[S.O_AMP]
    MAG, MBS = s.MAG, s.MBS
    for k in range(nm):
        mb = mount_at(t, MBS[k])
        if MBS[k, mb, L.M_MB_ON] == 0.0:  # failed: no force, and nothing to integrate
            for i in range(2 * nc):
                dydt[oi + 2 * nc * k + i] = 0.0
            if oa >= 0:
                dydt[oa + 2 * k] = dydt[oa + 2 * k + 1] = 0.0
            continue
        zsx, zsy, vsx, vsy = station_motion(s.SS, k, y, oq, ov, n)
        zax, zay, _, _ = station_motion(s.SM, k, y, oq, ov, n)
        d0, d1 = MAG[k, S.MG_KP], MAG[k, S.MG_KD]
        vx = _controller(s.CTL, k, d0, d1, zsx, vsx, y, dydt, oi + 2 * nc * k, nc)
        vy = _controller(s.CTL, k, d0, d1, zsy, vsy, y, dydt, oi + (2 * k + 1) * nc, nc)
        xkp, xkd = MAG[k, S.MG_XKP], MAG[k, S.MG_XKD]
        if xkp != 0.0 or xkd != 0.0:  # cross-axis feedback
            vx += xkp * zsy + xkd * vsy
            vy += MAG[k, S.MG_XSIGN] * (xkp * zsx + xkd * vsx)
        for r in range(s.INJ.shape[0]):  # tones injected at the controller's output
            if s.INJ[r, S.IN_BEARING] == k:
                tone = s.INJ[r, S.IN_AMPLITUDE] * math.sin(
                    s.INJ[r, S.IN_FREQUENCY] * t + s.INJ[r, S.IN_PHASE]
                )
                if s.INJ[r, S.IN_AXIS] == 0.0:
                    vx += tone
                else:
                    vy += tone
        limit = MAG[k, S.MG_V_LIMIT]  # the amplifier's current limit
        vx = min(max(vx, -limit), limit)
        vy = min(max(vy, -limit), limit)
        if oa >= 0:  # the amplifier's output follows the command at its bandwidth and slew
            vx = _amplifier(MAG, k, vx, y, dydt, oa + 2 * k)
            vy = _amplifier(MAG, k, vy, y, dydt, oa + 2 * k + 1)
        c_m, v0 = MAG[k, S.MG_C_M], MAG[k, S.MG_V0]
        f_max, k_f = MBS[k, mb, L.M_F_MAX], MBS[k, mb, L.M_K_F]
        fx = magnetic_force_gap(zax, vx, c_m, f_max, k_f, v0)
        fy = magnetic_force_gap(zay, vy, c_m, f_max, k_f, v0)
        for i in range(n):
            dydt[ov + i] += s.BM[k, i, 0] * fx + s.BM[k, i, 1] * fy


@njit(cache=True, _nrt=False, inline="always")
def _amplifier(MAG, k, command, y, dydt, o):
    """One axis's amplifier: its output ``a = y[o]`` [V] follows the ``command`` as a first
    order lag, ``a' = w_a (command - a)``, at most the slew rate in size; returns ``a``, the
    voltage eq. 3 sees. Without a bandwidth (another bearing has one) the command itself."""
    rate = MAG[k, S.MG_AMP_RATE]
    if rate <= 0.0:
        dydt[o] = 0.0
        return command
    slew = MAG[k, S.MG_SLEW]
    dydt[o] = min(max(rate * (command - y[o]), -slew), slew)
    return y[o]


@njit(cache=True, _nrt=False, inline="always")
def _controller(CTL, k, d0, d1, z, v, y, dydt, o, nc):
    """One axis's control voltage ``d0 z + d1 z' + C x`` and its states' rates ``x' = A x +
    B z`` (``rotors.controller``; ``CTL[k]`` bearing k's ``[A | B | C]``, its states at
    ``y[o:o + nc]``). For the PID, ``K_p z + K_d z' + K_i I`` and ``I' = z``, in that
    order: the paper's arithmetic."""
    volt = d0 * z + d1 * v
    if nc == 1:  # the PID's integral, unrolled (the loops' cost: 8 ns a call), same arithmetic
        x = y[o]
        volt += CTL[k, 0, 2] * x
        rate = CTL[k, 0, 1] * z
        rate += CTL[k, 0, 0] * x
        dydt[o] = rate
        return volt
    for i in range(nc):
        x = y[o + i]
        volt += CTL[k, i, nc + 1] * x
        rate = CTL[k, i, nc] * z
        for j in range(nc):
            rate += CTL[k, i, j] * y[o + j]
        dydt[o + i] = rate
    return volt


@njit(cache=True, _nrt=False, inline="always")
def ball_set(AUX, b, xb, yb):
    """A ball bearing's force on its inner race at ``(xb, yb)`` in the outer race (complex
    x + i y): ``sum_j K_n (d_j)^1.5 (cos psi_j, sin psi_j)``, ``d_j = xb cos psi_j + yb sin
    psi_j - P_d / 2`` where positive, the balls fixed at ``psi_j = 2 pi j / Z``
    (``model.ball_bearing``); and the largest ball load [N]."""
    z = int(AUX[b, S.AX_BALLS])
    k, gap = AUX[b, S.AX_BALL_K], AUX[b, S.AX_BALL_GAP]
    fx = fy = most = 0.0
    for j in range(z):
        psi = 2.0 * math.pi * j / z
        c, s = math.cos(psi), math.sin(psi)
        d = xb * c + yb * s - gap
        if d > 0.0:
            q = k * d * math.sqrt(d)
            fx += q * c
            fy += q * s
            most = max(most, q)
    return complex(fx, fy), most


@njit(cache=True, _nrt=False, inline="always")
def _contacts(s, t, y, omega, ahx, ahy, ctrl, dydt, fc, diag):
    """Eqs. 4-7 at every auxiliary bearing, with its ring, mount, actuator and race, and
    the work sums. Returns ``(total contact force, friction torque on the rotor [N m])``,
    the force -1.0 past a contact law's limit."""
    off, AUX = s.off, s.AUX
    n, na = off[S.O_N], off[S.O_NA]
    oq, ov, ob, orace, ot = off[S.O_Q], off[S.O_V], off[S.O_B], off[S.O_RACE], off[S.O_TEMP]
    total = 0.0
    torque = 0.0
    friction_work = 0.0
    damper_work = 0.0
    for b in range(na):
        xr, yr, vxr, vyr = station_motion(s.SA, b, y, oq, ov, n)
        o = ob + S.BEARING_STATE * b
        xb, yb, vxb, vyb = y[o], y[o + 1], y[o + 2], y[o + 3]
        race = y[orace + b] if orace >= 0 else 0.0
        dx = xr - xb
        dy = yr - yb
        dr = math.sqrt(dx * dx + dy * dy)
        c_r = clearance(s.THM, AUX[b, S.AX_C_R], b, y, ot)
        delta = dr - c_r
        f = 0.0
        fcx = fcy = 0.0
        power = 0.0
        work = 0.0
        race_torque = 0.0
        if delta > 0.0:
            if delta >= AUX[b, S.AX_DELTA_STAR]:
                return -1.0, 0.0
            f = hertz_force(delta, AUX[b, S.AX_HZ_K], AUX[b, S.AX_HZ_C])
            nx = dx / dr
            ny = dy / dr
            mu = AUX[b, S.AX_MU]
            slip = (omega * AUX[b, S.AX_R_R] - race * AUX[b, S.AX_R_B]
                    + (-ny * (vxr - vxb) + nx * (vyr - vyb)))  # fmt: skip
            law = AUX[b, S.AX_FRICTION_LAW]
            mu_eff = friction_coefficient(mu, slip, law, AUX[b, S.AX_V_EPS])
            fcx = f * (nx - mu_eff * ny)
            fcy = f * (ny + mu_eff * nx)
            work = mu_eff * f * slip  # rhs.py: the work state integrates the signed rate
            power = mu * f * abs(slip) if law == L.FRICTION_PAPER else work
            torque -= mu_eff * f * AUX[b, S.AX_R_R]
            race_torque = mu_eff * f * AUX[b, S.AX_R_B]
        fc[b] = f
        total += f
        drag_power = 0.0
        if orace >= 0:
            inertia = AUX[b, S.AX_RACE_INERTIA]
            drag = AUX[b, S.AX_RACE_DRAG] * race
            dydt[orace + b] = (race_torque - drag) / inertia if inertia > 0.0 else 0.0
            drag_power = drag * race
            damper_work += drag_power
        if ot >= 0:  # the bearing's thermal network: friction and drag heat it
            heat_rates(s.THM, b, y, ot + NODES * b, power, drag_power, f > 0.0, dydt)
        row = mount_at(t, s.MNT[b])
        k_b, c_b, m_b = s.MNT[b, row, L.M_K_B], s.MNT[b, row, L.M_C_B], AUX[b, S.AX_M_B]
        op = off[S.O_P] + S.ACTUATOR_STATE * b
        zb = complex(xb, yb)
        vb = complex(vxb, vyb)
        act = s.act
        if (ctrl[b, L.C_LAW] == 0.0 and ctrl[b, L.C_SUP] == 0.0 and ctrl[b, L.C_SUP_ON] == 0.0
                and act[b, 0, L.ACT_ON] == math.inf):  # fmt: skip
            # a passive mount (no orbit, law or supervisor's orbit): the actuator's arithmetic,
            # without its loops, cost 15 % of a step of the flexible rotor
            spring, ball = -k_b * zb, 0.0
            if AUX[b, S.AX_BALLS] != 0.0:  # its balls carry the ring
                force, ball = ball_set(AUX, b, xb, yb)
                spring = -force
            coupling, zp, vp, law_rate, saturated = spring - c_b * vb, 0j, 0j, 0j, False
        else:
            ball = 0.0
            coupling, zp, vp, law_rate, saturated = actuator(
                t, omega, m_b, c_b, k_b, act[b], ctrl[b], complex(xr, yr), complex(vxr, vyr),
                zb, vb, complex(y[op], y[op + 1]),
            )  # fmt: skip
        cx, cy = coupling.real, coupling.imag
        dydt[op] = law_rate.real
        dydt[op + 1] = law_rate.imag
        dydt[o] = vxb
        dydt[o + 1] = vyb
        dydt[o + 2] = (cx + fcx) / m_b + s.GXY[0] - ahx
        dydt[o + 3] = (cy + fcy) / m_b + s.GXY[1] - ahy
        for i in range(n):
            dydt[ov + i] -= s.BA[b, i, 0] * fcx + s.BA[b, i, 1] * fcy
        sx, sy = vp.real - vxb, vp.imag - vyb
        damper_work += c_b * (sx * sx + sy * sy)
        friction_work += work
        diag[b, L.D_STROKE] = abs(zp)
        diag[b, L.D_ACT_POWER] = cx * vp.real + cy * vp.imag
        diag[b, L.D_FRICTION_POWER] = power
        diag[b, L.D_SATURATED] = 1.0 if saturated else 0.0
        diag[b, L.D_BALL_LOAD] = ball
        diag[b, L.D_CLEARANCE] = c_r
        diag[b, L.D_TEMP] = 0.0  # a thermal network's temperatures (0: none)
        if ot >= 0:
            for i in range(NODES):
                diag[b, L.D_TEMP + i] = y[ot + NODES * b + i]
    dydt[off[S.O_WF]] = friction_work
    dydt[off[S.O_WD]] = damper_work
    return total, torque
