"""Contact-free unbalance response against the analytic response of the linearised loop.

Per axis the levitated rotor is ``m x'' = k_s x - k_i (K_p x + K_d x' + K_i int x) + F``; for
``F = m e Omega^2 exp(i (Omega t + phi))`` its steady orbit is ``X exp(i (Omega t + phi))`` with
``X = m e Omega^2 / (k_i K_p - k_s - m Omega^2 + i Omega k_i K_d - i k_i K_i / Omega)``.
Starting on that orbit (position, velocity and PID integral) leaves no transient to wait for.
"""

import cmath
import math

import numpy as np
import pytest

from auxbear.model.system import MagneticBearing, Rotor, System
from tests.helpers import complex_xy, run_one

E = 1e-6  # small unbalance: |X| ~ 1 um keeps eq. 3 linear to ~1e-6 and far from contact
PHI_DEG = 30.0


def analytic_amplitude(system: System) -> complex:
    g, r, ki = system.gains(), system.rotor, system.magnetic_bearing.k_i
    w = r.speed
    dyn = ki * g.K_p - g.k_s - r.mass * w**2 + 1j * w * ki * g.K_d - 1j * ki * g.K_i / w
    return r.mass * r.eccentricity * w**2 / dyn


@pytest.mark.parametrize("speed", [300.0, 1000.0, 2000.0])
@pytest.mark.parametrize("w_I", [0.0, 10.0])
def test_steady_orbit_matches_linear_response(speed, w_I, validation):
    system = System(
        rotor=Rotor(eccentricity=E, speed=speed, unbalance_phase_deg=PHI_DEG),
        magnetic_bearing=MagneticBearing(w_I=w_I),
    )
    X = analytic_amplitude(system) * cmath.exp(1j * math.radians(PHI_DEG))
    z0, v0, i0 = X, 1j * speed * X, X / (1j * speed)
    _, res = run_one(
        f"""
        parameters:
          rotor: {{eccentricity: {E}, speed: {speed}, unbalance_phase_deg: {PHI_DEG}}}
          magnetic_bearing: {{w_I: {w_I}}}
        cases:
          - name: levitated
            initial:
              rotor_position: [{z0.real!r}, {z0.imag!r}]
              rotor_velocity: [{v0.real!r}, {v0.imag!r}]
              pid_integral: [{i0.real!r}, {i0.imag!r}]
        """,
        t_end=0.1,
        save_every=10,
    )
    m = res.metrics
    assert m["outcome"] == "no_contact"
    assert m["sync_amplitude"] == pytest.approx(abs(X), rel=1e-4)
    assert m["sync_phase_lag_deg"] == pytest.approx(
        -math.degrees(cmath.phase(X / cmath.exp(1j * math.radians(PHI_DEG)))), abs=0.02
    )
    expected = X * np.exp(1j * speed * res.t)
    validation(
        "Contact-free orbit against the linearised PID loop's unbalance response",
        np.max(np.abs(complex_xy(res.rotor) - expected)) / abs(X),
        1e-4,
        "the analytic response, pointwise, 300 to 2000 rad/s, w_I 0 and 10",
        unit="of |X|",
    )
    assert np.max(np.abs(complex_xy(res.rotor) - expected)) < 1e-4 * abs(X)


def test_above_resonance_the_orbit_lags_nearly_180_degrees():
    # Independent sanity check of the phase convention: far above w_n the response opposes F.
    system = System(
        rotor=Rotor(eccentricity=E, speed=5000.0), magnetic_bearing=MagneticBearing(w_I=0)
    )
    lag = -math.degrees(cmath.phase(analytic_amplitude(system)))
    assert 170 < abs(lag) <= 180
