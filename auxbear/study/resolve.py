"""Resolution: one raw case of a study, with its overrides and sweep values, into the
``ResolvedCase`` the kernel runs. Every physical check that needs the whole system is here."""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from pydantic import ValidationError

from auxbear.errors import StudyError, from_validation_error
from auxbear.kernel import layout as L
from auxbear.kernel.pack import mount_schedule
from auxbear.model.actuation import actuation_array
from auxbear.model.control import Supervisor, control_array
from auxbear.model.disturbance import BaseShock
from auxbear.model.stability import rk4_step_limit
from auxbear.model.system import System
from auxbear.study.schema import EVENT_KEYS, Case, Event, Initial, Integration, Study


# --- paths into a case ---------------------------------------------------------------------
def set_path(case: dict, path: str, value: float) -> None:
    """Set ``path`` (e.g. ``initial.beta_deg``, ``mount.damping``) in a raw case dict."""
    head, _, rest = path.partition(".")
    if head in ("initial", "actuator", "control", "supervisor", "disturbance"):
        section = case.get(head)
        if head != "initial" and not isinstance(section, dict):
            raise StudyError(
                f"cannot sweep '{path}' in case '{case.get('name')}': the case has no {head} "
                "section to vary; add one"
            )
        case.setdefault(head, {})[rest] = value
    elif head == "actuation" and isinstance(case.get("actuation"), list):
        # several orbits (one per auxiliary bearing): actuation.<bearing name or index>.<key>
        which, _, key = rest.partition(".")
        acts = case["actuation"]
        found = [a for a in acts if isinstance(a, dict) and a.get("bearing") == which]
        if not found and which.isdigit() and int(which) < len(acts):
            found = [acts[int(which)]]
        if not found or not key:
            raise StudyError(
                f"cannot sweep '{path}' in case '{case.get('name')}': with several actuations "
                "give actuation.<bearing name or index>.<key>"
            )
        found[0][key] = value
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
    until_spin: Optional[float] = None  # [rad/s]: the run ends a final window after the spin
    # first falls to it (integration.until); None: at t_end
    history_rows: Optional[int] = None  # the most rows of history kept (None: every saved one)
    manifold_reuse: bool = False  # transient rubs' ends from their orbit's manifold (big maps)
    defer_follow_on: bool = False  # a transient rub's follow-on left to the caller (a map's
    # parent: attractors.asymptotic.follow_on), so each manifold is built once
    shock: Optional[BaseShock] = None  # a base shock (model.disturbance)
    levitated: bool = False  # y0 is the steady orbit's linear guess; simulate refines it
    stations: Optional[object] = None  # rotors.resolve.StationCase: a rotor description's
    # model and actuation (y0 is then in kernel.station_layout; system is its first bearing)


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
    if initial.levitated:  # the linearised orbit; execution.levitated refines it
        from auxbear.model.linear import steady_state

        return steady_state(system)
    y0[[L.XR, L.YR]] = initial.rotor_position or (-c_r, 0.0)
    if initial.V is not None:
        beta = math.radians(initial.beta_deg)
        y0[[L.VXR, L.VYR]] = (initial.V * math.cos(beta), initial.V * math.sin(beta))
    elif initial.rotor_velocity is not None:
        y0[[L.VXR, L.VYR]] = initial.rotor_velocity
    y0[[L.XB, L.YB]] = initial.bearing_position
    y0[[L.VXB, L.VYB]] = initial.bearing_velocity
    y0[[L.IX, L.IY]] = initial.pid_integral
    y0[L.SPIN] = system.rotor.speed
    return y0


def speeds_fixed(system) -> bool:
    """Whether rotor and race speeds are fixed, so the forced system can have periodic
    orbits (the asymptotic horizon); a spinning-down rotor or a race spinning up has none,
    and its class is that of the final window before t_end. ``system``: the paper's
    ``System`` or a ``RotorSystem`` description (any of its races)."""
    if hasattr(system, "auxiliary_bearings"):  # a heating bearing drifts: no orbit either
        return not (system.spin_state or system.races or system.thermal)
    return system.rotor.spin == "constant" and system.bearing.race_inertia == 0


def mount_changes(system: System, events: list[Event]) -> list[tuple[float, dict]]:
    """``(t, {path: value})`` per event, in time order (``kernel.pack.mount_schedule``
    makes them cumulative)."""
    return [(ev.t, dict(ev.set)) for ev in sorted(events, key=lambda e: e.t)]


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
    return check_step_count(integ, source)


MAX_STEPS = 10**13  # RK4 steps or adaptive samples: at 1 us a step, four months of work


