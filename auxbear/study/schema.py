"""The study schema: what a study YAML may contain, checked by pydantic.

A study names a system (Table 1 by default), optional parameter overrides, integration
settings, a list of cases and an optional sweep (a cartesian product applied to every case).
Everything is checked here, before any simulation starts; a problem becomes a one-line
``StudyError``. Units are SI except where a name says otherwise (``beta_deg``).
"""

from __future__ import annotations

import unicodedata
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator

from auxbear.model.actuation import Actuation
from auxbear.model.control import Actuator, Control, Supervisor
from auxbear.model.disturbance import BaseShock
from auxbear.model.system import System
from auxbear.rotors.description import RotorSystem

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
Pair = tuple[float, float]
PARAMETER_SECTIONS = tuple(System.model_fields)
MAX_CASES = 1_000_000  # beyond this, expansion alone would exhaust a laptop's memory


# Where a study names no step: RK4's converged step (MODEL.md), and the adaptive methods'
# sampling interval of the validated fast path (docs/performance.md).
DEFAULT_DT = {"rk4": 2.0e-6, "auto": 2.0e-5}
DEFAULT_SAVE_EVERY = {"rk4": 5, "auto": 1}
DEFAULT_T_END = 0.2  # the paper's Figures 3 to 8 and the built-in map base


class Until(BaseModel):
    """Where a run ends before ``t_end``: one final window after the rotor's spin first falls
    to ``spin_speed`` (a coast-down: ``rotor.spin: free``). Not 0: regularised friction
    brakes the spin to 0 only asymptotically."""

    model_config = _STRICT
    spin_speed: float = Field(
        ge=0, description="[rad/s]: the speed called rest, or any below the start"
    )


class Integration(BaseModel):
    """``rk4``: fixed step ``dt``. Adaptive, to ``rtol``/``atol``: ``dopri5`` (Dormand-Prince
    5(4)), ``adams`` (variable-order Adams-Moulton) and ``auto`` (Dormand-Prince out of contact,
    Adams in contact); ``dt`` is then the interval at which history and final-window
    statistics are sampled."""

    model_config = _STRICT
    method: Literal["rk4", "dopri5", "adams", "auto"] = Field(
        "auto", description="integrator; auto: the fast validated path (docs/performance.md)"
    )
    dt: Optional[float] = Field(
        None,
        gt=0,
        description="step (rk4) or sampling interval (adaptive) [s]; "
        f"default {DEFAULT_DT['rk4']:g} for rk4, {DEFAULT_DT['auto']:g} otherwise",
    )
    rtol: float = Field(1.0e-6, gt=0, lt=1, description="adaptive methods' relative tolerance")
    atol: Optional[float] = Field(
        None, gt=0, description="adaptive absolute tolerance, as a fraction of each state's scale"
    )
    early_exit: bool = Field(False, description="stop once the class cannot change")
    horizon: Literal["asymptotic", "t_end"] = Field(
        "asymptotic",
        description="class by where the trajectory ends up (rubs checked against their "
        "periodic orbit's stability), or by the final window before t_end",
    )
    asymptotic_limit: float = Field(
        30.0, gt=0, description="longest time an unstable rub is followed to its end [s]"
    )
    t_end: float = Field(
        DEFAULT_T_END, gt=0, description=f"[s], default {DEFAULT_T_END:g} (the paper's figures)"
    )
    save_every: Optional[int] = Field(
        None,
        ge=1,
        description="keep every n-th step (rk4) or sample (adaptive) in the history; default "
        "5 for rk4 (10 us), 1 otherwise (20 us)",
    )

    until: Optional[Until] = Field(
        None, description="end the run where the spin reaches a speed; t_end is then a limit"
    )
    history_rows: Optional[int] = Field(
        None,
        ge=16,
        le=100_000_000,
        description="the most rows a case's history keeps: a longer run keeps every other "
        "row each time it fills, so memory stays bounded whatever the duration; none: every "
        "saved row (a run too big for memory is then refused)",
    )

    @model_validator(mode="after")
    def _method_defaults(self) -> Integration:
        kind = "rk4" if self.method == "rk4" else "auto"
        if self.dt is None:
            self.dt = DEFAULT_DT[kind]
        if self.save_every is None:
            self.save_every = DEFAULT_SAVE_EVERY[kind]
        return self


class MetricsSettings(BaseModel):
    model_config = _STRICT
    final_window: float = Field(0.05, gt=0, description="window for final statistics [s]")


