"""The system description for rotors beyond the paper's point mass, SI units.

A study's ``system:`` is either ``paper-table1`` (the paper's point rotor, ``model.system``)
or a mapping (or a YAML file holding one) of this schema:

- ``rotor``: ``kind: point`` (the paper's 2-DOF rotor), ``rigid`` (4 DOF with tilt and
  gyroscopic coupling) or ``shaft`` (Timoshenko beam elements, ``model.shaft``, reduced by
  ``rotors.reduction``); positions along the axis from the rotor's left end [m];
- ``unbalances``: magnitude [kg m] and phase at positions;
- ``magnetic_bearings`` and ``auxiliary_bearings``: lists of named stations, each carrying
  the paper's parameters (``model.system``) at its position.

Every value is reachable by a study path, stations by name:
``auxiliary_bearings.B.mount.damping``, ``magnetic_bearings.A.w_n``, ``rotor.speed``.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, model_validator

from auxbear.model.system import (
    AuxiliaryBearing,
    Contact,
    Environment,
    MagneticBearing,
    Mount,
    Spin,
)
from auxbear.rotors.thermal import Thermal

_STRICT = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
# Counts are bounded here so that an absurd one (1e18) is a validation error, not an integer
# or an allocation; the model's real limit depends on the machine and is checked from the
# description before anything is assembled (``rotors.model_size.check_model_size``).
MAX_COUNT = 10**9
MAX_ITEMS = 10_000  # sections, disks, unbalances and bearings of one description


class _Spinning(Spin):
    model_config = _STRICT
    speed: float = Field(
        1000.0, ge=0, description="Omega [rad/s]: constant, or the start of a spin state; 0 at rest"
    )
    youngs_modulus: float = Field(2.1e11, gt=0, description="journal E_r for the Hertz law [Pa]")
    poisson_ratio: float = Field(0.3, ge=0, lt=0.5, description="journal nu_r [-]")
    spin_inertia: Optional[float] = Field(
        None,
        gt=0,
        description="the whole rotor's I_p about its axis for a spin state [kg m^2]; "
        "default: a rigid rotor's polar_inertia, a shaft's sections and disks",
    )


class PointRotor(_Spinning):
    """The paper's rotor: a point mass, every station at its centre (no tilt)."""

    kind: Literal["point"]
    mass: float = Field(4.25, gt=0, description="m_r [kg]")


class RigidRotor(_Spinning):
    """A rigid rotor: translation of its centre of mass and tilt (x, y, theta_x, theta_y)."""

    kind: Literal["rigid"]
    mass: float = Field(gt=0, description="[kg]")
    polar_inertia: float = Field(gt=0, description="I_p about the spin axis [kg m^2]")
    transverse_inertia: float = Field(
        gt=0, description="I_t about a diameter through the CoM [kg m^2]"
    )
    center_of_mass: float = Field(description="axial position of the centre of mass [m]")


class Material(BaseModel):
    model_config = _STRICT
    density: float = Field(7850.0, gt=0, description="[kg/m^3]")
    youngs_modulus: float = Field(2.1e11, gt=0, description="[Pa]")
    poisson_ratio: float = Field(0.3, ge=0, lt=0.5, description="[-]")


class ShaftSection(BaseModel):
    model_config = _STRICT
    length: float = Field(gt=0, description="[m]")
    outer_diameter: float = Field(gt=0, description="[m]")
    inner_diameter: float = Field(0.0, ge=0, description="[m]")
    elements: int = Field(
        1, ge=1, le=MAX_COUNT, description="elements of equal length (stations add nodes)"
    )

    @model_validator(mode="after")
    def _bore(self) -> ShaftSection:
        if self.inner_diameter >= self.outer_diameter:
            raise ValueError("inner_diameter must be below outer_diameter")
        return self


class DiskSpec(BaseModel):
    """A rigid disk on the shaft."""

    model_config = _STRICT
    position: float = Field(description="[m]")
    mass: float = Field(gt=0, description="[kg]")
    polar_inertia: float = Field(ge=0, description="[kg m^2]")
    diametral_inertia: float = Field(ge=0, description="[kg m^2]")


