"""Physical parameters of the rotor / auxiliary bearing / magnetic bearing system, SI units.

Frozen, validated models whose defaults are the paper's Table 1 (``system: paper-table1``),
plus the constants the paper states only indirectly, derived as MODEL.md tabulates. YAML
overrides are merged into these at the edge (``auxbear.study``); nothing downstream sees
units other than SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, model_validator

_STRICT = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Spin(BaseModel):
    """Whether the rotor's speed is held or a state, on every rotor (the paper's ``Rotor`` and
    a description's ``rotor``)."""

    model_config = _STRICT
    spin: Literal["constant", "free", "driven"] = Field(
        "constant",
        description="constant: Omega fixed (the paper); free: I_p Omega' = -friction torque; "
        "driven: plus drive_torque",
    )
    drive_torque: float = Field(0.0, description="drive torque, spin driven [N m]")
    rundown_speed: Optional[float] = Field(
        None, ge=0, description="report the time the spin falls to this speed [rad/s]"
    )


class Rotor(Spin):
    """Rigid disc rotor (Table 1)."""

    model_config = _STRICT
    mass: float = Field(4.25, gt=0, description="m_r [kg]")
    radius: float = Field(15.0e-3, gt=0, description="R_r [m]")
    eccentricity: float = Field(1.0e-4, ge=0, description="unbalance eccentricity e [m]")
    unbalance_phase_deg: float = Field(0.0, description="phi [deg]")
    speed: float = Field(1000.0, ge=0, description="Omega [rad/s]; 0 at rest")
    youngs_modulus: float = Field(2.1e11, gt=0, description="E_r [Pa]")
    poisson_ratio: float = Field(0.3, ge=0, lt=0.5, description="nu_r [-]")
    polar_inertia: Optional[float] = Field(
        None, gt=0, description="I_p [kg m^2] (spin free/driven)"
    )


class Environment(BaseModel):
    """Gravity on the rotor and the auxiliary bearing mass (off in the paper's model)."""

    model_config = _STRICT
    gravity: float = Field(0.0, ge=0, description="g [m/s^2]; 9.81 for a horizontal rotor")
    gravity_direction_deg: float = Field(-90.0, description="direction of g in x-y [deg]")


class BallSet(BaseModel):
    """A radial ball bearing's balls and races (``model.ball_bearing``): the ring is its
    inner race, and the balls carry it in the outer race, fixed in the housing."""

    model_config = _STRICT
    count: int = Field(ge=3, le=100, description="balls Z")
    ball_diameter: float = Field(gt=0, description="D [m]")
    pitch_diameter: float = Field(gt=0, description="d_m [m]")
    inner_conformity: float = Field(0.52, gt=0.5, le=0.6, description="groove radius / D")
    outer_conformity: float = Field(0.53, gt=0.5, le=0.6, description="groove radius / D")
    internal_clearance: float = Field(0.0, ge=0, description="diametral P_d [m]")
    youngs_modulus: float = Field(2.08e11, gt=0, description="balls and races [Pa]")
    poisson_ratio: float = Field(0.3, ge=0, lt=0.5, description="[-]")

    @model_validator(mode="after")
    def _geometry(self) -> BallSet:
        D, dm = self.ball_diameter, self.pitch_diameter
        if dm <= D:
            raise ValueError(f"balls: pitch_diameter ({dm:g} m) must exceed ball_diameter "
                             f"({D:g} m), or the inner race has no room; give a larger pitch")  # fmt: skip
        if self.count * D >= math.pi * dm:
            raise ValueError(f"balls: {self.count} balls of {D:g} m do not fit on a pitch circle "
                             f"of {dm:g} m (at most {math.floor(math.pi * dm / D - 1e-9)}); "
                             "give fewer or smaller balls")  # fmt: skip
        return self


