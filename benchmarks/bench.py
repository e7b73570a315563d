"""``python -m benchmarks`` / ``make bench``: one table of measurements, all taken side by side in
this run (these machines are shared and noisy: only ratios within one run mean anything).

0. The right-hand side: nanoseconds per call without and in contact, the contact law's
   inversion alone, and one RK4 step with its stages written out by hand against the
   tableau loop the kernel uses (``benchmarks.rk_step``).
1. Trajectories (Figure 4 rubbing, Figure 3 recovering, t_end 0.2 s): fixed RK4 at 2 us,
   our adaptive methods (Dormand-Prince 5(4), Adams-Moulton, and ``auto``, which switches
   between them at contact onset and separation), scipy ``solve_ivp`` DOP853 on a
   plain-Python RHS, and CyRK's compiled DOP853, RK45, LSODA and Radau on the same RHS as a
   Numba cfunc. Each adaptive solver runs at the loosest tolerance of a ladder whose state
   error at 20 ms, against a converged reference (RK4 at 0.5 us), is no worse than RK4's;
   the final-window metrics are shown beside it. Times are the best of five rounds in which
   every row runs once in turn (scipy: one run).
2. The 72 x 10 beta x V map: trajectories per second for RK4, Dormand-Prince, ``auto``,
   ``auto`` + early exit, ``auto`` + early exit + boundary refinement, with class agreement
   against the RK4 map; and 1 vs 2 workers (parallel efficiency). The adaptive maps run in
   three interleaved rounds, best of three.
3. ``auxbear --help``, and the first-run overhead with a warm Numba cache.
4. Peak memory of a 100 x 100 map.
"""

from __future__ import annotations

import dataclasses
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from auxbear.analysis.metrics import wrap_deg
from auxbear.execution.simulate import integrate, simulate, state_scales
from auxbear.kernel import layout as L
from auxbear.kernel.pack import pack_parameters
from auxbear.study import load_study_text
from benchmarks.reference_rhs import make_python_rhs

STUDY = """
name: bench
integration: {{method: {method}, dt: {dt}, t_end: {t_end}, save_every: {save_every}, rtol: {rtol}, horizon: t_end}}
metrics: {{final_window: {window}}}
cases:
  - name: c
    initial: {{V: 0.3, beta_deg: {beta}}}
"""
T_CHECK = 0.02  # [s] pointwise comparison time (MODEL.md: later, only statistics compare)
POS = [L.XR, L.YR, L.XB, L.YB]
LADDER = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
ROWS: list[tuple] = []
ROUNDS = 5  # interleaved repeats of each trajectory row; the best counts
MAP_ROUNDS = 3  # the same for the adaptive map rows
# Our adaptive methods: (method, title, with early-exit and default-tolerance rows).
OUR_METHODS = (
    ("dopri5", "Dormand-Prince 5(4)", True),
    ("adams", "Adams-Moulton, orders 1-12", False),
    ("auto", "auto", True),
)
MAP_METHOD = {"method": "auto", "dt": 2e-5, "rtol": 1e-6}  # the maps' adaptive settings


def _case(beta, method="rk4", dt=2e-6, t_end=0.2, rtol=1e-6, save_every=None):
    save_every = save_every or max(1, round(T_CHECK / dt / 100))
    text = STUDY.format(
        method=method,
        dt=dt,
        t_end=t_end,
        save_every=save_every,
        rtol=rtol,
        window=min(0.05, t_end / 2),
        beta=beta,
    )
    (case,) = load_study_text(text, "bench").cases()
    return case


def _at(res, t):
    k = int(np.argmin(np.abs(res.t - t)))
    assert abs(res.t[k] - t) < 1e-9
    return res.state[k]


def _best(fn, repeats=3):
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _window_metrics(sample, case):
    """Final-window metrics of an external solver from its dense output at the RK4 step."""
    from auxbear.kernel.rhs import contact_force

    t = np.arange(case.window_start, case.t_end, 2e-6)
    y = sample(t)
    P = pack_parameters(case.system)
    fc = np.array([max(contact_force(y[:, k], P), 0.0) for k in range(t.size)])
    z = (y[L.XR] + 1j * y[L.YR]) * np.exp(-1j * case.system.rotor.speed * t)
    s = z.mean()
    return {
        "final_mean_contact_force": float(fc.mean()),
        "sync_phase_lag_deg": wrap_deg(-math.degrees(math.atan2(s.imag, s.real))),
    }