class Reduction(BaseModel):
    """Which bending modes the shaft keeps (``rotors.reduction``): the free-free modes up to
    ``max_frequency`` or the lowest ``modes``, plus a static correction at every station."""

    model_config = _STRICT
    method: Literal["modal_static", "none"] = Field(
        "modal_static",
        description="modal_static: kept free-free modes plus static correction (residual "
        "flexibility) at every station; none: every node's DOF",
    )
    modes: Optional[int] = Field(
        None, ge=0, le=MAX_COUNT, description="flexible modes kept (both planes count once)"
    )
    max_frequency: Optional[float] = Field(None, gt=0, description="keep modes up to [Hz]")
    modal_damping: float = Field(
        0.0, ge=0, lt=1, description="damping ratio of each flexible mode (material damping)"
    )

    @model_validator(mode="after")
    def _one(self) -> Reduction:
        if self.method == "modal_static" and (self.modes is None) == (self.max_frequency is None):
            raise ValueError("give reduction.modes or reduction.max_frequency (one of them)")
        return self


class ShaftRotor(_Spinning):
    """A flexible shaft of Timoshenko elements carrying rigid disks (``model.shaft``)."""

    kind: Literal["shaft"]
    material: Material = Material()
    sections: list[ShaftSection] = Field(min_length=1, max_length=MAX_ITEMS)
    disks: list[DiskSpec] = Field([], max_length=MAX_ITEMS)
    reduction: Reduction = Reduction(modes=6)


class RossRotor(_Spinning):
    """A rotor built in ROSS and saved with ``Rotor.save`` (``model.ross_import``): its bare
    shaft and disks; auxbear's bearings replace ROSS's."""

    kind: Literal["ross"]
    file: str = Field(description="a file saved by ross.Rotor.save (relative to the study)")
    sha256: Optional[str] = Field(
        None, description="its digest; auxbear records it on loading and refuses a changed file"
    )
    reduction: Reduction = Reduction(modes=6)


RotorSpec = Annotated[
    Union[PointRotor, RigidRotor, ShaftRotor, RossRotor], Field(discriminator="kind")
]


class Unbalance(BaseModel):
    model_config = _STRICT
    position: float = Field(0.0, description="[m]")
    magnitude: float = Field(ge=0, description="m e [kg m]")
    phase_deg: float = Field(0.0, description="[deg], from +x towards +y at t = 0")


class Gains(BaseModel):
    """PID gains given explicitly (eq. 3's K_p, K_d, K_i)."""

    model_config = _STRICT
    K_p: float = Field(gt=0, description="[V/m]")
    K_d: float = Field(ge=0, description="[V s/m]")
    K_i: float = Field(ge=0, description="[V/(m s)]")


class PIDController(BaseModel):
    """The paper's PID (eq. 3): ``K_p z + K_d z' + K_i int z``, from ``gains`` or the paper's
    rule (the default controller)."""

    model_config = _STRICT
    kind: Literal["pid"]

    def problem(self) -> str | None:
        return None


class TransferFunctionController(BaseModel):
    """``V_c(s) / z_s(s) = N(s) / D(s)`` [V/m], the coefficients highest power of s [rad/s]
    first, the same on both axes. The numerator's order may exceed the denominator's by one:
    that derivative acts on the sensor's velocity, as the paper's PID's does."""

    model_config = _STRICT
    kind: Literal["transfer_function"]
    numerator: list[float] = Field(min_length=1, max_length=21)
    denominator: list[float] = Field(min_length=1, max_length=21)

    def problem(self) -> str | None:
        num, den = _trimmed(self.numerator), _trimmed(self.denominator)
        if not den:
            return "its denominator is zero; give its coefficients, highest power first"
        if len(num) > len(den) + 1:
            return (f"the transfer function is improper: the numerator's order ({len(num) - 1}) "
                    f"is above the denominator's ({len(den) - 1}) by more than the one "
                    "derivative the sensor's velocity gives; add poles (a low-pass) to it")  # fmt: skip
        return None


Root = Union[float, tuple[float, float]]  # a real root, or (real, imaginary) [rad/s]


