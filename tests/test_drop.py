"""Rotor drop, run-down and backward whirl against closed forms: free fall to first contact,
the run-down rate of a rub, the energy balance of a drop, a race spun up by a constant
friction torque, the regularised friction law, the levitated rotor carrying its weight, a
failing or weakened magnetic bearing, and the issue's high-friction case as a backward
whirl."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import auxbear
from auxbear.errors import StudyError
from auxbear.execution.levitated import levitated_state
from auxbear.execution.simulate import integrate, simulate
from auxbear.kernel import layout as L
from auxbear.kernel.forces import hertz_force, magnetic_force
from auxbear.kernel.pack import mount_schedule, pack_parameters
from auxbear.kernel.rhs import friction_coefficient, rhs
from auxbear.model.control import control_array
from auxbear.model.system import System

G = 9.81


def one_case(body: str, parameters: str = "", t_end: float = 0.05, method: str = "rk4",
             dt: float = 2e-6, save_every: int = 1):  # fmt: skip
    text = (
        f"name: d\nintegration: {{method: {method}, dt: {dt!r}, t_end: {t_end!r}, "
        f"save_every: {save_every}, early_exit: false}}\nmetrics: {{final_window: 0.01}}\n"
        f"{parameters}cases:\n  - name: c\n{body}"
    )
    (case,) = auxbear.load_study(text).cases()
    return case


def test_regularised_friction_law_is_regular_at_zero_slip():
    mu, v = 0.2, 1e-3
    law = L.FRICTION_REGULARISED
    assert friction_coefficient(mu, 0.0, law, v) == 0.0
    for s in (1e-5, 1e-3, 0.5):
        assert friction_coefficient(mu, -s, law, v) == -friction_coefficient(mu, s, law, v)
        assert abs(friction_coefficient(mu, s, law, v)) <= mu
    h = 1e-9
    slope = (friction_coefficient(mu, h, law, v) - friction_coefficient(mu, -h, law, v)) / (2 * h)
    assert slope == pytest.approx(mu / v, rel=1e-6)  # finite: mu / v_eps
    assert friction_coefficient(mu, 10 * v, law, v) == pytest.approx(mu, rel=1e-8)
    assert friction_coefficient(mu, -1.0, L.FRICTION_PAPER, v) == mu  # the paper's: fixed


@pytest.mark.parametrize("method,dt", [("rk4", 2e-6), ("auto", 2e-5)])
def test_free_fall_to_first_contact(method, dt, validation):
    """A failed bearing, the rotor at rest at the centre: it reaches the bearing (sagged by
    m_b g / k_b on its mount) after sqrt(2 (c_r + m_b g / k_b) / g)."""
    s = System()
    sag = s.bearing.mass * G / s.mount.stiffness
    case = one_case(
        f"    initial: {{rotor_position: [0, 0], rotor_velocity: [0, 0], bearing_position: [0, {-sag!r}]}}\n",
        "parameters: {environment: {gravity: 9.81}, magnetic_bearing: {enabled: false}, "
        "rotor: {eccentricity: 0}}\n",
        t_end=0.02, method=method, dt=dt,
    )  # fmt: skip
    m = integrate(case).metrics
    expected = math.sqrt(2 * (s.bearing.clearance + sag) / G)
    validation(
        "Drop: free fall to first contact, RK4 and auto",
        abs(m["first_contact_time"] - expected),
        2e-6,
        "sqrt(2 (c_r + m_b g / k_b) / g)",
        value=m["first_contact_time"],
        unit="s",
    )
    assert m["first_contact_time"] == pytest.approx(expected, abs=2e-6)


def test_run_down_rate_in_a_steady_rub():
    """Figure 4's forward rub with the spin as a state: I_p Omega' = -mu f_c R_r, so the
    speed lost over an interval is mu R_r / I_p times the integral of the contact force (the
    regularised law is mu itself at this 15 m/s slip: tanh(1500) = 1)."""
    case = one_case(
        "    initial: {V: 0.3, beta_deg: 135}\n",
        "parameters: {rotor: {spin: free, polar_inertia: 0.05, rundown_speed: 999.5},\n"
        "  contact: {friction_law: regularized, slip_velocity: 0.01}}\n",
        t_end=0.2, save_every=1,
    )  # fmt: skip
    r = integrate(case)
    t, f = r.t, r.contact_force
    w = r.state[:, L.SPIN]
    a, b = np.searchsorted(t, [0.1, 0.2 - 1e-9])
    lost = w[a] - w[b]
    s = case.system
    predicted = (
        s.contact.friction * s.rotor.radius / 0.05 * np.trapezoid(f[a : b + 1], t[a : b + 1])
    )
    assert lost == pytest.approx(predicted, rel=1e-4)
    mean_rate = predicted / (t[b] - t[a])
    assert mean_rate == pytest.approx(
        s.contact.friction * f[a : b + 1].mean() * s.rotor.radius / 0.05, rel=1e-2
    )
    assert r.metrics["final_contact_fraction"] == 1.0  # the rub survives the slow run-down
    assert r.metrics["rundown_time"] == pytest.approx(t[np.argmax(w <= 999.5)], abs=2e-6)
    assert r.metrics["final_spin_speed"] == pytest.approx(w[-1])


def hertz_energy(delta: float, system: System) -> float:
    h = system.hertz()
    return quad(lambda d: hertz_force(d, h.K, h.C), 0.0, delta, limit=200)[0] if delta > 0 else 0.0


def energy(y: np.ndarray, system: System) -> float:
    """Kinetic + potential energy of a state (no magnetic bearing, no unbalance)."""
    r, b = system.rotor, system.bearing
    d = math.radians(system.environment.gravity_direction_deg)
    g = system.environment.gravity * np.array([math.cos(d), math.sin(d)])
    zr, zb = y[[L.XR, L.YR]], y[[L.XB, L.YB]]
    kinetic = 0.5 * r.mass * (y[L.VXR] ** 2 + y[L.VYR] ** 2) + 0.5 * b.mass * (
        y[L.VXB] ** 2 + y[L.VYB] ** 2
    )
    kinetic += 0.5 * r.polar_inertia * y[L.SPIN] ** 2 + 0.5 * b.race_inertia * y[L.RACE] ** 2
    potential = -r.mass * g @ zr - b.mass * g @ zb + 0.5 * system.mount.stiffness * zb @ zb
    delta = math.hypot(*(zr - zb)) - b.clearance
    return kinetic + potential + hertz_energy(delta, system)


@pytest.mark.parametrize("t_end", [0.012, 0.03])
def test_drop_energy_balance(t_end, validation):
    """A failed bearing, gravity, a free spinning rotor, a race with inertia and drag, the
    regularised friction and the mount damper: kinetic + potential + the work sums equal the
    initial energy, to the integrator's accuracy (RK4 at 1 us). A 50 g race of 15 mm radius
    (1.2e-5 kg m^2): at stick the regularised law's stiffness mu f_c R_b^2 / (v_eps I_race)
    is then well inside RK4's stability at this step (docs/guide/drops.md)."""
    case = one_case(
        "    initial: {rotor_position: [0, 0], rotor_velocity: [0.2, -0.3]}\n",
        "parameters: {environment: {gravity: 9.81}, magnetic_bearing: {enabled: false},\n"
        "  rotor: {eccentricity: 0, spin: free, polar_inertia: 2e-3},\n"
        "  bearing: {race_inertia: 1.2e-5, race_drag: 1e-5},\n"
        "  contact: {friction: 0.15, friction_law: regularized, slip_velocity: 0.05}}\n",
        t_end=t_end, dt=1e-6,
    )  # fmt: skip
    r = integrate(case)
    y = r.final_state
    e0, e1 = energy(case.y0, case.system), energy(y, case.system)
    dissipated = y[L.W_FRIC] + y[L.W_DAMP]
    assert r.metrics["contact_events"] >= 1 and dissipated > 0.5
    print(f"E0 {e0:.9g} J, E {e1:.9g} J, dissipated {dissipated:.6g} J, "
          f"imbalance {e1 + dissipated - e0:.3g} J")  # fmt: skip
    validation(
        "Drop: energy balance (kinetic + potential + work states)",
        abs(e1 + dissipated - e0) / dissipated,
        1e-5,
        "the initial energy; gravity, free spin, race with drag, friction, mount damper",
        unit="of the energy dissipated",
    )
    assert abs(e1 + dissipated - e0) < 1e-5 * dissipated
    assert r.metrics["dissipated_energy"] == pytest.approx(dissipated)
    assert y[L.RACE] > 0  # friction spun the race up


