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
from auxbear.rotors.loop_stability import stability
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


PID_AS_ZPK = {"kind": "zero_pole_gain", "gain": GAINS.K_d, "poles": [0.0],
              "zeros": [[float(z.real), float(z.imag)]
                        for z in np.roots([GAINS.K_d, GAINS.K_p, GAINS.K_i])]}  # fmt: skip


@pytest.mark.parametrize("controller", [PID_AS_TF, PID_AS_SS, PID_AS_ZPK], ids=["tf", "ss", "zpk"])
def test_a_controller_equal_to_the_pid_reproduces_it(controller):
    """Figures 4 and 3 on the point description: the PID written as a transfer function
    (realised by python-control), as zeros, poles and gain, or as a state space gives the
    PID's outcomes, metrics and orbits to rounding."""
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
        ({"kind": "zero_pole_gain", "zeros": [[-10, 5]], "poles": [0], "gain": 1.0},
         "has no conjugate"),
        ({"kind": "zero_pole_gain", "zeros": [-1, -2, -3], "poles": [0], "gain": 1.0},
         "improper: 3 zeros against 1 poles"),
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


# --- composed stages -----------------------------------------------------------------------------
def test_stages_are_the_product_of_their_closed_forms():
    from auxbear.rotors.controller import realize
    from auxbear.rotors.description import StagesController

    spec = StagesController.model_validate({"kind": "stages", "stages": [
        {"kind": "pid"}, {"kind": "lead_lag", "zero_hz": 50.0, "pole_hz": 500.0},
        {"kind": "notch", "frequency_hz": 300.0, "width_hz": 30.0, "depth_db": 40.0},
        {"kind": "low_pass", "frequency_hz": 5000.0, "order": 2}]})  # fmt: skip
    r = realize(spec, GAINS)
    assert r.order == 1 + 1 + 2 + 2 and r.d1 == 0.0  # strictly proper overall
    w, z, depth = 2 * math.pi * 300.0, 30.0 / 600.0, 10 ** (-40 / 20)
    for f in (1.0, 49.0, 300.0, 301.5, 5000.0, 20000.0):
        s = 2j * math.pi * f
        want = ((GAINS.K_p + GAINS.K_d * s + GAINS.K_i / s)
                * (s / (2 * math.pi * 50) + 1) / (s / (2 * math.pi * 500) + 1)
                * (s * s + 2 * depth * z * w * s + w * w) / (s * s + 2 * z * w * s + w * w)
                / (s / (2 * math.pi * 5000) + 1) ** 2)  # fmt: skip
        assert r.transfer(s) == pytest.approx(want, rel=1e-9), f
    # at its centre the notch's gain is its depth: the stages without it, against with it
    without = realize(spec.model_copy(update={"stages": [spec.stages[i] for i in (0, 1, 3)]}),
                      GAINS)  # fmt: skip
    assert abs(r.transfer(1j * w) / without.transfer(1j * w)) == pytest.approx(depth, rel=1e-9)


@pytest.mark.parametrize("stages, words", [
    ([{"kind": "notch", "width_hz": 30.0, "depth_db": 40.0}], "frequency_hz"),
    ([{"kind": "pid"}, {"kind": "pid"}], "one pid stage at most"),
])  # fmt: skip
def test_bad_stages_are_one_line(stages, words):
    with pytest.raises(StudyError) as info:
        load_study_text(study(with_controller({"kind": "stages", "stages": stages}),
                              CASES[:1])).cases()  # fmt: skip
    assert "\n" not in str(info.value) and words in str(info.value)


# --- controller states in the monodromy ----------------------------------------------------------
PD_LOW_PASS = {"kind": "transfer_function", "numerator": [GAINS.K_d, GAINS.K_p],
               "denominator": [1.0e-5, 1.0]}  # the paper's PD, a 16 kHz low-pass  # fmt: skip


@pytest.mark.slow
def test_a_pd_rub_orbits_multipliers_against_a_perturbed_controller_state():
    """Figure 4's rub under PD + low-pass is a stable orbit (max |mu| 0.593; under the PID,
    1.0125, unstable). A perturbation of the controller's state alone, integrated by the
    kernel over periods, decays at the rate of the leading multiplier: the controller's
    state is in the monodromy."""
    from auxbear.attractors.orbit_file import case_orbit
    from auxbear.kernel import station_layout as SL

    doc = yaml.safe_load(study(with_controller(PD_LOW_PASS), CASES[:1]))
    doc["integration"]["horizon"] = "asymptotic"
    summary, check = case_orbit(load_study_text(yaml.safe_dump(doc)), None)
    assert summary["converged"] and summary["stable"] and summary["whirl"] == "forward"
    mu = summary["max_multiplier"]
    assert 0.55 < mu < 0.65
    orbit = check.orbit
    ps = orbit.system
    off = ps.model.kernel.off
    o = SL.controller_offset(off, 0, 0)
    scales, active = ps.model.scales, ps.active
    y = orbit.state.copy()
    y[o] += 1e-5 * scales[o]
    distances = []
    for k in range(12):
        Y, _, _ = ps.flow(y, orbit.t0 + k * ps.n_steps * ps.dt, n_steps=ps.n_steps)
        y = Y[0]
        distances.append(np.linalg.norm(((y - orbit.state) / scales)[active]))
    rate = (distances[-1] / distances[5]) ** (1 / 6)
    assert rate == pytest.approx(mu, rel=0.1), (rate, mu)


