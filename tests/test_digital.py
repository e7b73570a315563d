"""Digital magnetic-bearing controllers (issue #29, ``rotors.digital``, ``kernel.digital``):
the sensor sampled with a zero-order hold and a computation delay, the kernel stepping to
the sample instants, the sampled loop's exact roots and its sensitivity, and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.loop_stability import sample_map, stability
from auxbear.rotors.model import station_model
from auxbear.study import load_study_text
from tests.test_rotors import POINT, study

ZONE_A = {"w_n": 880.0, "zeta": 0.5}  # studies/controller-zone-a.yaml: ISO zone A, peak 1.99
SPEED = 1000.0  # Table 1's [rad/s]


def digital(rate=None, delay=0, unbalance=True, **bearing) -> dict:
    mb = {"name": "MB", **ZONE_A, **bearing}
    if rate is not None:
        mb["digital"] = {"sample_rate": rate, "delay_samples": delay}
    return {**POINT, "unbalances": POINT["unbalances"] if unbalance else [],
            "magnetic_bearings": [mb]}  # fmt: skip


def per_revolution(n: int) -> float:
    """The sample rate [Hz] of ``n`` samples a revolution at Table 1's speed."""
    return n * SPEED / (2 * math.pi)


def case_of(system, cases, t_end=0.2, dt=2e-6, **integration):
    doc = yaml.safe_load(study(system, cases, t_end=t_end, dt=dt))
    doc["integration"].update(integration)
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    return case


LEVITATED = [{"name": "levitated", "initial": {"levitated": True}}]


def knocked(system, speed, t_end, dt, **integration):
    """The case of ``system`` levitating, its rotor knocked at ``speed`` [m/s] (0.01 m/s
    moves it about 11 um, far from contact) towards 30 deg, as it starts."""
    import dataclasses

    case = case_of(system, LEVITATED, t_end=t_end, dt=dt, **integration)
    off = case.stations.model.offsets()
    y0 = case.y0.copy()
    y0[off[SL.O_V] : off[SL.O_V] + 2] += speed * np.array([math.cos(math.pi / 6), 0.5])
    return dataclasses.replace(case, y0=y0, levitated=False)


def sample_map_error(system, samples: int) -> float:
    """``system`` (a one-bearing description with a digital controller, balanced) knocked
    by 1e-4 m/s, RK4 at a fiftieth of the sample period for ``samples`` periods: the worst
    distance, per state scale, between the kernel's state just before each instant (``q``,
    ``q'``, any amplifier's outputs, then each axis's controller states as the last sample
    left them) and the linear one-sample map (``loop_stability.sample_map``: matrix
    exponentials, nothing of the kernel) applied to the first."""
    model = station_model(RotorSystem.model_validate(system))
    T = model.sample_period
    r = simulate(knocked(system, 1e-4, t_end=samples * T, dt=T / 50, save_every=50))
    assert np.allclose(r.t[1:4] / T, [1, 2, 3], rtol=1e-12)  # the saved rows are the instants
    off = model.offsets()
    n, m = model.size, model.digital_controllers[0].order
    amps = off[SL.O_AMP] >= 0

    def pre_sample(k):
        y = r.state[k]
        w = [y[off[SL.O_Q] : off[SL.O_Q] + n], y[off[SL.O_V] : off[SL.O_V] + n]]
        if amps:
            w.append(y[off[SL.O_AMP] : off[SL.O_AMP] + 2])
        X = [r.state[k - 1, SL.controller_offset(off, 0, j) :][:m] for j in range(2)]
        return np.concatenate([*w, *X])

    M = sample_map(model, SPEED)
    state = pre_sample(1)
    scale = np.abs(np.array([pre_sample(k) for k in range(1, samples)])).max(axis=0)
    worst = 0.0
    for k in range(2, samples):
        state = M @ state
        worst = max(worst, (np.abs(pre_sample(k) - state) / scale).max())
    return worst


def test_the_kernel_follows_the_sampled_loops_exact_map():
    """A small knock of the balanced rotor under a 10 kHz PID with one sample of delay: at
    every sample instant for 30 ms the nonlinear kernel's state is the linear one-sample map
    applied to its first (``sample_map_error``), to the magnetic force's nonlinearity at a
    tenth of a micrometre."""
    system = digital(10_000.0, delay=1, unbalance=False)
    model = station_model(RotorSystem.model_validate(system))
    assert model.sample_period == pytest.approx(2 * math.pi / SPEED / 63)  # 10.03 kHz
    assert sample_map_error(system, 300) < 1e-3
    assert abs(np.linalg.eigvals(sample_map(model, SPEED))).max() < 1.0  # stable (zone A)


