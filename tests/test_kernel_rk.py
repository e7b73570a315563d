"""The one explicit Runge-Kutta stage loop (``kernel.runge_kutta``) and its tableaux: the
classical RK4 tableau meets Butcher's order conditions, the tableau check rejects a wrong
one, one kernel RK4 step is the textbook formula bit for bit, and the Dormand-Prince stages
equal the stages computed from the tableau's arrays in NumPy."""

import numpy as np
import pytest

from auxbear.kernel import layout as L
from auxbear.kernel import tableaux as T
from auxbear.kernel.pack import pack_parameters
from auxbear.kernel.rhs import rhs
from auxbear.kernel.rk4 import integrate_rk4
from auxbear.kernel.runge_kutta import rk_stages, rk_update
from auxbear.kernel.systems import PointSystem
from tests.helpers import cases_from

# A rubbing start (Figure 4): the stages see contact, so the contact law is exercised too.
FIG4 = "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n"


def test_rk4_tableau_is_the_classical_one_and_of_order_four():
    a, b, c = T.RK4_A, T.RK4_B, T.RK4_C
    assert np.array_equal(b, [1 / 6, 1 / 3, 1 / 3, 1 / 6])
    assert np.array_equal(c, [0, 1 / 2, 1 / 2, 1])
    # the eight order conditions up to order 4 (Hairer, Norsett & Wanner, table II.2.1)
    assert b.sum() == pytest.approx(1)
    assert b @ c == pytest.approx(1 / 2)
    assert b @ c**2 == pytest.approx(1 / 3)
    assert b @ (a @ c) == pytest.approx(1 / 6)
    assert b @ c**3 == pytest.approx(1 / 4)
    assert b @ (c * (a @ c)) == pytest.approx(1 / 8)
    assert b @ (a @ c**2) == pytest.approx(1 / 12)
    assert b @ (a @ (a @ c)) == pytest.approx(1 / 24)
    assert T.RK4_WEIGHTS == (1.0, 2.0, 2.0, 1.0) and T.RK4_B_DENOMINATOR == 6.0


@pytest.mark.parametrize(
    "a, b, c, why",
    [
        (T.RK4_A, np.full(4, 0.25), T.RK4_C, "order"),  # equal weights: order 2 only
        (T.RK4_A, T.RK4_B, np.array([0, 0.5, 0.4, 1.0]), "rows of A"),
        (T.RK4_A.T, T.RK4_B, T.RK4_C, "explicit"),
    ],
)
def test_tableau_check_rejects_a_wrong_tableau(a, b, c, why):
    with pytest.raises(AssertionError, match=why):
        T._check(a, b, c)


def test_stage_rows_are_the_rows_of_a_below_the_diagonal():
    for a, rows in ((T.RK4_A, T.RK4_ROWS), (T.DOPRI5_A, T.DOPRI5_ROWS)):
        assert len(rows) == a.shape[0] - 1
        for s, row in enumerate(rows, start=1):
            assert row == tuple(a[s, :s])


def _model(body=FIG4):
    (case,) = cases_from(body, t_end=0.01)
    return case, pack_parameters(case.system)


def _f(t, y, case, P):
    out, diag = np.empty(L.N_STATE), np.empty(L.N_DIAG)
    fc = rhs(t, y, P, case.mount, case.actuation, case.ctrl, out, diag)
    return out, fc


def _state_in_contact(case, P):
    """A state in contact: the Figure 4 trajectory (RK4, 2 us) at its first contact."""
    n = 2000
    out_t, out_y, out_fc = np.empty(n + 1), np.empty((n + 1, L.N_STATE)), np.empty(n + 1)
    acc = np.empty(L.N_ACCUM)
    integrate_rk4(
        case.y0, P, case.mount, case.actuation, case.ctrl, 2e-6, n, 1, 0.0, 0.0,
        out_t, out_y, out_fc, acc,
    )  # fmt: skip
    i = int(np.argmax(out_fc > 0))
    assert out_fc[i] > 0
    return out_t[i], out_y[i]


