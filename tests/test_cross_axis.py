"""Cross-axis feedback at a magnetic bearing (issue #29, ``magnetic_bearings[*].cross_axis``):
each axis's voltage also takes the other axis's sensor, in the kernel, the linear loop, the
sampled loop and the sensitivity, against the closed forms of the paper's axis in complex
coordinates ``z = x + i y``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auxbear.model.system import System
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.loop_stability import closed_loop_roots
from auxbear.rotors.model import station_model
from tests.test_digital import SPEED, digital, sample_map_error

GAINS = System().gains()
CROSS = {"K_p": 4000.0, "K_d": 0.3}  # [V/m], [V s/m]: a quarter of K_p, a fifth of K_d


def with_cross(sense="skew", **extra) -> dict:
    doc = digital(**extra)
    doc["magnetic_bearings"][0]["cross_axis"] = {**CROSS, "sense": sense}
    return doc


def axis_polynomials(sense: str) -> list[np.ndarray]:
    """The paper axis's characteristic polynomials under the zone-A PID ``C`` and cross
    terms ``X = K_p + K_d s``: skew, ``V = (C - i X) z`` for ``z = x + i y`` (forward) and
    its conjugate; symmetric, ``V_x + V_y = (C + X)(x + y)`` and ``V_x - V_y = (C - X)(x -
    y)``. Each ``s (m s^2 - k_s) + k_i s V / z``."""
    model = station_model(RotorSystem.model_validate(digital()))
    g, m, k_i = model.gains[0], System().rotor.mass, System().magnetic_bearing.k_i
    base = np.array([m, k_i * g.K_d, k_i * g.K_p - g.k_s, k_i * g.K_i], dtype=complex)
    x = np.array([0.0, k_i * CROSS["K_d"], k_i * CROSS["K_p"], 0.0])
    if sense == "skew":
        return [base - 1j * x, base + 1j * x]
    return [base + x, base - x]


@pytest.mark.parametrize("sense", ["skew", "symmetric"])
def test_the_loops_roots_are_the_axis_closed_forms(sense):
    model = station_model(RotorSystem.model_validate(with_cross(sense)))
    got = closed_loop_roots(model, SPEED)
    want = np.concatenate([np.roots(p) for p in axis_polynomials(sense)])
    assert len(got) == len(want) == 6
    for root in want:  # each closed-form root is one of the loop's
        assert np.abs(got - root).min() < 1e-9 * abs(root)


def test_the_sensitivity_is_the_mean_of_the_whirl_loops():
    """With skew cross terms the x channel's sensitivity is the mean of the forward and
    backward loops' ``(m s^2 - k_s) / (m s^2 - k_s + k_i (C -+ i X))``."""
    from auxbear.rotors.sensitivity import loop, sensitivities

    model = station_model(RotorSystem.model_validate(with_cross()))
    g, m, k_i = model.gains[0], System().rotor.mass, System().magnetic_bearing.k_i
    f = np.geomspace(1.0, 5000.0, 25)
    s = 2j * math.pi * f
    C = g.K_p + g.K_d * s + g.K_i / s
    X = CROSS["K_p"] + CROSS["K_d"] * s
    plant = m * s**2 - g.k_s
    want = 0.5 * (plant / (plant + k_i * (C - 1j * X)) + plant / (plant + k_i * (C + 1j * X)))
    got = sensitivities(loop(model, SPEED), f)[:, 0]
    assert np.allclose(got, want, rtol=1e-9)


def test_the_kernel_feels_the_cross_terms_the_loop_predicts(validation):
    """A multisine at the x axis's controller output of the balanced rotor, cross terms
    on: the kernel's measured sensitivity is the linear loop's, and differs from the loop
    without them."""
    from auxbear.rotors.sensitivity import loop, sensitivities
    from auxbear.rotors.sensitivity_measure import levitated_case, measure

    stations = levitated_case(RotorSystem.model_validate(with_cross(unbalance=False)))
    f, got = measure(stations, 0, 0)
    want = sensitivities(loop(stations.model, SPEED), f)[:, 0]
    err = np.max(np.abs(got - want) / np.abs(want))
    validation("sensitivity: measured in the kernel against linear, skew cross-axis terms", err,
               5e-3, "the linear loop's S with the cross terms")  # fmt: skip
    assert err < 5e-3
    plain = sensitivities(loop(station_model(RotorSystem.model_validate(
        digital(unbalance=False))), SPEED), f)[:, 0]  # fmt: skip
    assert np.max(np.abs(got - plain) / np.abs(plain)) > 10 * err


def test_a_digital_controller_samples_its_cross_terms():
    """The zone-A PID at 10 kHz, one sample of delay, skew cross terms: the kernel's state at
    the sample instants is the sampled loop's one-sample map, as without them."""
    system = with_cross(rate=10_000.0, delay=1, unbalance=False)
    model = station_model(RotorSystem.model_validate(system))
    assert model.digital_controllers[0].order == 5  # integral, both previous samples, delay, hold
    assert sample_map_error(system, 200) < 1e-3