class Initial(BaseModel):
    """Initial state. Eq. 15 by default: bearing centred at rest, rotor at ``-c_r`` with
    velocity ``V exp(i beta)``; any part may be given explicitly instead. ``levitated:
    true`` starts on the levitated rotor's steady contact-free orbit at t = 0 (the unbalance
    at its phase phi), the bearing centred at rest: the state a base shock meets."""

    model_config = _STRICT
    levitated: bool = False
    V: Optional[float] = Field(None, ge=0, description="[m/s]")
    beta_deg: Optional[float] = Field(None, description="angle of incidence [deg]")
    rotor_position: Optional[Pair] = Field(None, description="[m], default (-c_r, 0)")
    rotor_velocity: Optional[Pair] = Field(None, description="[m/s]")
    bearing_position: Pair = (0.0, 0.0)
    bearing_velocity: Pair = (0.0, 0.0)
    pid_integral: Pair = (0.0, 0.0)
    shape: Literal["cylindrical", "conical"] = Field(
        "cylindrical",
        description="a rotor description's start at its auxiliary bearings: the same at each "
        "(cylindrical) or tilted about their midpoint (conical, rotors.resolve)",
    )

    @model_validator(mode="after")
    def _velocity_once(self) -> Initial:
        if (self.V is None) != (self.beta_deg is None):
            raise ValueError("give V and beta_deg together (eq. 15), or rotor_velocity")
        if self.V is not None and self.rotor_velocity is not None:
            raise ValueError("give either V and beta_deg or rotor_velocity, not both")
        if self.levitated:
            given = [
                k for k in ("V", "rotor_position", "rotor_velocity") if getattr(self, k) is not None
            ]
            moved = [k for k in ("bearing_position", "bearing_velocity", "pid_integral")
                     if tuple(getattr(self, k)) != (0.0, 0.0)]  # fmt: skip
            if given or moved:
                raise ValueError(
                    f"levitated: true sets the whole state; drop {', '.join(given + moved)}"
                )
        return self


EVENT_KEYS = (
    "mount.damping",
    "mount.stiffness",
    "magnetic_bearing.enabled",
    "magnetic_bearing.F_max",
)


def event_key(key: str) -> str | None:
    """The paper's event key that ``key`` is, by station for a rotor description
    (``auxiliary_bearings.A.mount.damping`` is ``mount.damping``); None if neither."""
    if key in EVENT_KEYS:
        return key
    head, _, rest = key.partition(".")
    _, _, tail = rest.partition(".")
    station = {"auxiliary_bearings": "", "magnetic_bearings": "magnetic_bearing."}.get(head)
    if station is None or not tail:
        return None
    base = station + tail
    ok = base in EVENT_KEYS and (
        base.startswith("magnetic_bearing.") == (head == "magnetic_bearings")
    )
    return base if ok else None


class Event(BaseModel):
    """A change at time ``t``: of the mount (Figure 6: c_b 2500 -> 17500 N s/m), or of the
    magnetic bearing (``magnetic_bearing.enabled: false``, a failure; a lower
    ``magnetic_bearing.F_max``, a loss of force capacity)."""

    model_config = _STRICT
    t: float = Field(ge=0, description="[s]")
    set: dict[str, Union[bool, float]] = Field(min_length=1)

    @field_validator("set")
    @classmethod
    def _keys(cls, values: dict) -> dict:
        for key in values:
            if event_key(key) is None:
                raise ValueError(
                    f"event key '{key}': give one of {', '.join(EVENT_KEYS)}, or on a rotor "
                    "description auxiliary_bearings.<name>.mount.damping|stiffness, "
                    "magnetic_bearings.<name>.enabled|F_max"
                )
        return values

    @model_validator(mode="after")
    def _positive(self) -> Event:
        for key, value in self.set.items():
            key = event_key(key)
            if key == "magnetic_bearing.enabled":
                if not isinstance(value, bool):
                    raise ValueError("magnetic_bearing.enabled takes true or false")
                continue
            if isinstance(value, bool):
                raise ValueError(f"{key} takes a number")
            if value < 0 or (key in ("mount.stiffness", "magnetic_bearing.F_max") and value == 0):
                raise ValueError(f"{key} must be {'>= 0' if key == 'mount.damping' else '> 0'}")
        return self


MAX_NAME = 100  # characters of a study or case name