class ZeroPoleGainController(BaseModel):
    """``V_c(s) / z_s(s) = gain prod (s - zeros) / prod (s - poles)`` [V/m], the same on both
    axes: each root a number or ``[re, im]`` [rad/s], complex ones in conjugate pairs. As a
    transfer function's, the zeros may outnumber the poles by one (that derivative acts on
    the sensor's velocity)."""

    model_config = _STRICT
    kind: Literal["zero_pole_gain"]
    zeros: list[Root] = Field([], max_length=20)
    poles: list[Root] = Field([], max_length=20)
    gain: float

    def polynomials(self) -> tuple[list[float], list[float]]:
        """``(numerator, denominator)``, highest power first."""
        import numpy as np

        def poly(roots):
            r = [complex(*x) if isinstance(x, tuple) else complex(x) for x in roots]
            return np.poly(r) if r else np.ones(1)

        return list((self.gain * poly(self.zeros)).real), list(poly(self.poles).real)

    def problem(self) -> str | None:
        for name in ("zeros", "poles"):
            roots = [complex(*x) if isinstance(x, tuple) else complex(x)
                     for x in getattr(self, name)]  # fmt: skip
            for r in roots:
                if r.imag != 0 and not any(abs(q - r.conjugate()) <= 1e-12 * abs(r) for q in roots):
                    return (f"{name}: {r.real:g}{r.imag:+g}j has no conjugate; give complex "
                            "roots in conjugate pairs (the controller's coefficients are real)")  # fmt: skip
        if self.gain == 0.0:
            return "gain is zero; give the transfer function's gain"
        if len(self.zeros) > len(self.poles) + 1:
            return (f"the transfer function is improper: {len(self.zeros)} zeros against "
                    f"{len(self.poles)} poles, more than the one derivative the sensor's "
                    "velocity gives; add poles (a low-pass) to it")  # fmt: skip
        return None


class StateSpaceController(BaseModel):
    """``x' = A x + B z_s``, ``V_c = C x + D z_s + D_velocity z_s'`` per axis [SI; V]."""

    model_config = _STRICT
    kind: Literal["state_space"]
    A: list[list[float]] = Field(max_length=20)
    B: list[float] = Field(max_length=20)
    C: list[float] = Field(max_length=20)
    D: float = 0.0
    D_velocity: float = 0.0

    def problem(self) -> str | None:
        n = len(self.A)
        if any(len(r) != n for r in self.A) or len(self.B) != n or len(self.C) != n:
            return (f"mismatched state-space shapes: A has {n} rows of "
                    f"{sorted({len(r) for r in self.A})} entries, B {len(self.B)} and C "
                    f"{len(self.C)}; give A n x n and B and C n each")  # fmt: skip
        return None


class PIDStage(BaseModel):
    """The bearing's PID, ``K_p + K_d s + K_i / s`` (its ``gains``, or the paper's rule)."""

    model_config = _STRICT
    kind: Literal["pid"]


class LeadLagStage(BaseModel):
    """``(s / w_z + 1) / (s / w_p + 1)``: phase lead where the zero lies below the pole."""

    model_config = _STRICT
    kind: Literal["lead_lag"]
    zero_hz: float = Field(gt=0)
    pole_hz: float = Field(gt=0)


class NotchStage(BaseModel):
    """``(s^2 + 2 d z w s + w^2) / (s^2 + 2 z w s + w^2)`` at ``w = 2 pi frequency_hz``:
    ``z = width_hz / (2 frequency_hz)`` (its -3 dB width) and a gain ``d`` = 10^(-depth_db /
    20) at the centre."""

    model_config = _STRICT
    kind: Literal["notch"]
    frequency_hz: float = Field(gt=0)
    width_hz: float = Field(gt=0)
    depth_db: float = Field(gt=0)


class LowPassStage(BaseModel):
    """``1 / (s / w + 1)^order`` at ``w = 2 pi frequency_hz``."""

    model_config = _STRICT
    kind: Literal["low_pass"]
    frequency_hz: float = Field(gt=0)
    order: int = Field(1, ge=1, le=8)


Stage = Annotated[Union[PIDStage, LeadLagStage, NotchStage, LowPassStage],
                  Field(discriminator="kind")]  # fmt: skip


class StagesController(BaseModel):
    """The product of ``stages`` (a PID at most once: its derivative acts on the sensor's
    velocity)."""

    model_config = _STRICT
    kind: Literal["stages"]
    stages: list[Stage] = Field(min_length=1, max_length=12)

    def problem(self) -> str | None:
        if sum(st.kind == "pid" for st in self.stages) > 1:
            return "stages: one pid stage at most (two would need the sensor's acceleration)"
        return None


def _trimmed(coefficients: list[float]) -> list[float]:
    """The coefficients without leading zeros."""
    out = list(coefficients)
    while out and out[0] == 0.0:
        out.pop(0)
    return out


Controller = Annotated[
    Union[
        PIDController,
        TransferFunctionController,
        ZeroPoleGainController,
        StateSpaceController,
        StagesController,
    ],  # fmt: skip
    Field(discriminator="kind"),
]


