"""Packing of a ``System`` into the kernel's parameter vector (layout in ``layout``)."""

import math

import numpy as np

from auxbear.kernel import layout as L
from auxbear.model.linear import unbalance_response
from auxbear.model.system import System


def pack_parameters(system: System) -> np.ndarray:
    g = system.gains()
    h = system.hertz()
    P = np.empty(L.N_PARAMS)
    P[L.P_M_R] = system.rotor.mass
    P[L.P_UNB] = system.unbalance_force
    P[L.P_PHI] = math.radians(system.rotor.unbalance_phase_deg)
    P[L.P_OMEGA] = system.rotor.speed
    P[L.P_M_B] = system.bearing.mass
    P[L.P_C_R] = system.bearing.clearance
    P[L.P_MU] = system.contact.friction
    P[L.P_HZ_K] = h.K
    P[L.P_HZ_C] = h.C
    P[L.P_DELTA_STAR] = h.delta_star
    P[L.P_C_M] = system.magnetic_bearing.clearance
    P[L.P_F_MAX] = system.magnetic_bearing.F_max
    P[L.P_K_F] = g.k_f
    P[L.P_V0] = g.V0
    P[L.P_KP] = g.K_p
    P[L.P_KD] = g.K_d
    P[L.P_KI] = g.K_i
    P[L.P_R_R] = system.rotor.radius
    x = unbalance_response(system) * complex(math.cos(P[L.P_PHI]), math.sin(P[L.P_PHI]))
    P[L.P_XSS_RE], P[L.P_XSS_IM] = x.real, x.imag
    P[L.P_EARLY_AFTER] = math.inf
    P[L.P_EARLY_RUB] = math.inf
    P[L.P_SHOCK_AX] = P[L.P_SHOCK_AY] = P[L.P_SHOCK_START] = P[L.P_SHOCK_DURATION] = 0.0
    env, rotor = system.environment, system.rotor
    d = math.radians(env.gravity_direction_deg)
    P[L.P_GX], P[L.P_GY] = env.gravity * math.cos(d), env.gravity * math.sin(d)
    P[L.P_SPIN_MODE] = L.SPIN_NAMES.index(rotor.spin)
    P[L.P_I_P] = rotor.polar_inertia or 0.0
    P[L.P_DRIVE_TORQUE] = rotor.drive_torque if rotor.spin == "driven" else 0.0
    P[L.P_ME] = rotor.mass * rotor.eccentricity
    P[L.P_FRICTION_LAW] = L.FRICTION_NAMES.index(system.contact.friction_law)
    P[L.P_V_EPS] = system.contact.slip_velocity
    P[L.P_RACE_INERTIA] = system.bearing.race_inertia
    P[L.P_RACE_DRAG] = system.bearing.race_drag
    P[L.P_R_B] = system.bearing.radius
    P[L.P_RUNDOWN_SPEED] = -1.0 if rotor.rundown_speed is None else rotor.rundown_speed
    P[L.P_UNTIL] = 0.0
    P[L.P_T_LIMIT] = math.inf
    return P


def pack_shock(P: np.ndarray, shock) -> None:
    """A ``model.disturbance.BaseShock`` (or None) into ``P``'s shock slots."""
    if shock is None:
        return
    P[L.P_SHOCK_AX], P[L.P_SHOCK_AY] = shock.peak.real, shock.peak.imag
    P[L.P_SHOCK_START], P[L.P_SHOCK_DURATION] = shock.start, shock.duration


def pack_until(P: np.ndarray, until_spin) -> None:
    """A run that ends where the spin falls to ``until_spin`` [rad/s] (None: at t_end);
    ``P`` one bearing's parameters or a row per bearing. Its crossing is the run-down time."""
    if until_spin is not None:
        P[..., L.P_RUNDOWN_SPEED] = until_spin
        P[..., L.P_UNTIL] = 1.0


def history_rows(n_steps: int, save_every: int, most: int | None) -> int:
    """Rows to allocate for a run's history: every ``save_every``-th of ``n_steps`` steps (or
    samples) and the start, at most ``most`` (even; None: no bound): the integrators keep
    every other row each time the history fills, so a longer run keeps a coarser history in
    the same memory."""
    rows = n_steps // save_every + 1
    return rows if most is None else min(rows, most)


def mount_schedule(system: System, changes=()) -> np.ndarray:
    """Schedule rows (``layout.MOUNT``) of the mount and the magnetic bearing; ``changes``
    is ``[(t, {path: value}), ...]`` (events), each keeping what it does not set. A lost
    force capacity ``magnetic_bearing.F_max`` keeps k_m (the small-signal bearing) and
    lowers the saturation: k_f = k_m / F_max."""
    k_m = system.gains().k_m
    row = {
        "mount.damping": system.mount.damping,
        "mount.stiffness": system.mount.stiffness,
        "magnetic_bearing.enabled": 1.0 if system.magnetic_bearing.enabled else 0.0,
        "magnetic_bearing.F_max": system.magnetic_bearing.F_max,
    }

    def as_row(t):
        f_max = row["magnetic_bearing.F_max"]
        return (t, row["mount.damping"], row["mount.stiffness"],
                row["magnetic_bearing.enabled"], f_max, k_m / f_max)  # fmt: skip

    rows = [as_row(-math.inf)]
    for t, values in sorted(changes, key=lambda c: c[0]):
        row.update({k: float(v) for k, v in values.items()})
        rows.append(as_row(t))
    return np.array(rows, dtype=np.float64).reshape(-1, L.N_MOUNT)
