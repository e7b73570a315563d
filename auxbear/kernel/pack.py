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
    return P


def pack_shock(P: np.ndarray, shock) -> None:
    """A ``model.disturbance.BaseShock`` (or None) into ``P``'s shock slots."""
    if shock is None:
        return
    P[L.P_SHOCK_AX], P[L.P_SHOCK_AY] = shock.peak.real, shock.peak.imag
    P[L.P_SHOCK_START], P[L.P_SHOCK_DURATION] = shock.start, shock.duration


def mount_schedule(system: System, changes=()) -> np.ndarray:
    """Mount schedule rows ``[t_from, c_b, k_b]``; ``changes`` is ``[(t, c_b, k_b), ...]``."""
    rows = [(-math.inf, system.mount.damping, system.mount.stiffness)]
    rows += sorted(changes)
    return np.array(rows, dtype=np.float64).reshape(-1, 3)
