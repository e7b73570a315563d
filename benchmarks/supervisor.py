"""``python -m benchmarks.supervisor``: the supervisor study (``studies/control-supervisor.yaml``,
0.25 s) with fixed-step RK4 at 2 us and with the adaptive methods (sampling 2e-5 s, rtol
1e-6): when each detects and stops, in revolutions, its class and effort, and its kernel
time (best of five, side by side in this run). ``--phase-error 120`` gives the wrong-phase
case, which keeps rubbing."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from auxbear.execution.simulate import integrate, simulate
from auxbear.study import load_study_text

STUDY = Path(__file__).resolve().parent.parent / "studies" / "control-supervisor.yaml"
RK4_LINE = "integration: {method: rk4, dt: 2.0e-6, t_end: 0.25, save_every: 5}"


def case(method: str, phase_error: float):
    dt = 2e-6 if method == "rk4" else 2e-5
    text = STUDY.read_text().replace(
        RK4_LINE, f"integration: {{method: {method}, dt: {dt}, t_end: 0.25}}"
    )
    text = text.replace(
        "      phase_deg: 180\n", f"      phase_deg: 180\n      phase_error_deg: {phase_error}\n"
    )
    (c,) = load_study_text(text, "control-supervisor").cases()
    return c


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.supervisor", description=__doc__)
    parser.add_argument("--phase-error", type=float, default=0.0, help="[deg]")
    args = parser.parse_args()
    methods = ("rk4", "auto", "dopri5", "adams")
    cases = {m: case(m, args.phase_error) for m in methods}
    results = {m: simulate(c).metrics for m, c in cases.items()}  # compiles, and the class
    best = dict.fromkeys(methods, math.inf)
    for _ in range(5):
        for m in methods:
            t0 = time.perf_counter()
            integrate(cases[m])
            best[m] = min(best[m], time.perf_counter() - t0)
    period = 2 * math.pi / cases["rk4"].system.rotor.speed
    print(f"{'method':8s} {'time [s]':>9s} {'vs RK4':>7s} {'detect [rev]':>13s} {'stop [rev]':>11s} "
          f"{'last contact [s]':>17s} {'energy [J]':>11s} {'peak f_c [N]':>13s} {'steps':>7s}  class")  # fmt: skip
    for m in methods:
        r = results[m]
        print(
            f"{m:8s} {best[m]:9.4f} {best[m] / best['rk4']:7.3f} "
            f"{r['supervisor_detect_time'] / period:13.4f} {r['supervisor_stop_time'] / period:11.4f} "
            f"{r['last_contact_time']:17.5f} {r['actuator_energy']:11.4f} "
            f"{r['peak_contact_force']:13.0f} {r['integration_steps']:7d}  {r['outcome']}"
        )


if __name__ == "__main__":
    main()
