"""``python -m benchmarks --what rotors-adaptive``: the adaptive methods and the early exit on
rotor descriptions against fixed-step RK4, every row measured side by side here.

Trajectories: the flexible rotor (``studies/systems/flexible-shaft.yaml``, 18 coordinates)
knocked conically into both auxiliary bearings (it recovers) and the rigid two-bearing rotor
(``rigid-two-bearing.yaml``) knocked likewise (a tilting rub at bearing A), 0.2 s each, best
of 3 after a warm-up call. Error: the largest journal-orbit difference at the auxiliary
bearings from a reference (the same model, RK4 at 1 us) at the common sample times [c_r];
the early exit's run is compared over the time it ran.

Map: a beta x V grid of the flexible rotor's conical hits at the study's t_end (0.3 s), one
process, every cell run with RK4 at 2 us and with the fast path (auto, sampled every 2e-5 s,
early exit): wall time and how many cells get the same class.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import yaml

from auxbear.execution.simulate import simulate
from auxbear.study import load_study_text

ROOT = Path(__file__).resolve().parent.parent
T_END = 0.2
RUNS = (  # name, integration
    ("RK4 2 us", {"method": "rk4", "dt": 2e-6, "save_every": 10}),
    ("dopri5, rtol 1e-7", {"method": "dopri5", "dt": 2e-5, "rtol": 1e-7}),
    ("adams, rtol 1e-6", {"method": "adams", "dt": 2e-5, "rtol": 1e-6}),
    ("auto, rtol 1e-6", {"method": "auto", "dt": 2e-5, "rtol": 1e-6}),
    (
        "auto, rtol 1e-6, early exit",
        {"method": "auto", "dt": 2e-5, "rtol": 1e-6, "early_exit": True},
    ),  # fmt: skip
)


def _cases(system: str, integ: dict, t_end=T_END, sweep=None):
    doc = {
        "name": "bench",
        "system": yaml.safe_load((ROOT / "studies/systems" / system).read_text()),
        "integration": {"t_end": t_end, "horizon": "t_end", **integ},
        "cases": [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}],
    }
    if sweep:
        doc["sweep"] = sweep
    return load_study_text(yaml.safe_dump(doc), "bench").cases()


def _best(case, repeats=3):
    simulate(case)  # warm-up: compiles on the first call
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = simulate(case)
        walls.append(time.perf_counter() - t0)
    return min(walls), res


def _error(res, ref, c_r):
    k = np.minimum(np.searchsorted(ref.t, res.t - 1e-12), ref.t.size - 1)
    ok = np.abs(ref.t[k] - res.t) < 1e-9
    return float(np.abs(res.station_rotor[ok] - ref.station_rotor[k[ok]]).max() / c_r)


def rotors_adaptive() -> None:
    for system, what in (("flexible-shaft.yaml", "flexible rotor, conical hit (recovers)"),
                         ("rigid-two-bearing.yaml", "rigid rotor, conical hit (rubs at A)")):  # fmt: skip
        (ref_case,) = _cases(system, {"method": "rk4", "dt": 1e-6, "save_every": 20})
        ref = simulate(ref_case)
        c_r = ref_case.stations.model.system.auxiliary_bearings[0].bearing.clearance
        print(f"\n{what}, {system}, {T_END:g} s; error: largest journal-orbit difference "
              "from RK4 at 1 us [c_r]; ratio: wall time / RK4 2 us")  # fmt: skip
        print(f"{'':32} {'wall [s]':>9} {'error':>9} {'ratio':>7}  ran to  class")
        base = None
        for name, integ in RUNS:
            (case,) = _cases(system, integ)
            wall, res = _best(case)
            base = base or wall
            print(f"{name:32} {wall:9.3f} {_error(res, ref, c_r):9.2e} {wall / base:7.2f}  "
                  f"{res.t[-1]:.3f} s {res.metrics['outcome']}")  # fmt: skip
    sweep = {"initial.beta_deg": {"start": -180, "stop": 150, "num": 12},
             "initial.V": [0.1, 0.3, 0.5, 0.7, 1.0]}  # fmt: skip
    grids = {}
    for name, integ in (RUNS[0], RUNS[-1]):
        cases = _cases("flexible-shaft.yaml", integ, t_end=0.3, sweep=sweep)
        simulate(cases[0])  # warm-up
        t0 = time.perf_counter()
        grids[name] = [simulate(c).metrics["outcome"] for c in cases], time.perf_counter() - t0
    (a, wa), (b, wb) = grids.values()
    same = sum(x == y for x, y in zip(a, b, strict=True))
    print(f"\nflexible rotor, {len(a)}-cell beta x V map, t_end 0.3 s, one process: RK4 2 us "
          f"{wa:.1f} s, auto + early exit {wb:.1f} s: {wa / wb:.1f} x faster; classes agree in "
          f"{same} of {len(a)} cells")  # fmt: skip
