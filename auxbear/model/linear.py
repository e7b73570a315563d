"""The linearised, contact-free levitated rotor: its analytic unbalance response."""

from __future__ import annotations

import numpy as np

from auxbear.model.system import System


def unbalance_response(system: System) -> complex:
    """Complex amplitude X [m] of the steady orbit ``X exp(i (Omega t + phi))``.

    Per axis ``m x'' = k_s x - k_i (K_p x + K_d x' + K_i int x) + m e Omega^2 cos(...)``, so
    ``X = m e Omega^2 / (k_i K_p - k_s - m Omega^2 + i Omega k_i K_d - i k_i K_i / Omega)``.
    """
    g, r, ki = system.gains(), system.rotor, system.magnetic_bearing.k_i
    w = r.speed
    dyn = ki * g.K_p - g.k_s - r.mass * w**2 + 1j * w * ki * g.K_d - 1j * ki * g.K_i / w
    return system.unbalance_force / dyn


def steady_state(system: System) -> np.ndarray:
    """The kernel state at t = 0 on the linearised steady orbit: ``z_r = X exp(i phi)``,
    ``z_r' = i Omega z_r``, the PID integral ``z_r / (i Omega)`` (zero mean: no static load),
    the bearing centred at rest."""
    from auxbear.kernel import layout as L

    w = system.rotor.speed
    z = unbalance_response(system) * np.exp(1j * np.radians(system.rotor.unbalance_phase_deg))
    y = np.zeros(L.N_STATE)
    y[[L.XR, L.YR]] = z.real, z.imag
    v, i = 1j * w * z, z / (1j * w)
    y[[L.VXR, L.VYR]] = v.real, v.imag
    y[[L.IX, L.IY]] = i.real, i.imag
    y[L.SPIN] = w
    return y
