"""What the orbit solver needs of a case's model, for either kind of rotor: the kernel's
system (``kernel.systems``) and control rows, which states feed back, their scales, the
states fed back nowhere, the bearings' names, and what makes a case not periodic.

This is the one place where the paper's rotor (``layout.STATE``) and a rotor description
(``station_layout``) differ for the attractors: the shooting map, Floquet analysis, the
orbit cache, the manifold and continuation above it see only a ``KernelModel``.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from auxbear.execution.trajectory import breakpoints, state_scales
from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.kernel.pack import pack_parameters


@dataclass(frozen=True)
class KernelModel:
    kernel: tuple  # kernel.systems.PointSystem or StationSystem
    ctrl: np.ndarray  # the control row (N_CTRL,), or one per auxiliary bearing (na, N_CTRL)
    active: np.ndarray  # indices of the states that feed back (the rest are trivial)
    scales: np.ndarray  # a typical size of each state (one clearance's worth of effect)
    unfed: np.ndarray  # states that only accumulate (angle, work sums): zero at a canonical start
    bearings: tuple[str, ...]  # the auxiliary bearings' names
    phases_deg: tuple[float, ...]  # each bearing's unbalance phase (its sync lag's reference)
    changes: np.ndarray  # times [s] where the right-hand side still jumps
    supervised: bool  # a supervisor switches an orbit on and off
    frequencies: np.ndarray  # [rad/s] of the actuation components that ever act
    step_limit: float  # [s] RK4's stability limit with contact, stiffest mounts

    @property
    def size(self) -> int:
        return len(self.scales)


def kernel_model(case) -> KernelModel:
    """``case``'s model for the orbit solver (module docstring)."""
    return _point(case) if case.stations is None else _stations(case)


def _point(case) -> KernelModel:
    from auxbear.kernel.systems import PointSystem
    from auxbear.study import cached_step_limit

    system = case.system
    P = pack_parameters(system)
    active = [L.XR, L.YR, L.VXR, L.VYR, L.XB, L.YB, L.VXB, L.VYB]
    bearing_on = case.mount[-1, L.M_MB_ON] != 0.0  # a failed bearing reads no integral
    if system.gains().K_i != 0.0 and bearing_on:  # with w_I = 0 the PID integral
        active += [L.IX, L.IY]  # feeds nothing back
    if case.ctrl[L.C_LAW] != L.LAW_NONE:  # the actuator lag is a state only under a law
        active += [L.XP, L.YP]
    scales = state_scales(system)
    w_i = system.magnetic_bearing.w_I
    if w_i > 0.0:  # the control sees the integral as K_i I = K_p (w_I I): c_r / w_I
        scales[[L.IX, L.IY]] = system.bearing.clearance / w_i
    mounts = tuple((row[1], row[2]) for row in case.mount)
    return KernelModel(
        kernel=PointSystem(P, case.mount, case.actuation),
        ctrl=case.ctrl,
        active=np.array(sorted(active)),
        scales=scales,
        unfed=np.array([L.TH, L.W_FRIC, L.W_DAMP]),
        bearings=("",),
        phases_deg=(system.rotor.unbalance_phase_deg,),
        changes=breakpoints(case),
        supervised=bool(case.ctrl[L.C_SUP]),
        frequencies=np.asarray(case.actuation[:, L.ACT_W], dtype=float),
        step_limit=cached_step_limit(system, mounts).dt_max,
    )


