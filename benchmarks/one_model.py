"""``python -m benchmarks --what one-model``: the paper's rotor on its own kernel against the
same rotor as the one-station ``kind: point`` description, side by side in one process: a
right-hand-side call (free flight and in contact) and Figure 4's RK4 trajectory (kernel
only, 1 s at 2 us). This is the cost that decides whether the paper kernel can go (issue
25: one model, at most the paper kernel's time).
"""

from __future__ import annotations

import math
import time

import numpy as np
import yaml

POINT = {"rotor": {"kind": "point"}, "unbalances": [{"magnitude": 4.25e-4}],
         "magnetic_bearings": [{"name": "MB"}], "auxiliary_bearings": [{"name": "AB"}]}  # fmt: skip


def _case(system, t_end: float = 1.0):
    from auxbear.study import load_study_text

    doc = {"name": "s", "integration": {"method": "rk4", "dt": 2e-6, "t_end": t_end,
                                        "horizon": "t_end"},
           "cases": [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}}]}  # fmt: skip
    if system is not None:
        doc["system"] = system
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    return case


def _best(fn, repeats: int = 3) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _systems():
    from auxbear.kernel.pack import pack_parameters
    from auxbear.kernel.systems import PointSystem
    from auxbear.rotors import integration as I
    from auxbear.rotors.model import kernel_arrays

    paper, point = _case(None), _case(POINT)
    st = point.stations
    station = I.station_system(kernel_arrays(st.model), st, None)
    return paper, point, PointSystem(pack_parameters(paper.system), paper.mount,
                                     paper.actuation), station  # fmt: skip


def _rhs_rows(paper, point, ps, ss, n: int = 1_000_000) -> list[tuple]:
    from numba import njit

    from auxbear.kernel import layout as L
    from auxbear.kernel.systems import system_rhs

    @njit
    def calls(s, y, ctrl, n, fcv, diag):
        dydt = np.empty_like(y)
        acc = 0.0
        for i in range(n):
            acc += system_rhs(s, 1e-3 * (i % 7), y, ctrl, dydt, fcv, diag) + dydt[3]
        return acc

    rows = []
    c_r = paper.system.bearing.clearance
    for label, x in (("free flight", 0.0), ("in contact (2 kN)", -1.008 * c_r)):
        yp, ys = paper.y0.copy(), point.y0.copy()
        yp[L.XR] = ys[0] = x  # the rotor's x (the one station's first coordinate)
        a = (ps, yp, paper.ctrl, n, np.zeros(1), np.zeros(L.N_DIAG))
        b = (ss, ys, point.stations.ctrl, n, np.zeros(1), np.zeros((1, L.N_DIAG)))
        calls(*a)
        calls(*b)
        tp, ts = _best(lambda a=a: calls(*a)), _best(lambda b=b: calls(*b))
        rows.append((f"right-hand side, {label} [ns a call]", tp / n * 1e9, ts / n * 1e9))
    return rows


def _kernel_row(paper, point, ps, ss) -> tuple:
    from auxbear.kernel import layout as L
    from auxbear.kernel import station_layout as SL
    from auxbear.kernel.rk4 import rk4_run
    from auxbear.rotors import integration as I
    from auxbear.rotors.model import kernel_arrays

    def run(system, case, y0, ctrl, P, width, nb):
        n_save = case.n_steps // case.save_every + 1
        fc = np.empty(n_save) if nb == 0 else np.empty((n_save, nb))
        acc = np.empty(L.N_ACCUM) if nb == 0 else np.empty((nb, L.N_ACCUM))
        rk4_run(system, y0, ctrl, P, case.dt, case.n_steps, case.save_every, case.window_start,
                case.window_mid, np.empty(n_save), np.empty((n_save, width)), fc, acc,
                np.empty(width), np.zeros(L.N_WATCH))  # fmt: skip

    P = ps.P.copy()
    P[L.P_EARLY_AFTER], P[L.P_EARLY_RUB] = math.inf, -math.inf
    st = point.stations
    arrays = kernel_arrays(st.model)
    Pst = I.bearing_parameters(arrays, st.model, math.inf, -math.inf)
    width = int(arrays["off"][SL.O_SIZE])

    def paper_run():
        run(ps, paper, paper.y0, paper.ctrl, P, L.N_STATE, 0)

    def point_run():
        run(ss, point, point.y0, st.ctrl, Pst, width, 1)

    paper_run()
    point_run()
    return ("Figure 4, RK4 2 us, 1 s, kernel only [s]", _best(paper_run), _best(point_run))


def one_model() -> None:
    paper, point, ps, ss = _systems()
    rows = [*_rhs_rows(paper, point, ps, ss), _kernel_row(paper, point, ps, ss)]
    print("| | paper kernel | one-station description | ratio |")
    print("| --- | --- | --- | --- |")
    for label, a, b in rows:
        print(f"| {label} | {a:.4g} | {b:.4g} | {b / a:.2f} |")