def check_name_characters(name: str) -> str:
    """Study and case names become HDF5 group names and default file names, so they may
    not hold path separators or control characters (a ``/`` would nest groups and ``..``
    point outside the working folder)."""
    if not name.strip():
        raise ValueError("a name must have visible characters")
    bad = sorted({c for c in name if c in "/\\" or unicodedata.category(c) == "Cc"})
    if bad:
        shown = ", ".join(repr(c) for c in bad)
        raise ValueError(
            f"{name!r} contains {shown}; names may not hold / \\ or control characters"
        )
    if name in (".", ".."):
        raise ValueError(f"{name!r} is not a name; use letters, digits, - or _")
    return name


def check_name(name: str) -> str:
    """A name as a user writes it: its characters, and at most MAX_NAME of them (names a
    sweep or a map generates from it, ``c[V=0.3]``, may be longer)."""
    check_name_characters(name)
    if len(name) > MAX_NAME:
        raise ValueError(f"a name has at most {MAX_NAME} characters (this one {len(name)})")
    return name


Name = Annotated[str, AfterValidator(check_name)]
CaseName = Annotated[str, AfterValidator(check_name_characters)]


class Case(BaseModel):
    model_config = _STRICT
    name: CaseName  # the written names' length is checked by Study
    description: str = ""
    initial: Initial = Initial()
    parameters: dict[str, dict[str, Any]] = {}
    actuation: Union[Actuation, list[Actuation], None] = None
    actuator: Optional[Actuator] = None
    control: Optional[Control] = None
    supervisor: Optional[Supervisor] = None
    events: list[Event] = []
    disturbance: Optional[BaseShock] = None

    def actuations(self) -> list[Actuation]:
        if self.actuation is None:
            return []
        return self.actuation if isinstance(self.actuation, list) else [self.actuation]


class SweepRange(BaseModel):
    """``num`` evenly spaced values from ``start`` to ``stop``, both included."""

    model_config = _STRICT
    start: float
    stop: float
    num: int = Field(ge=1)

    def values(self) -> list[float]:
        return [float(v) for v in np.linspace(self.start, self.stop, self.num)]


class Sequence(BaseModel):
    """Cases run one after another, each from where the case before left its touchdown
    bearings' temperatures, cooled in between (``execution.sequence``): repeated drop tests."""

    model_config = _STRICT
    cooling: float = Field(
        ge=0, description="[s] between two cases: the networks cool with the journal apart"
    )


class Study(BaseModel):
    model_config = _STRICT
    name: Name
    description: str = ""
    system: Union[Literal["paper-table1"], dict, str, RotorSystem] = Field(
        "paper-table1",
        description="paper-table1, a rotor description (rotors.description), or a YAML file "
        "holding one (relative to the study)",
    )
    parameters: dict[str, dict[str, Any]] = {}
    integration: Integration = Field(
        default_factory=Integration,
        description="defaults: method auto, dt 2e-5 s (sampling), rtol 1e-6, t_end 0.2 s",
    )
    metrics: MetricsSettings = MetricsSettings()
    cases: list[Case] = Field(min_length=1)
    sweep: dict[str, Union[SweepRange, list[float]]] = {}
    sequence: Sequence | None = Field(
        None, description="run the cases in order, carrying the bearings' temperatures"
    )

    @model_validator(mode="after")
    def _checks(self) -> Study:
        names = [c.name for c in self.cases]
        for i, name in enumerate(names):
            if len(name) > MAX_NAME:
                raise ValueError(
                    f"cases[{i}].name: a name has at most {MAX_NAME} characters "
                    f"(this one {len(name)})"
                )
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"duplicate case names {dup}; give every case its own name")
        for path, values in self.sweep.items():
            if isinstance(values, list) and not values:
                raise ValueError(f"sweep '{path}' has no values")
            check_path(path)
        if self.metrics.final_window >= self.integration.t_end:
            raise ValueError(
                f"metrics.final_window ({self.metrics.final_window:g} s) must be shorter "
                f"than integration.t_end ({self.integration.t_end:g} s)"
            )
        return self


# --- paths into a case ------------------------------------------------------------------
CASE_SECTIONS = ("initial", "actuation", "actuator", "control", "supervisor", "disturbance")


ROTOR_SECTIONS = ("unbalances", "magnetic_bearings", "auxiliary_bearings")  # and rotor


def check_path(path: str) -> None:
    head, _, rest = path.partition(".")
    heads = CASE_SECTIONS + PARAMETER_SECTIONS + ROTOR_SECTIONS
    if not rest or head not in heads:
        raise ValueError(
            f"sweep path '{path}' must be <section>.<key> with section one of {', '.join(heads)}"
        )
