"""``python -m benchmarks --what rotor-orbits``: what a rub's orbit check costs on each
rotor, against one 0.2 s trajectory of that rotor, measured side by side in this run.

Rotors: the paper's (Figure 4's rub), the symmetric rigid rotor of the tests in the same
rub (two paper rotors), and the repository's flexible rotor (``studies/systems/flexible-
shaft.yaml``, 18 coordinates, 54 states) at its levitated orbit after a conical knock.
Rows: the trajectory on the fast path (RK4 at 2 us, no early exit); the orbit check a map
makes (``asymptotic.check_orbit``: shot from where the trajectory ended, steps of at most 5
us, the orbit cache emptied first); and ``auxbear orbit``'s solve (steps of at most 2 us).
Best of 3 after a warm-up call each. The monodromy is forward differences of the coarse map
(``attractors/shooting.py``), so its cost is (states that feed back + 1) coarse periods.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import yaml

from auxbear.attractors import orbit_cache
from auxbear.attractors.asymptotic import VERDICT_MAX_DT, check_orbit
from auxbear.attractors.periodic import DEFAULT_MAX_DT
from auxbear.execution.simulate import integrate
from auxbear.study import load_study_text
from benchmarks.rotors import _best

ROOT = Path(__file__).resolve().parent.parent
RIGID = {
    "rotor": {"kind": "rigid", "mass": 8.5, "polar_inertia": 0.01, "transverse_inertia": 0.12,
              "center_of_mass": 0.2},
    "unbalances": [{"position": 0.2, "magnitude": 8.5e-4}],
    "magnetic_bearings": [{"name": "A", "position": 0.05}, {"name": "B", "position": 0.35}],
    "auxiliary_bearings": [{"name": "A", "position": 0.02}, {"name": "B", "position": 0.38}],
}  # fmt: skip


def _case(system, start):
    doc = {"name": "orbits", "integration": {"method": "rk4", "dt": 2e-6, "t_end": 0.2,
                                             "horizon": "t_end", "early_exit": False},
           "cases": [{"name": "c", "initial": start}]}  # fmt: skip
    if system is not None:
        doc["system"] = system
    (case,) = load_study_text(yaml.safe_dump(doc), "orbits").cases()
    return dataclasses.replace(case, save_every=case.n_steps)


def _check(case, result, max_dt):
    def solve():
        orbit_cache._CACHE.clear()
        return check_orbit(case, result, max_dt=max_dt)

    return solve


def rotor_orbits():
    flexible = yaml.safe_load((ROOT / "studies/systems/flexible-shaft.yaml").read_text())
    rub = {"V": 0.3, "beta_deg": 135}
    rows = (
        ("paper rotor, Figure 4 rub", _case(None, rub)),
        ("rigid rotor (2 paper rotors), rub", _case(RIGID, rub)),
        ("flexible rotor, levitated orbit", _case(flexible, {**rub, "shape": "conical"})),
    )
    print("| rotor | states (feed back) | 0.2 s trajectory [s] | orbit check, 5 us [s] "
          "| ratio | auxbear orbit, 2 us [s] | ratio | RK4 steps of the check |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for label, case in rows:
        t_traj, result = _best(lambda c=case: integrate(c))
        t_check, check = _best(_check(case, result, VERDICT_MAX_DT))
        t_orbit, _ = _best(_check(case, result, DEFAULT_MAX_DT))
        ps = check.orbit.system
        print(f"| {label} | {ps.model.size} ({len(ps.active)}) | {t_traj:.3f} | "
              f"{t_check:.3f} | {t_check / t_traj:.2f} | {t_orbit:.3f} | "
              f"{t_orbit / t_traj:.2f} | {check.orbit.rk4_steps} |")  # fmt: skip
