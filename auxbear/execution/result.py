"""What one trajectory gives: its saved history and its metrics (``CaseResult``), on its own
so that every integrator, the point rotor's and the rotor descriptions', can return it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auxbear.kernel import layout as L


@dataclass
class CaseResult:
    """History (saved rows only) and metrics of one trajectory, SI units."""

    name: str
    t: np.ndarray  # (N,) [s]
    state: np.ndarray  # (N, N_STATE) [layout.XR ...]
    contact_force: np.ndarray  # (N,) [N]
    metrics: dict
    final_t: float = -1.0  # where the run ended [s] (-1 if it failed) ...
    final_state: np.ndarray | None = None  # ... and its state, saved or not
    follow_on: object = None  # an unstable rub's OrbitCheck whose follow-on the caller owes
    # (``attractors.asymptotic.follow_on``); None once its destination is in the metrics

    @property
    def rotor(self) -> np.ndarray:
        return self.state[:, [L.XR, L.YR]]

    @property
    def bearing(self) -> np.ndarray:
        return self.state[:, [L.XB, L.YB]]
