"""Open-loop auxiliary bearing orbits (cases 0-4, eqs. 9-13) as rotating components.

Every orbit is a list of components ``A exp(i w t)`` (complex amplitude [m], frequency
[rad/s], on/off times [s]); the kernel maps each to the actuator force through the mount's
impedance at its own frequency (MODEL.md). Phases follow MODEL.md: a synchronous target is
``a_b exp(i (Omega t + phi + phi_b))``, ``phi_b`` measured from the unbalance vector.
"""

from __future__ import annotations

import cmath
import math
from typing import Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from auxbear.model.system import System

_STRICT = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Component(BaseModel):
    """One rotating component ``amplitude exp(i (frequency t + phi + phase))`` of an orbit."""

    model_config = _STRICT
    amplitude: float = Field(ge=0, description="[m]")
    frequency: float = Field(description="[rad/s], negative for backward rotation")
    phase_deg: float = 0.0


class Actuation(BaseModel):
    """A prescribed bearing orbit, switched on at ``start`` and off at ``stop``.

    ``circular``: case 1 (``detuning = 0``) or case 3 (``frequency Omega - detuning``).
    ``elliptical``: case 2 or case 4, semi-axes ``amplitude`` (along ``orientation_deg``)
    and ``minor_amplitude``. ``components``: any sum of rotating components.
    """

    model_config = _STRICT
    kind: Literal["circular", "elliptical", "components"]
    amplitude: float = Field(0.0, ge=0, description="a_b [m]")
    minor_amplitude: Optional[float] = Field(None, ge=0, description="b_b [m], elliptical")
    phase_deg: float = Field(0.0, description="phi_b, from the unbalance, with rotation [deg]")
    sign: Literal[1, -1] = 1
    detuning: float = Field(0.0, description="omega of eqs. 12-13 [rad/s]")
    orientation_deg: float = Field(0.0, description="major axis direction, elliptical [deg]")
    start: float = Field(0.0, ge=0, description="[s]")
    stop: Optional[float] = Field(None, description="[s], default never")
    components: list[Component] = []
    bearing: Optional[str] = Field(
        None, description="the auxiliary bearing it drives, by name (rotor descriptions)"
    )

    @model_validator(mode="after")
    def _consistent(self) -> Actuation:
        if self.stop is not None and self.stop <= self.start:
            raise ValueError(f"stop ({self.stop:g} s) must be after start ({self.start:g} s)")
        if self.kind == "elliptical" and self.minor_amplitude is None:
            raise ValueError("an elliptical orbit needs minor_amplitude (b_b, metres)")
        if self.kind == "components" and not self.components:
            raise ValueError("kind 'components' needs a non-empty 'components' list")
        if self.kind != "components" and self.components:
            raise ValueError("'components' is only for kind 'components'")
        return self


def components_of(act: Actuation, system: System) -> list[tuple[complex, float]]:
    """The ``(A, w)`` pairs of one orbit, ``A`` in metres, ``w`` in rad/s."""
    phi = math.radians(system.rotor.unbalance_phase_deg)
    if act.kind == "components":
        return [
            (c.amplitude * cmath.exp(1j * (phi + math.radians(c.phase_deg))), c.frequency)
            for c in act.components
        ]
    w = system.rotor.speed - act.detuning
    psi = phi + math.radians(act.phase_deg)
    if act.kind == "circular":
        return [(act.sign * act.amplitude * cmath.exp(1j * psi), w)]
    a, b = act.amplitude, act.minor_amplitude
    theta = math.radians(act.orientation_deg)
    return [
        (act.sign * 0.5 * (a + b) * cmath.exp(1j * (theta + psi)), w),
        (act.sign * 0.5 * (a - b) * cmath.exp(1j * (theta - psi)), -w),
    ]


def actuation_array(actuations: list[Actuation], system: System) -> np.ndarray:
    """Kernel array (n, 5) of rows ``[Re A, Im A, w, t_on, t_off]``."""
    rows = []
    for act in actuations:
        stop = math.inf if act.stop is None else act.stop
        for amp, w in components_of(act, system):
            rows.append((amp.real, amp.imag, w, act.start, stop))
    return np.array(rows, dtype=np.float64).reshape(-1, 5)


def bearing_target(actuations: list[Actuation], system: System, t: np.ndarray) -> np.ndarray:
    """The prescribed bearing orbit ``z_b_target(t)`` [m] (complex), for tests and plots."""
    z = np.zeros_like(t, dtype=complex)
    for row in actuation_array(actuations, system):
        on = (t >= row[3]) & (t < row[4])
        z += np.where(on, (row[0] + 1j * row[1]) * np.exp(1j * row[2] * t), 0)
    return z
