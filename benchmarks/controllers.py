"""``python -m benchmarks --what controllers``: what a controller other than the paper's
analogue PID costs a trajectory (issue 29), every row measured side by side in this run.

Figure 4's case (V = 0.3 m/s, beta = +135 deg, 0.2 s; ``execution.simulate.integrate``: the
trajectory alone, classed by its final window, without the orbit check of a rub) on the paper
rotor as the point description (``studies/controller-digital.yaml``'s system), in two pairs:

- **6-state transfer function against the PID.** Table 1's PID times a lead-lag
  (2 to 4 kHz), a notch (1 kHz, 100 Hz wide, 20 dB) and a second-order low-pass at 16 kHz,
  written out as one ``transfer_function`` (numerator of degree 5, denominator of degree 6:
  six controller states per axis), against the PID (one state per axis). The stages leave the
  70 Hz loop nearly as it was, so the case rubs throughout under both.
- **10 kHz digital against continuous.** The zone-A PID (``controller-zone-a.yaml``, w_n
  880 rad/s, zeta 0.5) continuous, and sampled at 10 kHz (63 samples a revolution:
  10.027 kHz) with one sample of delay (``controller-digital.yaml``): four states per axis,
  and a sample instant every 99.7 us that RK4 splits its step at and the adaptive methods
  step to. The case recovers after one contact under both. Every integrator has to end a
  step at each instant (the held voltage jumps there), so the adaptive methods take at least
  one step per sample: 2005 in 0.2 s, where the continuous controller's run takes 1396 in all.
- **The same on a rub.** Table 1's PID, which is unstable sampled at 10 kHz (its loop
  takes 43 us of effective delay, docs/guide/digital.md), continuous and at 20 kHz without
  delay (T = 49.87 us): the case rubs throughout under both, where the adaptive steps are
  shorter than a sample anyway.

Each under RK4 at 2 us and under the fast path (``auto``, dt 2e-5 s, rtol 1e-6, as the maps
run); the best of ``ROUNDS`` rounds in which every row runs once in turn, after a warm-up
call of each. Ratio: the row's wall time over its pair's reference under the same method.
"""

from __future__ import annotations

import copy
import math
import time
from pathlib import Path

import numpy as np
import yaml

from auxbear.execution.simulate import integrate
from auxbear.study import load_study_text

ROOT = Path(__file__).resolve().parent.parent
ROUNDS = 9
METHODS = (
    ("RK4 2 us", {"method": "rk4", "dt": 2e-6, "save_every": 5}),
    ("auto", {"method": "auto", "dt": 2e-5, "rtol": 1e-6}),
)
K_P, K_D, K_I = 16380.912863070538, 1.5518672199170125, 163809.12863070538  # Table 1 [V/m..]
ZONE_A = {"w_n": 880.0, "zeta": 0.5}


def six_state() -> dict:
    """Table 1's PID times a lead-lag, a notch and a second-order low-pass, as one transfer
    function (highest power of s first)."""
    w = lambda hz: 2 * math.pi * hz  # noqa: E731
    wz, wp, wn, wl = w(2000.0), w(4000.0), w(1000.0), w(16000.0)
    zn, depth = 100.0 / (2 * 1000.0), 10 ** (-20 / 20)
    num = np.polymul([K_D, K_P, K_I], [1 / wz, 1.0])
    num = np.polymul(num, [1.0, 2 * depth * zn * wn, wn**2])
    den = np.polymul([1.0, 0.0], [1 / wp, 1.0])
    den = np.polymul(den, [1.0, 2 * zn * wn, wn**2])
    den = np.polymul(den, np.polymul([1 / wl, 1.0], [1 / wl, 1.0]))
    return {"kind": "transfer_function", "numerator": num.tolist(), "denominator": den.tolist()}


PAIRS = (  # (pair, [(row, magnetic bearing)], the reference first)
    ("Figure 4, 6-state TF", [("PID (1 state)", {}),
                              ("6-state transfer function", {"controller": six_state()})]),
    ("Figure 4, digital", [("zone-A PID, continuous", ZONE_A),
                           ("zone-A PID, 10 kHz, 1 sample delay",
                            {**ZONE_A, "digital": {"sample_rate": 1e4, "delay_samples": 1}})]),
    ("Figure 4, digital rub", [("paper PID, continuous", {}),
                               ("paper PID, 20 kHz, no delay",
                                {"digital": {"sample_rate": 2e4, "delay_samples": 0}})]),
)  # fmt: skip


def _case(bearing: dict, integration: dict):
    doc = yaml.safe_load((ROOT / "studies/controller-digital.yaml").read_text())
    doc["system"]["magnetic_bearings"] = [{"name": "MB", **copy.deepcopy(bearing)}]
    doc["integration"] = {"t_end": 0.2, "horizon": "t_end", **integration}
    (case,) = load_study_text(yaml.safe_dump(doc), "bench-controllers").cases()
    return case


def controllers() -> None:
    rows = []  # (pair, method, row, case)
    for pair, entries in PAIRS:
        for method, integration in METHODS:
            rows += [(pair, method, name, _case(mb, integration)) for name, mb in entries]
    for *_, case in rows:
        integrate(case)  # warm-up: compiles, or loads from Numba's cache
    best, out = [math.inf] * len(rows), [None] * len(rows)
    for _ in range(ROUNDS):
        for i, (*_, case) in enumerate(rows):
            t0 = time.perf_counter()
            out[i] = integrate(case)
            best[i] = min(best[i], time.perf_counter() - t0)
    print(f"Controllers: Figure 4's case on the point description, 0.2 s, best of {ROUNDS} "
          "interleaved rounds; ratio: wall time / the pair's first row under the same method")  # fmt: skip
    print(f"{'pair':22} {'method':9} {'row':36} {'wall [s]':>9} {'ratio':>6} {'states':>6} "
          f"{'steps':>7}  class at t_end")  # fmt: skip
    ref = {}
    for (pair, method, name, case), wall, res in zip(rows, best, out, strict=True):
        ref.setdefault((pair, method), wall)
        m = res.metrics
        print(f"{pair:22} {method:9} {name:36} {wall:9.4f} {wall / ref[pair, method]:6.2f} "
              f"{len(case.y0):6d} {m['integration_steps']:7d}  {m['outcome']}")  # fmt: skip
    t_end = rows[0][3].t_end
    for T in sorted({c.stations.model.sample_period for *_, c in rows} - {None}, reverse=True):
        print(f"sample instants in {t_end:g} s at T = {T * 1e6:.3f} us: {int(t_end / T)} (the "
              "fewest steps a digital run can take)")  # fmt: skip