def test_one_kernel_rk4_step_is_the_textbook_formula_bit_for_bit():
    """y1 = y0 + h/6 (k1 + 2 k2 + 2 k3 + k4), written out here with the same right-hand side:
    the tableau loop must round exactly as the formula does (it is how the studies' results
    stay unchanged). The start is in contact, so the stages run the contact law."""
    case, P = _model()
    t0, y0 = _state_in_contact(case, P)
    h = 2e-6
    k1, _ = _f(t0, y0, case, P)
    k2, _ = _f(t0 + 0.5 * h, y0 + 0.5 * h * k1, case, P)
    k3, _ = _f(t0 + 0.5 * h, y0 + 0.5 * h * k2, case, P)
    k4, fc4 = _f(t0 + h, y0 + h * k3, case, P)
    assert fc4 > 0
    expected = y0 + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    K = np.empty((4, L.N_STATE))
    K[0] = k1
    tmp, d1, d2 = np.empty(L.N_STATE), np.empty(L.N_DIAG), np.empty(L.N_DIAG)
    f1, f2 = np.empty(1), np.empty(1)
    calls, fc, union, common = rk_stages(
        PointSystem(P, case.mount, case.actuation), t0, y0, h, T.RK4_ROWS, T.RK4_NODES, t0 + h,
        case.ctrl, K, tmp, f1, d1, f2, d2,
    )  # fmt: skip
    assert (calls, fc, union, common) == (3, fc4, 1, 1)
    assert f1[0] == fc4
    y1 = y0.copy()
    rk_update(y1, h, T.RK4_WEIGHTS, T.RK4_B_DENOMINATOR, K)
    assert np.array_equal(y1, expected)


def test_dormand_prince_stages_are_those_of_its_tableau():
    """Each stage against f(t + c_i h, y + h A[i] K) computed in NumPy from the tableau's
    arrays (a different summation order: equal to rounding)."""
    case, P = _model()
    t0, y0 = _state_in_contact(case, P)
    h = 1e-6
    stages = T.DOPRI5_A.shape[0]
    K = np.empty((stages, L.N_STATE))
    K[0], _ = _f(t0, y0, case, P)
    tmp, d1, d2 = np.empty(L.N_STATE), np.empty(L.N_DIAG), np.empty(L.N_DIAG)
    f1, f2 = np.empty(1), np.empty(1)
    calls, fc, _, common = rk_stages(
        PointSystem(P, case.mount, case.actuation), t0, y0, h, T.DOPRI5_ROWS, T.DOPRI5_NODES,
        t0 + h, case.ctrl, K, tmp, f1, d1, f2, d2,
    )  # fmt: skip
    assert calls == stages - 1 and common == 1
    for i in range(1, stages):
        yi = y0 + h * (T.DOPRI5_A[i, :i] @ K[:i])
        fi, fci = _f(t0 + T.DOPRI5_C[i] * h, yi, case, P)
        np.testing.assert_allclose(K[i], fi, rtol=1e-12, atol=1e-12 * np.abs(fi).max())
    np.testing.assert_allclose(tmp, y0 + h * (T.DOPRI5_B @ K), rtol=1e-14, atol=1e-20)
    assert fc == pytest.approx(fci, rel=1e-9)


def test_a_stage_past_the_contact_law_limit_stops_the_loop():
    """A step far too long for the contact: a stage lands beyond delta*, the loop returns
    there with a negative force and the number of stages it called."""
    case, P = _model()
    t0, y0 = _state_in_contact(case, P)
    y = y0.copy()
    y[[L.VXR, L.VYR]] *= 1e3  # a rotor moving at hundreds of m/s into the bearing
    K = np.empty((4, L.N_STATE))
    K[0], _ = _f(t0, y, case, P)
    tmp, d1, d2 = np.empty(L.N_STATE), np.empty(L.N_DIAG), np.empty(L.N_DIAG)
    f1, f2 = np.empty(1), np.empty(1)
    calls, fc, _, _ = rk_stages(
        PointSystem(P, case.mount, case.actuation), t0, y, 2e-6, T.RK4_ROWS, T.RK4_NODES,
        t0 + 2e-6, case.ctrl, K, tmp, f1, d1, f2, d2,
    )  # fmt: skip
    assert fc < 0.0 and 1 <= calls <= 3
