"""``python -m benchmarks --what drops``: the long horizons of issue 28, each trajectory in a
fresh process of its own (for its peak memory), printed as simulated seconds per wall
second, with the process's peak resident memory.

Rows:
- **the paper rotor's drop to rest**: ``studies/drop-to-rest.yaml``'s ring case (Table 1's
  rotor as the one-station description, dropped at 1000 rad/s, to 10 rad/s: 18.2 s);
- **the flywheel's coast-down**: ``studies/flywheel-coast.yaml`` (a 20 kg rotor at
  3770 rad/s rolling on a ball bearing in a vacuum), over a tenth of its hour and over the
  whole hour, so that the peak memory shows whether it grows with the duration (the
  history is bounded by ``integration.history_rows``; the accumulators stream).

Goal (issue 28): each under 10 minutes of wall time on one core, memory flat in the
duration. The whole part takes about 8 minutes.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WORKLOAD = r"""
import json, resource, sys, time, yaml
from auxbear.execution.simulate import simulate
from auxbear.study import load_study_text
study, case_name, t_end = sys.argv[1], sys.argv[2], float(sys.argv[3])
doc = yaml.safe_load(open(study))
doc["integration"]["t_end"] = t_end
doc["cases"] = [c for c in doc["cases"] if c["name"] == case_name]
(case,) = load_study_text(yaml.safe_dump(doc), study).cases()
short = yaml.safe_load(yaml.safe_dump(doc))
short["integration"]["t_end"] = 0.05
short["metrics"] = {"final_window": 0.01}
short["integration"].pop("until", None)
(warm,) = load_study_text(yaml.safe_dump(short), study).cases()
simulate(warm)  # the kernels loaded from Numba's cache (compiled on a first run)
t0 = time.perf_counter()
r = simulate(case)
wall = time.perf_counter() - t0
m = r.metrics
print(json.dumps({"wall": wall, "simulated": r.final_t, "steps": m["integration_steps"],
                  "rows": len(r.t), "peak_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                  "outcome": m["outcome"]}))
"""
ROWS = (  # (row, study, case, t_end [s])
    ("paper rotor, drop from 1000 rad/s to rest", "studies/drop-to-rest.yaml", "ring", 400.0),
    ("flywheel coast-down, 360 s", "studies/flywheel-coast.yaml", "coast", 360.0),
    ("flywheel coast-down, 1 h", "studies/flywheel-coast.yaml", "coast", 3600.0),
)


def _run(study: str, case: str, t_end: float) -> dict:
    proc = subprocess.run([sys.executable, "-c", WORKLOAD, str(ROOT / study), case, str(t_end)],
                          capture_output=True, text=True, check=True, cwd=ROOT)  # fmt: skip
    return json.loads(proc.stdout.strip().splitlines()[-1])


def drops() -> None:
    print("Drops and coast-downs (issue 28): one trajectory per fresh process, one core; "
          "peak: the process's resident memory")  # fmt: skip
    print(f"{'row':44} {'simulated [s]':>13} {'wall [s]':>9} {'sim s / wall s':>14} "
          f"{'steps':>11} {'rows':>7} {'peak [MiB]':>10}  class")  # fmt: skip
    for name, study, case, t_end in ROWS:
        r = _run(study, case, t_end)
        print(f"{name:44} {r['simulated']:13.1f} {r['wall']:9.1f} "
              f"{r['simulated'] / r['wall']:14.2f} {r['steps']:11,d} {r['rows']:7d} "
              f"{r['peak_rss'] / 1024:10.0f}  {r['outcome']}", flush=True)  # fmt: skip
