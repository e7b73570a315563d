"""Periodic orbits by shooting, and their Floquet multipliers, against independent references.

- The contact-free orbit against the analytic unbalance response of the linearised loop
  (``test_linear_response``'s closed form), and its multipliers against exp(lambda T) of the
  linearised system's eigenvalues (``stability.axis_matrix``, written from the equations).
- Each stability verdict against integration from the orbit plus a small perturbation along
  the leading Floquet vector: the perturbation must grow or decay as |mu|^n.
- The escape-time estimate against the time integration takes to leave the neighbourhood.
- The orbit converges as RK4's dt^4 (its change shrinks 16-fold per halving of dt).
"""

import cmath
import math

import numpy as np
import pytest

from auxbear.attractors.asymptotic import check_orbit
from auxbear.attractors.floquet import ESCAPE_RADIUS
from auxbear.attractors.periodic import periodic_system
from auxbear.attractors.shooting import find_orbit
from auxbear.execution.simulate import integrate
from auxbear.kernel import layout as L
from auxbear.model.stability import axis_matrix
from tests.helpers import cases_from
from tests.test_linear_response import analytic_amplitude

# Small unbalance: the orbit's multipliers differ from the origin's linearisation by
# (|X| / c_m)^2 (measured 3e-6 at e = 1e-6 m, 3e-8 at 1e-7 m), so 1e-7 m leaves them 1e-6.
E = 1e-7
PHI_DEG = 30.0
FIG4 = """
cases:
  - name: fig4
    initial: {V: 0.3, beta_deg: 135}
"""


def levitated(w_I: float, speed: float = 1000.0):
    (case,) = cases_from(
        f"""
        parameters:
          rotor: {{eccentricity: {E}, speed: {speed}, unbalance_phase_deg: {PHI_DEG}}}
          magnetic_bearing: {{w_I: {w_I}}}
        cases:
          - name: levitated
            initial: {{rotor_position: [0.0, 0.0]}}
        """,
        t_end=0.02,
    )
    ps = periodic_system(case)
    t0 = ps.next_boundary(0.0)
    return case, ps, find_orbit(ps, case.y0.copy(), t0)


@pytest.fixture(scope="module")
def fig4():
    (case,) = cases_from(FIG4, t_end=0.2, save_every=100000)
    result = integrate(case)
    return case, check_orbit(case, result)


@pytest.mark.parametrize("w_I", [0.0, 10.0])
@pytest.mark.parametrize("speed", [500.0, 1000.0])
def test_contact_free_orbit_is_the_linear_unbalance_response(w_I, speed):
    case, ps, orbit = levitated(w_I, speed)
    assert orbit.converged
    X = analytic_amplitude(case.system) * cmath.exp(1j * math.radians(PHI_DEG))
    z = X * cmath.exp(1j * speed * orbit.t0)  # the orbit at t0
    s = orbit.state
    assert complex(s[L.XR], s[L.YR]) == pytest.approx(z, rel=1e-4)
    assert complex(s[L.VXR], s[L.VYR]) == pytest.approx(1j * speed * z, rel=1e-4)
    if w_I:
        assert complex(s[L.IX], s[L.IY]) == pytest.approx(z / (1j * speed), rel=1e-4)
    assert abs(orbit.sync_vector) == pytest.approx(abs(X), rel=1e-4)
    assert orbit.contact_fraction == 0.0


@pytest.mark.parametrize("w_I", [0.0, 10.0])
def test_contact_free_multipliers_are_exp_lambda_T(w_I, validation):
    case, ps, orbit = levitated(w_I)
    m = case.system.mount
    A = axis_matrix(case.system, m.damping, m.stiffness, 0.0)  # per axis, no contact
    lam = np.linalg.eigvals(A)
    if not w_I:  # the integral state decouples: its eigenvalue 0 is the trivial multiplier
        lam = lam[np.abs(lam) > 1e-9]
    expected = np.exp(np.repeat(lam, 2) * ps.period)  # x and y axes alike
    got = orbit.floquet.multipliers[~orbit.floquet.trivial]
    assert len(got) == len(expected)
    validation(
        "Floquet multipliers of the contact-free orbit",
        max(np.min(np.abs(got - mu)) for mu in expected),
        1e-6,
        "exp(lambda T) of the linearised system's eigenvalues, w_I 0 and 10",
    )
    for mu in expected:
        assert np.min(np.abs(got - mu)) < 1e-6, (mu, got)
    n_trivial = int(orbit.floquet.trivial.sum())
    # the integral (w_I = 0) and the actuator lag; the angle, speeds and work sums (5)
    assert n_trivial == (4 if not w_I else 2) + 5
    assert np.allclose(orbit.floquet.multipliers[orbit.floquet.trivial], 1.0)
    assert orbit.floquet.stable