def test_a_pure_pd_has_no_controller_state_and_the_design_rules_mode():
    """``(K_d s + K_p) / 1``, order 0: no controller state in the kernel, and the loop's
    mode is what the gain rule designs, ``m (s^2 + 2 zeta w_n s + w_n^2)`` with w_n = 440
    rad/s and zeta = 0.1 (Table 1), exactly, without the integral that moves it."""
    pd = {"kind": "transfer_function", "numerator": [GAINS.K_d, GAINS.K_p], "denominator": [1.0]}
    (case,) = load_study_text(study(with_controller(pd), CASES[1:])).cases()
    model = case.stations.model
    assert model.controller_order == 0 and len(case.y0) == 12  # 14 with the PID's integrals
    st = stability(model, 1000.0)
    assert st.least_damping_ratio == pytest.approx(0.1, rel=1e-9) and not st.real_roots
    assert st.largest_real_part == pytest.approx(-0.1 * 440.0, rel=1e-9)
    result = simulate(case)
    assert result.metrics["outcome"] == "recovered"  # Figure 3's disturbance, as under the PID


# --- the amplifier's current limit -----------------------------------------------------------
def test_the_control_limit_is_the_force_the_rotor_feels():
    """``control_limit`` clips the control voltage before eq. 3. Figure 4's disturbance
    under a limit of 0.3 V0: in free flight the rotor's acceleration (central differences of
    its saved velocity) is eq. 3's force at the clipped voltage plus the unbalance, to the
    differences' O(dt^2), and not the force at the unclipped one. Unbound, the limit changes
    nothing: Figure 3 to the bit."""
    from auxbear.kernel import station_layout as SL
    from auxbear.kernel.forces import magnetic_force_gap

    v0 = GAINS.V0
    limited = {**POINT, "magnetic_bearings": [{"name": "MB", "control_limit": 0.3 * v0}]}
    (case,) = load_study_text(study(limited, CASES[:1], t_end=0.06)).cases()
    r = simulate(case)
    off, y, t = case.stations.model.offsets(), r.state, r.t
    x, vx = y[:, off[SL.O_Q]], y[:, off[SL.O_V]]
    integral = y[:, off[SL.O_I]]
    volts = GAINS.K_p * x + GAINS.K_d * vx + GAINS.K_i * integral
    system, m = System(), System().rotor.mass
    dt = t[1] - t[0]
    free = (r.contact_force[:-2] == 0) & (r.contact_force[1:-1] == 0) & (r.contact_force[2:] == 0)
    i = np.flatnonzero(free & (np.abs(volts[1:-1]) > 0.3 * v0)) + 1
    assert len(i) > 100  # the limit binds, in free flight
    accel = (vx[i + 1] - vx[i - 1]) / (2 * dt)
    mb = system.magnetic_bearing
    unb = m * system.rotor.eccentricity * system.rotor.speed**2 * np.cos(system.rotor.speed * t[i])

    def force(v):
        return np.array([magnetic_force_gap(xi, vi, mb.clearance, mb.F_max, GAINS.k_f, v0)
                         for xi, vi in zip(x[i], v, strict=True)])  # fmt: skip

    clipped = force(np.clip(volts[i], -0.3 * v0, 0.3 * v0)) + unb
    unclipped = force(volts[i]) + unb
    scale = np.abs(clipped).max()
    assert np.abs(m * accel - clipped).max() < 1e-3 * scale
    assert np.abs(m * accel - unclipped).max() > 0.1 * scale
    # unbound: the same bits as no limit
    loose = {**POINT, "magnetic_bearings": [{"name": "MB", "control_limit": 100 * v0}]}
    a, b = (simulate(c) for s_ in (POINT, loose)
            for c in load_study_text(study(s_, CASES[1:], t_end=0.06)).cases())  # fmt: skip
    assert np.array_equal(a.state, b.state)