def test_race_spin_up_under_constant_friction_torque():
    """The rotor resting on the bearing in equilibrium (gravity against the contact force and
    its friction, tan(angle) = mu), spinning at constant speed: the race feels the constant
    torque T = mu f_c R_b and its drag c w, so w(t) = (T / c) (1 - exp(-c t / I))."""
    s = System.model_validate({
        "environment": {"gravity": G}, "magnetic_bearing": {"enabled": False},
        "rotor": {"eccentricity": 0.0},
        "bearing": {"race_inertia": 1e-5, "race_drag": 1e-4},
        "contact": {"friction": 0.1, "friction_law": "regularized", "slip_velocity": 1e-3},
    })  # fmt: skip
    mu, h = s.contact.friction, s.hertz()
    g_vec = -1j * G
    f_c = s.rotor.mass * G / abs(1 + 1j * mu)
    n = s.rotor.mass * g_vec / ((1 + 1j * mu) * f_c)
    zb = (s.rotor.mass + s.bearing.mass) * g_vec / s.mount.stiffness
    from scipy.optimize import brentq

    delta = brentq(lambda d: hertz_force(d, h.K, h.C) - f_c, 1e-15, 0.9 * h.delta_star, xtol=1e-22)
    zr = zb + (s.bearing.clearance + delta) * n
    body = (f"    initial: {{rotor_position: [{zr.real!r}, {zr.imag!r}], rotor_velocity: [0, 0], "
            f"bearing_position: [{zb.real!r}, {zb.imag!r}]}}\n")  # fmt: skip
    params = ("parameters: {environment: {gravity: 9.81}, magnetic_bearing: {enabled: false},\n"
              "  rotor: {eccentricity: 0}, bearing: {race_inertia: 1e-5, race_drag: 1e-4},\n"
              "  contact: {friction: 0.1, friction_law: regularized, slip_velocity: 1e-3}}\n")  # fmt: skip
    case = one_case(body, params, t_end=0.05, dt=2e-6, save_every=50)
    r = integrate(case)
    T, c, inertia = mu * f_c * s.bearing.radius, 1e-4, 1e-5
    expected = T / c * (1 - np.exp(-c * r.t / inertia))
    assert np.allclose(r.state[:, L.RACE], expected, rtol=1e-6, atol=1e-9 * T / c)
    assert np.allclose(r.contact_force, f_c, rtol=1e-6)  # the rotor stayed in equilibrium


