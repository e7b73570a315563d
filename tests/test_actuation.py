"""Open-loop bearing orbits (cases 1-4) and mount changes, checked on the contact-free bearing.

With a centred, balanced rotor there is no contact, so the bearing is a driven oscillator:
once the switch-on transient has decayed (rate c_b / 2 m_b ~ 7e3 1/s) it must follow the
prescribed orbit exactly, whatever the mount impedance at that frequency.
"""

import math

import numpy as np
import pytest

from auxbear.model.actuation import Actuation, bearing_target
from auxbear.model.system import Rotor, System
from tests.helpers import complex_xy, run_one

BALANCED = "parameters: {rotor: {eccentricity: 0.0}}\n"
OMEGA = 1000.0


def simulate_actuated(actuation_yaml: str, t_end=0.02):
    case, res = run_one(
        BALANCED
        + f"""
cases:
  - name: driven
    initial: {{rotor_position: [0.0, 0.0]}}
    actuation: {actuation_yaml}
""",
        t_end=t_end,
        save_every=2,
    )
    return case, res


ORBITS = {
    "case1-circular": "{kind: circular, amplitude: 1.05e-4, phase_deg: 180}",
    "case1-minus-sign": "{kind: circular, amplitude: 1.0e-4, sign: -1, phase_deg: 45}",
    "case2-elliptical": "{kind: elliptical, amplitude: 1.0e-4, minor_amplitude: 4.0e-5}",
    "case3-detuned": "{kind: circular, amplitude: 8.0e-5, detuning: 200.0}",
    "case4-tumbling": "{kind: elliptical, amplitude: 1.0e-4, minor_amplitude: 2.0e-5, detuning: 300.0, orientation_deg: 30}",
    "components": "{kind: components, components: [{amplitude: 5.0e-5, frequency: 4000.0}, {amplitude: 2.0e-5, frequency: -1000.0, phase_deg: 90}]}",
}


@pytest.mark.parametrize("name", ORBITS)
def test_contact_free_bearing_follows_the_prescribed_orbit(name):
    case, res = simulate_actuated(ORBITS[name])
    assert res.metrics["outcome"] == "no_contact"
    settled = res.t > 0.005
    target = bearing_target(
        [Actuation.model_validate(case.definition["actuation"])], case.system, res.t[settled]
    )
    err = np.max(np.abs(complex_xy(res.bearing)[settled] - target))
    assert err < 1e-6 * np.max(np.abs(target))


def test_orbit_geometry_matches_eqs_10_and_11():
    # Written from the equations, not from the component list: eq. 10 and eq. 11.
    system = System(rotor=Rotor(unbalance_phase_deg=0.0))
    t = np.linspace(0, 0.01, 2001)
    circ = bearing_target([Actuation(kind="circular", amplitude=1e-4, sign=-1)], system, t)
    np.testing.assert_allclose(circ, -1e-4 * np.exp(1j * OMEGA * t), atol=1e-18)
    a, b = 1e-4, 4e-5
    ell = bearing_target([Actuation(kind="elliptical", amplitude=a, minor_amplitude=b)], system, t)
    np.testing.assert_allclose((ell.real / a) ** 2 + (ell.imag / b) ** 2, 1.0, rtol=1e-12)
    np.testing.assert_allclose(ell, a * np.cos(OMEGA * t) + 1j * b * np.sin(OMEGA * t), atol=1e-18)


def test_phase_is_measured_from_the_unbalance_in_the_direction_of_rotation():
    system = System(rotor=Rotor(unbalance_phase_deg=20.0))
    z = bearing_target(
        [Actuation(kind="circular", amplitude=1e-4, phase_deg=30.0)], system, np.array([0.0])
    )
    assert math.degrees(np.angle(z[0])) == pytest.approx(50.0)


def test_start_and_stop_times():
    case, res = simulate_actuated("{kind: circular, amplitude: 1.0e-4, start: 0.004, stop: 0.012}")
    zb = np.abs(complex_xy(res.bearing))
    assert np.all(zb[res.t <= 0.004] == 0.0)
    assert np.max(zb[(res.t > 0.008) & (res.t < 0.012)]) == pytest.approx(1e-4, rel=1e-3)
    assert np.max(zb[res.t > 0.0175]) < 1e-8  # free decay after stop


def test_mount_damping_change_matches_the_damped_oscillator():
    """Free bearing decay with c_b switched 2500 -> 17500 at t1, against the closed form."""
    t1 = 0.002
    case, res = run_one(
        BALANCED
        + f"""
cases:
  - name: decay
    initial: {{rotor_position: [0.0, 0.0], bearing_position: [1.0e-5, 0.0]}}
    events:
      - {{t: {t1}, set: {{mount.damping: 17500}}}}
""",
        t_end=0.004,
        save_every=1,
    )
    m, k = case.system.bearing.mass, case.system.mount.stiffness

    def free(c, x0, v0, t):
        # m x'' + c x' + k x = 0 from (x0, v0): roots of m s^2 + c s + k
        s1, s2 = np.roots([m, c, k]).astype(complex)
        a = np.linalg.solve([[1, 1], [s1, s2]], [x0, v0])
        return (a[0] * np.exp(s1 * t) + a[1] * np.exp(s2 * t)).real, (
            a[0] * s1 * np.exp(s1 * t) + a[1] * s2 * np.exp(s2 * t)
        ).real

    t = res.t
    before = t <= t1
    x_a, _ = free(2500.0, 1e-5, 0.0, t[before])
    x1, v1 = free(2500.0, 1e-5, 0.0, np.array([t1]))
    x_b, _ = free(17500.0, x1[0], v1[0], t[~before] - t1)
    expected = np.concatenate([x_a, x_b])
    np.testing.assert_allclose(res.bearing[:, 0], expected, atol=1e-4 * 1e-5)
