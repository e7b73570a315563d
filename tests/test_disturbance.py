"""Base shocks and the levitated start: the kernel's housing acceleration against the
half-sine closed form, the velocity change against eq. 15's (V, beta), and the levitated
orbit as a true periodic orbit of the full model."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

import auxbear
from auxbear.errors import StudyError
from auxbear.execution.levitated import levitated_state
from auxbear.execution.simulate import integrate
from auxbear.kernel import layout as L
from auxbear.kernel.pack import pack_parameters, pack_shock
from auxbear.model.disturbance import G_N, BaseShock

T = 2 * math.pi / 1000.0  # Table 1's revolution [s]


def study(body: str, t_end: float = 0.05, method: str = "rk4", dt: float = 2e-6):
    return auxbear.load_study(
        f"name: s\nintegration: {{method: {method}, dt: {dt!r}, t_end: {t_end!r}, "
        f"early_exit: false, horizon: t_end}}\nmetrics: {{final_window: 0.01}}\n{body}"
    )


def test_half_sine_closed_forms():
    shock = BaseShock(peak_g=12.0, duration=3e-3, direction_deg=30.0, start=0.01)
    a = abs(shock.peak)
    assert a == pytest.approx(12.0 * G_N)
    assert shock.acceleration(0.0105) == pytest.approx(shock.peak * math.sin(math.pi / 6))
    assert shock.acceleration(0.02) == 0 and shock.acceleration(0.0099) == 0
    dv, _ = quad(lambda t: shock.acceleration(t).real, 0.01, 0.013)
    assert dv == pytest.approx(shock.velocity_change().real, rel=1e-10)

    def velocity(s):  # a_h is zero outside [0.01, 0.013]
        return (
            quad(lambda t: shock.acceleration(t).real, 0.01, min(s, 0.013))[0] if s > 0.01 else 0.0
        )

    for t_end in (0.012, 0.02):
        x, _ = quad(velocity, 0.0, t_end, points=[0.01, 0.013], epsabs=1e-14)
        assert x == pytest.approx(shock.housing_displacement(t_end).real, rel=1e-8)
    V, beta = shock.equivalent_impulse()
    assert V == pytest.approx(2 * a * 3e-3 / math.pi)
    assert beta == pytest.approx(30.0 - 180.0)


def test_the_paper_10g_reading():
    """The paper: V = 0.3 m/s 'could be interpreted as being appropriate to a 10g base
    acceleration input'. As a half-sine, 10 g gives 0.3 m/s over a 4.8 ms pulse."""
    tau = 0.3 * math.pi / (2 * 10 * G_N)
    V, _ = BaseShock(peak_g=10.0, duration=tau).equivalent_impulse()
    assert V == pytest.approx(0.3) and tau == pytest.approx(4.805e-3, rel=1e-3)


def test_kernel_adds_minus_m_a_h_to_rotor_and_bearing():
    from auxbear.kernel.rhs import rhs

    case = study("cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n").cases()[0]
    shock = BaseShock(peak_g=7.0, duration=2e-3, direction_deg=-60.0, start=1e-3)
    P0 = pack_parameters(case.system)
    P1 = P0.copy()
    pack_shock(P1, shock)
    y = case.y0.copy()
    y[[L.XR, L.YR]] = -5.001e-4, 0.0  # 0.1 um into the bearing: every force acts
    for t in (0.0, 1e-3, 1.4e-3, 2.5e-3, 3e-3, 3.1e-3):
        d0, d1, diag = np.empty(L.N_STATE), np.empty(L.N_STATE), np.empty(L.N_DIAG)
        f0 = rhs(t, y, P0, case.mount, case.actuation, case.ctrl, d0, diag)
        f1 = rhs(t, y, P1, case.mount, case.actuation, case.ctrl, d1, diag)
        assert f0 == f1 > 0
        a_h = shock.acceleration(t)
        for vx, vy in ((L.VXR, L.VYR), (L.VXB, L.VYB)):
            assert d1[vx] - d0[vx] == pytest.approx(-a_h.real, abs=1e-9 * abs(shock.peak))
            assert d1[vy] - d0[vy] == pytest.approx(-a_h.imag, abs=1e-9 * abs(shock.peak))


def shocked_pair(tau: float, method: str = "rk4"):
    """A levitated rotor with and without a shock of fixed velocity change 5 mm/s."""
    peak_g = 5e-3 * math.pi / (2 * tau * G_N)
    body = (
        "cases:\n  - name: calm\n    initial: {levitated: true}\n"
        "  - name: shock\n    initial: {levitated: true}\n"
        f"    disturbance: {{kind: base_shock, peak_g: {peak_g!r}, duration: {tau!r}, "
        "direction_deg: 45, start: 0.004}\n"
    )
    calm, shock = study(
        body, t_end=0.02, method=method, dt=2e-7 if method == "rk4" else 2e-5
    ).cases()
    return shock.shock, integrate(calm), integrate(shock)


