"""The plain baseline a map is measured against: every grid point integrated by fixed-step
classical RK4 at dt = 2 us (the paper's step, and RK4's converged step for this model:
MODEL.md) to t_end = 0.2 s, and classed by its own simple rule on the final 0.05 s. This is
the naive snapshot a map replaces, and the "vs RK4" base of every other benchmark.

Independent of the kernel's drivers: it shares only the model's right-hand side
(``auxbear.kernel.rhs.rhs``, the per-step physics) and the packed parameters; the RK4 loop,
the contact test and the classification below are its own (no ``kernel.rk4`` loop, no
``kernel.flow``, no adaptive driver, no accumulators or classifier).

Contact, as MODEL.md has it (eqs. 4-7): ``|z_r - z_b| > c_r``, tested at every step's state.
Classes over the steps of the final window ``[t_end - 0.05 s, t_end]``:

- ``diverged``: a non-finite state, a penetration past the contact law's limit delta* (the
  right-hand side returns a negative force there: eq. 7 has no solution), or the rotor at
  the magnetic bearing's clearance c_m in either axis (the stator);
- ``recovered``: no step of the window in contact (this includes never touching);
- ``persistent_rub``: every step of the window in contact;
- ``intermittent``: some, not all.

``classify_points(cases, workers=2)`` runs the points over a forked pool of ``workers``
processes (the compiled loop loaded first in the parent, so the workers inherit it).
"""

from __future__ import annotations

import math
import multiprocessing
import sys

import numpy as np
from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.pack import pack_parameters, pack_shock
from auxbear.kernel.rhs import rhs

DT = 2.0e-6  # [s]
T_END = 0.2  # [s]
WINDOW = 0.05  # [s]
CLASSES = ("recovered", "persistent_rub", "intermittent", "diverged")
RECOVERED, PERSISTENT_RUB, INTERMITTENT, DIVERGED = range(4)
AXES = (  # the default 72 x 10 map (benchmarks.bench.maps)
    ("initial.beta_deg", np.linspace(-180, 175, 72)),
    ("initial.V", np.linspace(0.05, 0.5, 10)),
)


@njit(cache=True)
def _in_contact(y, c_r):
    dx = y[L.XR] - y[L.XB]
    dy = y[L.YR] - y[L.YB]
    return math.sqrt(dx * dx + dy * dy) > c_r


@njit(cache=True)
def _along(out, y, h, k):
    """``out = y + h k``, in place."""
    for j in range(y.shape[0]):
        out[j] = y[j] + h * k[j]
    return out


@njit(cache=True)
def _bad(y, c_m):
    for k in range(y.shape[0]):
        if not math.isfinite(y[k]):
            return True
    return abs(y[L.XR]) >= c_m or abs(y[L.YR]) >= c_m


