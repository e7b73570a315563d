"""``auxbear continue``: a case's periodic orbit continued over a study path.

The case is resolved again at every parameter value (so derived constants, gains and the
actuator's feed-forward follow, exactly as in a sweep), its schedules moved so that the
orbit's period boundary t0 is t = 0 (``asymptotic.shifted``). Every breakpoint then lies in
the past and the forcing phase at t = 0 is the unbalance phase for any speed, so the
stroboscopic map from t = 0 is the one to continue even where the period changes.

The branch ends at grazing: where the orbit's contact fraction leaves 1 (contact is lost
somewhere on the orbit) or leaves 0 (contact begins). The map is not smooth across that
point (the contact force's second derivative jumps), so the branch is stopped and the
reason given, not continued through.

Branch files (``file_kind = "branch"``)::

    /           attrs: param (study path), bifurcations (JSON list), stop, study_yaml, case,
                provenance
    /branch/<param>          (n,)  the parameter along the branch (dimension scale)
    /branch/state            (n, N_STATE) the orbit's state at t0
    /branch/mean_contact_force (n,) [N], contact_fraction (n,), max_rotor_radius (n,) [m],
    /branch/sync_amplitude (n,) [m], sync_phase_lag_deg (n,), stable (n,) 0/1,
    /branch/max_multiplier (n,), floquet_multipliers (n, k, 2) [re, im]
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np

from auxbear.attractors.continuation import MapPoint, MapProblem, continue_branch
from auxbear.attractors.periodic import (
    DEFAULT_MAX_DT,
    bearing_controls,
    periodic_system,
    supervised,
    supervisors_as_at_end,
    switching_supervisor,
)
from auxbear.errors import StudyError
from auxbear.kernel import layout as L

INFO_KEYS = (
    "mean_contact_force",
    "contact_fraction",
    "max_rotor_radius",
    "sync_amplitude",
    "sync_phase_lag_deg",
)
P_STEP = 1e-7  # finite-difference step in the parameter, relative to its scale
PARAMETER = "parameter"  # a point's info: the parameter's value there


class RotorBranch(MapProblem):
    """The orbit of ``raw_case`` (a case mapping of ``loaded``) over study path ``path``."""

    def __init__(self, loaded, raw_case, where, path, t0: float, p0: float, p_scale: float,
                 supervisors_on=None):  # fmt: skip
        self.loaded, self.raw, self.where, self.path, self.t0 = loaded, raw_case, where, path, t0
        self.p_scale = p_scale
        # a supervised rub's: each supervisor's orbit as it stood, no longer deciding
        self.supervisors_on = supervisors_on
        self._systems: dict = {}  # p -> (the case as resolved there, its periodic system)
        self._failure = ""
        ps = self.system_at(p0)
        self.active = ps.active
        self.template = np.zeros(ps.model.size)
        self.scales = ps.scales[ps.active]

    def system_at(self, p: float):
        return self._at(p)[1]

    def _at(self, p: float):
        if p not in self._systems:
            from auxbear.attractors.periodic import shifted
            from auxbear.study import resolve_case, set_path

            raw = copy.deepcopy(self.raw)
            set_path(raw, self.path, p)
            case = resolve_case(self.loaded.study, raw, self.loaded.source, self.where, {})
            frozen = case
            if self.supervisors_on is not None:  # phased as each supervisor would phase it at p
                frozen = supervisors_as_at_end(case, self.supervisors_on, deciding=False)
            if len(self._systems) > 64:
                self._systems.clear()
            self._systems[p] = (case, periodic_system(shifted(frozen, self.t0), t_from=0.0))
        return self._systems[p]

    def full(self, x_active: np.ndarray) -> np.ndarray:
        y = self.template.copy()
        y[self.active] = x_active
        return y

    def evaluate(self, x, p, jacobian=True):
        from auxbear.attractors.shooting import monodromy, orbit_statistics

        self._failure = ""
        try:
            ps = self.system_at(p)
            hp = P_STEP * self.p_scale
            ps_h = self.system_at(p + hp)
        except StudyError as e:  # the parameter left its valid range (a negative damping)
            self._failure = f"{self.path} left its valid range near {p:.4g}: {e}"
            return None
        if not np.array_equal(ps.active, self.active):
            self._failure = f"the set of states that feed back changes at {self.path} = {p:.4g}"
            return None
        y = self.full(x)
        Y, stats, status = ps.flow(y, 0.0)
        jac_x, base = monodromy(ps, y, 0.0) if status == L.STATUS_OK else (None, None)
        Yp, _, sp = ps_h.flow(y, 0.0, coarse=True)
        if jac_x is None or sp != L.STATUS_OK:
            return None
        # dPhi/dp differences the coarse maps at p and p + hp, at one number of steps
        if ps_h.jacobian_steps != ps.jacobian_steps:
            nh = ps_h.jacobian_steps
            base = ps.flow(y, 0.0, n_steps=nh, dt=ps.period / nh)[0][0]
        act = self.active
        jac_p = (Yp[0, act] - base[act]) / hp
        info = {**orbit_statistics(stats[0], ps), PARAMETER: p}
        return MapPoint(Y[0, act], jac_x, jac_p, info)

    def failure(self) -> str:
        return self._failure

    def stop_reason(self, prev: dict, this: dict) -> str:
        if self.supervisors_on is not None:  # the branch is the supervised system's only here
            case = self._at(this[PARAMETER])[0]  # the supervisors' settings at this point
            keys = [key for key, _ in bearing_controls(case)]
            why = switching_supervisor(
                case, self.supervisors_on, [this[f"{k}contact_fraction"] for k in keys]
            )
            if why:
                return f"on this orbit {why}, so the branch leaves the supervised system"
        a, b = prev["contact_fraction"], this["contact_fraction"]
        if a == 1.0 and b < 1.0:
            return (
                "grazing: the orbit loses contact during part of its period (contact fraction < 1)"
            )
        if a == 0.0 and b > 0.0:
            return "grazing: the contact-free orbit touches the auxiliary bearing"
        return ""


MAX_POINTS = 10_000  # a branch of the paper's system is traced in under 400


def check_steps(kw: dict, start: float, stop: float) -> None:
    """The continuation's arclength steps and point count, in one line each if unusable."""
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise StudyError(f"--param: start and stop must be finite (got {start:g}:{stop:g})")
    step, max_step = kw.get("step", 0.02), kw.get("max_step", 0.1)
    for name, value in (("--step", step), ("--max-step", max_step)):
        if not (math.isfinite(value) and 0 < value <= 1):
            raise StudyError(f"{name} {value:g}: an arclength in scales, 0 < step <= 1")
    if step > max_step:
        raise StudyError(f"--step {step:g} is above --max-step {max_step:g}; lower it")
    points = kw.get("max_points", 400)
    if not 2 <= points <= MAX_POINTS:
        raise StudyError(f"--max-points {points}: give 2 to {MAX_POINTS}")


