"""``auxbear orbit``: a case's periodic orbit from its trajectory, as JSON and in HDF5.

Orbit files (``file_kind = "orbit"``)::

    /                 attrs: the summary (JSON keys of ``auxbear orbit --json``) and provenance
    /orbit/state      (N,)           the orbit's state at t0, in the case's layout (the paper's
                                     rotor: x_r, y_r, x_r', ...; a description:
                                     kernel.station_layout)
    /orbit/t          (n,)    [s]    one period from t0, every RK4 step of the shooting map
    /orbit/rotor      (n, 2)  [m]    rotor centre over that period; a description: (n, na, 2),
                                     at each auxiliary bearing (attrs ``bearings``: names)
    /orbit/bearing    (n, 2)  [m]    auxiliary bearing centre; a description: (n, na, 2)
    /orbit/contact_force (n,) [N]    a description: (n, na)
    /orbit/monodromy  (k, k)         Jacobian of the map over the active states (SI)
    /orbit/active_states (k,)        their indices in the state vector
    /orbit/floquet_multipliers (N, 2)  [re, im], largest modulus first; trivial last
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from auxbear.attractors.asymptotic import rub_check
from auxbear.attractors.kernel_model import bearing_tracks
from auxbear.attractors.periodic import DEFAULT_MAX_DT
from auxbear.errors import StudyError


def case_orbit(loaded, case_name: str | None, periods: int = 1, case=None):
    """Run the case (its own method, to its t_end) and shoot for the orbit it settles on.
    Returns ``(summary dict, OrbitCheck)``."""
    import dataclasses

    from auxbear.execution.simulate import integrate

    if case is None:
        cases = loaded.cases()
        names = [c.name for c in cases]
        if case_name is None:
            case = cases[0]
        elif case_name in names:
            case = cases[names.index(case_name)]
        else:
            raise StudyError(f"--case {case_name}: no such case; cases: {', '.join(names[:20])}")
    # the trajectory only brings the state near the orbit: no early exit, two saved rows
    case = dataclasses.replace(case, early_exit=False, save_every=case.n_steps)
    result = integrate(case)
    if result.metrics["status"] != "ok":
        raise StudyError(
            f"case {case.name}: the trajectory diverged ({result.metrics['status_reason']}) "
            f"at t = {result.metrics['status_time']:g} s, so it settles on no orbit"
        )
    check = rub_check(case, result, periods, max_dt=DEFAULT_MAX_DT)  # the orbit to 2 us
    if check.orbit is None:
        raise StudyError(f"case {case.name}: {check.reason}")
    summary = check.orbit.summary()
    summary["outcome_at_t_end"] = result.metrics["outcome"]
    summary["trajectory_distance"] = check.distance
    if check.found and not check.orbit.floquet.stable:
        summary["escape_time_estimate"] = check.metrics()["escape_time_estimate"]
    return summary, check


TABLE_KEYS = (
    "case",
    "outcome_at_t_end",
    "converged",
    "mean_contact_force",
    "contact_fraction",
    "max_multiplier",
    "growth_rate",
    "stable",
)


def orbit_table(loaded, periods: int = 1) -> list[dict]:
    """One row per case of the study (``auxbear orbit --all``); a case whose orbit cannot
    be had gets its reason instead."""
    rows = []
    for case in loaded.cases():
        try:
            summary, _ = case_orbit(loaded, None, periods, case=case)
            rows.append({k: summary.get(k) for k in TABLE_KEYS} | {"swept": case.swept})
        except StudyError as e:
            rows.append({"case": case.name, "error": str(e), "swept": case.swept})
    return rows


def one_period(orbit):
    """The orbit sampled at every RK4 step over one period: ``(t, states, contact_force)``,
    the force (k,) at the one bearing of the paper's rotor, else (k, bearings)."""
    from auxbear.kernel.flow import F_FORCE_SUM

    ps = orbit.system
    n = ps.n_steps
    t = orbit.t0 + ps.dt * np.arange(n + 1)
    states = np.empty((n + 1, ps.model.size))
    fc = np.empty((n + 1, len(ps.model.bearings)))
    y = orbit.state.copy()
    for i in range(n + 1):  # one step's left-point force sum is the force where it starts
        states[i] = y
        Y, stats, _ = ps.flow(y, t[i], n_steps=1)
        fc[i] = stats[0, :, F_FORCE_SUM]
        y = Y[0]
    return t, states, fc[:, 0] if orbit.system.case.stations is None else fc


def write_orbit(path: Path, summary: dict, check, root: dict) -> Path:
    import h5py

    orbit = check.orbit
    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    t, states, fc = one_period(orbit)
    rotor, bearing = bearing_tracks(orbit.system.case, states)
    with h5py.File(partial, "w") as h5:
        for k, v in root.items():
            h5.attrs[k] = v
        h5.attrs["file_kind"] = "orbit"
        h5.attrs["summary"] = json.dumps(summary)
        g = h5.create_group("orbit")
        for k, v in summary.items():
            if isinstance(v, (int, float, str, bool)):
                g.attrs[k] = v
        g.create_dataset("state", data=orbit.state)
        for name, data, unit in (
            ("t", t, "s"),
            ("rotor", rotor, "m"),
            ("bearing", bearing, "m"),
            ("contact_force", fc, "N"),
        ):
            g.create_dataset(name, data=data).attrs["units"] = unit
        if orbit.monodromy is not None:
            g.create_dataset("monodromy", data=orbit.monodromy)
            mult = orbit.floquet.multipliers
            g.create_dataset("floquet_multipliers", data=np.c_[mult.real, mult.imag])
            g.create_dataset("trivial_multipliers", data=orbit.floquet.trivial.astype(np.uint8))
        g.create_dataset("active_states", data=orbit.system.active)
        if orbit.system.case.stations is not None:
            g.attrs["bearings"] = list(orbit.system.model.bearings)
    partial.replace(path)
    return path
