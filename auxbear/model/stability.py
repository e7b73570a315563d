"""Step-size limit of fixed-step RK4 from the stiffest linearised mode of the system.

Per axis the model linearises (friction and saturation ignored) to the 5-state system
``[x_r, x_r', x_b, x_b', I]``: rotor on the PID magnetic bearing (negative stiffness k_s),
bearing on its mount, and, in contact, a contact spring of the Hertz law's tangent stiffness
at a reference force. RK4 is stable for an eigenvalue ``lam`` when ``|R(lam dt)| <= 1`` with
``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``; the limit is the largest dt that keeps every
eigenvalue of a decaying (or neutral) mode inside that region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.errors import StudyError
from auxbear.model.system import System

# The paper's contact peaks are about 6 kN and the hydraulic coupling is designed for about
# 10 kN; the contact stiffness grows only logarithmically with force, so this reference is
# not sensitive: 6 kN instead of 10 kN changes the limit by under 6 %.
REFERENCE_CONTACT_FORCE = 1.0e4  # [N]


def contact_stiffness(system: System, force: float) -> float:
    """Tangent stiffness df/d(delta) [N/m] of the Hertz law (eq. 7) at ``force`` [N]."""
    h = system.hertz()
    # d(delta)/df = (ln(C/f) - 1/3) / K
    return h.K / (math.log(h.C / force) - 1.0 / 3.0)


def axis_matrix(system: System, damping: float, stiffness: float, k_contact: float):
    g = system.gains()
    m_r, m_b = system.rotor.mass, system.bearing.mass
    k_i = system.magnetic_bearing.k_i
    A = np.zeros((5, 5))
    A[0, 1] = 1.0
    A[1, 0] = (-k_i * g.K_p + g.k_s - k_contact) / m_r
    A[1, 1] = -k_i * g.K_d / m_r
    A[1, 2] = k_contact / m_r
    A[1, 4] = -k_i * g.K_i / m_r
    A[2, 3] = 1.0
    A[3, 0] = k_contact / m_b
    A[3, 2] = -(stiffness + k_contact) / m_b
    A[3, 3] = -damping / m_b
    A[4, 0] = 1.0
    return A


def _rk4_amplification(z):
    return abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


@dataclass(frozen=True)
class StepLimit:
    dt_max: float  # [s]
    stiffest_rate: float  # |lambda| of the stiffest mode [1/s]


def rk4_step_limit(system: System, mounts: list[tuple[float, float]]) -> StepLimit:
    """Largest stable RK4 dt over all mount settings ``[(c_b, k_b), ...]``, with and without contact."""
    k_c = contact_stiffness(system, REFERENCE_CONTACT_FORCE)
    matrices = [axis_matrix(system, c_b, k_b, kc) for c_b, k_b in mounts for kc in (0.0, k_c)]
    if not all(np.all(np.isfinite(A)) for A in matrices):
        raise StudyError(
            "the parameters overflow the linearised system (a ratio of them is beyond the "
            "float range: a mount damping or stiffness of 1e308 on a 0.18 kg ring, say); "
            "check their magnitudes and units (SI)"
        )
    return step_limit(np.concatenate([np.linalg.eigvals(A) for A in matrices]))


def step_limit(eigs: np.ndarray) -> StepLimit:
    """Largest stable RK4 dt for the linear modes ``eigs`` [1/s]."""
    # A growing mode (an unstable controller, say) is physics, not a step-size question:
    # the limit is set by the decaying modes, and the trajectory shows what the growth does.
    eigs = eigs[eigs.real <= 0]
    if eigs.size == 0 or not np.any(eigs):  # nothing decays: no stiff mode to resolve
        return StepLimit(math.inf, 0.0)
    rate = float(np.max(np.abs(eigs)))

    def stable(dt):
        return all(_rk4_amplification(lam * dt) <= 1.0 + 1e-12 for lam in eigs)

    lo, hi = 0.0, 3.0 / rate  # RK4's region reaches at most 2.79 along any direction
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return StepLimit(lo, rate)