def continue_case(loaded, case_name: str | None, path: str, start: float, stop: float, **kw):
    """Run the case at ``path = start``, shoot for its orbit, continue it to ``stop``.
    Returns ``(problem, branch)``."""
    import dataclasses

    from auxbear.attractors.asymptotic import rub_check, supervisors_at_end
    from auxbear.execution.simulate import integrate
    from auxbear.study import check_path, resolve_case, set_path

    try:
        check_path(path)
    except ValueError as e:
        raise StudyError(f"--param: {str(e).replace('sweep path', 'path')}") from None
    check_steps(kw, start, stop)
    names = [c["name"] for c in loaded.raw["cases"]]
    k = 0 if case_name is None else (names.index(case_name) if case_name in names else -1)
    if k < 0:
        raise StudyError(f"--case {case_name}: no such case; cases: {', '.join(names)}")
    raw = copy.deepcopy(loaded.raw["cases"][k])
    set_path(raw, path, start)
    where = f"cases[{k}]"
    case = resolve_case(loaded.study, raw, loaded.source, where, {})
    case = dataclasses.replace(case, early_exit=False, save_every=case.n_steps)
    result = integrate(case)
    # a supervised rub's orbit has each supervisor as it stood at the end (rub_check)
    check = rub_check(case, result, max_dt=DEFAULT_MAX_DT)  # the branch's step
    on = supervisors_at_end(case, result.metrics) if supervised(case) else None
    if not check.found:
        raise StudyError(
            f"case {case.name}: no periodic orbit at {path} = {start:g} "
            f"({check.reason or 'Newton shooting did not converge'})"
        )
    scale = abs(stop - start) or abs(start) or 1.0
    problem = RotorBranch(loaded, raw, where, path, check.orbit.t0, start, scale, on)
    x0 = check.orbit.state[problem.active]
    branch = continue_branch(problem, x0, start, stop, **kw)
    return problem, branch


def branch_summary(problem, branch) -> dict:
    return {
        "param": problem.path,
        "points": len(branch.p),
        "stop": branch.stop,
        "bifurcations": [
            {k: (float(v) if k == "p" else v) for k, v in b.items()} for b in branch.bifurcations
        ],
        "branch": [
            {
                "p": float(p),
                **{k: float(info[k]) for k in INFO_KEYS},
                "max_multiplier": float(np.max(np.abs(m))),
                "stable": bool(np.max(np.abs(m)) < 1.0),
            }
            for p, info, m in zip(branch.p, branch.info, branch.multipliers, strict=True)
        ],
    }


def write_branch(path: Path, problem, branch, root: dict) -> Path:
    import h5py

    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    summary = branch_summary(problem, branch)
    with h5py.File(partial, "w") as h5:
        for k, v in root.items():
            h5.attrs[k] = v
        h5.attrs["file_kind"] = "branch"
        h5.attrs["param"] = problem.path
        h5.attrs["stop"] = branch.stop
        h5.attrs["bifurcations"] = json.dumps(summary["bifurcations"])
        g = h5.create_group("branch")
        scale = g.create_dataset(problem.path, data=np.array(branch.p))
        scale.make_scale(problem.path)
        states = np.array([problem.full(x) for x in branch.x])
        g.create_dataset("state", data=states)
        for key in INFO_KEYS:
            ds = g.create_dataset(key, data=np.array([i[key] for i in branch.info]))
            ds.dims[0].attach_scale(scale)
        mults = np.array(branch.multipliers)
        g.create_dataset("floquet_multipliers", data=np.stack([mults.real, mults.imag], -1))
        g.create_dataset("max_multiplier", data=np.abs(mults).max(axis=1))
        g.create_dataset("stable", data=branch.stable.astype(np.uint8))
    partial.replace(path)
    return path
