"""``python -m benchmarks --what map-cost``: what a 72 x 10 beta x V map costs against a plain
fixed-step RK4 classification of its 720 points, and where a map's time goes besides its
trajectories. Every row is measured in this run, side by side (the machine is shared:
only ratios within one run mean anything).

Rows:

- the baseline (``benchmarks.plain_rk4``): the 720 points by plain RK4 at dt 2 us to
  0.2 s, classed on the final 0.05 s, on a forked pool of 2 processes;
- the default map end to end (``execution.mapping.run_map(axes, out, workers=2)``: default
  refinement, the asymptotic horizon) and the same at ``integration: {horizon: t_end}``,
  each as its wall and its ratio to the baseline; the baseline and both maps run in
  ROUNDS interleaved rounds, the best of each counts; every map runs in a process of its
  own, forked from this one, so that no map finds the orbits and manifolds of an earlier
  one in its parent's caches;
- one orbit solve (what ``attractors.asymptotic.check_orbit`` does, with its
  ``find_orbit`` called directly so that no per-process orbit cache can answer it) against
  the 0.2 s fast-path trajectory of the Figure 4 rub (``integrate``);
- a map's fixed costs, each measured on its own: pool start, a spawned process's kernel
  load, the compile check, the grid's validation, the map's first-result latency, and the
  map's wall less its trajectories' own time over the 2 workers. The trajectories are
  timed where they run: each cell's ``simulate`` (``execution.executors.simulate``) and
  each follow-on of a transient rub (``attractors.asymptotic.follow``) is wrapped, before
  the pool forks, by a timer that appends its seconds to a file (a few us a call; the
  wrapper is in place in every timed map, so the walls include it). Where the cells'
  wrapper cannot be installed the trajectory time is estimated instead (simulated count x
  the mean in-process time of a sample of simulated cells) and the row says so.
"""

from __future__ import annotations

import math
import os
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

ROUNDS = 2  # interleaved rounds of the baseline and the two maps; the best counts
ORBIT_ROUNDS = 5  # interleaved rounds of the trajectory and the orbit solve
WORKERS = 2
FIG4 = """
name: fig4
integration: {method: auto, dt: 2.0e-5, t_end: 0.2, early_exit: false}
cases:
  - name: c
    initial: {V: 0.3, beta_deg: 135}
"""
ROWS: list[tuple] = []

# --- the trajectory timer installed in the map's runner -----------------------------------
# Trajectory work enters through two module globals, looked up at call time in the parent
# and in the workers forked after they are replaced: ``execution.executors.simulate`` (every
# cell) and, where it exists, ``attractors.asymptotic.follow`` (a transient rub integrated
# on from t_end, by the cell's own simulate or by the map's parent spreading follow-ons over
# its workers). Only the outermost timed call of a process counts, so nothing is counted
# twice.
TIMED = (("auxbear.execution.executors", "simulate"), ("auxbear.attractors.asymptotic", "follow"))
_fd: int | None = None
_inner: dict = {}
_depth = 0


def _timed(name: str, fn, args, short: bool):
    global _depth
    t0 = time.perf_counter()
    _depth += 1
    try:
        return fn(*args)
    finally:
        _depth -= 1
        if _fd is not None and _depth == 0 and not short:
            os.write(_fd, f"{name} {time.perf_counter() - t0:.9f}\n".encode())


def _timed_simulate(case):
    # a case of ten steps is the pool's warm start (executors.short_case), not a cell
    return _timed("simulate", _inner["simulate"], (case,), case.n_steps <= 10)


def _timed_follow(*args):
    return _timed("follow", _inner["follow"], args, False)


class _Timer:
    """Times the trajectory work of a map, in the parent and the forked workers."""

    def __init__(self, path: Path):
        self.path = path
        self.installed: list[str] = []

    def __enter__(self):
        global _fd
        import importlib

        _fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND | os.O_TRUNC, 0o600)
        for module, name in TIMED:
            mod = importlib.import_module(module)
            if callable(getattr(mod, name, None)):
                _inner[name] = getattr(mod, name)
                setattr(mod, name, {"simulate": _timed_simulate, "follow": _timed_follow}[name])
                self.installed.append(name)
        return self

    def __exit__(self, *exc):
        global _fd
        import importlib

        for module, name in TIMED:
            if name in self.installed:
                setattr(importlib.import_module(module), name, _inner.pop(name))
        os.close(_fd)
        _fd = None
        return False

    def seconds(self) -> dict[str, list[float]]:
        out: dict[str, list[float]] = {name: [] for name in self.installed}
        for line in self.path.read_text().splitlines():
            name, value = line.split()
            out[name].append(float(value))
        return out