@pytest.mark.parametrize("method", ["rk4", "auto"])
def test_short_shock_is_eq15s_velocity_change(method, validation):
    """Relative velocity change at the pulse's end against -2 A tau / pi exp(i dir): exact
    as tau -> 0. The levitated bearing's damping (2 zeta w_n = 88 1/s) takes about
    zeta w_n tau = 44 tau of it meanwhile (0.9 % at 0.2 ms), so the error halves with tau."""
    errors = []
    for tau in (2e-4, 1e-4):
        shock, calm, hit = shocked_pair(tau, method)
        t = shock.end
        z = [np.interp(t, r.t, r.state[:, L.VXR]) + 1j * np.interp(t, r.t, r.state[:, L.VYR])
             for r in (calm, hit)]  # fmt: skip
        expected = -shock.velocity_change()
        errors.append(abs((z[1] - z[0]) - expected) / abs(expected))
        x = [np.interp(t, r.t, r.state[:, L.XR]) + 1j * np.interp(t, r.t, r.state[:, L.YR])
             for r in (calm, hit)]  # fmt: skip
        # the rotor, nearly free over the pulse, stays where the housing left it
        assert abs((x[1] - x[0]) + shock.housing_displacement(t)) < 0.01 * abs(
            shock.housing_displacement(t)
        )
        assert hit.metrics["outcome"] == "no_contact"
    validation(
        "Base shock of 0.2 ms: the velocity change against eq. 15's (V, beta)",
        errors[0],
        60 * 2e-4,
        "-2 A tau / pi exp(i direction), exact as tau -> 0 (RK4 and auto)",
        unit="relative",
    )
    assert errors[0] < 60 * 2e-4
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.15)


def test_levitated_start_is_the_periodic_orbit():
    """Started on it, the rotor is back at the same state after 10 revolutions (the full
    nonlinear model, RK4 at T / 3142), for any unbalance phase; the orbit turns with phi."""
    dt = T / 3142
    angles = []
    for phi in (0.0, 73.0, -150.0):
        body = (f"parameters: {{rotor: {{unbalance_phase_deg: {phi}}}}}\n"
                "cases:\n  - name: c\n    initial: {levitated: true}\n")  # fmt: skip
        case = study(body, t_end=31420 * dt, dt=dt).cases()[0]
        y0 = levitated_state(case)
        r = integrate(case)
        assert r.metrics["outcome"] == "no_contact"
        scale = np.abs(y0[[L.XR, L.YR]]).max()
        assert np.max(np.abs(r.final_state[[L.XR, L.YR]] - y0[[L.XR, L.YR]])) < 1e-9 * scale
        angles.append(math.degrees(math.atan2(y0[L.YR], y0[L.XR])))
        lin = case.y0  # the linearised orbit it was refined from: close, not equal
        assert 0 < np.max(np.abs(lin[[L.XR, L.YR]] - y0[[L.XR, L.YR]])) < 1e-2 * scale
    # per-axis magnetic bearings make the orbit slightly non-circular: the angle of the
    # state at t = 0 turns with phi to within a hundredth of a degree, not exactly
    assert (angles[1] - angles[0]) % 360 == pytest.approx(73.0, abs=0.02)
    assert (angles[2] - angles[0]) % 360 == pytest.approx(210.0, abs=0.02)


def test_bad_disturbances_are_one_line():
    with pytest.raises(StudyError, match="levitated: true sets the whole state; drop V"):
        study("cases:\n  - name: c\n    initial: {levitated: true, V: 0.3, beta_deg: 0}\n")
    with pytest.raises(StudyError, match="disturbance ends at 0.06 s, not before"):
        study(
            "cases:\n  - name: c\n    initial: {levitated: true}\n"
            "    disturbance: {kind: base_shock, peak_g: 10, duration: 0.01, start: 0.05}\n"
        ).cases()
    with pytest.raises(StudyError, match="peak_g"):
        study(
            "cases:\n  - name: c\n    initial: {levitated: true}\n"
            "    disturbance: {kind: base_shock, peak_g: -1, duration: 0.01}\n"
        )


def test_disturbance_paths_sweep():
    s = study(
        "cases:\n  - name: c\n    initial: {levitated: true}\n"
        "    disturbance: {kind: base_shock, peak_g: 10, duration: 0.003}\n"
        "sweep:\n  disturbance.direction_deg: [0, 90]\n"
    )
    cases = s.cases()
    assert [c.shock.direction_deg for c in cases] == [0.0, 90.0]
    assert dataclasses.replace(cases[0]).levitated


def test_an_orbit_check_continues_from_the_state_it_is_given():
    """Following a rub on from a period boundary (``attractors.asymptotic.shifted``) must not
    restart a levitated case on its orbit, nor shock it again: the shock is over by then."""
    from auxbear.attractors.asymptotic import continued

    case = study(
        "cases:\n  - name: c\n    initial: {levitated: true}\n"
        "    disturbance: {kind: base_shock, peak_g: 20, duration: 0.005}\n",
        t_end=0.05,
    ).cases()[0]
    y = np.full(L.N_STATE, 1e-5)
    more = continued(case, y, 0.04, 0.1)
    assert more.shock is None and not more.levitated
    assert np.array_equal(more.y0, y)
