"""How much computation delay turns the paper's transient rubs persistent? (issue 29;
``make digital-delay``, docs/guide/digital.md). Prints one table; about 2.5 minutes on
one core.

The paper rotor as the point description (``studies/controller-digital.yaml``'s system) and
Figure 4's disturbance (V = 0.3 m/s, beta = +135 deg), under two PIDs run digitally with a
growing delay:

- the paper's PID (Table 1: w_n 440 rad/s, zeta 0.1) at 200 kHz, so that the delay comes in
  5 us steps, from 0 samples until the levitated loop is unstable;
- the zone-A PID of ``controller-zone-a.yaml`` (w_n 880 rad/s, zeta 0.5) at 10 kHz, likewise.

Each row, the continuous design first:

- the sample period T (rounded to a whole number of samples a revolution) and the effective
  delay ``(d + 1/2) T`` (``d`` samples and the hold's half sample);
- the levitated loop's largest real part [1/s] and least damping ratio
  (``rotors.loop_stability.stability``: the exact sampled-data roots), and its sensitivity
  peak, where and its zone (``rotors.sensitivity``; stable loops only);
- ``levitated``: the class of the rotor started on its levitated unbalance orbit
  (``initial: {levitated: true}``), and that orbit's largest radius [c_r]: whether it fits
  in the clearance;
- Figure 4's case at the asymptotic horizon (``execution.simulate``, as ``auxbear run``):
  its class and its last contact; where it ends in contact, the orbit it settles on
  (``auxbear orbit``'s ``case_orbit``: its largest Floquet multiplier and contact fraction);
- ``tracking``: the same case with the digital controller's states started as if it had
  tracked the rotor's eq. 15 state (``tracking``); auxbear starts them at zero.

A delay that leaves the loop unstable is refused by auxbear, as here. Last, the effective
delay at which the paper PID's levitated loop loses stability, by bisection over the sample
rate at 8 samples of delay (``threshold``), and Figure 4's case under the zone-A PID with 4
samples of delay followed to 30 s (``followed``; auto, ``horizon: t_end``).
"""

from __future__ import annotations

import copy
import dataclasses
import sys
import time
from pathlib import Path

import yaml

from auxbear.attractors.orbit_file import case_orbit
from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.loop_stability import stability
from auxbear.rotors.model import station_model
from auxbear.rotors.sensitivity import loop, peaks
from auxbear.study import load_study_text

BASE = Path(__file__).resolve().parent / "controller-digital.yaml"
SWEEPS = (  # name, the bearing's gains, sample rate [Hz], delays [samples]
    ("paper PID", {}, 200_000.0, range(0, 10)),
    ("zone-A PID", {"w_n": 880.0, "zeta": 0.5}, 10_000.0, range(0, 6)),
)


def tracking(case):
    """``case`` with each digital controller's states started as if it had sampled the
    rotor's initial motion all along (``rotors.digital.Sampled.initial``: the previous sample
    on that motion, the delay line and the hold at the design's output), where auxbear's
    eq. 15 start leaves them at zero: a hold of 0 V until the first sample, and a previous
    sample at the centre."""
    model = case.stations.model
    off, n, y0 = model.offsets(), model.size, case.y0.copy()
    q, v = y0[off[SL.O_Q] : off[SL.O_Q] + n], y0[off[SL.O_V] : off[SL.O_V] + n]
    for k, d in enumerate(model.digital_controllers):
        if d is None:
            continue
        for j in range(2):
            o = SL.controller_offset(off, k, j)
            z, z_rate = model.sensor_out[k, j] @ q, model.sensor_out[k, j] @ v
            y0[o : o + d.order] = d.initial(y0[o : o + d.design.order], z, z_rate)
    return dataclasses.replace(case, y0=y0)


def study(gains: dict, rate: float | None, delay: int, initial: dict | None = None) -> dict:
    """``controller-digital.yaml`` with this bearing (continuous where ``rate`` is None)."""
    doc = yaml.safe_load(BASE.read_text())
    bearing = {"name": "MB", **gains}
    if rate is not None:
        bearing["digital"] = {"sample_rate": rate, "delay_samples": delay}
    doc["system"]["magnetic_bearings"] = [bearing]
    if initial is not None:
        doc["cases"][0]["initial"] = initial
    return doc


def _last(m: dict) -> float:
    return m["rub_end_time"] if m["outcome"] == "transient_rub" else m["last_contact_time"]


def row(gains: dict, rate: float | None, delay: int) -> dict:
    doc = study(gains, rate, delay)
    model = station_model(RotorSystem.model_validate(copy.deepcopy(doc["system"])))
    st = stability(model, model.speed)
    T = model.sample_period
    out = {"T": T, "delay": (delay + 0.5) * T if T else 0.0, "margin": st.largest_real_part,
           "zeta": st.least_damping_ratio}  # fmt: skip
    if st.stable:
        p = peaks(loop(model, model.speed))[0]
        out |= {"peak": p.peak, "f": p.frequency_hz, "zone": p.zone}
    try:
        loaded = load_study_text(yaml.safe_dump(doc), "digital-delay")
        (case,) = loaded.cases()
    except StudyError:  # the unstable loop, refused with its poles
        out["class"] = "refused: the levitated loop is unstable"
        return out
    m = simulate(case).metrics
    out |= {"class": m["outcome"], "last": _last(m)}
    if m["outcome"] not in ("recovered", "no_contact"):
        orbit, _ = case_orbit(loaded, None, 1, case=case)
        out |= {"mu": orbit["max_multiplier"], "fraction": orbit["contact_fraction"]}
    if T is not None:
        t = simulate(tracking(case)).metrics
        out |= {"tracking": t["outcome"], "tracking_last": _last(t)}
    lev = study(gains, rate, delay, initial={"levitated": True})
    (still,) = load_study_text(yaml.safe_dump(lev), "levitated").cases()
    m = simulate(still).metrics
    out["levitated"] = f"{m['outcome']} {m['max_orbit_cr']:.2f}"
    return out


