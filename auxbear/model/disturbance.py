"""Disturbances as they happen: a base shock moves the housing.

The housing carries the magnetic bearing's stator and sensors and the auxiliary bearing's
mount. auxbear's coordinates are relative to it (what the position sensors read), so a
housing acceleration ``a_h(t)`` enters the equations as the inertial force ``-m a_h(t)`` on
the rotor and on the auxiliary bearing mass. The magnetic bearing, the mount's spring and
damper and the contact see relative positions only and are unchanged; the unbalance force is
unchanged too (the housing translates, it does not rotate).

A half-sine pulse of peak ``A = peak_g g_n`` and duration ``tau`` along ``direction_deg``:

    a_h(t) = A sin(pi (t - start) / tau) exp(i direction)   for start <= t <= start + tau

changes every relative velocity by ``-integral a_h dt = -(2 / pi) A tau exp(i direction)``.
For a pulse short against the levitated period (2 pi / 440 rad/s = 14 ms for Table 1) that
is the paper's disturbance of eq. 15: a rotor velocity ``V exp(i beta)`` with

    V = 2 A tau / pi,    beta = direction_deg + 180 deg.

(The rotor of eq. 15 starts touching the bearing at -c_r; a shocked rotor starts from its
levitated orbit, so it meets the bearing later and elsewhere.)
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

G_N = 9.80665  # standard gravity [m/s^2]: the unit of peak_g


class BaseShock(BaseModel):
    """A half-sine base acceleration pulse of the housing (naval and seismic shock
    specifications give level, duration and direction)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    kind: Literal["base_shock"] = "base_shock"
    shape: Literal["half_sine"] = "half_sine"
    peak_g: float = Field(gt=0, description="peak housing acceleration [g = 9.80665 m/s^2]")
    duration: float = Field(gt=0, description="pulse duration [s]")
    direction_deg: float = Field(0.0, description="direction of the housing acceleration [deg]")
    start: float = Field(0.0, ge=0, description="pulse start time [s]")

    @property
    def peak(self) -> complex:
        """Peak housing acceleration [m/s^2] as a complex vector."""
        d = math.radians(self.direction_deg)
        return self.peak_g * G_N * complex(math.cos(d), math.sin(d))

    @property
    def end(self) -> float:
        return self.start + self.duration

    def acceleration(self, t: float) -> complex:
        """Housing acceleration a_h(t) [m/s^2] (the closed form the kernel evaluates)."""
        s = t - self.start
        if not 0.0 <= s <= self.duration:
            return 0j
        return self.peak * math.sin(math.pi * s / self.duration)

    def velocity_change(self) -> complex:
        """The housing's velocity change over the pulse, 2 A tau / pi [m/s]; relative
        velocities change by minus this."""
        return 2.0 / math.pi * self.duration * self.peak

    def equivalent_impulse(self) -> tuple[float, float]:
        """The paper's (V [m/s], beta [deg]) of the same velocity change (eq. 15)."""
        dv = -self.velocity_change()
        return abs(dv), math.degrees(math.atan2(dv.imag, dv.real))

    def housing_displacement(self, t: float) -> complex:
        """Housing displacement [m] from rest, the double integral of a_h (for checks)."""
        s = min(max(t - self.start, 0.0), self.duration)
        w = math.pi / self.duration
        inside = (s / w - math.sin(w * s) / w**2) * self.peak
        after = max(t - self.end, 0.0) * self.velocity_change()
        return inside + after
