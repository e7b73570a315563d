"""Active auxiliary bearing control: actuator limits, closed-loop laws (eq. 14) and the
supervisor of the paper's recovery procedure, as validated YAML models packed for the kernel.

Closed-loop laws command the actuator (piezo) displacement z_p, which follows its command
through a first-order lag of ``actuator.bandwidth``; the coupling then pushes the bearing
with ``k_b (z_p - z_b) + c_b (z_p' - z_b')``. Every actuation (open-loop orbits included)
obeys ``actuator.stroke`` (|z_p|) and ``actuator.force_limit`` (|k_b z_p + c_b z_p'|); the
steps spent at a limit are counted.

Law (iv) feeds back the coupling pressure p = F / A (MODEL.md's proxy: the coupling force
over a piston area). Its gain is given per unit of coupling force, so the area cancels.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from auxbear.kernel import layout as L

_STRICT = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Actuator(BaseModel):
    model_config = _STRICT
    stroke: Optional[float] = Field(None, gt=0, description="largest |z_p| [m]; none: unlimited")
    force_limit: Optional[float] = Field(None, gt=0, description="largest actuator force [N]")
    bandwidth: float = Field(2 * math.pi * 2000, gt=0, description="closed-loop lag [rad/s]")


class Control(BaseModel):
    """A closed-loop law of eq. 14 with its gains."""

    model_config = _STRICT
    law: Literal["bearing", "relative", "anticipation", "force"]
    # (i) bearing states: the mount gains these (z_p = -(dk z_b + dc z_b') / k_b)
    delta_stiffness: float = Field(0.0, description="[N/m], bearing law")
    delta_damping: float = Field(0.0, description="[N s/m], bearing law")
    # (ii) relative, (iii) anticipation, (iv) force
    gain: float = Field(0.0, description="[-]: relative, anticipation and force laws")
    rate_gain: float = Field(0.0, description="[s]: relative law, on z_r' - z_b'")
    lookahead: float = Field(0.0, ge=0, description="[s]: anticipation, z_r + lookahead z_r'")
    trigger_radius: float = Field(0.0, ge=0, description="[m]: anticipation acts beyond it")
    start: float = Field(0.0, ge=0, description="the law acts from this time [s]")


class Supervisor(BaseModel):
    """The paper's practical procedure (conclusion 3): detect persistent contact, start an
    open-loop forward synchronous bearing orbit, stop it once levitation is restored."""

    model_config = _STRICT
    amplitude: float = Field(1.05e-4, gt=0, description="bearing orbit radius [m]")
    phase_deg: float = Field(180.0, description="orbit phase from the unbalance [deg]")
    detect_revolutions: int = Field(5, ge=1, description="revolutions of contact to act on")
    detect_fraction: float = Field(0.9, gt=0, le=1, description="contact fraction per rev")
    stop_revolutions: int = Field(10, ge=1, description="contact-free revolutions to stop")
    unbalance_phase: Literal["true", "estimated"] = Field(
        "estimated", description="reference the orbit to the true or the estimated phase"
    )
    phase_error_deg: float = Field(0.0, description="deliberate error added to the reference")
    sensor_noise: float = Field(1.0e-6, ge=0, description="estimate: sensor noise per axis [m]")
    estimation_time: float = Field(0.1, gt=0, description="estimate: levitated record [s]")


LAW_CODES = {name: code for code, name in enumerate(L.LAW_NAMES)}


def control_array(
    actuator: Optional[Actuator], control: Optional[Control], supervisor: Optional[Supervisor]
) -> np.ndarray:
    """Kernel array (N_CTRL,). The supervisor's phase slot is filled at simulation time,
    once the unbalance phase reference (true or estimated) is known."""
    act = actuator or Actuator()
    c = np.zeros(L.N_CTRL)
    c[L.C_TAU] = 1.0 / act.bandwidth
    c[L.C_STROKE] = math.inf if act.stroke is None else act.stroke
    c[L.C_FORCE_LIMIT] = math.inf if act.force_limit is None else act.force_limit
    if control is not None:
        c[L.C_LAW] = LAW_CODES[control.law]
        c[L.C_LAW_START] = control.start
        if control.law == "bearing":
            c[L.C_G1], c[L.C_G2] = control.delta_stiffness, control.delta_damping
        elif control.law == "relative":
            c[L.C_G1], c[L.C_G2] = control.gain, control.rate_gain
        elif control.law == "anticipation":
            c[L.C_G1], c[L.C_G2], c[L.C_G3] = (
                control.gain,
                control.lookahead,
                control.trigger_radius,
            )
        else:
            c[L.C_G1] = control.gain
    if supervisor is not None:
        c[L.C_SUP] = 1.0
        c[L.C_SUP_AMP] = supervisor.amplitude
        c[L.C_SUP_DETECT_REVS] = supervisor.detect_revolutions
        c[L.C_SUP_DETECT_FRAC] = supervisor.detect_fraction
        c[L.C_SUP_STOP_REVS] = supervisor.stop_revolutions
    return c
