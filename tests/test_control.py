"""Active control: each law's actuator command and force against its formula on a known
state, actuator limits, the energy accounts against closed forms, the phase estimator, and
the supervisor recovering the Figure 4 rub."""

import math

import numpy as np
import pytest

from auxbear.kernel import layout as L
from auxbear.kernel.pack import mount_schedule, pack_parameters
from auxbear.kernel.rhs import rhs
from auxbear.model.control import Actuator, Control, control_array
from auxbear.model.estimate import estimate_unbalance_phase
from auxbear.model.system import Rotor, System
from tests.helpers import complex_xy, run_one
from tests.test_linear_response import analytic_amplitude

SYS = System(rotor=Rotor(eccentricity=0.0))
C_B, K_B, M_B = SYS.mount.damping, SYS.mount.stiffness, SYS.bearing.mass
TAU = 1 / Actuator().bandwidth


def known_state():
    y = np.zeros(L.N_STATE)
    y[[L.XR, L.YR, L.VXR, L.VYR]] = 3.1e-4, -2.2e-4, 0.12, 0.05
    y[[L.XB, L.YB, L.VXB, L.VYB]] = 2.0e-5, 1.0e-5, -0.03, 0.02
    y[[L.XP, L.YP]] = 4.0e-6, -1.0e-6
    return y


def evaluate(control, actuator=None, y=None):
    y = known_state() if y is None else y
    dydt, diag = np.empty(L.N_STATE), np.empty(L.N_DIAG)
    ctrl = control_array(actuator, control, None)
    rhs(0.0, y, pack_parameters(SYS), mount_schedule(SYS), np.zeros((0, 5)), ctrl, dydt, diag)
    zs = complex(y[L.XP], y[L.YP])
    rate = complex(dydt[L.XP], dydt[L.YP])
    zb, vb = complex(y[L.XB], y[L.YB]), complex(y[L.VXB], y[L.VYB])
    # no contact in the known state: the bearing feels the coupling force only
    coupling = M_B * complex(dydt[L.VXB], dydt[L.VYB])
    return zs, rate, zb, vb, coupling, diag, y


def test_bearing_law_adds_stiffness_and_damping():
    zs, rate, zb, vb, coupling, _, _ = evaluate(
        Control(law="bearing", delta_stiffness=2e6, delta_damping=9000.0)
    )
    cmd = -(2e6 * zb + 9000.0 * vb) / K_B
    assert rate == pytest.approx((cmd - zs) / TAU, rel=1e-12)
    assert coupling == pytest.approx(K_B * (zs - zb) + C_B * (rate - vb), rel=1e-12)


def test_relative_law_follows_the_relative_motion():
    zs, rate, zb, vb, _, _, y = evaluate(Control(law="relative", gain=0.3, rate_gain=1e-4))
    zr, vr = complex(y[L.XR], y[L.YR]), complex(y[L.VXR], y[L.VYR])
    cmd = 0.3 * (zr - zb) + 1e-4 * (vr - vb)
    assert rate == pytest.approx((cmd - zs) / TAU, rel=1e-12)


@pytest.mark.parametrize("trigger, acts", [(3.0e-4, True), (6.0e-4, False)])
def test_anticipation_law_moves_towards_the_predicted_rotor(trigger, acts):
    zs, rate, _, _, _, _, y = evaluate(
        Control(law="anticipation", gain=0.8, lookahead=5e-4, trigger_radius=trigger)
    )
    pred = complex(y[L.XR], y[L.YR]) + 5e-4 * complex(y[L.VXR], y[L.VYR])
    cmd = 0.8 * (abs(pred) - trigger) * pred / abs(pred) if abs(pred) > trigger else 0
    assert (abs(pred) > trigger) == acts
    assert rate == pytest.approx((cmd - zs) / TAU, rel=1e-12)


def test_force_law_commands_minus_gain_times_the_coupling_force():
    zs, rate, zb, vb, coupling, _, _ = evaluate(Control(law="force", gain=0.7))
    cmd = zs + TAU * rate
    assert coupling == pytest.approx(K_B * (zs - zb) + C_B * (rate - vb), rel=1e-12)
    assert cmd == pytest.approx(-0.7 * coupling / K_B, rel=1e-9)  # the loop closes exactly


def test_stroke_limit_saturates_the_command():
    _, rate, _, _, _, diag, y = evaluate(Control(law="relative", gain=5.0), Actuator(stroke=1e-5))
    zs = complex(y[L.XP], y[L.YP])
    assert abs(zs + TAU * rate) == pytest.approx(1e-5, rel=1e-12)
    assert diag[L.D_SATURATED] == 1.0


def test_force_limit_caps_the_actuator_force():
    _, rate, _, _, coupling, diag, y = evaluate(
        Control(law="bearing", delta_stiffness=5e8), Actuator(force_limit=50.0)
    )
    zb, vb = complex(y[L.XB], y[L.YB]), complex(y[L.VXB], y[L.VYB])
    f_act = coupling + K_B * zb + C_B * vb
    assert abs(f_act) == pytest.approx(50.0, rel=1e-12)
    assert diag[L.D_SATURATED] == 1.0


