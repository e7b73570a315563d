"""The power amplifier between a magnetic bearing's controller and eq. 3 (issue #29,
``magnetic_bearings[*].amplifier``): a first-order lag of its bandwidth with a slew-rate
limit, in the kernel, the linear loop, the sampled loop and the sensitivity."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.model.system import System
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.loop_stability import stability
from auxbear.rotors.model import station_model
from auxbear.study import load_study_text
from tests.test_digital import case_of, digital, sample_map_error
from tests.test_rotors import POINT, study

GAINS = System().gains()
FIG4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]


def with_amplifier(bandwidth_hz, slew_rate=None, **extra) -> dict:
    doc = digital(**extra)
    doc["magnetic_bearings"][0]["amplifier"] = {"bandwidth_hz": bandwidth_hz,
                                                "slew_rate": slew_rate}  # fmt: skip
    return doc


def command_and_output(r, model):
    """The PID's command (``K_p z + K_d z' + K_i I``, from the saved state) and the
    amplifier's output, x axis."""
    off = model.offsets()
    g = model.gains[0]
    y = r.state
    command = g.K_p * y[:, off[SL.O_Q]] + g.K_d * y[:, off[SL.O_V]] + g.K_i * y[:, off[SL.O_I]]
    return command, y[:, off[SL.O_AMP]]


def test_the_amplifiers_output_is_the_first_order_lag_of_the_command():
    """Figure 4's disturbance under the zone-A PID and a 500 Hz amplifier: the kernel's
    amplifier output is the command passed through ``w_a / (s + w_a)``, integrated here from
    the saved command by the trapezoid rule (its O(dt^2)), and the rotor feels it: its path
    leaves the one without an amplifier by more than 5 % of c_r, and faster amplifiers
    approach it as ``1 / w_a``."""
    system = with_amplifier(500.0)
    case = case_of(system, FIG4, t_end=0.05, dt=1e-6)
    r = simulate(case)
    command, a = command_and_output(r, case.stations.model)
    t = r.t
    w = 2 * math.pi * 500.0
    lag = np.empty_like(a)
    lag[0] = a[0]
    for i in range(1, len(t)):  # a' = w (u - a), trapezoid
        h = t[i] - t[i - 1]
        lag[i] = (lag[i - 1] * (1 - w * h / 2) + w * h / 2 * (command[i] + command[i - 1])) / (
            1 + w * h / 2
        )
    assert np.abs(lag - a).max() < 1e-4 * np.abs(command).max()
    assert a[0] == pytest.approx(command[0])  # it starts at the command (eq. 15's start)
    c_r = case.stations.model.bearing_systems[0].bearing.clearance
    plain = simulate(case_of(digital(), FIG4, t_end=0.05, dt=1e-6))
    gaps = [np.abs(simulate(case_of(with_amplifier(f), FIG4, t_end=0.05, dt=1e-6)).rotor
                   - plain.rotor).max() for f in (5000.0, 20000.0)]  # fmt: skip
    assert 2.5 < gaps[0] / gaps[1] < 6  # the lag's 1 / w_a
    assert np.abs(r.rotor - plain.rotor).max() > 0.05 * c_r > gaps[0]


def test_the_slew_limit_bounds_the_outputs_rate():
    """With a slew limit of 3000 V/s on a 2 kHz amplifier, Figure 4's knock drives the
    output at exactly that rate (central differences of the saved output, to their O(dt^2)),
    never faster, where the unlimited lag's rate is several times it."""
    slew = 3e3
    case = case_of(with_amplifier(2000.0, slew), FIG4, t_end=0.02, dt=1e-6)
    r = simulate(case)
    _, a = command_and_output(r, case.stations.model)
    rate = np.diff(a) / np.diff(r.t)
    assert np.abs(rate).max() <= slew * (1 + 1e-6)
    assert np.mean(np.abs(rate) > 0.999 * slew) > 0.05  # it binds
    free = simulate(case_of(with_amplifier(2000.0), FIG4, t_end=0.02, dt=1e-6))
    _, b = command_and_output(free, case.stations.model)
    assert np.abs(np.diff(b) / np.diff(free.t)).max() > 3 * slew


def test_the_loops_sensitivity_with_an_amplifier_is_its_closed_form():
    """The paper's axis under its PID and an amplifier: ``S = (m s^2 - k_s) / (m s^2 - k_s
    + k_i C(s) w_a / (s + w_a))``, and the loop's roots are those of that denominator."""
    from auxbear.rotors.campbell import paper_description
    from auxbear.rotors.sensitivity import loop, sensitivities

    system = System()
    doc = paper_description(system).model_dump(mode="json")
    doc["magnetic_bearings"][0]["amplifier"] = {"bandwidth_hz": 2000.0}
    model = station_model(RotorSystem.model_validate(doc))
    f = np.geomspace(1.0, 5000.0, 25)
    s = 2j * math.pi * f
    m, k_i, w = system.rotor.mass, system.magnetic_bearing.k_i, 2 * math.pi * 2000.0
    C = GAINS.K_p + GAINS.K_d * s + GAINS.K_i / s
    want = (m * s**2 - GAINS.k_s) / (m * s**2 - GAINS.k_s + k_i * C * w / (s + w))
    got = sensitivities(loop(model, system.rotor.speed), f)[:, 0]
    assert np.allclose(got, want, rtol=1e-9)
    # s (s + w)(m s^2 - k_s) + k_i w (K_d s^2 + K_p s + K_i): the axis's characteristic polynomial
    poly = np.polyadd(np.polymul([1.0, w, 0.0], [m, 0.0, -GAINS.k_s]),
                      k_i * w * np.array([GAINS.K_d, GAINS.K_p, GAINS.K_i]))  # fmt: skip
    st = stability(model, system.rotor.speed)
    assert st.largest_real_part == pytest.approx(np.roots(poly).real.max(), rel=1e-9)


def test_the_sampled_loop_with_an_amplifier_follows_the_kernel():
    """A 10 kHz PID with one sample of delay driving a 2 kHz amplifier: the kernel's state
    at the sample instants is the sampled loop's one-sample map (the held voltage now drives
    the amplifier's lag, not the force), as without one (``test_digital``)."""
    system = with_amplifier(2000.0, rate=10_000.0, delay=1, unbalance=False)
    assert sample_map_error(system, 200) < 1e-3


def test_a_slow_amplifier_that_destabilises_the_loop_is_refused():
    """The paper's PID (its phase margin about a degree) behind a 1 kHz amplifier: the study
    is refused with the poles."""
    from auxbear.errors import StudyError

    doc = {**POINT, "magnetic_bearings": [{"name": "MB", "amplifier": {"bandwidth_hz": 1000.0}}]}
    with pytest.raises(StudyError, match="leave the levitated rotor unstable"):
        load_study_text(study(doc, FIG4)).cases()