def test_levitated_rotor_carries_its_weight_on_the_integral():
    """Under gravity the levitated orbit is centred (the integral carries m_r g) and
    periodic in the full model."""
    T = 2 * math.pi / 1000.0
    dt = T / 3142
    case = one_case(
        "    initial: {levitated: true}\n",
        "parameters: {environment: {gravity: 9.81}}\n", t_end=31420 * dt, dt=dt, save_every=10,
    )  # fmt: skip
    y0 = levitated_state(case)
    r = integrate(case)
    assert r.metrics["outcome"] == "no_contact"
    assert np.max(np.abs(r.final_state[[L.XR, L.YR]] - y0[[L.XR, L.YR]])) < 1e-9 * 1.3e-4
    assert abs(r.state[:, L.YR].mean()) < 1e-6  # centred: the mean sag is gone
    s, g = case.system, case.system.gains()
    mb = s.magnetic_bearing
    f = magnetic_force(0.0, 0.0, r.state[:, L.IY].mean(), mb.clearance, mb.F_max, g.k_f, g.V0,
                       g.K_p, g.K_d, g.K_i)  # fmt: skip
    assert f == pytest.approx(s.rotor.mass * 9.81, rel=2e-2)


def test_magnetic_bearing_failure_and_lost_capacity_events():
    s = System(rotor={"eccentricity": 0.0})
    sched = mount_schedule(s, [(0.01, {"magnetic_bearing.F_max": 200.0}),
                               (0.02, {"magnetic_bearing.enabled": False})])  # fmt: skip
    P = pack_parameters(s)
    y = np.zeros(L.N_STATE)
    y[L.XR], y[L.SPIN] = 4e-4, 1000.0  # far off centre: the bearing pulls at full capacity
    forces = []
    for t in (0.005, 0.015, 0.025):
        d = np.empty(L.N_STATE)
        rhs(
            t, y, P, sched, np.zeros((0, 5)), control_array(None, None, None), d, np.empty(L.N_DIAG)
        )
        forces.append(d[L.VXR] * s.rotor.mass)
    g = s.gains()
    mb = s.magnetic_bearing
    full = magnetic_force(4e-4, 0, 0, mb.clearance, mb.F_max, g.k_f, g.V0, g.K_p, g.K_d, g.K_i)
    weak = magnetic_force(4e-4, 0, 0, mb.clearance, 200.0, g.k_m / 200.0, g.V0, g.K_p, g.K_d, g.K_i)
    assert forces[0] == pytest.approx(full, rel=1e-12) and abs(full) > 390
    assert forces[1] == pytest.approx(weak, rel=1e-12) and 190 < abs(weak) < 200
    assert forces[2] == 0.0
    # small displacements: the same stiffness before and after the loss of capacity
    f1 = magnetic_force(1e-7, 0, 0, mb.clearance, mb.F_max, g.k_f, g.V0, g.K_p, g.K_d, g.K_i)
    f2 = magnetic_force(1e-7, 0, 0, mb.clearance, 200.0, g.k_m / 200.0, g.V0, g.K_p, g.K_d, g.K_i)
    assert f2 == pytest.approx(f1, rel=1e-3)