def test_actuator_power_of_a_steady_circular_orbit_matches_the_closed_form():
    """A free bearing driven round a circle of radius a at Omega: the coupling force is
    -m_b Omega^2 z_b and the piezo moves at i Omega G z_b, so the power is the constant
    m_b Omega^3 a^2 Im(G), G = (k_b - m_b Omega^2 + i Omega c_b)/(k_b + i Omega c_b)."""
    a, w = 1e-4, 1000.0
    body = (
        "parameters: {rotor: {eccentricity: 0.0}}\ncases:\n  - name: c\n"
        "    initial: {rotor_position: [0.0, 0.0]}\n"
        f"    actuation: {{kind: circular, amplitude: {a}}}\n"
    )
    energies = [run_one(body, t_end=te)[1].metrics["actuator_net_energy"] for te in (0.02, 0.04)]
    G = complex(K_B - M_B * w**2, w * C_B) / complex(K_B, w * C_B)
    power = M_B * w**3 * a**2 * G.imag
    assert (energies[1] - energies[0]) / 0.02 == pytest.approx(power, rel=1e-3)


@pytest.mark.slow
def test_friction_energy_matches_the_history(paper_runs):
    """mu f_c times the slip speed (Omega R_r plus the tangential relative velocity),
    integrated independently over the saved history of the Figure 4 rub."""
    case, res = paper_runs["beta+135"]
    s = case.system
    rel = complex_xy(res.state[:, [L.XR, L.YR]]) - complex_xy(res.state[:, [L.XB, L.YB]])
    vrel = complex_xy(res.state[:, [L.VXR, L.VYR]]) - complex_xy(res.state[:, [L.VXB, L.VYB]])
    n = rel / np.abs(rel)
    slip = s.rotor.speed * s.rotor.radius + (np.conj(n) * vrel).imag
    power = s.contact.friction * res.contact_force * np.abs(slip)
    energy = np.sum(power[:-1]) * (res.t[1] - res.t[0])
    assert res.metrics["friction_energy"] == pytest.approx(energy, rel=0.01)


@pytest.mark.parametrize("phase_deg", [0.0, 37.0, -120.0])
def test_phase_estimator_recovers_a_known_phase_within_its_stated_error(phase_deg):
    system = System(rotor=Rotor(unbalance_phase_deg=phase_deg))
    est = estimate_unbalance_phase(system, 1e-5, 0.1)
    error = math.remainder(est.phase - math.radians(phase_deg), 2 * math.pi)
    assert abs(error) < 4 * est.std
    amplitude = abs(analytic_amplitude(system))  # the test suite's own closed form
    assert est.std == pytest.approx(1e-5 / (amplitude * math.sqrt(est.samples)), rel=0.02)


def test_phase_estimator_error_is_what_it_states():
    """Over many noise draws the scatter of the estimate equals its stated standard error."""
    system = System()
    draws = [estimate_unbalance_phase(system, 2e-5, 0.05, seed=s) for s in range(40)]
    errors = np.array([math.remainder(d.phase, 2 * math.pi) for d in draws])
    assert np.std(errors) == pytest.approx(draws[0].std, rel=0.3)
    assert abs(np.mean(errors)) < 3 * draws[0].std / math.sqrt(len(draws)) + 2e-4


SUPERVISED = """
cases:
  - name: supervised
    initial: {V: 0.3, beta_deg: 135}
    supervisor: {amplitude: 1.05e-4, phase_deg: 180%s}
"""


@pytest.mark.slow
@pytest.mark.parametrize("reference", [', unbalance_phase: "true"', ""])
def test_supervisor_recovers_the_figure4_rub(reference):
    _, res = run_one(SUPERVISED % reference, t_end=0.25)
    m = res.metrics
    assert m["outcome"] == "recovered"
    assert m["supervisor_starts"] == 1
    assert 0.02 < m["supervisor_detect_time"] < m["last_contact_time"] < m["supervisor_stop_time"]
    assert m["time_to_recover"] == pytest.approx(
        m["last_contact_time"] - m["supervisor_detect_time"]
    )
    assert m["peak_stroke"] == pytest.approx(1.05e-4, rel=0.05)
    assert m["actuator_energy"] > 0
    if not reference:
        assert abs(m["unbalance_phase_estimate_deg"]) < 4 * m["unbalance_phase_estimate_std_deg"]


@pytest.mark.slow
def test_supervisor_with_a_wrong_phase_does_not_recover():
    """120 deg off the unbalance phase, the supervisor's orbit keeps the rub going at t_end:
    an unstable orbit with the orbit running, which it then drives into the stator."""
    _, res = run_one(SUPERVISED % ", phase_error_deg: 120", t_end=0.25)
    m = res.metrics
    assert m["outcome"] == "transient_rub" and m["orbit_converged"] is True
    assert m["destination"] == "diverged" and "stator" in m["outcome_reason"]
    assert m["supervisor_starts"] == 1


def test_control_sections_validate():
    from auxbear.errors import StudyError
    from auxbear.study import load_study_text

    base = (
        "name: s\nintegration: {t_end: 0.01}\nmetrics: {final_window: 0.005}\ncases:\n  - name: c\n"
    )
    for bad, msg in (
        ("    control: {law: magic}\n", "cases[0].control.law"),
        ("    control: {law: relative, gian: 1}\n", "did you mean 'gain'"),
        ("    actuator: {stroke: -1}\n", "cases[0].actuator.stroke"),
        ("    supervisor: {detect_fraction: 1.5}\n", "cases[0].supervisor.detect_fraction"),
    ):
        with pytest.raises(StudyError, match=msg.replace("[", r"\[").replace("]", r"\]")):
            load_study_text(base + bad, "s.yaml").cases()
