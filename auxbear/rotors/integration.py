"""What the kernel needs to integrate a rotor description with any method: the model as a
``kernel.systems.StationSystem``, each bearing's point-layout parameters (its steady orbit
and the early exit), the adaptive methods' state scales and the breakpoints.

The point rotor's counterparts are ``execution.simulate.state_scales``, ``breakpoints`` and
``early_exit_after``; the rules are theirs, per station.
"""

from __future__ import annotations

import math

import numpy as np

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.kernel.packed import pack
from auxbear.kernel.systems import StationSystem
from auxbear.rotors.linearised import forward_orbits
from auxbear.rotors.model import StationModel


def station_system(arrays: dict, stations, shock=None, injection=None) -> StationSystem:
    """The kernel's tuple from ``model.kernel_arrays``, a case's ``StationCase``, its base
    shock (``model.disturbance.BaseShock`` or None) and the tones injected at the magnetic
    bearings' controller outputs (``station_layout.INJECTION`` rows; None: none)."""
    inj = np.zeros((0, SL.N_INJECTION)) if injection is None else np.asarray(injection, float)
    case = {"SHK": shock_row(shock), "MNT": stations.mounts, "MBS": stations.magnetic,
            "act": stations.actuation, "INJ": inj}  # fmt: skip
    off, F = pack(arrays["off"], {**arrays, **case})
    return StationSystem(off, F, float(arrays["omega"]))


def shock_row(shock) -> np.ndarray:
    """``station_layout.SHOCK`` of a base shock (zeros: none)."""
    row = np.zeros(SL.N_SHOCK)
    if shock is not None:
        row[[SL.SH_AX, SL.SH_AY]] = shock.peak.real, shock.peak.imag
        row[[SL.SH_START, SL.SH_DURATION]] = shock.start, shock.duration
    return row


def bearing_parameters(
    arrays: dict, model: StationModel, early_after: float, early_rub: float = -math.inf
) -> np.ndarray:
    """``Pst`` (na, N_PARAMS) with each bearing's steady orbit and the early exit: from
    ``early_after`` [s] (inf: never); a steady rub is a candidate until ``early_rub`` [s]
    (its orbit check, ``attractors.asymptotic``, accepts or rejects it), as the point
    rotor's ``P_EARLY_RUB``."""
    P = arrays["Pst"].copy()
    X = model.once("forward_orbits", forward_orbits)
    P[:, L.P_XSS_RE], P[:, L.P_XSS_IM] = X.real, X.imag
    P[:, L.P_EARLY_AFTER] = early_after
    P[:, L.P_EARLY_RUB] = early_rub
    return P


def state_scales(model: StationModel) -> np.ndarray:
    """A typical size of each state [SI] for the adaptive methods' absolute tolerance, as
    the point rotor's (``execution.simulate.state_scales``): for a rotor coordinate, the
    amount that moves some station or node by the smallest clearance c; for its rate, that
    times the speed; the rings and actuators c and c Omega, the integrals c / Omega, the work
    sums the kinetic energy of a clearance-wide orbit of the whole rotor."""
    system, phys, w = model.system, model.physical, model.speed
    c = min(a.bearing.clearance for a in system.auxiliary_bearings)
    positions = sorted(set(system.positions()) | set(np.asarray(phys.nodes).tolist()))
    gain = np.zeros(model.size)
    if phys.kind == "shaft":  # every station is a node: the nodes' rows of the basis
        gain = np.abs(phys.node_xy(model.basis.T)).max(axis=(0, 1))
        positions = []
    for p in positions:
        gain = np.maximum(gain, np.abs(phys.station(p) @ model.basis.T).max(axis=0))
    off = model.offsets()
    s = np.empty(int(off[SL.O_SIZE]))
    n = int(off[SL.O_N])
    q = c / np.where(gain > 0, gain, 1.0)
    s[off[SL.O_Q] : off[SL.O_Q] + n] = q
    s[off[SL.O_V] : off[SL.O_V] + n] = q * w
    for b in range(int(off[SL.O_NA])):
        o = int(off[SL.O_B]) + SL.BEARING_STATE * b
        s[o : o + 2] = c
        s[o + 2 : o + 4] = c * w
    for k, (r, d) in enumerate(zip(model.controllers, model.digital_controllers, strict=True)):
        if d is not None:
            scale = d.scales(c, w)
        else:  # a PID's integral: c / Omega
            scale = np.full(r.order, c / w) if r.pid else r.scales(c, w)
        for axis in range(2):
            o = SL.controller_offset(off, k, axis)
            s[o : o + len(scale)] = scale
            s[o + len(scale) : o + int(off[SL.O_NC])] = 1.0  # padding: never moves
    s[off[SL.O_P] : off[SL.O_P] + SL.ACTUATOR_STATE * int(off[SL.O_NA])] = c
    mass, _ = phys.mass_and_center()
    s[[off[SL.O_WF], off[SL.O_WD]]] = mass * (c * w) ** 2
    if off[SL.O_TH] >= 0:  # a radian for the angle, the speed for the spin (as the point's)
        s[off[SL.O_TH]], s[off[SL.O_TH] + 1] = 1.0, w
    if off[SL.O_RACE] >= 0:
        s[off[SL.O_RACE] : off[SL.O_RACE] + int(off[SL.O_NA])] = w
    if off[SL.O_TEMP] >= 0:  # temperatures: 10 K
        s[off[SL.O_TEMP] : off[SL.O_TEMP] + 5 * int(off[SL.O_NA])] = 10.0
    if off[SL.O_AMP] >= 0:  # the amplifiers' outputs: each bearing's bias voltage
        for k, g in enumerate(model.gains):
            s[off[SL.O_AMP] + 2 * k : off[SL.O_AMP] + 2 * k + 2] = g.V0
    return s


