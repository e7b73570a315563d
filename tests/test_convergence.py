"""Fixed-step RK4 converges at order 4 on a smooth (contact-free) trajectory.

The reference is scipy's DOP853 at tight tolerance on the same right-hand side; the order is
the least-squares slope of log(error) against log(dt) as dt halves.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auxbear.kernel import layout as L
from auxbear.kernel.pack import pack_parameters
from auxbear.kernel.rhs import rhs
from tests.helpers import cases_from

BODY = """
cases:
  - name: smooth
    initial:
      rotor_position: [5.0e-5, -2.0e-5]
      rotor_velocity: [0.01, 0.02]
      bearing_position: [2.0e-5, 0.0]
      bearing_velocity: [0.0, -0.3]
"""
T_END = 8e-3
DTS = [16e-6, 8e-6, 4e-6, 2e-6]


def final_state(dt):
    from auxbear.execution.simulate import simulate

    (case,) = cases_from(BODY, t_end=T_END, dt=dt, save_every=1)
    res = simulate(case)
    assert res.metrics["outcome"] == "no_contact"
    return res.state[-1]


def reference_final_state():
    (case,) = cases_from(BODY, t_end=T_END, dt=DTS[-1])
    P = pack_parameters(case.system)

    def f(t, y):
        out = np.empty(L.N_STATE)
        rhs(t, y, P, case.mount, case.actuation, case.ctrl, out, np.empty(L.N_DIAG))
        return out

    sol = solve_ivp(f, (0, T_END), case.y0, method="DOP853", rtol=1e-13, atol=1e-20)
    return sol.y[:, -1]


def test_rk4_is_fourth_order(validation):
    ref = reference_final_state()
    pos = [L.XR, L.YR, L.XB, L.YB]
    errors = [np.max(np.abs(final_state(dt)[pos] - ref[pos])) for dt in DTS]
    slope = np.polyfit(np.log(DTS), np.log(errors), 1)[0]
    validation(
        "RK4's order of convergence (slope of log error against log dt)",
        abs(slope - 4),
        0.2,
        "4; errors against DOP853 at rtol 1e-13",
        value=slope,
    )
    assert slope == pytest.approx(4.0, abs=0.2), errors