def _row(group, name, wall, base, accuracy, metrics=None, note=""):
    m = metrics or {}
    wall = math.nan if wall is None else wall
    stats = (
        f"f_c {m['final_mean_contact_force']:.0f} N, lag {m['sync_phase_lag_deg']:.1f} deg"
        if "final_mean_contact_force" in m
        else ""
    )
    ROWS.append((group, name, wall, wall / base if base else None, accuracy, stats, note))


def _ladder(err_of, target):
    for rtol in LADDER:
        err = err_of(rtol)
        if err <= target:
            return rtol, err
    return None, None


def trajectories(t_end: float = 0.2) -> None:
    for label, beta in (("Figure 4 (rubbing)", 135), ("Figure 3 (recovering)", -135)):
        _trajectory(label, beta, t_end)


def _forget_orbits() -> None:
    """Empty this process's orbit and manifold caches, so that a timed run solves and builds
    what it meets (a second map in one process would find the first's)."""
    from auxbear.attractors import manifold, orbit_cache

    orbit_cache._CACHE.clear()
    manifold._CACHE.clear()


def _round_robin(runs, rounds=ROUNDS):
    """Best wall time of each callable over ``rounds`` interleaved rounds (a noisy spell then
    slows one repeat of every row, not every repeat of one row), and its last result."""
    best, out = [math.inf] * len(runs), [None] * len(runs)
    for _ in range(rounds):
        for i, run in enumerate(runs):
            t0 = time.perf_counter()
            out[i] = run()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best, out


