"""The linearised, contact-free levitated rotor: its analytic unbalance response."""

from __future__ import annotations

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