def threshold(gains: dict, delay: int, lo: float, hi: float) -> tuple[float, float]:
    """``(rate [Hz], effective delay [s])`` where the levitated loop under ``gains`` sampled
    with ``delay`` samples crosses to unstable, bisected between a stable rate ``hi`` and an
    unstable ``lo`` to 0.01 % (the period as the kernel samples: a whole number of samples a
    revolution, so the crossing is between two such periods)."""

    def margin(rate):
        system = study(gains, rate, delay)["system"]
        model = station_model(RotorSystem.model_validate(system))
        return stability(model, model.speed).largest_real_part, model.sample_period

    assert margin(hi)[0] < 0 < margin(lo)[0]
    while hi - lo > 1e-4 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if margin(mid)[0] > 0 else (lo, mid)
    return hi, (delay + 0.5) * margin(hi)[1]


def followed(gains: dict, rate: float, delay: int, t_end: float = 30.0) -> str:
    """Figure 4's case followed to ``t_end`` [s] by the fast path (auto) at ``horizon: t_end``:
    its class there and its share of time in contact over the last 10 s."""
    doc = study(gains, rate, delay)
    doc["integration"] = {"method": "auto", "dt": 2e-5, "rtol": 1e-6, "t_end": t_end,
                          "horizon": "t_end", "save_every": 1}  # fmt: skip
    (case,) = load_study_text(yaml.safe_dump(doc), "followed").cases()
    r = simulate(case)
    late = r.t >= t_end - 10.0
    touching = (r.contact_force.reshape(len(r.t), -1) > 0).any(axis=1)
    return (f"{r.metrics['outcome']} ({r.metrics['whirl']}) at {t_end:g} s, last contact "
            f"{r.metrics['last_contact_time']:.2f} s, in contact {100 * touching[late].mean():.0f} % "
            f"of the samples of the last 10 s")  # fmt: skip


def margins(gains: dict, rate: float, delays) -> str:
    """The levitated loop's largest real part [1/s] under ``gains`` at ``rate`` [Hz] for
    each of ``delays`` [samples] (no trajectories)."""
    out = []
    for d in delays:
        system = study(gains, rate, d)["system"]
        model = station_model(RotorSystem.model_validate(system))
        out.append(f"d = {d}: {stability(model, model.speed).largest_real_part:+.2f}")
    return f"{rate / 1e3:g} kHz " + ", ".join(out)


def main() -> None:
    t0 = time.perf_counter()
    print("paper PID, the levitated loop's largest real part [1/s]: "
          f"{margins({}, 1e4, (0, 1))}; {margins({}, 5e4, (0, 1, 2))}")  # fmt: skip
    print(f"{'controller':<10} {'d':>2} {'T [us]':>7} {'eff [us]':>8} {'margin':>7} "
          f"{'zeta':>7} {'peak |S|':>8} {'at [Hz]':>7} {'zone':>4} {'levitated':>12}  "
          "Figure 4 at the asymptotic horizon; tracking: the controller started on its motion")  # fmt: skip
    for name, gains, rate, delays in SWEEPS:
        for rate_, d in [(None, 0)] + [(rate, d) for d in delays]:
            r = row(gains, rate_, d)
            T = "cont." if r["T"] is None else f"{r['T'] * 1e6:.3f}"
            peak = (f"{r['peak']:8.2f} {r['f']:7.1f} {r['zone']:>4}" if "peak" in r
                    else f"{'-':>8} {'-':>7} {'-':>4}")  # fmt: skip
            case = r["class"]
            if "last" in r:
                case += f" (last contact {r['last']:.4g} s)"
            if "mu" in r:
                case += f", orbit max |mu| {r['mu']:.5f}, contact {r['fraction']:.3f}"
            if "tracking" in r:
                case += f"; tracking: {r['tracking']} ({r['tracking_last']:.4g} s)"
            print(f"{name:<10} {'-' if rate_ is None else d:>2} {T:>7} {r['delay'] * 1e6:8.2f} "
                  f"{r['margin']:7.2f} {r['zeta']:7.4f} {peak} {r.get('levitated', '-'):>12}  "
                  f"{case}", flush=True)  # fmt: skip
    rate, eff = threshold({}, 8, 150_000.0, 200_000.0)
    print(f"paper PID: the levitated loop is stable up to an effective delay of {eff * 1e6:.2f} "
          f"us (8 samples at {rate / 1e3:.2f} kHz, the last stable rate)")  # fmt: skip
    print(f"zone-A PID, 4 samples, Figure 4's case followed: {followed(SWEEPS[1][1], 1e4, 4)}")
    print(f"d: delay [samples]; eff: (d + 1/2) T; margin: the levitated loop's largest real "
          f"part [1/s]; zeta: its least damping ratio; {time.perf_counter() - t0:.0f} s",
          file=sys.stderr)  # fmt: skip


if __name__ == "__main__":
    main()
