"""One trajectory: a resolved case through the kernel into a result with metrics."""

from __future__ import annotations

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


def simulate(case: ResolvedCase) -> CaseResult:
    from auxbear.kernel.rk4 import integrate_rk4  # numba: imported only when simulating

    n_save = case.n_steps // case.save_every + 1
    out_t = np.empty(n_save)
    out_y = np.empty((n_save, L.N_STATE))
    out_fc = np.empty(n_save)
    acc = np.empty(L.N_ACCUM)
    status, n_saved = integrate_rk4(
        case.y0,
        pack_parameters(case.system),
        case.mount,
        case.actuation,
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
    metrics = metrics_from_accumulators(acc, status, case)
    return CaseResult(case.name, out_t[:n_saved], out_y[:n_saved], out_fc[:n_saved], metrics)
