"""One trajectory: a resolved case, from its own initial state, through the kernel into a
result with the metrics of its final window. Below the orbit solver (``attractors``), which
runs trajectories through it; ``execution.simulate`` is the case above both."""

from __future__ import annotations

import math

import numpy as np

from auxbear.analysis.metrics import metrics_from_accumulators
from auxbear.execution.result import CaseResult
from auxbear.execution.watch import run_watched
from auxbear.kernel import layout as L
from auxbear.kernel.pack import history_rows, pack_parameters, pack_shock, pack_until
from auxbear.study import ResolvedCase


def supervisor_reference(case: ResolvedCase) -> tuple[float, dict]:
    """Absolute phase [rad] of the supervisor's orbit, and what it was referenced to."""
    sup, system = case.supervisor, case.system
    true_phase = math.radians(system.rotor.unbalance_phase_deg)
    info = {}
    if sup.unbalance_phase == "estimated":
        from auxbear.model.estimate import estimate_unbalance_phase

        est = estimate_unbalance_phase(system, sup.sensor_noise, sup.estimation_time)
        reference = est.phase
        info = {
            "unbalance_phase_estimate_deg": math.degrees(est.phase),
            "unbalance_phase_estimate_std_deg": math.degrees(est.std),
        }
    else:
        reference = true_phase
    phase = reference + math.radians(sup.phase_error_deg + sup.phase_deg)
    return phase, info


def state_scales(system) -> np.ndarray:
    """A typical size of each state [SI], for the adaptive method's absolute tolerance:
    clearance for positions, clearance x speed for velocities, clearance / speed for the
    PID integral; a radian for the rotation angle, the speed for the spin speeds, the
    kinetic energy of a clearance-wide orbit for the work sums."""
    c_r, w = system.bearing.clearance, system.rotor.speed
    s = np.empty(L.N_STATE)
    s[[L.XR, L.YR, L.XB, L.YB, L.XP, L.YP]] = c_r
    s[[L.VXR, L.VYR, L.VXB, L.VYB]] = c_r * w
    s[[L.IX, L.IY]] = c_r / w
    s[L.TH] = 1.0
    s[[L.SPIN, L.RACE]] = w
    s[[L.W_FRIC, L.W_DAMP]] = system.rotor.mass * (c_r * w) ** 2
    return s


def breakpoints(case: ResolvedCase) -> np.ndarray:
    """Times where the right-hand side jumps: mount changes, actuation and law switching.
    The supervisor's revolution boundaries are not listed: the adaptive kernel ends steps
    there itself while a supervisor is enabled (``kernel.adaptive``)."""
    times = set(case.mount[1:, 0].tolist())
    for row in case.actuation:
        times.update(v for v in (row[3], row[4]) if math.isfinite(v))
    times.add(float(case.ctrl[L.C_LAW_START]))
    if case.shock is not None:  # the pulse's derivative jumps where it starts and ends
        times.update((case.shock.start, case.shock.end))
    return np.array(sorted(t for t in times if 0.0 < t < case.t_end), dtype=np.float64)


def early_exit_after(case: ResolvedCase) -> float:
    """From when the steady-state detector may end the run: after the last mount change;
    never with actuation, a control law or a supervisor (the contact-free motion is then
    not the levitated rotor's decaying transient that the detector bounds), nor where the
    rotor is not that levitated rotor at constant speed (gravity, a failed magnetic
    bearing, spin or race as states)."""
    if not case.early_exit or len(case.actuation) or case.ctrl[L.C_LAW] or case.ctrl[L.C_SUP]:
        return math.inf
    system = case.system
    if (system.environment.gravity > 0 or not case.mount[:, L.M_MB_ON].all()
            or system.rotor.spin != "constant" or system.bearing.race_inertia > 0):  # fmt: skip
        return math.inf
    after = float(case.mount[-1, 0]) if len(case.mount) > 1 else 0.0
    return max(after, case.shock.end) if case.shock is not None else after


def run(case: ResolvedCase) -> CaseResult:
    """The trajectory to t_end (or its early exit) from the case's own start, classed by its
    final window. A levitated start is found above this layer, by the orbit solver
    (``execution.simulate.integrate``), and arrives here as the case's ``y0``."""
    from auxbear.kernel.rk4 import integrate_rk4  # numba: imported only when simulating

    if case.levitated:
        raise ValueError(f"{case.name}: start the levitated case first (with_levitated_start)")
    if case.stations is not None:  # a rotor description: the multi-station kernel
        from auxbear.rotors.simulate import integrate_stations

        return integrate_stations(case)
    n_save = history_rows(case.n_steps, case.save_every, case.history_rows)
    out_t = np.empty(n_save)
    out_y = np.empty((n_save, L.N_STATE))
    out_fc = np.empty(n_save)
    acc = np.empty(L.N_ACCUM)
    ctrl = case.ctrl.copy()
    extra = {}
    if case.supervisor is not None:
        ctrl[L.C_SUP_PHASE], extra = supervisor_reference(case)
    P = pack_parameters(case.system)
    pack_shock(P, case.shock)
    P[L.P_EARLY_AFTER] = early_exit_after(case)
    # A rub candidate that the orbit check rejects costs a rerun: take candidates only in
    # the first half of the run, so a rejection costs at most half a run again.
    P[L.P_EARLY_RUB] = 0.5 * case.t_end if case.early_exit_rub else -math.inf
    pack_until(P, case.until_spin)
    common = (
        case.y0,
        P,
        case.mount,
        case.actuation,
        ctrl,
        case.dt,
        case.n_steps,
        case.save_every,
        case.window_start,
        case.window_mid,
    )
    if case.method != "rk4":
        from auxbear.kernel.adaptive import MODES, integrate_adaptive
        from auxbear.kernel.dopri5 import N_STATS

        atol = (case.atol if case.atol is not None else case.rtol) * state_scales(case.system)
        stats = np.empty(N_STATS)
        status, n_saved = run_watched(lambda watch: integrate_adaptive(
            *common, case.rtol, atol, breakpoints(case), out_t, out_y, out_fc, acc, stats,
            MODES[case.method], watch=watch,
        ), case.t_end)  # fmt: skip
    else:
        status, n_saved = run_watched(
            lambda watch: integrate_rk4(*common, out_t, out_y, out_fc, acc, watch), case.t_end
        )
    metrics = {**metrics_from_accumulators(acc, status, case), **extra}
    final = acc[L.A_FINAL_STATE : L.A_FINAL_STATE + L.N_STATE].copy()
    return CaseResult(
        case.name, out_t[:n_saved], out_y[:n_saved], out_fc[:n_saved], metrics,
        float(acc[L.A_FINAL_T]) if status == L.STATUS_OK else -1.0, final,
    )  # fmt: skip