class Digital(BaseModel):
    """The controller run digitally (``rotors.digital``): the sensor sampled ``sample_rate``
    times a second, the output held between samples (a zero-order hold) and applied
    ``delay_samples`` samples after the sample it was computed from (the computation delay)."""

    model_config = _STRICT
    sample_rate: float = Field(gt=0, description="[Hz]")
    delay_samples: int = Field(0, ge=0, le=16, description="whole samples of computation delay")


class CrossAxis(BaseModel):
    """Cross-axis feedback: each axis's control voltage also takes the other axis's sensor,
    ``V_x += K_p z_y + K_d z_y'`` and ``V_y += s (K_p z_x + K_d z_x')``, ``s = -1`` (``skew``:
    it acts on forward and backward whirl with opposite signs, as the cross feedback that
    damps a gyroscopic mode does) or ``+1`` (``symmetric``). A digital controller samples
    it with its own terms (``rotors.digital``)."""

    model_config = _STRICT
    K_p: float = Field(0.0, description="[V/m]")
    K_d: float = Field(0.0, description="[V s/m]")
    sense: Literal["skew", "symmetric"] = "skew"

    @property
    def sign(self) -> float:
        return -1.0 if self.sense == "skew" else 1.0


class Amplifier(BaseModel):
    """The power amplifier between the controller's output and eq. 3's control voltage: its
    output follows the command as a first-order lag of ``bandwidth_hz`` (the current loop's
    bandwidth), and changes at most at ``slew_rate`` [V/s] (the supply voltage against the
    coils' inductance). ``control_limit`` clips the command before it."""

    model_config = _STRICT
    bandwidth_hz: float = Field(gt=0, description="[Hz], first-order")
    slew_rate: Optional[float] = Field(None, gt=0, description="[V/s]; none: unlimited")


class MagneticBearingStation(MagneticBearing):
    """A magnetic bearing at ``position``. Gains are derived as for the paper's bearing
    (``System.gains``: ``w_n``, ``zeta``, ``w_I``) with the mass it carries, its share of the
    rotor's weight by the lever rule (all of it for one bearing), unless ``gains`` gives them."""

    name: str = Field(min_length=1)
    position: float = Field(0.0, description="actuator position [m]")
    sensor_position: Optional[float] = Field(
        None, description="sensor position; default the actuator's"
    )
    gains: Optional[Gains] = None
    controller: Optional[Controller] = None  # None: the PID (``PIDController``)
    digital: Optional[Digital] = None  # None: the controller is continuous (analogue)
    amplifier: Optional[Amplifier] = None  # None: the command is eq. 3's voltage at once
    cross_axis: Optional[CrossAxis] = None  # None: each axis's controller sees its own sensor
    control_limit: Optional[float] = Field(
        None,
        gt=0,
        description="the amplifier's largest |V_c| [V], a current limit (at V0 "
        "one coil's current reaches zero); none: unlimited, the paper's",
    )

    @model_validator(mode="after")
    def _controller(self) -> MagneticBearingStation:
        why = self.controller.problem() if self.controller is not None else None
        if why is not None:
            raise ValueError(f"magnetic bearing {self.name}: controller: {why}")
        return self


class AuxiliaryBearingStation(BaseModel):
    """An auxiliary bearing at ``position`` with the paper's ring, mount and contact."""

    model_config = _STRICT
    name: str = Field(min_length=1)
    position: float = Field(0.0, description="[m]")
    journal_radius: float = Field(15.0e-3, gt=0, description="rotor radius R_r at the bearing [m]")
    bearing: AuxiliaryBearing = AuxiliaryBearing()
    mount: Mount = Mount()
    contact: Contact = Contact()
    thermal: Optional[Thermal] = None  # its lumped thermal network (rotors.thermal); None: none

    @model_validator(mode="after")
    def _race(self) -> AuxiliaryBearingStation:
        if self.bearing.race_inertia > 0 and self.contact.friction_law != "regularized":
            raise ValueError(
                f"auxiliary_bearings.{self.name}.bearing.race_inertia > 0: a turning race needs "
                "contact.friction_law: regularized (the slip, and so the friction, can change sign)"
            )
        return self