def _trajectory(label: str, beta: float, t_end: float) -> None:
    """One trajectory's rows. Every row is a (name, run, describe) entry, timed together in
    ``_round_robin``; ``describe(result)`` gives the accuracy, metrics and note columns."""
    from scipy.integrate import solve_ivp

    ref = integrate(_case(beta, dt=0.5e-6, t_end=t_end, save_every=4 * round(T_CHECK / 2e-6 / 100)))
    ref_check = _at(ref, T_CHECK)[POS]
    rk4_case = _case(beta, t_end=t_end)
    rk4 = integrate(rk4_case)
    err_rk4 = float(np.max(np.abs(_at(rk4, T_CHECK)[POS] - ref_check)))
    rows = [
        (
            "RK4, dt 2 us (Numba)",
            lambda: integrate(rk4_case),
            lambda r: (f"{err_rk4:.1e} m", r.metrics, f"{r.metrics['integration_steps']} steps"),
        )
    ]

    for method, title, early_rows in OUR_METHODS:

        def err_of(rtol, method=method):
            res = integrate(_case(beta, method, 2e-6, T_CHECK * 1.5, rtol))
            return float(np.max(np.abs(_at(res, T_CHECK)[POS] - ref_check)))

        matched, _ = _ladder(err_of, err_rk4)
        runs = [(matched, "matched", False)]
        if early_rows:
            runs += [(matched, "matched, early exit", True), (1e-6, "default", False)]
        for rtol, why, early in runs:
            if rtol is None:
                continue
            case = dataclasses.replace(
                _case(beta, method, 2e-5, t_end, rtol, save_every=1), early_exit=early
            )
            integrate(case)  # compile outside the timing
            accuracy = "(statistics)" if early else f"{err_of(rtol):.1e} m"

            def describe(r, accuracy=accuracy, early=early):
                note = f"{r.metrics['integration_steps']} steps"
                return (
                    accuracy,
                    r.metrics,
                    note + (f", stopped at {r.t[-1]:.3f} s" if early else ""),
                )

            rows.append((f"{title}, rtol {rtol:g} ({why})", lambda c=case: integrate(c), describe))

    P = pack_parameters(rk4_case.system)
    atol = state_scales(rk4_case.system)
    f = make_python_rhs(P, rk4_case.mount, rk4_case.actuation)

    def sp_err(rtol):
        sol = solve_ivp(f, (0, T_CHECK), rk4_case.y0, method="DOP853", rtol=rtol, atol=rtol * atol)
        return float(np.max(np.abs(sol.y[POS, -1] - ref_check)))

    scipy_row = None  # one run only: at 13x RK4, noise does not matter
    sp_rtol, sp_error = _ladder(sp_err, err_rk4)
    if sp_rtol is not None:
        t0 = time.perf_counter()
        sol = solve_ivp(
            f, (0, t_end), rk4_case.y0, method="DOP853", rtol=sp_rtol, atol=sp_rtol * atol,
            dense_output=True,
        )  # fmt: skip
        scipy_row = (
            f"scipy DOP853 (Python RHS), rtol {sp_rtol:g}",
            time.perf_counter() - t0,
            (f"{sp_error:.1e} m", _window_metrics(sol.sol, rk4_case), f"{sol.nfev} RHS calls"),
        )
    try:
        from CyRK import nbsolve2_ivp

        from benchmarks.cyrk_rhs import cyrk_rhs
    except ImportError:
        nbsolve2_ivp = None
    cyrk_rows = []
    if nbsolve2_ivp is not None:
        cb, args = cyrk_rhs(P, rk4_case.mount, rk4_case.actuation, rk4_case.ctrl)
        t_window = np.arange(rk4_case.window_start, t_end, 2e-6)
        for method in ("DOP853", "RK45", "LSODA", "RADAU"):

            def cy(rtol, t1, t_eval, method=method):
                return nbsolve2_ivp(
                    cb.address, (0.0, t1), rk4_case.y0, method=method, rtol=rtol,
                    atols=rtol * atol, args=args, t_eval=t_eval,
                )  # fmt: skip

            def cy_err(rtol, cy=cy):
                y = cy(rtol, T_CHECK, np.array([T_CHECK])).y[POS, -1]
                return float(np.max(np.abs(y - ref_check)))

            cy(1e-6, 1e-4, np.array([1e-4]))  # compile outside the timing
            rtol, err = _ladder(cy_err, err_rk4)
            if rtol is None:
                cyrk_rows.append((f"CyRK {method}", None, "not reached at rtol 1e-12"))
                continue

            def describe(sol, err=err):
                metrics = _window_metrics(lambda t, s=sol: s.y[:, : t.size], rk4_case)
                return f"{err:.1e} m", metrics, f"{sol.steps_taken} steps"

            name = f"CyRK {method} (compiled), rtol {rtol:g}"
            cyrk_rows.append((name, lambda r=rtol, cy=cy: cy(r, t_end, t_window), describe))

    timed = rows + [r for r in cyrk_rows if r[1] is not None]
    walls, results = _round_robin([run for _, run, _ in timed])
    by_name = {
        name: (wall, describe(res))
        for (name, _, describe), wall, res in zip(timed, walls, results, strict=True)
    }
    base = walls[0]
    for name, _, _ in rows:
        _row(label, name, by_name[name][0], base, *by_name[name][1])
    if scipy_row is not None:
        _row(label, scipy_row[0], scipy_row[1], base, *scipy_row[2])
    if nbsolve2_ivp is None:
        _row(label, "CyRK", math.nan, base, "not installed: pip install 'auxbear[bench]'")
    for name, run, describe in cyrk_rows:
        if run is None:
            _row(label, name, math.nan, base, describe)
        else:
            _row(label, name, by_name[name][0], base, *by_name[name][1])


def maps() -> None:
    from auxbear.execution.mapping import run_map
    from auxbear.execution.maps import Axis

    axes = [
        Axis("initial.beta_deg", tuple(np.linspace(-180, 175, 72))),
        Axis("initial.V", tuple(np.linspace(0.05, 0.5, 10))),
    ]
    # the integrators' own speed: classes at t_end (rubs checked against their orbit, not
    # followed on; the attractors part times the asymptotic horizon)
    at_t_end = {**MAP_METHOD, "horizon": "t_end"}
    early = {**at_t_end, "early_exit": True}
    configs = [
        ("RK4, full grid", {"method": "rk4", "horizon": "t_end"}, 0, 2),
        ("Dormand-Prince", {"method": "dopri5", "dt": 2e-5, "horizon": "t_end"}, 0, 2),
        ("auto", at_t_end, 0, 2),
        ("auto + early exit", early, 0, 2),
        ("auto + early exit + refinement", early, 2, 2),
        ("auto, 1 worker", at_t_end, 0, 1),
    ]
    import h5py

    # The adaptive maps are a few seconds each: every one runs in MAP_ROUNDS interleaved
    # rounds and the best counts (RK4, 40 s, runs once).
    plan = [configs[0]] + configs[1:] * MAP_ROUNDS
    with tempfile.TemporaryDirectory() as d:
        results = {}
        for k, (name, integ, refine, workers) in enumerate(plan):
            out = Path(d) / f"{k}.h5"
            t0 = time.perf_counter()
            _forget_orbits()  # every map meets its orbits and manifolds anew
            run_map(axes, out, refine_levels=refine, workers=workers, integration=integ)
            wall = time.perf_counter() - t0
            if name in results and results[name][0] <= wall:
                continue
            with h5py.File(out) as h5:
                results[name] = (
                    wall,
                    h5["map/class"][()],
                    h5["map/whirl"][()],
                    int(h5.attrs["simulated_count"]),
                )
        _pool_efficiency(axes)
        base_wall, base_cls, base_whirl, _ = results["RK4, full grid"]
        for name, (wall, cls, whirl, n) in results.items():
            agree = np.mean((cls == base_cls) & (whirl == base_whirl))
            note = f"{n} simulated, {720 / wall:.0f} grid points/s"
            if name == "auto, 1 worker":
                eff = wall / (2 * results["auto"][0])
                note += f"; end-to-end parallel efficiency on 2 workers {eff:.0%}"
            _row("72 x 10 map", name, wall, base_wall, f"{agree:.1%} classes agree", None, note)


