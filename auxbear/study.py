"""YAML studies: schema, validation and expansion into fully resolved cases.

A study names a system (Table 1 by default), optional parameter overrides, integration
settings, a list of cases and an optional sweep (a cartesian product applied to every case).
Everything is checked here, before any simulation starts; a problem becomes a one-line
``StudyError``. Units are SI except where a name says otherwise (``beta_deg``).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from auxbear.actuation import Actuation, actuation_array
from auxbear.control import Actuator, Control, Supervisor, control_array
from auxbear.errors import StudyError, from_validation_error
from auxbear.kernel import layout as L
from auxbear.kernel.pack import mount_schedule
from auxbear.stability import rk4_step_limit
from auxbear.system import SYSTEMS, System
from auxbear.yamlio import parse_yaml, read_yaml

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
Pair = tuple[float, float]
PARAMETER_SECTIONS = tuple(System.model_fields)
MAX_CASES = 1_000_000  # beyond this, expansion alone would exhaust a laptop's memory


class Integration(BaseModel):
    """``rk4``: fixed step ``dt``. Adaptive, to ``rtol``/``atol``: ``dopri5`` (Dormand-Prince
    5(4)), ``adams`` (variable-order Adams-Moulton) and ``auto`` (Dormand-Prince out of contact,
    Adams in contact); ``dt`` is then the interval at which history and final-window
    statistics are sampled."""

    model_config = _STRICT
    method: Literal["rk4", "dopri5", "adams", "auto"] = "rk4"
    dt: float = Field(2.0e-6, gt=0, description="step (rk4) or sampling interval (adaptive) [s]")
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
    t_end: float = Field(gt=0, description="[s]")
    save_every: int = Field(5, ge=1, description="keep every n-th step in the history")


class MetricsSettings(BaseModel):
    model_config = _STRICT
    final_window: float = Field(0.05, gt=0, description="window for final statistics [s]")


class Initial(BaseModel):
    """Initial state. Eq. 15 by default: bearing centred at rest, rotor at ``-c_r`` with
    velocity ``V exp(i beta)``; any part may be given explicitly instead."""

    model_config = _STRICT
    V: Optional[float] = Field(None, ge=0, description="[m/s]")
    beta_deg: Optional[float] = Field(None, description="angle of incidence [deg]")
    rotor_position: Optional[Pair] = Field(None, description="[m], default (-c_r, 0)")
    rotor_velocity: Optional[Pair] = Field(None, description="[m/s]")
    bearing_position: Pair = (0.0, 0.0)
    bearing_velocity: Pair = (0.0, 0.0)
    pid_integral: Pair = (0.0, 0.0)

    @model_validator(mode="after")
    def _velocity_once(self) -> Initial:
        if (self.V is None) != (self.beta_deg is None):
            raise ValueError("give V and beta_deg together (eq. 15), or rotor_velocity")
        if self.V is not None and self.rotor_velocity is not None:
            raise ValueError("give either V and beta_deg or rotor_velocity, not both")
        return self


class Event(BaseModel):
    """A change of the mount at time ``t`` (e.g. Figure 6: c_b 2500 -> 17500 N s/m)."""

    model_config = _STRICT
    t: float = Field(ge=0, description="[s]")
    set: dict[Literal["mount.damping", "mount.stiffness"], float] = Field(min_length=1)

    @model_validator(mode="after")
    def _positive(self) -> Event:
        for key, value in self.set.items():
            if value < 0 or (key == "mount.stiffness" and value == 0):
                raise ValueError(f"{key} must be {'> 0' if 'stiff' in key else '>= 0'}")
        return self


class Case(BaseModel):
    model_config = _STRICT
    name: str = Field(min_length=1)
    description: str = ""
    initial: Initial = Initial()
    parameters: dict[str, dict[str, Any]] = {}
    actuation: Union[Actuation, list[Actuation], None] = None
    actuator: Optional[Actuator] = None
    control: Optional[Control] = None
    supervisor: Optional[Supervisor] = None
    events: list[Event] = []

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


class Study(BaseModel):
    model_config = _STRICT
    name: str = Field(min_length=1)
    description: str = ""
    system: Literal["paper-table1"] = "paper-table1"
    parameters: dict[str, dict[str, Any]] = {}
    integration: Integration
    metrics: MetricsSettings = MetricsSettings()
    cases: list[Case] = Field(min_length=1)
    sweep: dict[str, Union[SweepRange, list[float]]] = {}

    @model_validator(mode="after")
    def _checks(self) -> Study:
        names = [c.name for c in self.cases]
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
CASE_SECTIONS = ("initial", "actuation", "actuator", "control", "supervisor")


def check_path(path: str) -> None:
    head, _, rest = path.partition(".")
    if not rest or (head not in CASE_SECTIONS and head not in PARAMETER_SECTIONS):
        raise ValueError(
            f"sweep path '{path}' must be <section>.<key> with section one of "
            f"{', '.join(CASE_SECTIONS + PARAMETER_SECTIONS)}"
        )


def set_path(case: dict, path: str, value: float) -> None:
    """Set ``path`` (e.g. ``initial.beta_deg``, ``mount.damping``) in a raw case dict."""
    head, _, rest = path.partition(".")
    if head in ("initial", "actuator", "control", "supervisor"):
        section = case.get(head)
        if head != "initial" and not isinstance(section, dict):
            raise StudyError(
                f"cannot sweep '{path}' in case '{case.get('name')}': the case has no {head} "
                "section to vary; add one"
            )
        case.setdefault(head, {})[rest] = value
    elif head == "actuation":
        act = case.get("actuation")
        if not isinstance(act, dict):
            raise StudyError(
                f"cannot sweep '{path}' in case '{case.get('name')}': it needs exactly one "
                "actuation (a mapping, not a list or nothing)"
            )
        act[rest] = value
    else:
        case.setdefault("parameters", {}).setdefault(head, {})[rest] = value


def label(paths: list[str], values: tuple) -> str:
    short = [p.rsplit(".", 1)[-1] for p in paths]
    names = short if len(set(short)) == len(short) else paths
    return ",".join(f"{n}={v:.10g}" for n, v in zip(names, values, strict=True))


# --- resolution -----------------------------------------------------------------------------
@dataclass(frozen=True)
class ResolvedCase:
    """Everything the kernel needs for one trajectory, plus what the store records."""

    name: str
    system: System
    y0: np.ndarray
    actuation: np.ndarray
    mount: np.ndarray
    ctrl: np.ndarray  # control array (layout.C_*); the supervisor's phase is set at run time
    dt: float
    n_steps: int
    save_every: int
    t_end: float
    method: str
    early_exit: bool
    rtol: float
    atol: Optional[float]
    window_start: float  # final window [window_start, t_end], a whole number of revolutions
    window_mid: float  # splits the window in halves (steadiness test)
    window_revolutions: int  # 0 when the window is shorter than one revolution
    swept: dict[str, float] = field(default_factory=dict)
    definition: dict = field(default_factory=dict)
    index: int = 0  # position in the study's expansion order
    supervisor: Optional[Supervisor] = None
    horizon: str = "asymptotic"  # "asymptotic" or "t_end" (Integration.horizon)
    asymptotic_limit: float = 30.0  # [s]
    early_exit_rub: bool = True  # the early exit may stop at a rub (then checked by its orbit)
    manifold_reuse: bool = False  # transient rubs' ends from their orbit's manifold (big maps)


def merge(base: dict, override: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def build_system(overrides: dict, source: str, prefix: str = "parameters") -> System:
    try:
        return System.model_validate(overrides)
    except ValidationError as e:
        raise from_validation_error(e, System, source, prefix) from None


def check_initial(y0: np.ndarray, system: System, source: str, where: str) -> None:
    """An initial state must be one the model can start from."""
    c_m, c_r = system.magnetic_bearing.clearance, system.bearing.clearance
    if max(abs(y0[L.XR]), abs(y0[L.YR])) >= c_m:
        raise StudyError(
            f"{source}: {where}.initial.rotor_position is at or beyond the magnetic bearing "
            f"clearance c_m = {c_m:g} m; start the rotor inside it"
        )
    gap = math.hypot(y0[L.XR] - y0[L.XB], y0[L.YR] - y0[L.YB]) - c_r
    delta_star = system.hertz().delta_star
    if gap >= delta_star:
        raise StudyError(
            f"{source}: {where}.initial: the rotor starts {gap:.3g} m into the auxiliary bearing, "
            f"beyond the contact law's limit delta* = {delta_star:.3g} m; start it closer in"
        )


def initial_state(initial: Initial, system: System) -> np.ndarray:
    c_r = system.bearing.clearance
    y0 = np.zeros(L.N_STATE)
    y0[[L.XR, L.YR]] = initial.rotor_position or (-c_r, 0.0)
    if initial.V is not None:
        beta = math.radians(initial.beta_deg)
        y0[[L.VXR, L.VYR]] = (initial.V * math.cos(beta), initial.V * math.sin(beta))
    elif initial.rotor_velocity is not None:
        y0[[L.VXR, L.VYR]] = initial.rotor_velocity
    y0[[L.XB, L.YB]] = initial.bearing_position
    y0[[L.VXB, L.VYB]] = initial.bearing_velocity
    y0[[L.IX, L.IY]] = initial.pid_integral
    return y0


def mount_changes(system: System, events: list[Event]) -> list[tuple[float, float, float]]:
    """Cumulative ``(t, c_b, k_b)`` rows: each event keeps what it does not set."""
    c_b, k_b = system.mount.damping, system.mount.stiffness
    rows = []
    for ev in sorted(events, key=lambda e: e.t):
        c_b = ev.set.get("mount.damping", c_b)
        k_b = ev.set.get("mount.stiffness", k_b)
        rows.append((ev.t, c_b, k_b))
    return rows


@functools.lru_cache(maxsize=256)
def cached_step_limit(system: System, mounts: tuple):
    """``stability.rk4_step_limit`` for ``mounts`` ((c_b, k_b), ...), once per system."""
    return rk4_step_limit(system, list(mounts))


def check_step(integ: Integration, system: System, mounts: list, source: str) -> int:
    lim = cached_step_limit(system, tuple(mounts))
    if integ.method == "rk4" and integ.dt > lim.dt_max:
        raise StudyError(
            f"{source}: integration.dt = {integ.dt:g} s is above the RK4 stability limit "
            f"{lim.dt_max:.3g} s of this system's stiffest mode ({lim.stiffest_rate:.3g} rad/s, "
            f"contact mode near 10 kN); use dt <= {lim.dt_max:.2g} s (2e-6 s is converged)"
        )
    n_steps = round(integ.t_end / integ.dt)
    if abs(n_steps * integ.dt - integ.t_end) > 1e-9 * integ.t_end:
        raise StudyError(
            f"{source}: integration.t_end ({integ.t_end:g} s) is not a whole number of "
            f"steps dt = {integ.dt:g} s; choose t_end = n * dt"
        )
    return n_steps


def resolve_case(study: Study, raw_case: dict, source: str, where: str, swept: dict):
    try:
        case = Case.model_validate(raw_case)
    except ValidationError as e:
        raise from_validation_error(e, Case, source, where) from None
    overrides = merge(study.parameters, case.parameters)
    system = build_system(
        overrides, source, f"{where}.parameters" if case.parameters else "parameters"
    )
    changes = mount_changes(system, case.events)
    mounts = [(system.mount.damping, system.mount.stiffness)] + [(c, k) for _, c, k in changes]
    integ = study.integration
    n_steps = check_step(integ, system, mounts, source)
    y0 = initial_state(case.initial, system)
    check_initial(y0, system, source, where)
    if integ.method != "rk4" and case.supervisor is not None:
        raise StudyError(
            f"{source}: {where}.supervisor needs integration.method rk4 (it acts once per "
            "revolution between fixed steps)"
        )
    return ResolvedCase(
        name=case.name,
        system=system,
        y0=y0,
        actuation=actuation_array(case.actuations(), system),
        mount=mount_schedule(system, changes),
        ctrl=control_array(case.actuator, case.control, case.supervisor),
        supervisor=case.supervisor,
        dt=integ.dt,
        n_steps=n_steps,
        save_every=integ.save_every,
        t_end=integ.t_end,
        method=integ.method,
        early_exit=integ.early_exit,
        horizon=integ.horizon,
        asymptotic_limit=integ.asymptotic_limit,
        rtol=integ.rtol,
        atol=integ.atol,
        **final_window(system, integ, study.metrics.final_window),
        swept=swept,
        definition=case.model_dump(mode="json", exclude_defaults=True),
    )


def final_window(system: System, integ: Integration, length: float) -> dict:
    """The last whole number of revolutions within ``length`` seconds of ``t_end``, on the
    step grid (so harmonic sums over it do not leak); the raw length if under a revolution."""
    period = 2 * math.pi / system.rotor.speed
    revs = math.floor(length / period)
    span = revs * period if revs >= 1 else length
    n_win = max(2, round(span / integ.dt))
    start = integ.t_end - n_win * integ.dt
    return {
        "window_start": start,
        "window_mid": start + (n_win // 2) * integ.dt,
        "window_revolutions": revs,
    }


@dataclass
class LoadedStudy:
    study: Study
    text: str  # the YAML as written
    raw: dict
    source: str

    def cases(self) -> list[ResolvedCase]:
        return expand(self)


def load_study_text(text: str, source: str = "<study>") -> LoadedStudy:
    raw = parse_yaml(text, source)
    if not isinstance(raw, dict):
        raise StudyError(f"{source}: a study must be a YAML mapping with name, integration, cases")
    try:
        study = Study.model_validate(raw)
    except ValidationError as e:
        raise from_validation_error(e, Study, source) from None
    if study.system not in SYSTEMS:  # guarded by the schema too; kept for clarity
        raise StudyError(f"{source}: unknown system {study.system!r}")
    build_system(study.parameters, source)  # fail early on a bad override
    return LoadedStudy(study, text, raw, source)


def load_study(path: str | Path) -> LoadedStudy:
    text, _ = read_yaml(path)
    return load_study_text(text, str(path))


def expand(loaded: LoadedStudy, extra_axes: dict[str, list[float]] | None = None):
    """All cases of the study: each case crossed with the sweep (and any ``extra_axes``)."""
    study, source = loaded.study, loaded.source
    axes = {
        p: (v.values() if isinstance(v, SweepRange) else list(v)) for p, v in study.sweep.items()
    }
    axes.update(extra_axes or {})
    paths = list(axes)
    count = len(loaded.raw["cases"]) * math.prod(len(v) for v in axes.values())
    if count > MAX_CASES:
        raise StudyError(
            f"{source}: the study expands to {count} cases, more than {MAX_CASES}; split it, "
            "or use auxbear map with refinement"
        )
    out = []
    for i, raw_case in enumerate(loaded.raw["cases"]):
        for values in itertools.product(*(axes[p] for p in paths)):
            case = copy.deepcopy(raw_case)
            for p, v in zip(paths, values, strict=True):
                set_path(case, p, v)
            if paths:
                case["name"] = f"{raw_case['name']}[{label(paths, values)}]"
            out.append(
                resolve_case(
                    study, case, source, f"cases[{i}]", dict(zip(paths, values, strict=True))
                )
            )
    out = [dataclasses.replace(c, index=i) for i, c in enumerate(out)]
    names = [c.name for c in out]
    if len(set(names)) != len(names):
        raise StudyError(
            f"{source}: sweep values give duplicate case names; space them further apart"
        )
    return out
