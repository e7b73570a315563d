"""The RK4 step two ways on the same right-hand side (``python -m benchmarks --what rhs``): its
stages written out by hand, as ``kernel/rk4.py`` had them before issue 14, and the tableau
loop ``runge_kutta.rk_stages`` with ``rk_update`` that the kernel uses now. Both integrate
the Figure 3 start (contact-free after its first bounce: the right-hand side is at its
cheapest, so the stepper's own cost shows most) and must give the same bits."""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.rhs import rhs
from auxbear.kernel.runge_kutta import rk_stages, rk_update
from auxbear.kernel.systems import PointSystem
from auxbear.kernel.tableaux import RK4_B_DENOMINATOR, RK4_NODES, RK4_ROWS, RK4_WEIGHTS


@njit
def hand_written(y, P, mount, act, ctrl, dt, n_steps):
    n = y.shape[0]
    k1, k2, k3, k4, tmp = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    diag, scratch = np.empty(L.N_DIAG), np.empty(L.N_DIAG)
    for i in range(n_steps):
        t = i * dt
        rhs(t, y, P, mount, act, ctrl, k1, diag)
        for k in range(n):
            tmp[k] = y[k] + 0.5 * dt * k1[k]
        if rhs(t + 0.5 * dt, tmp, P, mount, act, ctrl, k2, scratch) < 0.0:
            return -1
        for k in range(n):
            tmp[k] = y[k] + 0.5 * dt * k2[k]
        if rhs(t + 0.5 * dt, tmp, P, mount, act, ctrl, k3, scratch) < 0.0:
            return -1
        for k in range(n):
            tmp[k] = y[k] + dt * k3[k]
        if rhs(t + dt, tmp, P, mount, act, ctrl, k4, scratch) < 0.0:
            return -1
        for k in range(n):
            y[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
    return 0


@njit
def tableau_loop(y, P, mount, act, ctrl, dt, n_steps):
    n = y.shape[0]
    K = np.empty((len(RK4_WEIGHTS), n))
    f0 = K[0]
    tmp = np.empty(n)
    diag, scratch = np.empty(L.N_DIAG), np.empty(L.N_DIAG)
    fc_stage = np.empty(1)
    system = PointSystem(P, mount, act)
    for i in range(n_steps):
        t = i * dt
        rhs(t, y, P, mount, act, ctrl, f0, diag)
        _, fc, _, _ = rk_stages(
            system, t, y, dt, RK4_ROWS, RK4_NODES, t + dt, ctrl, K, tmp, fc_stage, scratch,
            fc_stage, scratch,
        )  # fmt: skip
        if fc < 0.0:
            return -1
        rk_update(y, dt, RK4_WEIGHTS, RK4_B_DENOMINATOR, K)
    return 0


def compare(n_steps: int = 100_000, rounds: int = 15) -> tuple[float, float]:
    """Seconds per step of each, best of ``rounds`` interleaved rounds."""
    from auxbear.kernel.pack import pack_parameters
    from auxbear.study import load_study_text

    text = (
        "name: b\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.2}\n"
        "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: -135}\n"
    )
    (case,) = load_study_text(text, "bench").cases()
    args = (pack_parameters(case.system), case.mount, case.actuation, case.ctrl, 2e-6, n_steps)
    ends = []
    for fn in (hand_written, tableau_loop):
        y = case.y0.copy()
        fn(y, *args)
        ends.append(y)
    assert np.array_equal(ends[0], ends[1]), "the two RK4 steps must give the same bits"
    best = [math.inf, math.inf]
    for _ in range(rounds):
        for i, fn in enumerate((hand_written, tableau_loop)):
            y = case.y0.copy()
            t0 = time.perf_counter()
            fn(y, *args)
            best[i] = min(best[i], time.perf_counter() - t0)
    return best[0] / n_steps, best[1] / n_steps