def breakpoints(stations, t_end: float, shock=None) -> np.ndarray:
    """Times where the right-hand side jumps: every station's schedule changes, actuation
    switching, law starts and a base shock's start and end (the supervisors' revolutions
    the kernel ends steps at itself)."""
    times = set(stations.mounts[:, 1:, L.M_T_FROM].ravel().tolist())
    times.update(stations.magnetic[:, 1:, L.M_T_FROM].ravel().tolist())
    times.update(stations.actuation[:, :, L.ACT_ON].ravel().tolist())
    times.update(stations.actuation[:, :, L.ACT_OFF].ravel().tolist())
    times.update(stations.ctrl[:, L.C_LAW_START].tolist())
    if shock is not None:  # the pulse's derivative jumps where it starts and ends
        times.update((shock.start, shock.end))
    return np.array(sorted(t for t in times if math.isfinite(t) and 0.0 < t < t_end))


def early_exit_after(case) -> float:
    """From when the steady-state detector may end a description's run: as the point
    rotor's rule, never with actuation, a law or a supervisor at any bearing, gravity, a
    failed magnetic bearing, or spin or race as states; otherwise after the last scheduled
    change."""
    st = case.stations
    if (not case.early_exit or np.isfinite(st.actuation[:, :, L.ACT_ON]).any()
            or st.ctrl[:, L.C_LAW].any() or st.ctrl[:, L.C_SUP].any()):  # fmt: skip
        return math.inf
    system = st.model.system
    if system.environment.gravity > 0 or system.spin_state or system.races:
        return math.inf  # the detector bounds the levitated rotor at constant speed
    held = st.magnetic[:, :, L.M_T_FROM] < math.inf
    if not st.magnetic[:, :, L.M_MB_ON][held].all():
        return math.inf
    changes = breakpoints(st, math.inf, case.shock)
    return float(changes.max()) if changes.size else 0.0


def as_it_starts(stations):
    """A ``StationCase`` as its system starts: every station's schedule cut to its first row
    (the rest padding, never in force), no actuation and no control (the levitated orbit's
    system, ``execution.levitated``, and the phase estimator's, ``rotors.phase_estimate``)."""
    import dataclasses

    from auxbear.model.control import control_array

    mounts, magnetic = stations.mounts.copy(), stations.magnetic.copy()
    mounts[:, 1:, :] = np.inf
    magnetic[:, 1:, :] = np.inf
    actuation = np.full_like(stations.actuation[:, :1, :], np.inf)
    ctrl = np.array([control_array(None, None, None)] * len(stations.ctrl))
    return dataclasses.replace(stations, mounts=mounts, magnetic=magnetic, actuation=actuation,
                               ctrl=ctrl)  # fmt: skip
