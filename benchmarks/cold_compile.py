"""``python -m benchmarks --what cold-compile``: the first run's compile of everything a
study needs, on a fresh Numba cache, for the paper's rotor and for the flexible rotor
(``studies/systems/flexible-shaft.yaml``), each alone and one after the other in one cache
(the drivers and the flow are one for both models, compiled once per model type).

Each row runs ``auxbear run`` in a fresh process with ``NUMBA_CACHE_DIR`` an empty folder
and reads the compile's own measurement from the marker it leaves there
(``execution.compile``: rk4, auto and the orbit flow); the wall time of the whole command
is printed beside it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHORT = ("integration: {method: rk4, dt: 2.0e-6, t_end: 0.002, save_every: 100, horizon: t_end}\n"
         "metrics: {final_window: 0.001}\n")


def _study(folder: Path, name: str, system: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(f"name: {name}\nsystem: {system}\n{SHORT}"
                    "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n")  # fmt: skip
    return path


def _run(study: Path, cache: Path) -> tuple[float, dict]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "auxbear", "run", str(study), "-o",
                    str(study.with_suffix(".h5")), "-q", "--force", "-j", "1"],
                   check=True, capture_output=True, env=env)  # fmt: skip
    wall = time.perf_counter() - t0
    marks = {}
    for marker in ("compiled.json", "compiled-stations.json"):
        path = cache / marker
        if path.exists():
            marks[marker] = json.loads(path.read_text())["total"]
    return wall, marks


def cold_compile() -> None:
    with tempfile.TemporaryDirectory(prefix="auxbear-compile-") as tmp:
        folder = Path(tmp)
        (folder / "systems").mkdir()
        flexible = (ROOT / "studies/systems/flexible-shaft.yaml").read_text()
        (folder / "systems/flexible-shaft.yaml").write_text(flexible)
        paper = _study(folder, "paper", "paper-table1")
        shaft = _study(folder, "flexible", "systems/flexible-shaft.yaml")
        print("| runs, each on a fresh cache | compile [s] | whole command [s] |")
        print("| --- | --- | --- |")
        for label, studies in (("paper rotor", [paper]), ("flexible rotor", [shaft]),
                               ("paper, then flexible, one cache", [paper, shaft])):  # fmt: skip
            cache = folder / f"cache-{label.split()[0]}-{len(studies)}"
            cache.mkdir()
            walls, marks = [], {}
            for study in studies:
                wall, marks = _run(study, cache)
                walls.append(wall)
            compile_s = " + ".join(f"{v:.1f}" for v in marks.values())
            print(f"| {label} | {compile_s} | {' + '.join(f'{w:.1f}' for w in walls)} |")