def test_a_sampled_controller_converges_to_the_continuous_at_first_order():
    """The unbalanced rotor knocked without contact, 20 ms, under the zone-A PID sampled
    64, 128 and 256 times a revolution (10.2, 20.4 and 40.7 kHz) without delay: the rotor's
    distance from the continuous controller's run halves with the period (the hold's half
    a sample of lag), and so does the sampled loop's least damping's distance from the
    continuous one's."""
    t_end = 0.02
    cont = simulate(knocked(digital(), 0.01, t_end=t_end, dt=1e-6, save_every=10))
    errors, damping = [], []
    for n in (64, 128, 256):
        system = digital(per_revolution(n))
        r = simulate(knocked(system, 0.01, t_end=t_end, dt=1e-6, save_every=10))
        assert np.array_equal(r.t, cont.t)
        errors.append(np.abs(r.rotor - cont.rotor).max())
        model = station_model(RotorSystem.model_validate(system))
        damping.append(stability(model, SPEED).least_damping_ratio)
    model = station_model(RotorSystem.model_validate(digital()))
    zeta = stability(model, SPEED).least_damping_ratio
    gaps = [abs(z - zeta) for z in damping]
    for series in (errors, gaps):
        for a, b in zip(series[:-1], series[1:], strict=True):
            assert 1.7 < a / b < 2.3, series
    assert not cont.contact_force.any()  # levitated throughout: the loop alone


def test_the_sensitivity_measured_in_the_kernel_is_the_sampled_one(validation):
    """A multisine at the digital controller's output (added after the hold, as an analogue
    injection), the balanced paper rotor under the zone-A PID at 10 kHz with one sample of
    delay: the measured S is the sampled loop's (``Sampled.transfer``: the difference
    equation, the delay and the hold at ``exp(j w T)``). The hold's images above Nyquist,
    which that leaves out, fold back through the rotor's ``1 / w^2``: at the tones' 1 kHz
    top about ``(1 / 9)^2`` of a small term."""
    from auxbear.rotors.sensitivity import loop, sensitivities
    from auxbear.rotors.sensitivity_measure import levitated_case, measure

    system = RotorSystem.model_validate(digital(10_000.0, delay=1, unbalance=False))
    stations = levitated_case(system)
    f, got = measure(stations, 0, 0)
    lp = loop(stations.model, SPEED)
    want = sensitivities(lp, f)[:, 0]
    err = np.max(np.abs(got - want) / np.abs(want))
    validation("sensitivity: measured in the kernel against the sampled loop's, 10 kHz digital "
               "PID", err, 1e-2, "Sampled.transfer at the tones")  # fmt: skip
    assert err < 1e-2
    continuous = sensitivities(loop(station_model(RotorSystem.model_validate(
        digital(unbalance=False))), SPEED), f)[:, 0]  # fmt: skip
    assert np.max(np.abs(got - continuous) / np.abs(continuous)) > 5 * err  # it is not that


def test_the_papers_pid_at_10_khz_is_refused_as_unstable():
    """The paper's PID (sensitivity peak 53, zone D) loses its damping to the hold's half
    sample of lag alone at 10 kHz: the study is refused with the poles, and the margin
    shrinks with the delay at 50 kHz (``docs/guide/digital.md``)."""
    with pytest.raises(StudyError, match=r"leave the levitated rotor unstable: poles \S+"):
        load_study_text(study({**POINT, "magnetic_bearings": [
            {"name": "MB", "digital": {"sample_rate": 10_000.0}}]}, LEVITATED)).cases()  # fmt: skip
    margins = []
    for delay in (0, 1, 2):
        doc = {
            **POINT,
            "magnetic_bearings": [
                {"name": "MB", "digital": {"sample_rate": 50_000.0, "delay_samples": delay}}
            ],
        }
        margins.append(stability(station_model(RotorSystem.model_validate(doc)), SPEED))
    assert margins[0].stable and margins[1].stable and not margins[2].stable
    assert margins[0].largest_real_part < margins[1].largest_real_part < 0


@pytest.mark.parametrize("bearings, words", [
    ([{"name": "MB", "digital": {"sample_rate": 150.0}}],
     "digital.sample_rate (150 Hz) is below twice the levitated rotor's highest kept mode"),
    ([{"name": "MB", "digital": {"sample_rate": 0.0}}], "sample_rate"),
    ([{"name": "MB", "digital": {"sample_rate": 1e4, "delay_samples": -1}}], "delay_samples"),
    ([{"name": "MB", "digital": {"sample_rate": 1e4, "hold": "first"}}], "hold"),
])  # fmt: skip
def test_bad_digital_controllers_are_one_line(bearings, words):
    doc = {**POINT, "magnetic_bearings": [{**b, **ZONE_A} for b in bearings]}
    with pytest.raises(StudyError) as e:
        load_study_text(study(doc, LEVITATED)).cases()
    assert words in str(e.value) and "\n" not in str(e.value)