class RotorSystem(BaseModel):
    model_config = _STRICT
    rotor: RotorSpec
    unbalances: list[Unbalance] = Field([], max_length=MAX_ITEMS)
    magnetic_bearings: list[MagneticBearingStation] = Field(min_length=1, max_length=MAX_ITEMS)
    auxiliary_bearings: list[AuxiliaryBearingStation] = Field(min_length=1, max_length=MAX_ITEMS)
    environment: Environment = Environment()

    @model_validator(mode="after")
    def _stations(self) -> RotorSystem:
        for kind in ("magnetic_bearings", "auxiliary_bearings"):
            names = [s.name for s in getattr(self, kind)]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"{kind}: duplicate names {dup}; name each station once")
        for aux in self.auxiliary_bearings:
            for mb in self.magnetic_bearings:
                if mb.clearance <= aux.bearing.clearance:
                    raise ValueError(
                        f"magnetic_bearings.{mb.name}.clearance ({mb.clearance:g} m) must exceed "
                        f"auxiliary_bearings.{aux.name}.bearing.clearance "
                        f"({aux.bearing.clearance:g} m), so the auxiliary bearings protect it"
                    )
            if aux.bearing.radius <= aux.bearing.clearance:
                raise ValueError(
                    f"auxiliary_bearings.{aux.name}.bearing.radius must exceed its clearance"
                )
        if self.rotor.kind == "point":
            off = [s.name for s in (*self.magnetic_bearings, *self.auxiliary_bearings)
                   if s.position != 0.0] + [f"unbalances[{i}]" for i, u in enumerate(self.unbalances)
                                            if u.position != 0.0]  # fmt: skip
            if off:
                raise ValueError(
                    f"a point rotor has one station at position 0; {', '.join(off)} lie elsewhere "
                    "(use rotor kind rigid or shaft for stations along the axis)"
                )
        if self.rotor.spin != "constant":
            paper = [
                a.name for a in self.auxiliary_bearings if a.contact.friction_law != "regularized"
            ]
            if paper:
                raise ValueError(
                    f"rotor.spin: {self.rotor.spin} needs contact.friction_law: regularized at "
                    f"every auxiliary bearing (not at {', '.join(paper)}): the paper's law would "
                    "brake the rotor through zero speed"
                )
            if spin_inertia(self) is None:
                raise ValueError(
                    f"rotor.spin: {self.rotor.spin} makes the speed a state; give "
                    "rotor.spin_inertia [kg m^2] (the rotor's own is known for rigid and shaft rotors)"
                )
        rates = sorted({m.digital.sample_rate for m in self.magnetic_bearings if m.digital})
        if len(rates) > 1:
            raise ValueError(
                f"magnetic_bearings: digital controllers sampled at {', '.join(f'{r:g}' for r in rates)}"
                " Hz; give every digital bearing the same sample_rate (one controller clock)"
            )
        if len(self.magnetic_bearings) > 2 and any(m.gains is None for m in self.magnetic_bearings):
            raise ValueError(
                "more than two magnetic bearings: the lever rule cannot share the weight; give "
                "every magnetic_bearings[].gains (K_p, K_d, K_i)"
            )
        return self

    @property
    def spin_state(self) -> bool:
        return self.rotor.spin != "constant"

    @property
    def thermal(self) -> bool:
        """Whether any auxiliary bearing has a thermal network (its temperatures states)."""
        return any(a.thermal is not None for a in self.auxiliary_bearings)

    @property
    def amplifiers(self) -> bool:
        """Whether any magnetic bearing has an amplifier with a bandwidth (its output a state)."""
        return any(m.amplifier is not None for m in self.magnetic_bearings)

    @property
    def races(self) -> bool:
        """Whether any auxiliary bearing's race turns (its speed a state)."""
        return any(a.bearing.race_inertia > 0 for a in self.auxiliary_bearings)

    def positions(self) -> list[float]:
        """Every station's axial position [m]: bearings, sensors and unbalances."""
        out = [s.position for s in self.auxiliary_bearings]
        for m in self.magnetic_bearings:
            out += [m.position, m.position if m.sensor_position is None else m.sensor_position]
        return out + [u.position for u in self.unbalances]


def spin_inertia(system: RotorSystem) -> float | None:
    """The whole rotor's polar moment of inertia [kg m^2] for its spin state: given, or a
    rigid rotor's ``polar_inertia``, or a shaft's sections (rho pi (D^4 - d^4) / 32 per
    length) and disks; None where neither (a point rotor or a ROSS file without it)."""
    r = system.rotor
    if r.spin_inertia is not None:
        return r.spin_inertia
    if r.kind == "rigid":
        return r.polar_inertia
    if r.kind == "shaft":
        rho = r.material.density
        sections = sum(rho * math.pi * (s.outer_diameter**4 - s.inner_diameter**4) / 32 * s.length
                       for s in r.sections)  # fmt: skip
        return sections + sum(d.polar_inertia for d in r.disks)
    return None
