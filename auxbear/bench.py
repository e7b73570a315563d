"""``auxbear bench``: the Figure 4 trajectory with fixed-step RK4 (Numba) against scipy's
``solve_ivp`` (DOP853, plain-Python right-hand side) at matched accuracy, in one run.

Accuracy is measured against a converged reference (RK4 at dt = 0.5 us): the state error at
20 ms (MODEL.md: long trajectories are only comparable statistically), and the final-window
metrics. scipy's tolerance is the loosest of a ladder whose 20 ms error is no worse than
RK4's at dt = 2 us. Times are best-of-n wall clock on one core; only ratios measured side by
side in this run mean anything on a shared machine.
"""

from __future__ import annotations

import math
import time

import numpy as np

from auxbear.kernel import layout as L
from auxbear.kernel.pack import pack_parameters
from auxbear.metrics import wrap_deg
from auxbear.reference_rhs import make_python_rhs
from auxbear.simulate import simulate
from auxbear.study import load_study_text

STUDY = """
name: bench-fig4
integration: {{dt: {dt}, t_end: {t_end}, save_every: {save_every}}}
metrics: {{final_window: {window}}}
cases:
  - name: beta+135
    initial: {{V: 0.3, beta_deg: 135}}
"""
T_CHECK = 0.02  # [s] pointwise comparison time
POS = [L.XR, L.YR, L.XB, L.YB]


def _case(dt, t_end, save_every):
    text = STUDY.format(dt=dt, t_end=t_end, save_every=save_every, window=min(0.05, t_end / 2))
    (case,) = load_study_text(text, "bench").cases()
    return case


def _state_at(res, t):
    k = int(np.argmin(np.abs(res.t - t)))
    assert abs(res.t[k] - t) < 1e-9
    return res.state[k]


def _best_time(fn, repeats):
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _scipy_metrics(sol, case):
    """Final-window metrics of a dense scipy solution, sampled at the RK4 step."""
    from auxbear.kernel.rhs import contact_force

    t = np.arange(case.window_start, case.t_end, case.dt)
    y = sol.sol(t)
    P = pack_parameters(case.system)
    fc = np.array([contact_force(y[:, k], P) for k in range(t.size)])
    z = (y[L.XR] + 1j * y[L.YR]) * np.exp(-1j * case.system.rotor.speed * t)
    sync = z.mean()
    return {
        "final_mean_contact_force": float(fc.mean()),
        "final_contact_fraction": float(np.mean(fc > 0)),
        "sync_phase_lag_deg": wrap_deg(-math.degrees(math.atan2(sync.imag, sync.real))),
    }


def main(t_end: float = 0.2, repeats: int = 3) -> None:
    from scipy.integrate import solve_ivp

    save = round(T_CHECK / 2e-6 / 100)  # a saved row lands exactly on T_CHECK for each dt
    ref_case = _case(0.5e-6, t_end, save * 4)
    rk4_case = _case(2e-6, t_end, save)
    simulate(rk4_case)  # compile or load the cache outside the timing

    ref = simulate(ref_case)
    ref_check = _state_at(ref, T_CHECK)[POS]
    t_rk4, rk4 = _best_time(lambda: simulate(rk4_case), repeats)
    err_rk4 = float(np.max(np.abs(_state_at(rk4, T_CHECK)[POS] - ref_check)))

    P = pack_parameters(rk4_case.system)
    f = make_python_rhs(P, rk4_case.mount, rk4_case.actuation)
    chosen = None
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        sol = solve_ivp(f, (0, T_CHECK), rk4_case.y0, method="DOP853", rtol=rtol, atol=rtol * 1e-4)
        err = float(np.max(np.abs(sol.y[POS, -1] - ref_check)))
        if err <= err_rk4:
            chosen = rtol
            break
    if chosen is None:
        print("scipy DOP853 did not reach RK4's accuracy at rtol 1e-12; no ratio")
        return
    t_sp, sol = _best_time(
        lambda: solve_ivp(
            f,
            (0, t_end),
            rk4_case.y0,
            method="DOP853",
            rtol=chosen,
            atol=chosen * 1e-4,
            dense_output=True,
        ),
        1,
    )
    err_sp = float(np.max(np.abs(sol.sol(T_CHECK)[POS] - ref_check)))
    sp_metrics = _scipy_metrics(sol, rk4_case)

    rows = [
        ("reference RK4 dt=0.5us", None, 0.0, ref.metrics, None),
        ("Numba RK4 dt=2us", t_rk4, err_rk4, rk4.metrics, None),
        (f"scipy DOP853 rtol={chosen:g}", t_sp, err_sp, sp_metrics, sol.nfev),
    ]
    print(f"Figure 4 trajectory (V = 0.3 m/s, beta = +135 deg), t_end = {t_end:g} s, one core")
    print(
        f"{'method':28s} {'wall [s]':>9s} {'s per sim s':>11s} {'err@20ms [m]':>13s} "
        f"{'mean f_c [N]':>12s} {'contact':>8s} {'lag [deg]':>9s} {'RHS calls':>10s} {'vs RK4':>7s}"
    )
    for name, wall, err, m, nfev in rows:
        calls = (
            nfev
            if nfev is not None
            else (4 * round(t_end / 2e-6) if wall and "RK4" in name else None)
        )
        print(
            f"{name:28s} {'-' if wall is None else f'{wall:.3f}':>9s} "
            f"{'-' if wall is None else f'{wall / t_end:.3f}':>11s} {err:13.2e} "
            f"{m['final_mean_contact_force']:12.0f} {m['final_contact_fraction']:8.3f} "
            f"{m['sync_phase_lag_deg']:9.1f} {'-' if calls is None else calls:>10} "
            f"{'-' if wall is None else f'{wall / t_rk4:.1f}x':>7s}"
        )
    print(f"scipy DOP853 / Numba RK4 wall-time ratio: {t_sp / t_rk4:.1f}")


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
    from auxbear.cluster import DaskRunner
    from auxbear.runner import CaseRunner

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
