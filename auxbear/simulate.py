"""One trajectory: a resolved case through the kernel into a result with metrics."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.kernel import layout as L
from auxbear.kernel.pack import pack_parameters
from auxbear.metrics import metrics_from_accumulators
from auxbear.study import ResolvedCase


@dataclass
class CaseResult:
    """History (saved rows only) and metrics of one trajectory, SI units."""

    name: str
    t: np.ndarray  # (N,) [s]
    state: np.ndarray  # (N, 10) [layout.XR ...]
    contact_force: np.ndarray  # (N,) [N]
    metrics: dict

    @property
    def rotor(self) -> np.ndarray:
        return self.state[:, [L.XR, L.YR]]

    @property
    def bearing(self) -> np.ndarray:
        return self.state[:, [L.XB, L.YB]]


def supervisor_reference(case: ResolvedCase) -> tuple[float, dict]:
    """Absolute phase [rad] of the supervisor's orbit, and what it was referenced to."""
    sup, system = case.supervisor, case.system
    true_phase = math.radians(system.rotor.unbalance_phase_deg)
    info = {}
    if sup.unbalance_phase == "estimated":
        from auxbear.estimate import estimate_unbalance_phase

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


def simulate(case: ResolvedCase) -> CaseResult:
    from auxbear.kernel.rk4 import integrate_rk4  # numba: imported only when simulating

    n_save = case.n_steps // case.save_every + 1
    out_t = np.empty(n_save)
    out_y = np.empty((n_save, L.N_STATE))
    out_fc = np.empty(n_save)
    acc = np.empty(L.N_ACCUM)
    ctrl = case.ctrl.copy()
    extra = {}
    if case.supervisor is not None:
        ctrl[L.C_SUP_PHASE], extra = supervisor_reference(case)
    status, n_saved = integrate_rk4(
        case.y0,
        pack_parameters(case.system),
        case.mount,
        case.actuation,
        ctrl,
        case.dt,
        case.n_steps,
        case.save_every,
        case.window_start,
        case.window_mid,
        out_t,
        out_y,
        out_fc,
        acc,
    )
    metrics = {**metrics_from_accumulators(acc, status, case), **extra}
    return CaseResult(case.name, out_t[:n_saved], out_y[:n_saved], out_fc[:n_saved], metrics)
