"""Is the digital zone-A PID's smaller no-contact region the sampling's, or its start's?
(``make digital-start``, docs/guide/digital.md; about 2.5 minutes on one core; with
``--figure-4`` only its first part, seconds.)

auxbear starts a digital controller's states at zero at eq. 15's disturbance: its hold gives
0 V until the first sample, ``(d + 1) T`` of no control force, and its previous sample is at
the centre, so its first backward difference sees the jump from the centre to ``c_r``. The
continuous PID acts on the rotor's state from t = 0. This script runs the beta x V grid of
``make controllers``' maps (72 x 10, V up to 0.5 m/s, RK4 at 2 us to 0.2 s, as the map) with
the digital controller's states started as if it had tracked the rotor's initial motion
(``digital_delay.tracking``), and compares every cell's class with the two maps:
``results/runs/map-controller-digital.h5`` (auxbear's zero start) and
``results/runs/map-controller-zone-a.h5`` (the same PID continuous). Every cell of these
maps recovers or never touches, so the class at t_end is the class at the asymptotic
horizon (a rub would be reported). First, Figure 4's case itself under both starts: the
voltage held on the x axis over the first samples, and the peak contact force.
"""

from __future__ import annotations

import collections
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from auxbear.api import open_results
from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.rotors.model import kernel_arrays
from auxbear.study import load_study_text

sys.path.insert(0, str(Path(__file__).resolve().parent))
from digital_delay import BASE, tracking  # noqa: E402

RUNS = Path(__file__).resolve().parent.parent / "results" / "runs"


def figure_4() -> None:
    """Figure 4's case under both starts and continuous: the held voltage just after each of
    the first samples (x axis) and the peak contact force."""
    doc = yaml.safe_load(BASE.read_text())
    doc["integration"]["save_every"] = 1
    (case,) = load_study_text(yaml.safe_dump(doc), "figure-4").cases()
    model = case.stations.model
    T, d = model.sample_period, model.digital_controllers[0]
    hold = SL.controller_offset(model.offsets(), 0, 0) + d.order - 1
    for name, c in (("zero start", case), ("started tracking", tracking(case))):
        r = simulate(c)
        k = [int(np.searchsorted(r.t, j * T + 1e-9)) for j in range(5)]  # just after instant j
        volts = ", ".join(f"{r.state[i, hold]:.1f}" for i in k)
        print(f"Figure 4, digital, {name}: held voltage from t = 0, T, 2T, 3T, 4T: {volts} V; "
              f"peak contact force {r.metrics['peak_contact_force']:.0f} N, "
              f"{r.metrics['outcome']}")  # fmt: skip
    doc["system"]["magnetic_bearings"][0].pop("digital")
    (cont,) = load_study_text(yaml.safe_dump(doc), "figure-4").cases()
    m = simulate(cont).metrics
    print(
        f"Figure 4, continuous: peak contact force {m['peak_contact_force']:.0f} N, "
        f"{m['outcome']} (the bias voltage V0 = {kernel_arrays(model)['MAG'][0, SL.MG_V0]:.2f} V)"
    )


def main() -> None:
    t0 = time.perf_counter()
    figure_4()
    digital = open_results(RUNS / "map-controller-digital.h5")
    continuous = open_results(RUNS / "map-controller-zone-a.h5")
    betas, Vs = digital.axes["initial.beta_deg"], digital.axes["initial.V"]
    doc = yaml.safe_load(BASE.read_text())
    doc["integration"]["save_every"] = 1000  # the classes only
    doc["sweep"] = {"initial.beta_deg": [float(b) for b in betas],
                    "initial.V": [float(v) for v in Vs]}  # fmt: skip
    grid = np.empty((len(betas), len(Vs)), dtype=object)
    for case in load_study_text(yaml.safe_dump(doc), "digital-start").cases():
        i = int(np.argmin(np.abs(betas - case.swept["initial.beta_deg"])))
        j = int(np.argmin(np.abs(Vs - case.swept["initial.V"])))
        grid[i, j] = simulate(tracking(case)).metrics["outcome"]
    n = grid.size
    for name, classes in (("digital, auxbear's zero start (the map)", digital.classes),
                          ("digital, started tracking (this run)", grid),
                          ("continuous (the map)", continuous.classes)):  # fmt: skip
        counts = collections.Counter(np.asarray(classes).ravel().tolist())
        print(
            f"{name:42} " + ", ".join(f"{k} {100 * c / n:.1f} %" for k, c in sorted(counts.items()))
        )
    for name, classes in (("the digital map (zero start)", digital.classes),
                          ("the continuous map", continuous.classes)):  # fmt: skip
        same = int((grid == np.asarray(classes)).sum())
        print(f"started tracking against {name}: the same class in {same} of {n} cells")
    print(f"{time.perf_counter() - t0:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    figure_4() if "--figure-4" in sys.argv else main()  # --figure-4: that part alone