def _pool_efficiency(axes) -> None:
    """The execution engine alone: the map's 720 adaptive trajectories in-process, then on
    a warm pool of 2 (workers started and the kernel loaded beforehand)."""
    from auxbear.execution.executors import CaseRunner

    text = STUDY.format(**MAP_METHOD, t_end=0.2, save_every=10000, window=0.05, beta=135)
    from auxbear.study import expand

    cases = expand(load_study_text(text, "bench"), {a.path: list(a.values) for a in axes})
    t0 = time.perf_counter()
    for c in cases:
        simulate(c)
    serial = time.perf_counter() - t0
    with CaseRunner(2) as runner:
        sum(1 for _ in runner.run(cases[:8]))
        t0 = time.perf_counter()
        sum(1 for _ in runner.run(cases))
        pooled = time.perf_counter() - t0
    _row(
        "72 x 10 map",
        "auto, warm pool of 2 vs in-process",
        pooled,
        None,
        f"efficiency {serial / (2 * pooled):.0%}",
        None,
        f"in-process {serial:.2f} s; start-up excluded",
    )


def rhs_cost(n: int = 2_000_000) -> None:
    """Nanoseconds per right-hand-side call, without and in contact, and the share of the
    contact law's inversion (the profile that decides where kernel time goes)."""
    from numba import njit

    from auxbear.kernel.forces import hertz_force
    from auxbear.kernel.pack import mount_schedule
    from auxbear.kernel.rhs import rhs
    from auxbear.model.control import control_array
    from auxbear.model.system import System

    @njit
    def calls(n, y, P, mount, act, ctrl, out, diag):
        s = 0.0
        for i in range(n):
            y[0] += 1e-15  # defeat hoisting
            s += rhs(i * 1e-9, y, P, mount, act, ctrl, out, diag)
        return s

    @njit
    def inversions(n, delta, K, C):
        s = 0.0
        for i in range(n):
            s += hertz_force(delta + i * 1e-18, K, C)
        return s

    system = System()
    P, mount = pack_parameters(system), mount_schedule(system)
    act, ctrl = np.zeros((0, 5)), control_array(None, None, None)
    out, diag = np.empty(L.N_STATE), np.empty(L.N_DIAG)
    for label, x in (("no contact", -3e-4), ("in contact (2 kN)", -5.04e-4)):
        y = np.zeros(L.N_STATE)
        y[L.XR] = x
        calls(10, y, P, mount, act, ctrl, out, diag)
        wall = _best(lambda y=y: calls(n, y, P, mount, act, ctrl, out, diag))[0]
        _row(
            "right-hand side", f"one call, {label}", None, None, f"{wall / n * 1e9:.0f} ns per call"
        )
    from benchmarks.rk_step import compare

    hand, loop = compare()
    _row(
        "right-hand side",
        "RK4 step, stages written out by hand",
        None,
        None,
        f"{hand * 1e9:.0f} ns per step",
    )
    _row(
        "right-hand side",
        "RK4 step, tableau loop (runge_kutta.rk_stages)",
        None,
        None,
        f"{loop * 1e9:.0f} ns per step",
        note=f"{loop / hand:.3f} x the hand-written step, same bits",
    )
    h = system.hertz()
    inversions(10, 4e-6, h.K, h.C)
    wall = _best(lambda: inversions(n, 4e-6, h.K, h.C))[0]
    _row(
        "right-hand side",
        "contact law inversion alone (Lambert W_-1)",
        None,
        None,
        f"{wall / n * 1e9:.0f} ns per call",
    )