def _first_advance_progress():
    from auxbear.execution.progress import Progress

    class FirstAdvance(Progress):
        """Records when the first trajectory's result arrived."""

        def __init__(self):
            self.first = None

        def advance(self) -> None:
            if self.first is None:
                self.first = time.perf_counter()

    return FirstAdvance()


def _row(group, what, wall, ratio=None, of="", goal="", note=""):
    ROWS.append((group, what, wall, ratio, of, goal, note))


# --- the parts ------------------------------------------------------------------------------


def _axes():
    from auxbear.execution.maps import Axis
    from benchmarks import plain_rk4

    return [Axis(p, tuple(v)) for p, v in plain_rk4.AXES]


def _run_map(axes, out: Path, integration):
    """One map, end to end; returns wall, first-result latency, simulated count, the
    trajectories' times, and the class grids."""
    import h5py

    from auxbear.execution.mapping import run_map

    progress = _first_advance_progress()
    timer = _Timer(out.with_suffix(".times"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with timer:
        t0 = time.perf_counter()
        run_map(axes, out, workers=WORKERS, integration=integration, progress=progress)
        wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    with h5py.File(out) as h5:
        g = h5["map"]
        info = {
            "wall": wall,
            "first": None if progress.first is None else progress.first - t0,
            "simulated": int(h5.attrs["simulated_count"]),
            "times": timer.seconds(),
            "children_cpu": (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
            "class": g["class"][()],
            "at_t_end": g["outcome_at_t_end"][()],
            "simulated_mask": g["simulated"][()].astype(bool),
        }
    return info


def _map_child(conn, axes, out, integration) -> None:
    try:
        conn.send(("ok", _run_map(axes, out, integration)))
    except BaseException as e:  # noqa: BLE001  (reported by the parent)
        conn.send(("error", f"{type(e).__name__}: {e}"))
    finally:
        conn.close()


def _run_map_fresh(axes, out: Path, integration):
    """``_run_map`` in a child forked from this process for the one map: the map's parent
    starts with the integrators this process loaded (the pool's ten-step warm start) but
    none of the orbits and manifolds an earlier map left in its per-process caches (a
    second default map in one process reuses them: measured 1.4 s against 2.9 s)."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    here, there = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_map_child, args=(there, axes, out, integration))
    child.start()
    there.close()
    status, info = here.recv()
    child.join()
    if status != "ok":
        raise RuntimeError(f"the map failed in its process: {info}")
    return info


def _agreement(info, plain: np.ndarray, horizon_t_end: bool) -> str:
    """The map's class at t_end against the plain classes: over the simulated cells
    (``outcome_at_t_end``), and, at horizon t_end, over the whole grid."""
    from auxbear.analysis.classify import CLASSES

    as_plain = {
        "no_contact": "recovered",
        "recovered": "recovered",
        "persistent_rub": "persistent_rub",
        "transient_rub": "persistent_rub",  # a rub at t_end whose orbit is unstable
        "backward_whirl": "persistent_rub",
        "intermittent": "intermittent",
        "bouncing": "intermittent",
        "diverged": "diverged",
    }

    def names(codes):
        return np.array([as_plain.get(CLASSES[c], "?") if c >= 0 else "" for c in codes.ravel()])

    sim = info["simulated_mask"].ravel()
    at = names(info["at_t_end"])[sim]
    text = f"class at t_end = plain in {np.mean(at == plain.ravel()[sim]):.1%} of simulated cells"
    if horizon_t_end:
        text += f", {np.mean(names(info['class']) == plain.ravel()):.1%} of all 720"
    return text


def maps_against_baseline() -> dict:
    """The baseline and the two maps in ROUNDS interleaved rounds."""
    from benchmarks import plain_rk4

    t0 = time.perf_counter()
    cases = plain_rk4.map_cases()
    resolve = time.perf_counter() - t0
    plain_rk4.warm(plain_rk4.packed(cases[0]))  # compile or load outside the timing
    from auxbear.execution.executors import short_case
    from auxbear.execution.simulate import simulate

    simulate(short_case(cases[0]))  # the kernel loaded here, as the pool's warm start does
    axes = _axes()
    configs = (
        ("default map (asymptotic horizon, default refinement)", None, 0.10),
        ("map at integration: {horizon: t_end}", {"horizon": "t_end"}, 0.05),
    )
    best_plain, plain = math.inf, None
    best = {}
    walls: dict[str, list[float]] = {"plain": [], **{name: [] for name, _, _ in configs}}
    with tempfile.TemporaryDirectory() as d:
        for r in range(ROUNDS):
            t0 = time.perf_counter()
            classes = plain_rk4.classify_points(cases, workers=WORKERS)
            wall = time.perf_counter() - t0
            walls["plain"].append(wall)
            if wall < best_plain:
                best_plain, plain = wall, np.array(classes)
            for k, (name, integ, _) in enumerate(configs):
                info = _run_map_fresh(axes, Path(d) / f"{k}-{r}.h5", integ)
                walls[name].append(info["wall"])
                if name not in best or info["wall"] < best[name]["wall"]:
                    best[name] = info
    counts = ", ".join(f"{(plain == c).sum()} {c}" for c in plain_rk4.CLASSES if (plain == c).any())
    _row(
        "72 x 10 map",
        f"plain RK4 baseline, dt {plain_rk4.DT * 1e6:g} us to 0.2 s, 720 points",
        best_plain,
        1.0,
        "baseline",
        "",
        f"{plain_rk4.pool_kind(WORKERS)}; {counts}; best of {_rounds(walls['plain'])}; the 720 cases "
        f"resolved beforehand ({resolve:.2f} s, not counted)",
    )
    for name, integ, goal in configs:
        info = best[name]
        ratio = info["wall"] / best_plain
        _row(
            "72 x 10 map",
            f"{name}, 2 workers",
            info["wall"],
            ratio,
            "baseline",
            f"<= {goal:.2f} {'met' if ratio <= goal else 'NOT met'}",
            f"{info['simulated']} simulated; "
            + _agreement(info, plain.reshape(72, 10), integ is not None)
            + f"; best of {_rounds(walls[name])}",
        )
    return best


def _rounds(walls: list[float]) -> str:
    return f"{len(walls)} rounds (" + ", ".join(f"{w:.2f}" for w in walls) + " s)"


def orbit_against_trajectory() -> None:
    """An orbit solve from the 0.2 s state of the Figure 4 rub, against that trajectory."""
    from auxbear.attractors import asymptotic
    from auxbear.attractors.shooting import find_orbit
    from auxbear.execution.simulate import integrate
    from auxbear.study import load_study_text

    (case,) = load_study_text(FIG4, "fig4").cases()
    settled = integrate(case)

    def solve():
        # check_orbit's start, its map's step (VERDICT_MAX_DT), find_orbit called directly
        ps, t0, start = asymptotic.orbit_start(case, settled)
        return find_orbit(ps, start, t0)

    solve()  # the flow compiled or loaded outside the timing
    via_check = asymptotic.check_orbit(case, settled)
    best = [math.inf, math.inf]
    orbit = None
    for _ in range(ORBIT_ROUNDS):
        for i, fn in enumerate((lambda: integrate(case), solve)):
            t0 = time.perf_counter()
            out = fn()
            best[i] = min(best[i], time.perf_counter() - t0)
            if i == 1:
                orbit = out
    t0 = time.perf_counter()
    asymptotic.check_orbit(case, settled)
    as_called = time.perf_counter() - t0
    traj, solve_wall = best
    _row(
        "Figure 4 rub",
        "trajectory to 0.2 s, fast path (auto, dt 2e-5 s, no early exit)",
        traj,
        1.0,
        "trajectory",
        "",
        f"{settled.metrics['integration_steps']} steps; best of {ORBIT_ROUNDS}",
    )
    ratio = solve_wall / traj
    if via_check.orbit is not None:
        dev = np.max(np.abs(orbit.scaled_deviation(via_check.orbit.state)))
        same = f"check_orbit's orbit within {dev:.1e} state scales"
    else:
        same = f"check_orbit found none: {via_check.reason}"
    _row(
        "Figure 4 rub",
        "orbit solve with multipliers, from the 0.2 s state",
        solve_wall,
        ratio,
        "trajectory",
        f"<= 1.00 {'met' if ratio <= 1.0 else 'NOT met'}",
        f"find_orbit direct, map step {orbit.system.dt * 1e6:.3g} us (check_orbit's); "
        f"{orbit.iterations} Newton iterations, {orbit.rk4_steps} RK4 steps, max |mu| "
        f"{orbit.floquet.max_multiplier:.6f}; {same}; best of "
        f"{ORBIT_ROUNDS}",
    )
    _row(
        "Figure 4 rub",
        "check_orbit as called, after one call in this process",
        as_called,
        as_called / traj,
        "trajectory",
        "",
        "answered from the orbit cache (attractors.orbit_cache)",
    )


def _cold_load() -> dict:
    """In a fresh spawned process: the kernel's import and a first ten-step simulate."""
    t0 = time.perf_counter()
    import auxbear.kernel.rk4  # noqa: F401

    t1 = time.perf_counter()
    from auxbear.execution.executors import short_case
    from auxbear.execution.simulate import simulate
    from benchmarks import plain_rk4

    case = short_case(plain_rk4.point_case(-180.0, 0.05))
    t2 = time.perf_counter()
    simulate(case)
    t3 = time.perf_counter()
    return {"import": t1 - t0, "resolve": t2 - t1, "simulate": t3 - t2}


def fixed_costs(best: dict) -> None:
    import multiprocessing

    from auxbear.execution.compile import ensure_compiled
    from auxbear.execution.executors import CaseRunner
    from auxbear.execution.mapping import MapGrid, base_study

    grid = MapGrid(base_study(None), None, _axes(), False)
    first = grid.validate()
    validate = min(_seconds(grid.validate) for _ in range(3))
    compile_check = min(_seconds(lambda: ensure_compiled(first)) for _ in range(3))
    starts, stops = [], []
    for _ in range(2):
        runner = CaseRunner(WORKERS, warm_case=first)
        t0 = time.perf_counter()
        runner.__enter__()
        t1 = time.perf_counter()
        runner.__exit__(None, None, None)
        starts.append(t1 - t0)
        stops.append(time.perf_counter() - t1)
    t0 = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        cold = pool.apply(_cold_load)
    spawn_wall = time.perf_counter() - t0
    name = "default map (asymptotic horizon, default refinement)"
    wall = best[name]["wall"]

    def share(x):
        return x / wall

    _row("fixed costs", "pool start: CaseRunner(2, warm_case) entered", min(starts),
         share(min(starts)), "default map", "",
         f"a ten-step warm simulate, then 2 workers forked; closing it: {min(stops):.3f} s")  # fmt: skip
    load = cold["import"] + cold["simulate"]
    _row("fixed costs", "per-worker kernel load: spawned process, import + first simulate",
         load, share(load), "default map", "",
         f"import auxbear.kernel.rk4 {cold['import']:.3f} s, a first ten-step simulate "
         f"{cold['simulate']:.3f} s (loads the kernel from Numba's cache; case resolved "
         f"before it in {cold['resolve']:.3f} s); the process, start to result: "
         f"{spawn_wall:.2f} s; paid by spawned workers (Dask, non-Linux), not by the forked "
         "local pool")  # fmt: skip
    _row("fixed costs", "compile check (ensure_compiled, marker present)", compile_check,
         share(compile_check), "default map", "", "best of 3")  # fmt: skip
    _row("fixed costs", "grid validation (MapGrid.validate, 72 x 10)", validate,
         share(validate), "default map", "", "best of 3")  # fmt: skip
    for label, info in best.items():
        short = "default map" if label == name else "t_end map"
        if info["first"] is not None:
            _row("fixed costs", f"first-result latency, {short}", info["first"],
                 info["first"] / info["wall"], short, "",
                 "run_map called to the first advance(): validation, compile check, pool "
                 "start, the first chunk")  # fmt: skip
        times = info["times"]
        calls = {k: len(v) for k, v in times.items()}
        traj = sum(sum(v) for v in times.values())
        how = "timed where they ran: " + ", ".join(
            f"{n} {k} calls {sum(times[k]):.2f} s" for k, n in calls.items()
        )
        if calls.get("simulate", 0) < info["simulated"]:  # the timer did not see the cells
            traj = sum(_estimate(info))
            how = "ESTIMATED: simulated count x mean in-process simulate time of 24 cells"
        busy = traj / WORKERS
        rest = info["wall"] - busy
        ratio = rest / info["wall"]
        _row("fixed costs", f"{short}: wall less its trajectories' time / {WORKERS} workers",
             rest, ratio, short, f"< 0.20 {'met' if ratio < 0.2 else 'NOT met'}",
             f"{info['simulated']} cells simulated; trajectories {traj:.2f} s ({how}), "
             f"{busy:.2f} s a worker of {info['wall']:.2f} s wall; the pool's and other "
             f"children's CPU {info['children_cpu']:.2f} s")  # fmt: skip


def from_the_command_line(best_plain: float) -> None:
    """The two maps as a new user runs them: ``auxbear map`` in a fresh process, Python's
    start, the imports, Numba's initialisation and the kernel's cache load included (the
    baseline's rows exclude its own loop's load)."""
    import subprocess
    import sys

    args = ["map", "--beta-range", "-180:175:72", "--v-range", "0.05:0.5:10", "-q", "--force"]
    with tempfile.TemporaryDirectory() as d:
        for label, extra, goal in (("default map", [], 0.10),
                                   ("t_end map", ["--horizon", "t_end"], 0.05)):  # fmt: skip
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "auxbear", *args, *extra, "-o", f"{d}/m.h5"],
                           check=True, capture_output=True)  # fmt: skip
            wall = time.perf_counter() - t0
            ratio = wall / best_plain
            _row("72 x 10 map", f"auxbear map, fresh process: {label}", wall, ratio, "baseline",
                 f"<= {goal:.2f} {'met' if ratio <= goal else 'NOT met'}",
                 "end to end as typed: interpreter start, imports, Numba's initialisation "
                 "and kernel load included")  # fmt: skip


def _estimate(info) -> list[float]:
    """Trajectory times where the runner could not be timed: the simulated count times the
    mean in-process simulate time of up to 24 evenly spread simulated cells."""
    from auxbear.execution.mapping import MapGrid, base_study
    from auxbear.execution.simulate import simulate

    grid = MapGrid(base_study(None), None, _axes(), False)
    cells = np.argwhere(info["simulated_mask"])
    pick = cells[np.linspace(0, len(cells) - 1, min(24, len(cells))).astype(int)]
    sample = [_seconds(lambda idx=tuple(i): simulate(grid.case_at(idx))) for i in pick]
    return [float(np.mean(sample))] * info["simulated"]


def _seconds(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def print_table() -> None:
    print(
        f"{'group':13s} {'what':68s} {'wall [s]':>9s} {'ratio':>7s} {'ratio of':12s} "
        f"{'goal':15s} notes"
    )
    for group, what, wall, ratio, of, goal, note in ROWS:
        w = "-" if wall is None else f"{wall:.3f}"
        r = "" if ratio is None else f"{ratio:.3f}"
        print(f"{group:13s} {what:68s} {w:>9s} {r:>7s} {of:12s} {goal:15s} {note}")
    print(
        "ratio: the maps' wall over the baseline's; the orbit solve's over the trajectory's; "
        "a fixed cost over that map's wall"
    )


def map_cost() -> None:
    ROWS.clear()
    load = os.getloadavg()
    t0 = time.perf_counter()
    best = maps_against_baseline()
    from_the_command_line(ROWS[0][2])
    orbit_against_trajectory()
    fixed_costs(best)
    print(
        f"map-cost: {os.cpu_count()} cores, load average {load[0]:.2f} at start, "
        f"{os.getloadavg()[0]:.2f} at end; the part took {time.perf_counter() - t0:.0f} s"
    )
    print_table()


if __name__ == "__main__":
    map_cost()
