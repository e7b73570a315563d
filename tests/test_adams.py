"""The Adams-Moulton method and the switching ``auto`` method: the Nordsieck coefficients
against the literature's error constants and polynomial exactness, the order of convergence
at fixed order, meeting the tolerance, never missing a grazing contact, identity with
Dormand-Prince where there is no contact, and the paper's outcomes."""

import math

import numpy as np
import pytest

from auxbear.execution.simulate import breakpoints, simulate, state_scales
from auxbear.kernel import layout as L
from auxbear.kernel.adams import _interpolate, _predict
from auxbear.kernel.adaptive import MODE_ADAMS, integrate_adaptive
from auxbear.kernel.pack import pack_parameters
from auxbear.kernel.tableaux import ADAMS_L, ADAMS_MAX_ORDER, ADAMS_TEST
from tests.test_convergence import BODY, reference_final_state
from tests.test_dopri5 import GRAZE, PAPER, PAPER_CASES, POS, case_for

# Local error constants C of the Adams-Moulton methods of order q, error C h^(q+1) y^(q+1)
# (Hairer, Norsett & Wanner, Solving ODEs I, Table III.1.2; Henrici).
AM_ERROR_CONSTANTS = [1 / 2, 1 / 12, 1 / 24, 19 / 720, 3 / 160, 863 / 60480]


def test_error_constants_match_the_literature():
    for q, c in enumerate(AM_ERROR_CONSTANTS, start=1):
        assert 1 / ADAMS_TEST[q - 1, 1] == pytest.approx(c, rel=1e-12), q


def _nordsieck(coeffs, t, h, q):
    """Nordsieck array z_j = h^j y^(j)(t) / j! of the polynomial y = sum coeffs[k] t^k."""
    p = np.polynomial.Polynomial(coeffs)
    z = np.zeros((q + 1, 1))
    for j in range(q + 1):
        z[j, 0] = h**j * p.deriv(j)(t) / math.factorial(j) if j else p(t)
    return z


# Nordsieck vectors of the Adams-Moulton methods of orders 4 and 5 (Gear, Numerical Initial
# Value Problems in ODEs, 1971, Table 9.4).
GEAR_L = {
    4: [3 / 8, 1, 11 / 12, 1 / 3, 1 / 24],
    5: [251 / 720, 1, 25 / 24, 35 / 72, 5 / 48, 1 / 120],
}


def test_nordsieck_vectors_match_gear():
    for q, el in GEAR_L.items():
        np.testing.assert_allclose(ADAMS_L[q - 1, : q + 1], el, rtol=1e-13)
        assert np.all(ADAMS_L[q - 1, q + 1 :] == 0)


@pytest.mark.parametrize("q", range(1, ADAMS_MAX_ORDER + 1))
def test_each_order_is_exact_for_polynomials_of_its_degree(q):
    """One predict-correct step on y' = p'(t) is exact when p has degree q, and not for
    degree q + 1."""
    rng = np.random.default_rng(q)
    t, h = 0.3, 0.5
    for degree in (q, q + 1):
        p = np.polynomial.Polynomial(rng.normal(size=degree + 1))
        z = _nordsieck(p.coef, t, h, q)
        _predict(z, q)
        delta = h * p.deriv()(t + h) - z[1, 0]  # the converged corrector (f is y-free)
        y_new = z[0, 0] + ADAMS_L[q - 1, 0] * delta
        exact = abs(y_new - p(t + h)) < 1e-11
        assert exact == (degree == q), (degree, y_new - p(t + h))


def test_prediction_and_interpolation_are_the_taylor_polynomial():
    coeffs = [0.5, -1.0, 2.0, 0.25, -0.75]
    q, t, h = 4, 0.2, 0.05
    p = np.polynomial.Polynomial(coeffs)
    z = np.repeat(_nordsieck(coeffs, t, h, q), 3, axis=1)
    _predict(z, q)
    np.testing.assert_allclose(z[:, 0], _nordsieck(coeffs, t + h, h, q)[:, 0], atol=1e-15)
    out = np.empty(3)
    _interpolate(z, q, -0.4, out)  # back from t + h
    assert out[0] == pytest.approx(p(t + 0.6 * h), abs=1e-14)