def check_step_count(integ: Integration, source: str) -> int:
    ratio = integ.t_end / integ.dt
    if not ratio <= MAX_STEPS:  # also inf, where t_end / dt overflows
        raise StudyError(
            f"{source}: integration.t_end / dt = {ratio:.3g} steps, more than {MAX_STEPS:.0e} "
            "any run could finish; shorten t_end or raise dt"
        )
    n_steps = round(ratio)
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
    if not isinstance(study.system, str):
        return resolve_station_case(study, case, source, where, swept)
    station_events = [k for ev in case.events for k in ev.set if k not in EVENT_KEYS]
    if station_events:
        raise StudyError(
            f"{source}: {where}.events: '{station_events[0]}' names a station; the paper's "
            f"system takes {', '.join(EVENT_KEYS)}"
        )
    if case.initial.shape != "cylindrical" or any(a.bearing for a in case.actuations()):
        raise StudyError(
            f"{source}: {where}: initial.shape and actuation.bearing are for rotor descriptions "
            "(system: a mapping); the paper's point rotor has one station"
        )
    overrides = merge(study.parameters, case.parameters)
    system = build_system(
        overrides, source, f"{where}.parameters" if case.parameters else "parameters"
    )
    check_turning(system.rotor.speed, source, where)
    check_until(study.integration, system.rotor, source)
    if system.bearing.kind == "ball":
        raise StudyError(f"{source}: {where}: bearing.kind ball is for rotor descriptions; the "
                         "paper's kernel has its ring (write the rotor as system: {rotor: {kind: "
                         "point}, ...})")  # fmt: skip
    changes = mount_changes(system, case.events)
    schedule = mount_schedule(system, changes)
    mounts = [(row[L.M_C_B], row[L.M_K_B]) for row in schedule]
    integ = study.integration
    n_steps = check_step(integ, system, mounts, source)
    y0 = initial_state(case.initial, system)
    check_initial(y0, system, source, where)
    if case.supervisor is not None and system.rotor.spin != "constant":
        raise StudyError(
            f"{source}: {where}.supervisor decides at revolutions of a constant speed; it "
            "cannot run with rotor.spin free or driven"
        )
    if case.disturbance is not None and case.disturbance.end >= integ.t_end:
        raise StudyError(
            f"{source}: {where}.disturbance ends at {case.disturbance.end:g} s, not before "
            f"integration.t_end ({integ.t_end:g} s); start it earlier or run longer"
        )
    return ResolvedCase(
        name=case.name,
        system=system,
        y0=y0,
        actuation=actuation_array(case.actuations(), system),
        mount=schedule,
        ctrl=control_array(case.actuator, case.control, case.supervisor),
        supervisor=case.supervisor,
        early_exit=integ.early_exit,
        horizon=integ.horizon if speeds_fixed(system) else "t_end",
        **common_fields(study, case, system, n_steps, swept),
        shock=case.disturbance,
        levitated=case.initial.levitated,
    )


def check_turning(speed: float, source: str, where: str) -> None:
    """A time run needs the rotor turning: its revolution sets the final window, the early
    exit's statistics, the supervisor's decisions and the orbit check. At rest the model is
    still whole for ``auxbear modes``; a start from rest is refused here in one line."""
    if speed <= 0:
        raise StudyError(
            f"{source}: {where}: rotor.speed is 0; a run needs a turning rotor (revolutions "
            "set its final window, early exit and orbit check), so give a speed > 0 "
            "(auxbear modes takes 0, the rotor at rest)"
        )


def check_until(integ: Integration, rotor, source: str) -> None:
    """``integration.until`` needs a speed that can fall to it: a free (or driven) spin
    starting above it, not a driven rotor told to stop (its drive turns it at rest), and not
    0 itself, which a spin braked by regularised friction only approaches."""
    if integ.until is None:
        return
    target = integ.until.spin_speed
    where = f"{source}: integration.until.spin_speed ({target:g} rad/s)"
    if rotor.spin == "constant":
        raise StudyError(f"{where}: the rotor's speed is constant (rotor.spin: constant) and "
                         "never falls; give rotor.spin: free for a coast-down")  # fmt: skip
    if rotor.spin == "driven" and target == 0.0 and rotor.drive_torque >= 0.0:
        raise StudyError(f"{where}: a driven rotor (drive_torque {rotor.drive_torque:g} N m) "
                         "never comes to rest; give rotor.spin: free, or a speed above 0")  # fmt: skip
    if target == 0.0:
        raise StudyError(f"{where}: under the regularized friction law (every spin state has "
                         "it) the friction vanishes with the slip, so the spin falls to 0 only "
                         "asymptotically; give the speed you call rest (e.g. 1 rad/s)")  # fmt: skip
    if target >= rotor.speed:
        raise StudyError(f"{where}: the rotor starts at {rotor.speed:g} rad/s, at or below it; "
                         "give a speed below rotor.speed")  # fmt: skip
    if rotor.rundown_speed is not None and rotor.rundown_speed != target:
        raise StudyError(f"{where}: rotor.rundown_speed ({rotor.rundown_speed:g} rad/s) differs; "
                         "the run-down time is the time until's speed is reached: give one")  # fmt: skip