def test_two_clocks_are_refused():
    from tests.test_rotors import rigid

    doc = rigid()
    doc["magnetic_bearings"][0]["digital"] = {"sample_rate": 10_000.0}
    doc["magnetic_bearings"][1]["digital"] = {"sample_rate": 12_000.0}
    with pytest.raises(StudyError, match="the same sample_rate"):
        load_study_text(study(doc, LEVITATED)).cases()


def test_the_adaptive_methods_step_to_the_instants():
    """Figure 4's disturbance under the 10 kHz zone-A PID with one sample of delay on the
    fast path (``auto``, rtol 1e-8) against RK4 at 2 us (which splits its steps at the
    instants): the rotor's paths agree to 1e-4 c_r on the saved grid (measured: 3.4e-6;
    1.9e-7 under the continuous PID), where one instant missed would hold a voltage a
    whole sample long."""
    fig4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]
    system = digital(10_000.0, delay=1)
    rk4 = simulate(case_of(system, fig4, t_end=0.1, save_every=10))
    auto = simulate(case_of(system, fig4, t_end=0.1, method="auto", dt=2e-5, save_every=1))
    assert np.allclose(rk4.t, auto.t, rtol=0, atol=1e-12)  # the same grid, to rounding
    assert auto.metrics["outcome"] == rk4.metrics["outcome"]
    c_r = case_of(system, fig4).stations.model.bearing_systems[0].bearing.clearance
    assert np.abs(rk4.rotor - auto.rotor).max() < 1e-4 * c_r


def test_an_eq_15_start_holds_what_the_design_commands():
    """Figure 4's knock under the zone-A PID at 10 kHz without delay: the state at t = 0 is
    the one just after a sample there, so the voltage held over the first period is the
    continuous design's at its instant to O(T) (measured 0.9 %; a previous sample taken a
    period back doubled the first difference, 20 % off)."""
    fig4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]
    system = digital(10_000.0)
    case = case_of(system, fig4, t_end=0.002)
    model = case.stations.model
    T = model.sample_period
    r = simulate(case)
    off, g = model.offsets(), model.gains[0]
    hold = SL.controller_offset(off, 0, 0) + model.digital_controllers[0].order - 1
    k = int(np.argmin(np.abs(r.t - 1.5 * T)))  # inside the first period after the instant T
    i = int(np.argmin(np.abs(r.t - T)))
    x, v, integral = (r.state[i, off[SL.O_Q]], r.state[i, off[SL.O_V]],
                      r.state[i - 1, SL.controller_offset(off, 0, 0)])  # fmt: skip
    continuous = g.K_p * x + g.K_d * v + g.K_i * integral
    assert r.state[k, hold] == pytest.approx(continuous, rel=0.03)


@pytest.mark.parametrize("extra", [{"digital": {"sample_rate": 10_000.0}},
                                   {"amplifier": {"bandwidth_hz": 5000.0}},
                                   {"cross_axis": {"K_p": 100.0}}], ids=["digital", "amp", "cross"])  # fmt: skip
def test_a_pid_without_integral_action_is_not_refused(extra):
    """``w_I: 0`` (the zone-A PD): its integral state feeds nothing, so its root at 0 is no
    root of the loop; the case resolves, starts levitated and runs."""
    doc = {**POINT, "magnetic_bearings": [{"name": "MB", **ZONE_A, "w_I": 0.0, **extra}]}
    model = station_model(RotorSystem.model_validate(doc))
    assert stability(model, SPEED).stable
    case = case_of(doc, LEVITATED, t_end=0.01)
    assert simulate(case).metrics["outcome"] == "no_contact"


def test_sensitivity_stops_at_the_nyquist_frequency():
    """``auxbear sensitivity`` of a digital loop seeks its peak only below the Nyquist
    frequency (above it ``S(jw)`` is no sampled loop's response), and says so."""
    import json

    from typer.testing import CliRunner

    from auxbear.cli import app

    r = CliRunner().invoke(app, ["sensitivity", "studies/controller-digital.yaml", "--json"])
    assert r.exit_code == 0 and "Nyquist frequency, 5013.38 Hz" in r.output
    text = r.output[r.output.index("{") :]
    report = json.loads(text)
    assert report["f_max_hz"] == pytest.approx(0.5 / (2 * math.pi / SPEED / 63))
