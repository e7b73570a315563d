"""Magnetic bearing controllers as data (issue #29, ``rotors.controller``): a transfer
function or a state space in place of the paper's PID, their states in the kernel's state,
the linear loop and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.model.system import System
from auxbear.rotors.campbell import paper_description
from auxbear.rotors.linearised import stability
from auxbear.rotors.model import station_model
from auxbear.rotors.sensitivity import loop, sensitivities
from auxbear.study import load_study_text
from tests.test_rotors import POINT, close, study

GAINS = System().gains()
K_I = System().magnetic_bearing.k_i  # [N/V]
PID_AS_TF = {"kind": "transfer_function", "numerator": [GAINS.K_d, GAINS.K_p, GAINS.K_i],
             "denominator": [1.0, 0.0]}  # fmt: skip
PID_AS_SS = {"kind": "state_space", "A": [[0.0]], "B": [1.0], "C": [GAINS.K_i], "D": GAINS.K_p,
             "D_velocity": GAINS.K_d}  # fmt: skip


def with_controller(controller, **bearing) -> dict:
    return {**POINT, "magnetic_bearings": [{"name": "MB", "controller": controller, **bearing}]}


def run(system, cases, horizon="t_end"):
    doc = yaml.safe_load(study(system, cases))
    doc["integration"]["horizon"] = horizon
    return [simulate(c) for c in load_study_text(yaml.safe_dump(doc)).cases()]


CASES = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}},
         {"name": "fig3", "initial": {"V": 0.3, "beta_deg": -135}}]  # fmt: skip


@pytest.mark.parametrize("controller", [PID_AS_TF, PID_AS_SS], ids=["tf", "ss"])
def test_a_controller_equal_to_the_pid_reproduces_it(controller):
    """Figures 4 and 3 on the point description: the PID written as a transfer function
    (realised by python-control) or as a state space gives the PID's outcomes, metrics and
    orbits to rounding."""
    pid = run(POINT, CASES)
    other = run(with_controller(controller), CASES)
    for a, b in zip(pid, other, strict=True):
        assert a.metrics["outcome"] == b.metrics["outcome"]
        close(a.metrics, b.metrics, 1e-9)
        assert np.abs(a.rotor - b.rotor).max() < 1e-12


def test_the_pids_rub_end_under_the_transfer_function():
    """Figure 4 at the asymptotic horizon: the rub ends where the PID's does."""
    (pid,) = run(POINT, CASES[:1], horizon="asymptotic")
    (tf,) = run(with_controller(PID_AS_TF), CASES[:1], horizon="asymptotic")
    assert pid.metrics["outcome"] == tf.metrics["outcome"] == "transient_rub"
    assert tf.metrics["rub_end_time"] == pytest.approx(pid.metrics["rub_end_time"], abs=1e-6)


def test_a_pd_with_a_low_pass_has_its_closed_form_sensitivity():
    """The paper rotor's axis under ``C(s) = (K_d s + K_p) / (tau s + 1)``:
    ``S = (m s^2 - k_s) / (m s^2 - k_s + k_i C(s))``."""
    tau = 1e-5  # 16 kHz: at 1.6 kHz (1e-4 s) this loop is unstable (its poles: docs)
    system = System()
    doc = paper_description(system).model_dump(mode="json")
    doc["magnetic_bearings"][0]["controller"] = {
        "kind": "transfer_function", "numerator": [GAINS.K_d, GAINS.K_p],
        "denominator": [tau, 1.0]}  # fmt: skip
    model = station_model(type(paper_description(system)).model_validate(doc))
    assert model.controller_order == 1 and stability(model, system.rotor.speed).stable
    f = np.geomspace(1.0, 5000.0, 25)
    s = 2j * math.pi * f
    m, k_i = system.rotor.mass, system.magnetic_bearing.k_i
    want = (m * s**2 - GAINS.k_s) / (m * s**2 - GAINS.k_s + k_i * (GAINS.K_d * s + GAINS.K_p)
                                     / (tau * s + 1))  # fmt: skip
    got = sensitivities(loop(model, system.rotor.speed), f)[:, 0]
    assert np.abs(got - want).max() < 1e-10 * np.abs(want).max()


@pytest.mark.parametrize(
    "controller, words",
    [
        ({"kind": "transfer_function", "numerator": [1, 2, 3, 4], "denominator": [1, 0]},
         "improper"),
        ({"kind": "transfer_function", "numerator": [1], "denominator": [0, 0]},
         "denominator is zero"),
        ({"kind": "state_space", "A": [[0, 1]], "B": [1], "C": [1]}, "mismatched state-space"),
        # a PD whose stiffness is below the bearing's negative stiffness: the rotor falls out
        ({"kind": "transfer_function", "numerator": [GAINS.K_d, 0.5 * GAINS.k_s / K_I],
          "denominator": [1]}, "unstable: poles"),
    ],
)  # fmt: skip
def test_bad_controllers_are_one_line_naming_the_bearing(controller, words):
    with pytest.raises(StudyError) as info:
        load_study_text(study(with_controller(controller), CASES[:1])).cases()
    msg = str(info.value)
    assert "\n" not in msg and words in msg and "MB" in msg, msg