def _run_at_order(case, max_order):
    P = pack_parameters(case.system)
    P[L.P_EARLY_AFTER] = math.inf
    n = case.n_steps // case.save_every + 1
    out_t, out_y, out_fc = np.empty(n), np.empty((n, L.N_STATE)), np.empty(n)
    acc, stats = np.empty(L.N_ACCUM), np.empty(4)
    atol = case.rtol * state_scales(case.system)
    status, n_saved = integrate_adaptive(
        case.y0, P, case.mount, case.actuation, case.ctrl, case.dt, case.n_steps,
        case.save_every, case.window_start, case.window_mid, case.rtol, atol,
        breakpoints(case), out_t, out_y, out_fc, acc, stats, MODE_ADAMS, max_order,
    )  # fmt: skip
    assert status == L.STATUS_OK
    return out_y[n_saved - 1], stats[0]


@pytest.mark.parametrize("order", [1, 2])
def test_order_of_convergence_at_fixed_order(order):
    """Held at order q, the global error falls as (number of steps)^-q on the smooth case."""
    ref = reference_final_state()
    steps, errors = [], []
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9):
        y, n = _run_at_order(case_for(BODY, method="adams", rtol=rtol), order)
        steps.append(n)
        errors.append(np.max(np.abs(y[POS] - ref[POS])))
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(-order, abs=0.2), (steps, errors)


@pytest.mark.parametrize("method, bound", [("adams", 30), ("auto", 10)])
def test_meets_its_tolerance_against_the_converged_reference(method, bound):
    """Scaled global error at t_end within ``bound`` tolerances, and falling with the
    tolerance. Adams steps at a tenth of the tolerance (``TOLERANCE_SCALE``) and has no local
    extrapolation, so its global error is the sum of hundreds of controlled local errors and
    scatters more; ``auto`` runs Dormand-Prince here (no contact)."""
    ref = reference_final_state()
    errors = []
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9):
        case = case_for(BODY, method=method, rtol=rtol)
        y = simulate(case).state[-1]
        scaled = np.max(np.abs(y - ref) / (rtol * (state_scales(case.system) + np.abs(ref))))
        assert scaled < bound, (rtol, scaled)
        errors.append(np.max(np.abs(y - ref)[POS]))
    assert errors[-1] < errors[0] / 30  # 1000 times tighter: at least 30 times closer


def test_auto_is_dormand_prince_without_contact():
    """Out of contact ``auto`` takes Dormand-Prince steps: the very same ones."""
    dp = simulate(case_for(BODY, method="dopri5"))
    auto = simulate(case_for(BODY, method="auto"))
    assert auto.metrics["outcome"] == "no_contact"
    assert auto.metrics["integration_steps"] == dp.metrics["integration_steps"]
    np.testing.assert_array_equal(auto.state, dp.state)


@pytest.mark.parametrize("method", ["adams", "auto"])
@pytest.mark.parametrize(
    "V, rtol",
    [(0.0514, 1e-6), (0.0516, 1e-6), (0.052, 1e-6), (0.0513, 1e-8)],  # 1.6 to 255 nm deep
)
def test_never_misses_a_grazing_contact(method, V, rtol):
    rk4 = simulate(case_for(GRAZE.format(V=V), method="rk4", t_end=0.01, window=0.005))
    res = simulate(case_for(GRAZE.format(V=V), method, rtol=rtol, t_end=0.01, window=0.005))
    depth = np.max(np.abs(rk4.rotor[:, 0])) - 5e-4
    assert 0 < depth < 3e-7  # a graze indeed
    assert rk4.metrics["contact_events"] == res.metrics["contact_events"] == 1
    assert np.max(np.abs(res.rotor[:, 0])) - 5e-4 == pytest.approx(depth, abs=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["adams", "auto"])
@pytest.mark.parametrize("beta, extra, outcome", PAPER_CASES)
def test_paper_outcomes(method, beta, extra, outcome):
    res = simulate(case_for(PAPER % (beta, extra), method, 1e-7, 2e-5, 0.2, save_every=10))
    rk4 = simulate(case_for(PAPER % (beta, extra), method="rk4", t_end=0.2, save_every=10))
    assert res.metrics["outcome"] == rk4.metrics["outcome"] == outcome
    for key in ("final_mean_contact_force", "sync_amplitude", "sync_phase_lag_deg"):
        assert res.metrics[key] == pytest.approx(rk4.metrics[key], rel=0.01, abs=1.0), key
    for key in ("peak_contact_force", "friction_energy"):
        assert res.metrics[key] == pytest.approx(rk4.metrics[key], rel=0.02, abs=1.0), key