def _perturbed_growth(orbit, eps: float, periods: int) -> complex:
    """Integrate the orbit plus eps along the leading Floquet vector (a real perturbation:
    eps (v + conj v) for a complex pair) for ``periods`` periods; return the deviation's
    component along that vector over its start value, which linear theory says is mu^n."""
    ps = orbit.system
    fl = orbit.floquet
    v = fl.right
    d = 2 * eps * v.real if np.abs(v.imag).max() > 0 else eps * v.real
    y = orbit.state + d * ps.scales
    Y, _, status = ps.flow(np.array([y, orbit.state]), orbit.t0, n_steps=ps.n_steps * periods)
    assert status == L.STATUS_OK
    return fl.deviation((Y[0] - Y[1]) / ps.scales) / fl.deviation(d)


def test_fig4_rub_orbit_is_unstable_and_perturbations_grow_as_mu_n(fig4):
    case, check = fig4
    orbit = check.orbit
    assert check.found and not orbit.floquet.stable
    n = 40
    ratio = _perturbed_growth(orbit, 1e-6, n)
    assert ratio == pytest.approx(orbit.floquet.leading**n, rel=1e-3)
    assert abs(ratio) > 1.5  # and it does grow


def test_contact_free_perturbations_decay_as_mu_n():
    case, ps, orbit = levitated(10.0)
    n = 10
    ratio = _perturbed_growth(orbit, 1e-3, n)
    assert ratio == pytest.approx(orbit.floquet.leading**n, rel=1e-3)
    assert abs(ratio) < 0.5


def test_rub_orbit_agrees_with_the_time_domain_rub(fig4, validation):
    # While it stays near the (slowly unstable) orbit, the 0.2 s trajectory's final window
    # is the orbit's statistics: the deviation is 2 % of the scales, its effect smaller.
    case, check = fig4
    result = integrate(case)
    m = result.metrics
    o = check.orbit
    validation(
        "Figure 4's rub orbit: mean contact force against the 0.2 s final window",
        abs(o.mean_contact_force / m["final_mean_contact_force"] - 1),
        2e-3,
        "the trajectory's final-window mean (RK4 at 2 us)",
        value=o.mean_contact_force,
        unit="relative",
    )
    assert o.mean_contact_force == pytest.approx(m["final_mean_contact_force"], rel=2e-3)
    assert abs(o.sync_vector) == pytest.approx(m["sync_amplitude"], rel=2e-3)
    assert o.sync_phase_lag_deg == pytest.approx(m["sync_phase_lag_deg"], abs=0.3)
    assert o.contact_fraction == 1.0 and o.whirl == "forward"


def test_escape_time_estimate_against_integration(fig4):
    case, check = fig4
    orbit = check.orbit
    ps = orbit.system
    eps = 1e-4
    v = orbit.floquet.right
    d = 2 * eps * v.real
    predicted = orbit.floquet.escape_time(d)
    y = orbit.state + d * ps.scales
    t = orbit.t0
    left = math.nan
    for k in range(2000):
        Y, _, status = ps.flow(y, t)
        y, t = Y[0], t + ps.period
        if abs(orbit.floquet.deviation(orbit.scaled_deviation(y))) >= ESCAPE_RADIUS:
            left = (k + 1) * ps.period
            break
    assert left == pytest.approx(predicted, rel=0.15)


def test_rub_orbit_converges_as_dt_to_the_fourth(fig4):
    case, check = fig4
    forces = []
    for dt in (8e-6, 4e-6, 2e-6):
        ps = periodic_system(case, max_dt=dt, t_from=check.orbit.t0)
        forces.append(find_orbit(ps, check.orbit.state, check.orbit.t0).mean_contact_force)
    # RK4: the change of the orbit's mean force shrinks ~16-fold per halving of dt
    r = abs(forces[0] - forces[1]) / abs(forces[1] - forces[2])
    assert 10 < r < 24


def test_orbit_under_a_closed_loop_law():
    """Law (i) switched on once the rub is established: the actuator lag is then a state
    that feeds back, so nothing is trivial, and the verdict still matches integration."""
    (case,) = cases_from(
        """
        cases:
          - name: law
            initial: {V: 0.3, beta_deg: 135}
            control: {law: bearing, delta_damping: 15000, start: 0.05}
            actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
        """,
        t_end=0.2,
        save_every=100000,
    )
    check = check_orbit(case, integrate(case))
    assert check.found and check.orbit.contact_fraction == 1.0
    fl = check.orbit.floquet
    # every state is active but the angle, speeds and work sums of constant speed
    assert not fl.trivial[: L.TH].any() and fl.trivial[L.TH :].all()
    assert L.XP in check.orbit.system.active
    ratio = _perturbed_growth(check.orbit, 1e-6, 40)
    assert ratio == pytest.approx(fl.leading**40, rel=1e-3)


def test_orbit_under_open_loop_actuation():
    # a forward synchronous bearing orbit from t = 0 too weak to end the rub (0.02 c_r)
    (case,) = cases_from(
        """
        cases:
          - name: act
            initial: {V: 0.3, beta_deg: 135}
            actuation: {kind: circular, amplitude: 1.0e-5, phase_deg: 0, start: 0.0}
        """,
        t_end=0.2,
        save_every=100000,
    )
    check = check_orbit(case, integrate(case))
    assert check.found and check.orbit.contact_fraction == 1.0
    ratio = _perturbed_growth(check.orbit, 1e-6, 40)
    assert ratio == pytest.approx(check.orbit.floquet.leading**40, rel=1e-3)