def common_fields(study: Study, case: Case, system: System, n_steps: int, swept: dict) -> dict:
    """The ``ResolvedCase`` fields every kind of system fills alike: integration as asked,
    the final window, what the store records."""
    integ = study.integration
    return {
        "dt": integ.dt,
        "n_steps": n_steps,
        "save_every": integ.save_every,
        "t_end": integ.t_end,
        "method": integ.method,
        "asymptotic_limit": integ.asymptotic_limit,
        "until_spin": integ.until.spin_speed if integ.until is not None else None,
        "history_rows": None
        if integ.history_rows is None
        else integ.history_rows - integ.history_rows % 2,  # halves evenly
        "rtol": integ.rtol,
        "atol": integ.atol,
        **final_window(system, integ, study.metrics.final_window),
        "swept": swept,
        "definition": case.model_dump(mode="json", exclude_defaults=True),
    }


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


_STEP_CHECKED: dict = {}  # (system JSON, dt) already checked against the RK4 limit
STEP_CHECKS_KEPT = 256  # the oldest forgotten first (a map over a system axis has a key a value)


def resolve_station_case(study: Study, case: Case, source: str, where: str, swept: dict):
    """A case on a rotor description (``rotors``): the multi-station kernel with the study's
    method, early exit and horizon."""
    from auxbear.rotors import resolve as R
    from auxbear.rotors.model import station_model

    overrides = merge(study.parameters, case.parameters)
    described = R.build_rotor_system(
        study.system.model_dump(mode="json"), overrides, source,
        f"{where}.parameters: " if case.parameters else "",
    )  # fmt: skip
    check_turning(described.rotor.speed, source, where)
    check_until(study.integration, described.rotor, source)
    model = station_model(described)
    from auxbear.rotors.loop_stability import check_controllers

    check_controllers(model, source)
    integ = study.integration
    mounts, magnetic = R.schedules(case, model, source, where)
    stiffest = R.stiffest_mounts(described, mounts)
    checks = {described.model_dump_json(): described, stiffest.model_dump_json(): stiffest}
    for text, checked in checks.items():
        if integ.method == "rk4" and (text, integ.dt) not in _STEP_CHECKED:
            R.check_rk4_step(station_model(checked), integ.dt, source)
            _STEP_CHECKED[text, integ.dt] = True
            if len(_STEP_CHECKED) > STEP_CHECKS_KEPT:  # dicts keep insertion order
                del _STEP_CHECKED[next(iter(_STEP_CHECKED))]
    n_steps = check_step_count(integ, source)
    system = model.bearing_systems[0]
    return ResolvedCase(
        name=case.name,
        system=system,
        y0=R.initial_state(case, model, source, where),
        actuation=np.zeros((0, 5)),
        mount=mount_schedule(system),
        ctrl=control_array(None, None, None),
        early_exit=integ.early_exit,
        horizon=integ.horizon if speeds_fixed(described) else "t_end",
        **common_fields(study, case, system, n_steps, swept),
        supervisor=case.supervisor,
        levitated=case.initial.levitated,  # y0: the linearised orbit, refined before the run
        shock=case.disturbance,
        stations=check_ball_bearings(
            R.StationCase(
                model,
                R.actuation_rows(case, model, source, where),
                R.control_rows(case, model, source, where),
                mounts,
                magnetic,
            ),
            f"{source}: {where}",
        ),
    )


def check_ball_bearings(stations, where: str):
    """``stations``, unless a ball bearing (``bearing.kind: ball``) is actuated: its inner
    race rides on its balls, not on a mount an actuator moves."""
    for b, a in enumerate(stations.model.system.auxiliary_bearings):
        actuated = (stations.ctrl[b, L.C_LAW] != 0.0 or stations.ctrl[b, L.C_SUP] != 0.0
                    or np.isfinite(stations.actuation[b, :, L.ACT_ON]).any())  # fmt: skip
        if a.bearing.kind == "ball" and actuated:
            raise StudyError(f"{where}: auxiliary bearing {a.name} is a ball bearing (its inner "
                             "race rides on its balls) and cannot be actuated; actuate a ring "
                             "(bearing.kind: ring)")  # fmt: skip
    return stations