class AuxiliaryBearing(BaseModel):
    """Nominally rigid auxiliary (touchdown) bearing ring (Table 1); ``kind: ball``: the ring is
    the inner race of a radial ball bearing (``balls``, ``model.ball_bearing``)."""

    model_config = _STRICT
    kind: Literal["ring", "ball"] = Field("ring", description="ring: the paper's, on its mount")
    balls: Optional[BallSet] = None
    mass: float = Field(0.18, gt=0, description="m_b [kg]")
    radius: float = Field(15.4e-3, gt=0, description="R_b [m]")
    length: float = Field(10.0e-3, gt=0, description="l_b [m]")
    clearance: float = Field(0.5e-3, gt=0, description="radial clearance c_r [m]")
    youngs_modulus: float = Field(2.1e11, gt=0, description="E_b [Pa]")
    poisson_ratio: float = Field(0.3, ge=0, lt=0.5, description="nu_b [-]")
    race_inertia: float = Field(
        0.0,
        ge=0,
        description="inner race polar inertia [kg m^2]; 0: the race does not turn (paper)",
    )
    race_drag: float = Field(0.0, ge=0, description="race viscous drag torque per speed [N m s]")

    @model_validator(mode="after")
    def _kind(self) -> AuxiliaryBearing:
        if (self.kind == "ball") != (self.balls is not None):
            raise ValueError("bearing: kind ball takes balls (count, ball_diameter, "
                             "pitch_diameter, ...); kind ring takes none")  # fmt: skip
        return self


class Mount(BaseModel):
    """Spring and damper of the hydraulic coupling between actuator and bearing (Table 1)."""

    model_config = _STRICT
    stiffness: float = Field(6.0e7, gt=0, description="k_b [N/m]")
    damping: float = Field(2500.0, ge=0, description="c_b [N s/m]")


class MagneticBearing(BaseModel):
    """Eight-pole differential magnetic bearing under PID control (eq. 3).

    The paper gives performance figures, not k_m, k_f, V0 and the gains; ``gains()`` derives
    them (MODEL.md). ``V0`` defaults to ``F_max / k_i``.
    """

    model_config = _STRICT
    clearance: float = Field(0.8e-3, gt=0, description="c_m [m]")
    F_max: float = Field(2500.0, gt=0, description="maximum radial force k_m/k_f [N]")
    k_i: float = Field(241.0, gt=0, description="current (voltage) gain [N/A]")
    V0: Optional[float] = Field(None, gt=0, description="bias; default F_max / k_i")
    w_n: float = Field(440.0, gt=0, description="levitated natural frequency [rad/s]")
    zeta: float = Field(0.1, ge=0, description="levitated damping ratio [-]")
    w_I: float = Field(10.0, ge=0, description="integral corner K_i/K_p [rad/s]")
    enabled: bool = Field(True, description="false: failed, no force and no control")


class Contact(BaseModel):
    """Rotor / auxiliary bearing contact."""

    model_config = _STRICT
    friction: float = Field(0.05, ge=0, description="Coulomb coefficient mu [-]")
    friction_law: Literal["paper", "regularized"] = Field(
        "paper",
        description="paper: mu f_c in the direction of forward slip, always; regularized: "
        "mu tanh(v_slip / slip_velocity) f_c against the slip at the contact",
    )
    slip_velocity: float = Field(0.01, gt=0, description="v_eps of the regularized law [m/s]")


@dataclass(frozen=True)
class MagneticBearingGains:
    """Constants of eq. 3 derived from the performance figures (MODEL.md table)."""

    k_m: float  # [N m^2 / V^2]
    k_f: float  # [m^2 / V^2]
    V0: float  # bias [V]
    k_s: float  # negative stiffness 4 k_m V0^2 / c_m^3 [N/m]
    K_p: float  # [V/m]
    K_d: float  # [V s/m]
    K_i: float  # [V/(m s)]