def start_up() -> None:
    exe = [sys.executable, "-m", "auxbear"]
    best = min(_timed(exe + ["--help"]) for _ in range(5))
    _row("start-up", "auxbear --help", best, None, "", None, "numba, h5py, matplotlib not imported")
    with tempfile.TemporaryDirectory() as d:
        study = Path(d) / "tiny.yaml"
        study.write_text(
            STUDY.format(
                method="rk4",
                dt=2e-6,
                t_end=0.001,
                save_every=50,
                rtol=1e-6,
                window=0.0005,
                beta=135,
            )
        )
        run = exe + ["run", str(study), "-o", str(Path(d) / "t.h5"), "-q", "--force"]
        _timed(run)  # warm the cache
        wall = min(_timed(run) for _ in range(3))
        compute = _best(lambda: simulate(_case(135, t_end=0.001, save_every=50)))[0]
        _row(
            "start-up",
            "auxbear run, warm Numba cache",
            wall,
            None,
            "",
            None,
            f"overhead {wall - compute:.2f} s over {compute * 1e3:.1f} ms of simulation",
        )


def _timed(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def memory() -> None:
    with tempfile.TemporaryDirectory() as d:
        cmd = [
            sys.executable,
            "-m",
            "auxbear",
            "map",
            "--beta-range",
            "-180:176.4:100",
            "--v-range",
            "0.05:0.5:100",
            "--method",
            MAP_METHOD["method"],
            "--dt",
            "2e-5",
            "--early-exit",
            "-j",
            "1",
            "-q",
            "-o",
            str(Path(d) / "m.h5"),
        ]
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        wall = _timed(cmd)
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        _row(
            "memory",
            "100 x 100 map (auto, early exit, refinement, 1 process)",
            wall,
            None,
            f"peak {max(peak, before) / 1024:.0f} MB resident",
            None,
            "",
        )


def attractors() -> None:
    """One orbit solve against one trajectory; the asymptotic map against brute force."""
    from auxbear.attractors.asymptotic import check_orbit
    from auxbear.execution.mapping import run_map
    from auxbear.execution.maps import Axis

    rub = _case(135.0, method="auto", dt=2e-5)
    rk4 = _case(135.0)
    settled = integrate(rub)
    names = (
        "trajectory to 0.2 s, RK4 at 2 us",
        "trajectory to 0.2 s, auto",
        "first orbit check of a process (shot, then canonical), from 0.2 s",
    )
    walls, outs = _round_robin(
        [
            lambda: integrate(rk4),
            lambda: integrate(rub),
            lambda: _forget_orbits() or check_orbit(rub, settled),
        ]  # a solve, not a cache hit
    )
    o = outs[2].orbit
    for name, wall in zip(names, walls, strict=True):
        note = ""
        if name == names[2]:
            note = (
                f"{o.iterations} Newton iterations, {o.rk4_steps} RK4 steps; max |mu| "
                f"{o.floquet.max_multiplier:.6f}; {wall / walls[1]:.2f}x the auto trajectory"
            )
        _row("Figure 4 orbit", name, wall, walls[0], "", None, note)

    from auxbear.attractors.branch import continue_case
    from auxbear.study import load_study_text

    loaded = load_study_text(STUDY.format(method="auto", dt=2e-5, t_end=0.2, save_every=10000,
                                          rtol=1e-6, window=0.05, beta=135.0), "bench")  # fmt: skip
    t0 = time.perf_counter()
    _, branch = continue_case(loaded, None, "magnetic_bearing.w_I", 10.0, 0.5)
    wall = time.perf_counter() - t0
    _row(
        "Figure 4 orbit",
        "continuation over w_I from 10 to 0.5 rad/s",
        wall,
        None,
        "",
        None,
        f"{len(branch.p)} points, {len(branch.p) / wall:.1f} points/s (start-up trajectory included)",
    )

    axes = [
        Axis("initial.beta_deg", tuple(np.linspace(-180, 175, 72))),
        Axis("initial.V", tuple(np.linspace(0.05, 0.5, 10))),
    ]
    brute = {**MAP_METHOD, "t_end": 5.0, "horizon": "t_end", "early_exit": False}
    asym = {**MAP_METHOD, "horizon": "asymptotic", "early_exit": True}
    import h5py

    with tempfile.TemporaryDirectory() as d:
        out = {}
        for name, integ, refine in (
            ("brute force to t_end = 5 s, full grid", brute, 0),
            ("asymptotic, auto + early exit, full grid", asym, 0),
            ("asymptotic, auto + early exit + refinement", asym, 2),
        ):
            path = Path(d) / f"{len(out)}.h5"
            t0 = time.perf_counter()
            _forget_orbits()
            run_map(axes, path, refine_levels=refine, workers=2, integration=integ)
            wall = time.perf_counter() - t0
            with h5py.File(path) as h5:
                g = h5["map"]
                final = g["destination"][()] if "destination" in g else g["class"][()]
                out[name] = (wall, final, int(h5.attrs["simulated_count"]))
        base_wall, base_final, _ = out["brute force to t_end = 5 s, full grid"]
        for name, (wall, final, n) in out.items():
            agree = np.mean(final == base_final)
            _row(
                "asymptotic 72 x 10 map",
                name,
                wall,
                base_wall,
                f"{agree:.1%} destinations agree",
                None,
                f"{n} simulated; ratio to brute force {wall / base_wall:.3f}",
            )


def print_table() -> None:
    print(
        f"{'group':22s} {'what':58s} {'wall [s]':>9s} {'vs RK4':>7s}  {'accuracy / agreement':26s} "
        f"{'final window':30s} notes"
    )
    for group, name, wall, ratio, acc, stats, note in ROWS:
        r = "" if ratio is None or math.isnan(ratio) else f"{ratio:.3f}"
        w = "-" if wall is None or math.isnan(wall) else f"{wall:.3f}"
        print(f"{group:22s} {name:58s} {w:>9s} {r:>7s}  {acc:26s} {stats:30s} {note}")


def main(
    t_end: float = 0.2,
    parts=("trajectories", "rhs", "maps", "attractors", "start-up", "memory"),
) -> None:
    ROWS.clear()
    for part in parts:
        {
            "trajectories": lambda: trajectories(t_end),
            "rhs": rhs_cost,
            "maps": maps,
            "start-up": start_up,
            "memory": memory,
            "attractors": attractors,
        }[part]()
    print_table()


# --- runner overhead --------------------------------------------------------------------------
OVERHEAD_STUDY = """
name: overhead
integration: {{dt: 2.0e-6, t_end: {t_end}, save_every: 1000}}
metrics: {{final_window: {window}}}
cases:
  - name: c
    initial: {{V: 0.3, beta_deg: 135}}
sweep:
  initial.beta_deg: {{start: -180, stop: 179, num: {n}}}
"""


def runner_overhead(n: int = 400, t_end: float = 0.004) -> None:
    """Per-trajectory cost of the process pool and of Dask (local cluster, 2 workers) on
    short trajectories, against simulating in-process, all in this run. Start-up (workers
    started and the kernel loaded, measured with a first batch of 8) is reported apart."""
    from auxbear.execution.cluster import DaskRunner
    from auxbear.execution.executors import CaseRunner

    text = OVERHEAD_STUDY.format(t_end=t_end, window=t_end / 2, n=n)
    cases = load_study_text(text, "overhead").cases()
    simulate(cases[0])
    t0 = time.perf_counter()
    for c in cases:
        simulate(c)
    serial = time.perf_counter() - t0
    rows = [("in-process, 1 core", 0.0, serial)]
    for name, make in (
        ("process pool, 2 workers", lambda: CaseRunner(2)),
        ("Dask local cluster, 2 workers", lambda: DaskRunner("local:2")),
    ):
        t0 = time.perf_counter()
        with make() as runner:
            sum(1 for _ in runner.run(cases[:8]))  # start-up: workers up, kernel loaded
            started = time.perf_counter()
            done = sum(1 for _ in runner.run(cases))
            wall = time.perf_counter() - started
        assert done == n
        rows.append((name, started - t0, wall))
    print(f"{n} trajectories of {t_end * 1e3:g} ms (about {serial / n * 1e3:.2f} ms of work each)")
    print(
        f"{'runner':32s} {'start-up [s]':>12s} {'wall [s]':>9s} {'per traj [ms]':>14s} "
        f"{'vs in-process':>14s}"
    )
    for name, startup, wall in rows:
        print(
            f"{name:32s} {startup:12.2f} {wall:9.3f} {wall / n * 1e3:14.3f} {wall / serial:13.2f}x"
        )
