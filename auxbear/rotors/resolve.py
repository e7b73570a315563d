"""A study case on a ``RotorSystem`` into the ``ResolvedCase`` the multi-station kernel runs.

Overrides and sweep paths address the description by name: ``auxiliary_bearings.B.mount.
damping``, ``magnetic_bearings.A.w_n``, ``unbalances.0.magnitude``, ``rotor.speed``. They come
as ``parameters: {auxiliary_bearings: {B.mount.damping: 5000}}`` (a sweep writes them so) or
nested (``{auxiliary_bearings: {B: {mount: {damping: 5000}}}}``).

Initial state (eq. 15 at every auxiliary bearing): the rotor touches each bearing at
``-c_r`` (x) moving at ``V exp(i beta)``, the bearings centred at rest. ``shape: conical``
tilts it instead about the midpoint between the first and the last auxiliary bearing: the
first at ``-c_r`` moving at ``V exp(i beta)``, the last mirrored through the pivot.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from auxbear.errors import StudyError, from_validation_error
from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.model.actuation import actuation_array
from auxbear.model.control import control_array
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.model import StationModel

SECTIONS = ("rotor", "unbalances", "magnetic_bearings", "auxiliary_bearings", "environment")


@dataclass(frozen=True)
class StationCase:
    model: StationModel
    actuation: np.ndarray  # (na, rows, 5): each auxiliary bearing's orbits (layout: act)
    ctrl: np.ndarray  # (na, N_CTRL): each auxiliary bearing's control (layout.CTRL)
    mounts: np.ndarray  # (na, rows, N_MOUNT): each auxiliary bearing's mount schedule
    magnetic: np.ndarray  # (nm, rows, N_MOUNT): each magnetic bearing's state schedule


def _flatten(prefix: str, value, out: dict) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}", v, out)
    else:
        out[prefix] = value


def apply_overrides(description: dict, overrides: dict, source: str) -> dict:
    """``description`` (a RotorSystem as a dict) with ``overrides`` applied by path."""
    out = copy.deepcopy(description)
    paths: dict = {}
    for head, value in overrides.items():
        if head not in SECTIONS:
            raise StudyError(
                f"{source}: parameters.{head}: this study's system is a rotor description; "
                f"override one of {', '.join(SECTIONS)} (stations by name, e.g. "
                "auxiliary_bearings.<name>.mount.damping)"
            )
        _flatten(head, value, paths)
    for path, value in paths.items():
        _set(out, path.split("."), value, source, path)
    return out


def _set(node, tokens, value, source, path):
    for i, tok in enumerate(tokens):
        last = i == len(tokens) - 1
        if isinstance(node, list):
            named = [
                k
                for k, item in enumerate(node)
                if isinstance(item, dict) and item.get("name") == tok
            ]
            if named:
                idx = named[0]
            elif tok.isdigit() and int(tok) < len(node):
                idx = int(tok)
            else:
                names = [item.get("name") for item in node if isinstance(item, dict)]
                have = f"names {names}" if any(names) else f"indices 0 to {len(node) - 1}"
                raise StudyError(f"{source}: '{path}': no entry '{tok}' (have {have})")
            if last:
                node[idx] = value
                return
            node = node[idx]
        elif isinstance(node, dict):
            if last:
                node[tok] = value
                return
            if node.get(tok) is None:  # an optional section not given (gains: null)
                node[tok] = {}
            node = node[tok]
        else:
            raise StudyError(f"{source}: '{path}': cannot set inside a value")


def build_rotor_system(description: dict, overrides: dict, source: str, where: str) -> RotorSystem:
    """The description with the overrides, validated, and its model's size checked against
    this machine (``rotors.model_size.check_model_size``) before anything is assembled."""
    from auxbear.rotors.model_size import check_model_size

    try:
        system = RotorSystem.model_validate(apply_overrides(description, overrides, source))
    except ValidationError as e:
        raise from_validation_error(
            e, RotorSystem, source, f"{where}system" if where else "system"
        ) from None
    check_model_size(system, source, where)
    return system


def initial_state(case, model: StationModel, source: str, where: str) -> np.ndarray:
    init = case.initial
    bad = [k for k in ("rotor_position", "rotor_velocity") if getattr(init, k) is not None]
    if (
        bad
        or tuple(init.pid_integral) != (0.0, 0.0)
        or (init.levitated and init.shape != "cylindrical")
    ):
        raise StudyError(
            f"{source}: {where}.initial: a rotor description starts from eq. 15 at its "
            "auxiliary bearings (V, beta_deg, shape) or levitated; rotor_position, "
            "rotor_velocity and pid_integral are for the point rotor (system: paper-table1)"
        )
    if init.levitated:
        from auxbear.rotors.linearised import levitated_state

        return model.set_speeds(levitated_state(model))
    system, phys = model.system, model.physical
    aux = system.auxiliary_bearings
    c_r = aux[0].bearing.clearance
    if init.shape == "cylindrical":
        shape = phys.translation(0.0)
        vshape = phys.translation(math.radians(init.beta_deg or 0.0))
    else:
        if phys.kind == "point" or len(aux) < 2:
            raise StudyError(f"{source}: {where}.initial.shape: conical needs a rigid or shaft "
                             "rotor with two auxiliary bearings")  # fmt: skip
        p_a, p_b = aux[0].position, aux[-1].position
        pivot = 0.5 * (p_a + p_b)
        arm = p_a - pivot
        shape = phys.rigid_tilt(0.0, pivot) / arm
        vshape = phys.rigid_tilt(math.radians(init.beta_deg or 0.0), pivot) / arm
    T, Mp = model.basis.T, phys.M
    project = np.linalg.solve(T.T @ Mp @ T, T.T @ Mp)  # least squares in the mass norm
    off = model.offsets()
    y = np.zeros(off[SL.O_SIZE])
    n = model.size
    y[off[SL.O_Q] : off[SL.O_Q] + n] = project @ (-c_r * shape)
    if init.V is not None:
        y[off[SL.O_V] : off[SL.O_V] + n] = project @ (init.V * vshape)
    ob = off[SL.O_B]
    for b in range(len(aux)):
        o = ob + SL.BEARING_STATE * b
        y[o : o + 2] = init.bearing_position
        y[o + 2 : o + 4] = init.bearing_velocity
    q = y[off[SL.O_Q] : off[SL.O_Q] + n]
    for mb, S in zip(system.magnetic_bearings, model.actuator_out, strict=True):
        if np.abs(S @ q).max() >= mb.clearance:
            raise StudyError(f"{source}: {where}.initial: the rotor starts at or beyond magnetic "
                             f"bearing {mb.name}'s clearance; start it inside")  # fmt: skip
    for b, (a, S) in enumerate(zip(aux, model.aux_out, strict=True)):
        o = ob + SL.BEARING_STATE * b
        gap = math.hypot(*(S @ q - y[o : o + 2])) - a.bearing.clearance
        if gap >= model.bearing_systems[b].hertz().delta_star:
            raise StudyError(f"{source}: {where}.initial: the rotor starts beyond the contact "
                             f"law's limit at auxiliary bearing {a.name}; start it closer in")  # fmt: skip
    return model.outputs_at_command(model.set_speeds(y))


def actuation_rows(case, model: StationModel, source: str, where: str) -> np.ndarray:
    """(na, rows, 5): each bearing's orbit components in the point kernel's rows, padded
    with rows never on."""
    names = [a.name for a in model.system.auxiliary_bearings]
    rows: list[list] = [[] for _ in names]
    for act in case.actuations():
        if act.bearing is None and len(names) > 1:
            raise StudyError(f"{source}: {where}.actuation: name the auxiliary bearing it drives "
                             f"(bearing: one of {names})")  # fmt: skip
        name = act.bearing or names[0]
        if name not in names:
            raise StudyError(f"{source}: {where}.actuation.bearing: no auxiliary bearing "
                             f"'{name}' (have {names})")  # fmt: skip
        b = names.index(name)
        rows[b].append(actuation_array([act], model.bearing_systems[b]))
    per = [np.concatenate(r) if r else np.zeros((0, 5)) for r in rows]
    out = np.full((len(names), max([len(p) for p in per] + [1]), 5), math.inf)
    for b, p in enumerate(per):
        out[b, : len(p)] = p
    return out


def control_rows(case, model: StationModel, source: str, where: str) -> np.ndarray:
    """(na, N_CTRL): the case's actuator, closed-loop law and supervisor at every auxiliary
    bearing, each on its own station; the supervisor's orbit is phased from the (first)
    unbalance's true phase (an estimated one replaces it when the case runs:
    ``rotors.simulate.supervisor_rows``)."""
    sup = case.supervisor
    row = control_array(case.actuator, case.control, sup)
    rows = np.tile(row, (len(model.bearing_systems), 1))
    if sup is not None:
        for b, s in enumerate(model.bearing_systems):
            rows[b, L.C_SUP_PHASE] = math.radians(
                s.rotor.unbalance_phase_deg + sup.phase_error_deg + sup.phase_deg
            )
    return rows


def schedules(case, model: StationModel, source: str, where: str):
    """Each auxiliary bearing's mount schedule and each magnetic bearing's state schedule
    (``layout.MOUNT`` rows, ``kernel.pack.mount_schedule``) from the case's events, keyed by
    station: ``auxiliary_bearings.<name>.mount.damping``, ``magnetic_bearings.<name>.enabled``."""
    from auxbear.kernel.pack import mount_schedule
    from auxbear.study.schema import event_key

    system = model.system
    groups = {"auxiliary_bearings": [a.name for a in system.auxiliary_bearings],
              "magnetic_bearings": [m.name for m in system.magnetic_bearings]}  # fmt: skip
    changes = {(head, n): [] for head, names in groups.items() for n in names}
    for ev in sorted(case.events, key=lambda e: e.t):
        per: dict = {}
        for key, value in ev.set.items():
            head, _, rest = key.partition(".")
            name = rest.partition(".")[0]
            if head not in groups:
                raise StudyError(f"{source}: {where}.events: '{key}' names no station; on a rotor "
                                 "description write auxiliary_bearings.<name>.mount.damping or "
                                 "magnetic_bearings.<name>.enabled")  # fmt: skip
            if name not in groups[head]:
                raise StudyError(f"{source}: {where}.events: '{key}': no {head} '{name}' "
                                 f"(have {groups[head]})")  # fmt: skip
            per.setdefault((head, name), {})[event_key(key)] = value
        for station, values in per.items():
            changes[station].append((ev.t, values))

    def padded(rows):
        out = np.full((len(rows), max(len(r) for r in rows), rows[0].shape[1]), np.inf)
        for i, r in enumerate(rows):
            out[i, : len(r)] = r
        return out

    mounts = [mount_schedule(s, changes[("auxiliary_bearings", a.name)])
              for s, a in zip(model.bearing_systems, system.auxiliary_bearings, strict=True)]  # fmt: skip
    magnetic = []
    for k, mb in enumerate(system.magnetic_bearings):
        rows = mount_schedule(model.magnet_systems[k], changes[("magnetic_bearings", mb.name)])
        magnetic.append(rows)
    return padded(mounts), padded(magnetic)


def stiffest_mounts(system: RotorSystem, mounts: np.ndarray) -> RotorSystem:
    """``system`` with each auxiliary bearing's stiffest and most damped scheduled mount at
    once: the RK4 step that is stable for it is stable for every mount the events set."""
    bearings = []
    for a, rows in zip(system.auxiliary_bearings, mounts, strict=True):
        rows = rows[rows[:, L.M_T_FROM] < math.inf]  # the padding rows are never in force
        mount = {
            "stiffness": float(rows[:, L.M_K_B].max()),
            "damping": float(rows[:, L.M_C_B].max()),
        }
        bearings.append(a.model_copy(update={"mount": a.mount.model_copy(update=mount)}))
    return system.model_copy(update={"auxiliary_bearings": bearings})


def check_rk4_step(model: StationModel, dt: float, source: str) -> None:
    from auxbear.rotors.linearised import rk4_limit

    lim = rk4_limit(model)
    if dt > lim.dt_max:
        raise StudyError(
            f"{source}: integration.dt = {dt:g} s is above the RK4 stability limit "
            f"{lim.dt_max:.3g} s of this rotor's stiffest mode ({lim.stiffest_rate:.3g} rad/s, "
            f"with contact); use dt <= {lim.dt_max:.2g} s or keep fewer shaft modes"
        )