def test_high_friction_case_is_a_backward_whirl():
    """The issue's case: Table 1 with friction 0.15, V = 0.4 m/s, beta = 90 deg, which ended
    as diverged (stator_contact) at about 51 ms: a backward whirl with its onset before."""
    case = one_case(
        "    initial: {V: 0.4, beta_deg: 90}\n", "parameters: {contact: {friction: 0.15}}\n",
        t_end=0.2, method="auto", dt=2e-5,
    )  # fmt: skip
    m = simulate(case).metrics
    assert m["status"] == "stator_contact"
    assert m["outcome"] == "backward_whirl" and m["whirl"] == "backward"
    assert 0 <= m["whirl_onset_time"] < m["status_time"] < 0.06
    assert m["peak_whirl_frequency"] > case.system.rotor.speed  # faster than the spin
    assert 0 < m["whirl_frequency_ratio"] < 1  # below the dry-whirl limit


def test_bad_drop_inputs_are_one_line():
    with pytest.raises(StudyError, match="give rotor.polar_inertia"):
        one_case("    initial: {V: 0.3, beta_deg: 0}\n", "parameters: {rotor: {spin: free}}\n")
    with pytest.raises(StudyError, match="brake the rotor through zero speed"):
        one_case("    initial: {V: 0.3, beta_deg: 0}\n",
                 "parameters: {rotor: {spin: free, polar_inertia: 1e-3}}\n")  # fmt: skip
    with pytest.raises(StudyError, match="friction_law: regularized"):
        one_case(
            "    initial: {V: 0.3, beta_deg: 0}\n", "parameters: {bearing: {race_inertia: 1e-5}}\n"
        )
    with pytest.raises(StudyError, match="magnetic_bearing.enabled takes true or false"):
        one_case("    initial: {V: 0.3, beta_deg: 0}\n"
                 "    events: [{t: 0.01, set: {magnetic_bearing.enabled: 0.5}}]\n")  # fmt: skip
    with pytest.raises(StudyError, match="nothing levitates"):
        case = one_case("    initial: {levitated: true}\n",
                        "parameters: {environment: {gravity: 9.81}, magnetic_bearing: {enabled: false}}\n")  # fmt: skip
        levitated_state(case)


def test_backward_whirl_episodes_are_the_historys():
    """The issue's high-friction case under RK4, saved at every step: the kernel's
    backward whirl episodes (their count, start, last backward turn in contact and peak
    speed) are those the history gives step by step (``metrics.accumulate_history``), the
    first one starts at the whirl's onset, and the episode list says so."""
    from auxbear.analysis.metrics import accumulate_history

    case = one_case(
        "    initial: {V: 0.4, beta_deg: 90}\n", "parameters: {contact: {friction: 0.15}}\n",
        t_end=0.06,
    )  # fmt: skip
    r = simulate(case)
    m = r.metrics
    assert m["whirl_episodes"] >= 1 and m["status"] == "stator_contact"
    acc = np.empty(L.N_ACCUM)
    n = case.n_steps + 1
    from auxbear.kernel.rk4 import integrate_rk4

    integrate_rk4(
        case.y0, pack_parameters(case.system), case.mount, case.actuation, case.ctrl, case.dt,
        case.n_steps, 1, case.window_start, case.window_mid, np.empty(n),
        np.empty((n, L.N_STATE)), np.empty(n), acc,
    )  # fmt: skip
    again = accumulate_history(r.t, r.state, r.contact_force, case.window_start,
                               case.window_mid, case.system.rotor.speed)  # fmt: skip
    assert acc[L.A_EPISODES] == again[L.A_EPISODES]
    episodes = slice(L.A_EPISODE, L.A_EPISODE + 3 * L.MAX_EPISODES)
    np.testing.assert_allclose(acc[episodes], again[episodes], rtol=1e-9, atol=0)
    assert acc[L.A_EPISODE] == pytest.approx(m["whirl_onset_time"])
    first = m["whirl_episode_list"].split(";")[0]
    assert first.startswith(f"{m['whirl_onset_time']:.4g}-")
    assert acc[L.A_EPISODE + 1] <= m["status_time"] and acc[L.A_EPISODE + 2] > 0