def _stations(case) -> KernelModel:
    from auxbear.rotors import integration as I
    from auxbear.rotors.model import kernel_arrays

    st = case.stations
    model = st.model
    arrays = model.once("kernel_arrays", kernel_arrays)
    off = arrays["off"]
    n, na, nm = (int(off[k]) for k in (SL.O_N, SL.O_NA, SL.O_NM))
    active = [*range(off[SL.O_Q], off[SL.O_Q] + n), *range(off[SL.O_V], off[SL.O_V] + n)]
    active += range(off[SL.O_B], off[SL.O_B] + SL.BEARING_STATE * na)
    scales = model.once("state_scales", I.state_scales).copy()
    c = min(a.bearing.clearance for a in model.system.auxiliary_bearings)
    for k, (mb, r, d) in enumerate(zip(model.system.magnetic_bearings, model.controllers,
                                       model.digital_controllers, strict=True)):  # fmt: skip
        held = st.magnetic[k, :, L.M_T_FROM] < math.inf  # the schedule's rows, unpadded
        on = st.magnetic[k, held][-1, L.M_MB_ON] != 0.0
        fed = r.fed_states() if d is None else d.fed_states()  # the others feed nothing
        for axis in range(2):
            o = SL.controller_offset(off, k, axis)
            if on:  # the states that feed the voltage (a PID's: its integral, if K_i > 0)
                active += [o + i for i in fed]
            if d is not None:
                corner = mb.w_I if mb.w_I > 0.0 else model.speed
                scales[o : o + d.order] = d.scales(c, corner)
            elif r.pid and mb.w_I > 0.0:  # as the point rotor's: c / w_I
                scales[o] = c / mb.w_I
            elif not r.pid and r.order:  # its states' sizes at the same corner
                corner = mb.w_I if mb.w_I > 0.0 else model.speed
                scales[o : o + r.order] = r.scales(c, corner)
        if on and mb.amplifier is not None:  # its outputs lag the command: states of the loop
            active += [int(off[SL.O_AMP]) + 2 * k, int(off[SL.O_AMP]) + 2 * k + 1]
    for b in range(na):
        if st.ctrl[b, L.C_LAW] != L.LAW_NONE:
            o = int(off[SL.O_P]) + SL.ACTUATOR_STATE * b
            active += [o, o + 1]
    acts = st.actuation.reshape(-1, st.actuation.shape[-1])
    return KernelModel(
        kernel=I.station_system(arrays, st, case.shock),
        ctrl=st.ctrl,
        active=np.array(sorted(active)),
        scales=scales,
        unfed=np.array(
            [off[SL.O_WF], off[SL.O_WD]] + ([off[SL.O_TH]] if off[SL.O_TH] >= 0 else [])
        ),
        bearings=tuple(a.name for a in model.system.auxiliary_bearings),
        phases_deg=tuple(s.rotor.unbalance_phase_deg for s in model.bearing_systems),
        changes=I.breakpoints(st, case.t_end, case.shock),
        supervised=bool(st.ctrl[:, L.C_SUP].any()),
        frequencies=acts[np.isfinite(acts[:, L.ACT_ON]), L.ACT_W],
        step_limit=_station_step_limit(st),
    )


def _station_step_limit(st) -> float:
    """``rotors.linearised.rk4_limit`` with every mount the case schedules at its stiffest,
    once per model and schedule (a map's cells share both)."""
    from auxbear.rotors.linearised import rk4_limit
    from auxbear.rotors.model import station_model
    from auxbear.rotors.resolve import stiffest_mounts

    def limit(model):
        return rk4_limit(station_model(stiffest_mounts(model.system, st.mounts))).dt_max

    key = hashlib.sha256(np.ascontiguousarray(st.mounts).tobytes()).hexdigest()
    return st.model.once(f"orbit_step_limit {key}", limit)


def bearing_tracks(case, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(rotor, bearing)`` centres [m] at each auxiliary bearing along ``states`` (k, n):
    (k, 2) each for the paper's rotor, (k, bearings, 2) for a description."""
    if case.stations is None:
        return states[:, [L.XR, L.YR]], states[:, [L.XB, L.YB]]
    model = case.stations.model
    off = model.offsets()
    q = states[:, off[SL.O_Q] : off[SL.O_Q] + off[SL.O_N]]
    rotor = np.einsum("bkj,nj->nbk", model.aux_out, q)
    o = int(off[SL.O_B])
    bearing = np.stack([states[:, o + SL.BEARING_STATE * b : o + SL.BEARING_STATE * b + 2]
                        for b in range(len(model.aux_out))], axis=1)  # fmt: skip
    return rotor, bearing
