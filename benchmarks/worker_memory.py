"""``python -m benchmarks --what worker-memory``: the peak memory of a map's processes at
10^5, 10^6 and 10^7 cells, side by side in this run (docs/guide/maps.md, Maps at scale).

Each map runs as ``auxbear map`` (the built-in base: the fast path, early exit, horizon
asymptotic, refinement at the automatic depth, 2 workers) in a child process, over the
beta x V plane at n x n cells. The parent and every process it forks are polled from
/proc every 0.2 s. Columns [MB]:

- ``parent``: the parent's VmHWM (its resident high-water mark);
- ``worker peak``: the larger VmHWM of the two pool workers. A forked worker starts with
  the parent's pages mapped (shared, copy on write) and counts them as resident, so this
  includes what it inherited: ``at fork`` is its resident size when first seen;
- ``own``: the most a worker held alone (Private_Clean + Private_Dirty of smaps_rollup,
  sampled each second): what grows if anything in a worker grows with the map;
- ``writer peak``, ``own``: the same for the largest short-lived fork, the guarded HDF5
  writes (``store.guarded``: a fork per batch of results, and one for the final file);
- ``tree max``: the largest ru_maxrss of the whole process tree, as ``wait4`` reports it
  (what ``/usr/bin/time`` would print): the parent or one of its forks.

``--sizes`` picks the sizes (cells, rounded to a square grid), ``--beta`` and ``--v`` a
window of the plane, ``--t-end`` shorter trajectories, and anything after ``--`` goes to
``auxbear map``. The three default sizes take about 25 minutes on 2 cores (the 10^7 map
alone about 15; most of it the 29,000 simulated boundary points). With PYTHONPATH naming
another copy of the package, the maps run that copy (a before/after comparison).
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

POLL = 0.2  # [s]


def _status(pid: int) -> dict:
    out = {}
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                k, _, v = line.partition(":")
                if k in ("VmHWM", "VmRSS", "PPid"):
                    out[k] = int(v.split()[0]) * (1024 if k != "PPid" else 1)
    except OSError:
        pass
    return out


def _private(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            return sum(
                int(line.split()[1]) * 1024
                for line in f
                if line.startswith(("Private_Clean:", "Private_Dirty:"))
            )
    except OSError:
        return 0


def _children(pid: int) -> list[int]:
    kids = []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            if ppid == pid:
                kids.append(int(name))
    return kids


def measure(args: list[str], workers: int, cwd: str | None = None, command=None) -> dict:
    """Run ``auxbear ARGS``: wall time, the parent's peak, each pool worker's peaks, the
    largest short-lived fork seen (the guarded HDF5 writes) and the largest process of the
    whole tree (the ru_maxrss that ``wait4`` reports for it) [bytes]."""
    t0 = time.perf_counter()
    command = command or [sys.executable, "-m", "auxbear"]
    proc = subprocess.Popen([*command, *args], stdout=subprocess.DEVNULL, cwd=cwd)
    # (from another folder, so that PYTHONPATH can name the auxbear to measure)
    parent_peak, tick = 0, 0
    kids: dict[int, dict] = {}
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid == proc.pid:
            break
        parent_peak = max(parent_peak, _status(proc.pid).get("VmHWM", 0))
        for kid in _children(proc.pid):
            st = _status(kid)
            if "VmRSS" not in st:  # gone, or a zombie
                continue
            k = kids.setdefault(kid, {"at_fork": st["VmRSS"], "peak": 0, "own": 0,
                                      "first": tick, "last": tick})  # fmt: skip
            k["peak"], k["last"] = max(k["peak"], st["VmHWM"]), tick
            if tick % 5 == 0 or k["first"] == tick:  # smaps_rollup costs a walk of the maps
                k["own"] = max(k["own"], _private(kid))
        tick += 1
        time.sleep(POLL)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"auxbear {' '.join(args)} failed ({proc.returncode})")
    by_life = sorted(kids.values(), key=lambda k: k["last"] - k["first"], reverse=True)
    return {
        "wall": time.perf_counter() - t0,
        "parent": parent_peak,
        "workers": by_life[:workers],  # the pool: forked first, alive to the end
        "forks": by_life[workers:],  # the rest: the guarded HDF5 writes, each a fork
        "tree": usage.ru_maxrss * 1024,
    }


def _square(cells: int) -> int:
    return round(math.sqrt(cells))


BETA, V = (-180.0, 180.0), (0.05, 0.5)  # the built-in base's beta x V plane (beta's end open)


def worker_memory(sizes=(10**5, 10**6, 10**7), t_end=None, workers: int = 2, extra=(),
                  beta=BETA, v=V):  # fmt: skip
    rows = []
    with tempfile.TemporaryDirectory(prefix="auxbear-wmem-") as d:
        for cells in sizes:
            n = _square(cells)
            hi = beta[1] - (beta[1] - beta[0]) / n if beta == BETA else beta[1]
            out = Path(d) / f"map-{n}.h5"
            args = ["map", "--beta-range", f"{beta[0]:g}:{hi:.8g}:{n}",
                    "--v-range", f"{v[0]:g}:{v[1]:g}:{n}", "-j", str(workers), "-q", "-o", str(out),
                    *extra]  # fmt: skip
            if t_end is not None:
                args += ["--t-end", f"{t_end:g}"]
            m = measure(args, workers, cwd=d)
            import h5py

            with h5py.File(out, "r") as h5:
                m["simulated"] = int(h5.attrs["simulated_count"])
                m["levels"] = int(h5.attrs["refine_levels"])
            out.unlink()
            m["n"], m["cells"] = n, n * n
            rows.append(m)
            print(f"  {n} x {n}: {m['wall']:.0f} s", file=sys.stderr, flush=True)
    mb = 1e6
    print(f"{'map':>11s} {'cells':>9s} {'depth':>5s} {'simulated':>9s} {'wall [s]':>8s} "
          f"{'parent':>7s} {'worker peak':>11s} {'at fork':>7s} {'own':>5s} "
          f"{'writer peak':>11s} {'own':>5s} {'tree max':>8s}   [MB]")  # fmt: skip
    for m in rows:
        ws, fs = m["workers"], m["forks"]
        peak = max((w["peak"] for w in ws), default=0)
        fork = max((w["at_fork"] for w in ws), default=0)
        own = max((w["own"] for w in ws), default=0)
        writer = max((f["peak"] for f in fs), default=0)
        writer_own = max((f["own"] for f in fs), default=0)
        print(f"{m['n']:>4d} x {m['n']:<4d} {m['cells']:>9d} {m['levels']:>5d} "
              f"{m['simulated']:>9d} {m['wall']:>8.0f} {m['parent'] / mb:>7.0f} "
              f"{peak / mb:>11.0f} {fork / mb:>7.0f} {own / mb:>5.0f} "
              f"{writer / mb:>11.0f} {writer_own / mb:>5.0f} {m['tree'] / mb:>8.0f}")  # fmt: skip
    return rows


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="1e5,1e6,1e7", help="cells per map, comma separated")
    p.add_argument("--t-end", type=float, default=None)
    p.add_argument("-j", "--workers", type=int, default=2)
    p.add_argument("--beta", default="-180:180", help="beta range [deg] (-180:180: end open)")
    p.add_argument("--v", default="0.05:0.5", help="V range [m/s]")
    p.add_argument("extra", nargs="*", help="more auxbear map options (after --)")
    a = p.parse_args()
    worker_memory(
        tuple(int(float(s)) for s in a.sizes.split(",")), a.t_end, a.workers, a.extra,
        tuple(float(x) for x in a.beta.split(":")), tuple(float(x) for x in a.v.split(":")),
    )  # fmt: skip