@dataclass(frozen=True)
class HertzConstants:
    """Constants of the line-contact law (eqs. 5-7) in the form delta = (f/K)(2/3 + ln(C/f))."""

    E_star: float  # [Pa]
    R_star: float  # [m]
    K: float  # pi E* l_b [N/m]
    C: float  # R_r R_b K / R* [N]
    f_star: float  # largest force of the monotonic branch, C e^{-1/3} [N]
    delta_star: float  # its penetration, f*/K [m]


class System(BaseModel):
    """The whole system. Defaults are Table 1 of the paper."""

    model_config = _STRICT
    rotor: Rotor = Rotor()
    bearing: AuxiliaryBearing = AuxiliaryBearing()
    mount: Mount = Mount()
    magnetic_bearing: MagneticBearing = MagneticBearing()
    contact: Contact = Contact()
    environment: Environment = Environment()

    @model_validator(mode="after")
    def _geometry(self) -> System:
        if self.rotor.spin != "constant" and self.rotor.polar_inertia is None:
            raise ValueError(
                f"rotor.spin: {self.rotor.spin} makes the speed a state; give rotor.polar_inertia [kg m^2]"
            )
        if self.contact.friction_law != "regularized":
            if self.bearing.race_inertia > 0:
                raise ValueError(
                    "bearing.race_inertia > 0: a turning race needs contact.friction_law: "
                    "regularized (the slip, and so the friction, can change sign)"
                )
            if self.rotor.spin != "constant":
                raise ValueError(
                    f"rotor.spin: {self.rotor.spin} needs contact.friction_law: regularized (the "
                    "paper's law would brake the rotor through zero speed)"
                )
        c_r = self.bearing.clearance
        if self.magnetic_bearing.clearance <= c_r:
            raise ValueError(
                f"magnetic_bearing.clearance (c_m = {self.magnetic_bearing.clearance:g} m) must "
                f"exceed bearing.clearance (c_r = {c_r:g} m) so the auxiliary bearing protects "
                "the magnetic bearing (MODEL.md erratum); raise c_m or lower c_r"
            )
        if self.bearing.radius <= c_r:
            raise ValueError(
                f"bearing.radius (R_b = {self.bearing.radius:g} m) must exceed bearing.clearance "
                f"(c_r = {c_r:g} m)"
            )
        return self

    # --- derived constants ----------------------------------------------------------------
    def gains(self) -> MagneticBearingGains:
        mb = self.magnetic_bearing
        V0 = mb.V0 if mb.V0 is not None else mb.F_max / mb.k_i
        k_m = mb.k_i * mb.clearance**2 / (4.0 * V0)  # from k_i = 4 k_m V0 / c_m^2
        k_f = k_m / mb.F_max  # from F_max = k_m / k_f
        k_s = 4.0 * k_m * V0**2 / mb.clearance**3
        m_r = self.rotor.mass
        K_p = (m_r * mb.w_n**2 + k_s) / mb.k_i
        K_d = 2.0 * mb.zeta * mb.w_n * m_r / mb.k_i
        return MagneticBearingGains(k_m, k_f, V0, k_s, K_p, K_d, K_p * mb.w_I)

    def hertz(self) -> HertzConstants:
        r, b = self.rotor, self.bearing
        inv_e = (1 - r.poisson_ratio**2) / r.youngs_modulus + (
            1 - b.poisson_ratio**2
        ) / b.youngs_modulus
        E_star = 1.0 / inv_e
        R_star = b.radius * (b.radius - b.clearance) / b.clearance  # eq. 6 as printed
        K = math.pi * E_star * b.length
        C = r.radius * b.radius * K / R_star
        f_star = C * math.exp(-1.0 / 3.0)
        return HertzConstants(E_star, R_star, K, C, f_star, f_star / K)

    @property
    def unbalance_force(self) -> float:
        """m_r e Omega^2 [N] (425 N for Table 1)."""
        return self.rotor.mass * self.rotor.eccentricity * self.rotor.speed**2


SYSTEMS = {"paper-table1": System}


def paper_table1() -> System:
    """Table 1 of the paper with MODEL.md's derived constants."""
    return System()
