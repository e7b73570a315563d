"""``python -m benchmarks --what scale``: maps at scale, every row measured in this run.

1. The 72 x 10 beta x V grid in full (``--refine 0``), the reference of the goals below.
2. The same axes at 1000 x 1000 (10^6 cells) at the default refinement depth: wall time,
   trajectories simulated, the parent's peak resident memory (VmHWM, polled from /proc).
3. The cost of that map's own simulated trajectories: the same cases, read back from its
   file, on the same two workers with no planning (so wall / cost is the planner's and the
   parent's overhead).
4. ``auxbear show`` on the 10^6-cell map, and ``show --cells --json`` streamed to /dev/null.

Goals of the maps-at-scale issue: the 10^6 map in at most 20 x the 72 x 10 full grid's wall
time, within 1.5 x the cost of its simulated trajectories, its parent under 1 GB, show
under 10 s. Each map runs as ``auxbear map`` (fast path defaults, 2 workers) in a child
process.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _peak(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/status") as f:
            return next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmHWM:"))
    except (OSError, StopIteration):
        return 0


def _cpu(pid: int) -> float:
    """CPU seconds (user + system) of the process itself, not its children."""
    import os

    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError):
        return 0.0


def _timed(args: list[str]) -> tuple[float, int, float]:
    """Wall seconds, the peak resident memory and the CPU seconds of the command's own
    process (the parent: its workers are not counted)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "auxbear", *args], stdout=subprocess.DEVNULL)
    peak, cpu = 0, 0.0
    while proc.poll() is None:
        peak, cpu = max(peak, _peak(proc.pid)), max(cpu, _cpu(proc.pid))
        time.sleep(0.05)
    if proc.returncode != 0:
        raise SystemExit(f"auxbear {' '.join(args)} failed ({proc.returncode})")
    return time.perf_counter() - t0, peak, cpu


def _simulated_cost(path: Path) -> tuple[float, int]:
    """The map's simulated cells, run again on two workers with no planning [s]."""
    import h5py
    import numpy as np

    from auxbear.execution.batches import run_batch
    from auxbear.execution.executors import CaseRunner
    from auxbear.execution.mapping import DEFAULT_MAP_BASE, MapGrid
    from auxbear.execution.maps import Axis
    from auxbear.study import load_study_text

    with h5py.File(path, "r") as h5:
        axes = [Axis(a["path"], tuple(a["values"])) for a in json.loads(h5.attrs["axes"])]
        cells = np.argwhere(h5["map/simulated"][()].astype(bool))
    grid = MapGrid(load_study_text(DEFAULT_MAP_BASE, "map"), None, axes, False)
    cases = [grid.case_at(tuple(c)) for c in cells]
    done = []
    with CaseRunner(2, warm_case=cases[0]) as runner:
        t0 = (
            time.perf_counter()
        )  # the cells, and their transient rubs' follow-ons, as the map ran them
        run_batch(runner, cases, lambda case, result: done.append(case.index))
        return time.perf_counter() - t0, len(done)


def scale(n: int = 1000) -> None:
    with tempfile.TemporaryDirectory(prefix="auxbear-scale-") as d:
        small, big = Path(d) / "small.h5", Path(d) / "big.h5"
        base = ["--beta-range", "-180:175:72", "--v-range", "0.05:0.5:10", "-j", "2", "-q"]
        wall_small, _, _ = _timed(["map", *base, "--refine", "0", "-o", str(small)])
        step = 360.0 / n
        axes = ["--beta-range", f"-180:{180 - step:.6g}:{n}", "--v-range", f"0.05:0.5:{n}"]
        wall_big, peak, parent_cpu = _timed(["map", *axes, "-j", "2", "-q", "-o", str(big)])
        import h5py

        with h5py.File(big, "r") as h5:
            simulated, levels = int(h5.attrs["simulated_count"]), int(h5.attrs["refine_levels"])
        cost, count = _simulated_cost(big)
        wall_show, _, _ = _timed(["show", str(big)])
        t0 = time.perf_counter()
        with open("/dev/null", "w") as sink:
            subprocess.run([sys.executable, "-m", "auxbear", "show", str(big), "--cells", "--json"],
                           stdout=sink, check=True)  # fmt: skip
        wall_cells = time.perf_counter() - t0
    print(f"{'row':58s} {'value':>12s}  goal")
    print(f"{'72 x 10 full grid (720 trajectories), wall [s]':58s} {wall_small:12.1f}")
    print(f"{f'{n} x {n} map, refine {levels}: trajectories simulated':58s} {simulated:12d}")
    print(f"{f'{n} x {n} map, wall [s]':58s} {wall_big:12.1f}")
    print(f"{'   its wall / the 72 x 10 full grid':58s} {wall_big / wall_small:12.2f}  <= 20")
    print(f"{'   its simulated trajectories alone, same 2 workers [s]':58s} {cost:12.1f}")
    print(f"{'   its wall / the cost of its trajectories':58s} {wall_big / cost:12.2f}  <= 1.5")
    print(f"{'   parent peak resident memory [MB]':58s} {peak / 1e6:12.0f}  < 1000")
    per_traj = parent_cpu / simulated
    work = 2 * cost / simulated  # worker seconds per trajectory
    print(f"{'   parent CPU per trajectory (planning, resolving, storing) [ms]':58s} "
          f"{per_traj * 1e3:12.2f}")  # fmt: skip
    print(f"{'   workers one parent can feed (worker time / parent time)':58s} "
          f"{work / per_traj:12.0f}")  # fmt: skip
    print(f"{'auxbear show (summary) [s]':58s} {wall_show:12.1f}  < 10")
    print(f"{f'auxbear show --cells --json, {n * n} cells streamed [s]':58s} {wall_cells:12.1f}")
    assert count == simulated