@njit(cache=True)
def rk4_window(y0, t0, P, mount, act, ctrl, dt, n_steps, n_window, y_out):
    """``n_steps`` classical RK4 steps of ``dt`` from ``y0`` at ``t0``; the final state into
    ``y_out``. Returns ``(code, window_steps, contact_steps, steps_done)``: the class code
    (``CLASSES``) from the last ``n_window + 1`` step states, ``t0 + i dt`` for
    ``i >= n_steps - n_window`` (both ends included)."""
    n = y0.shape[0]
    y = y0.copy()
    ctrl = ctrl.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    diag = np.empty(L.N_DIAG)
    c_r = P[L.P_C_R]
    c_m = P[L.P_C_M]
    first = n_steps - n_window
    win = 0
    touched = 0
    h2 = 0.5 * dt
    for i in range(n_steps + 1):
        if _bad(y, c_m):
            y_out[:] = y
            return DIVERGED, win, touched, i
        if i >= first:
            win += 1
            if _in_contact(y, c_r):
                touched += 1
        if i == n_steps:
            break
        t = t0 + i * dt
        # the classical stages: k1 at y, k2 and k3 at half steps, k4 at a full step
        ok = rhs(t, y, P, mount, act, ctrl, k1, diag) >= 0.0
        ok = ok and rhs(t + h2, _along(tmp, y, h2, k1), P, mount, act, ctrl, k2, diag) >= 0.0
        ok = ok and rhs(t + h2, _along(tmp, y, h2, k2), P, mount, act, ctrl, k3, diag) >= 0.0
        ok = ok and rhs(t + dt, _along(tmp, y, dt, k3), P, mount, act, ctrl, k4, diag) >= 0.0
        if not ok:  # a penetration past the contact law's limit
            y_out[:] = y
            return DIVERGED, win, touched, i
        for k in range(n):
            y[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
    y_out[:] = y
    if touched == 0:
        return RECOVERED, win, touched, n_steps
    if touched == win:
        return PERSISTENT_RUB, win, touched, n_steps
    return INTERMITTENT, win, touched, n_steps


def packed(case) -> tuple:
    """What the loop needs of a resolved case, started as the kernel would start it
    (``execution.levitated.with_levitated_start``, as ``execution.simulate.integrate``)."""
    from auxbear.execution.levitated import with_levitated_start

    case = with_levitated_start(case)
    P = pack_parameters(case.system)
    pack_shock(P, case.shock)
    return (np.ascontiguousarray(case.y0, dtype=np.float64), P, case.mount, case.actuation,
            case.ctrl)  # fmt: skip


def trajectory(args, t_end=T_END, dt=DT, window=WINDOW, t0=0.0):
    """``(class, final state, window steps, contact steps)`` of one packed point."""
    y0, P, mount, act, ctrl = args
    n_steps = round(t_end / dt)
    n_window = min(n_steps, round(window / dt))
    y_out = np.empty_like(y0)
    code, win, touched, _ = rk4_window(y0, t0, P, mount, act, ctrl, dt, n_steps, n_window, y_out)
    return CLASSES[code], y_out, win, touched


def _classify_one(args, dt=DT) -> str:
    return trajectory(args, dt=dt)[0]


def warm(args) -> None:
    """Compile (or load from the cache) the loop, on ten steps of one point."""
    y0, P, mount, act, ctrl = args
    rk4_window(y0, 0.0, P, mount, act, ctrl, DT, 10, 5, np.empty_like(y0))


def pool_kind(workers: int) -> str:
    if workers <= 1:
        return "in-process, 1 process"
    how = "forked" if sys.platform.startswith("linux") else "spawned"
    return f"multiprocessing pool of {workers} {how} processes"


def classify_points(cases, workers: int = 2, dt: float = DT) -> list[str]:
    """The plain class of every case (in order), at steps ``dt``, on ``workers`` processes."""
    import functools

    items = [packed(c) for c in cases]
    if not items:
        return []
    warm(items[0])  # compiled (or loaded) here, inherited by forked workers
    if workers <= 1 or len(items) == 1:
        return [_classify_one(a, dt) for a in items]
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    with multiprocessing.get_context(method).Pool(workers) as pool:
        chunk = max(1, min(8, len(items) // (workers * 16)))
        return pool.map(functools.partial(_classify_one, dt=dt), items, chunksize=chunk)


def map_cases(integration: dict | None = None, axes=AXES) -> list:
    """The resolved cases of the default 72 x 10 beta x V map (the built-in base
    ``execution.mapping.DEFAULT_MAP_BASE``), in C order over (beta, V)."""
    from auxbear.execution.mapping import MapGrid, base_study
    from auxbear.execution.maps import Axis

    grid = MapGrid(base_study(None, integration), None, [Axis(p, tuple(v)) for p, v in axes], False)
    return [grid.case_at(idx) for idx in np.ndindex(grid.shape)]


def point_case(beta_deg: float, V: float, integration: dict | None = None):
    """The map base's case at one (beta, V) point, resolved as a map cell is."""
    (case,) = map_cases(integration, (("initial.beta_deg", [beta_deg]), ("initial.V", [V])))
    return case


if __name__ == "__main__":
    import time

    cases = map_cases()
    t0 = time.perf_counter()
    classes = classify_points(cases)
    wall = time.perf_counter() - t0
    counts = {c: classes.count(c) for c in CLASSES}
    print(f"{len(cases)} points in {wall:.2f} s ({pool_kind(2)}): {counts}")
