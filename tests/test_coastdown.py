"""Runs that end where the spin falls to a speed (``integration.until``, issue #28) and
histories bounded in memory whatever the duration (``integration.history_rows``)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.study import load_study_text

# studies/drop.yaml's dry drop, lighter (I_p 5e-4 kg m^2) and at friction 0.1: the magnetic
# bearing fails at 10 ms and the rotor runs down on the ring, which does not turn, from
# 1000 rad/s to about 380 rad/s at 0.3 s
DROP = {
    "name": "coast",
    "system": "paper-table1",
    "metrics": {"final_window": 0.05},
    "parameters": {
        "environment": {"gravity": 9.81, "gravity_direction_deg": -90},
        "rotor": {"spin": "free", "polar_inertia": 5.0e-4},
        "contact": {"friction": 0.1, "friction_law": "regularized", "slip_velocity": 0.05},
    },
    "cases": [{"name": "drop", "initial": {"levitated": True},
               "events": [{"t": 0.01, "set": {"magnetic_bearing.enabled": False}}]}],
}  # fmt: skip
UNTIL = 400.0  # [rad/s]


def drop(method="auto", t_end=0.6, system=None, **integration):
    doc = yaml.safe_load(yaml.safe_dump(DROP))
    doc["integration"] = {"method": method, "t_end": t_end, "horizon": "t_end", **integration}
    if system is not None:
        doc["system"], doc["parameters"] = system, {}
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    return case, simulate(case)


@pytest.mark.parametrize("method", ["rk4", "auto"])
def test_the_run_ends_a_final_window_after_the_spin_reaches_until(method):
    """The drop with ``until: {spin_speed: 400}``: the same trajectory as without it up to
    there (to the bit), its run-down time the first crossing of 400 rad/s, and the run ends
    one final window after (0.05 s in whole revolutions at the nominal speed: 7, 44 ms)."""
    _, full = drop(method)
    t_cross = full.t[np.argmax(full.state[:, L.SPIN] <= UNTIL)]
    case, r = drop(method, until={"spin_speed": UNTIL})
    assert r.metrics["early_exit_reason"] == L.EARLY_NAMES[L.EARLY_UNTIL]
    assert r.metrics["rundown_time"] == pytest.approx(t_cross, abs=2.1e-5)  # a saved row apart
    end = r.t[-1]
    window = case.t_end - case.window_start
    assert end == pytest.approx(r.metrics["rundown_time"] + window, abs=5e-5)  # a sample, a step
    assert end < 0.6 - 0.05
    n = len(r.t)
    assert np.array_equal(r.state[: n - 1], full.state[: n - 1])
    assert r.state[-1, L.SPIN] < UNTIL


def test_a_description_ends_there_too():
    """The same on the one-station description (the multi-station kernel)."""
    point = {"rotor": {"kind": "point", "spin": "free", "spin_inertia": 5.0e-4},
             "unbalances": [{"magnitude": 4.25e-4}],
             "magnetic_bearings": [{"name": "MB"}],
             "auxiliary_bearings": [{"name": "AB", "contact": {
                 "friction": 0.1, "friction_law": "regularized", "slip_velocity": 0.05}}],
             "environment": {"gravity": 9.81, "gravity_direction_deg": -90}}  # fmt: skip
    doc = yaml.safe_load(yaml.safe_dump(DROP))
    doc["system"], doc["parameters"] = point, {}
    doc["cases"][0]["events"] = [{"t": 0.01, "set": {"magnetic_bearings.MB.enabled": False}}]
    doc["integration"] = {"method": "auto", "t_end": 0.6, "horizon": "t_end",
                          "until": {"spin_speed": UNTIL}}  # fmt: skip
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    r = simulate(case)
    assert r.metrics["early_exit_reason"] == L.EARLY_NAMES[L.EARLY_UNTIL]
    window = case.t_end - case.window_start
    assert r.t[-1] == pytest.approx(r.metrics["rundown_time"] + window, abs=5e-5)


@pytest.mark.parametrize("method", ["rk4", "auto"])
def test_a_bounded_history_keeps_every_other_row_as_it_fills(method):
    """The drop's history bounded to 64 rows (30 001 sampled): each time it fills it keeps
    every other row, so it ends with at most 64 rows on a uniform grid 2^k times as coarse,
    each row the full history's at that time to the bit; the metrics, which stream, are the
    same."""
    _, full = drop(method, t_end=0.3, dt=1e-5 if method == "rk4" else 2e-5, save_every=1)
    _, r = drop(method, t_end=0.3, dt=1e-5 if method == "rk4" else 2e-5, save_every=1,
                history_rows=64)  # fmt: skip
    assert len(r.t) <= 64 and len(r.t) > 16
    stride = round((r.t[1] - r.t[0]) / (full.t[1] - full.t[0]))
    assert stride & (stride - 1) == 0 and stride >= len(full.t) // 64  # a power of two
    assert np.array_equal(r.t, full.t[::stride][: len(r.t)])
    assert np.array_equal(r.state, full.state[::stride][: len(r.t)])
    for key, value in full.metrics.items():
        if isinstance(value, float) and not np.isnan(value):
            assert r.metrics[key] == value, key


@pytest.mark.parametrize("rotor, until, words", [
    ({"spin": "constant"}, 400.0, "the rotor's speed is constant"),
    ({"spin": "driven", "drive_torque": 0.1}, 0.0, "never comes to rest"),
    ({}, 0.0, "only asymptotically"),
    ({}, 1000.0, "at or below it"),
    ({"rundown_speed": 500.0}, 400.0, "rotor.rundown_speed (500 rad/s) differs"),
])  # fmt: skip
def test_an_until_a_case_cannot_reach_is_refused(rotor, until, words):
    doc = yaml.safe_load(yaml.safe_dump(DROP))
    doc["parameters"]["rotor"].update(rotor)
    doc["integration"] = {"t_end": 0.6, "until": {"spin_speed": until}}
    with pytest.raises(StudyError) as e:
        load_study_text(yaml.safe_dump(doc)).cases()
    assert words in str(e.value) and "\n" not in str(e.value)


def test_a_coast_down_under_a_constant_friction_torque_is_linear():
    """The rotor resting in the ring at its friction angle (tan phi = mu), the magnetic
    bearing off, no unbalance, spinning down on the ring's friction: the torque is ``mu N
    R_r`` with ``N = m_r g / sqrt(1 + mu^2)``, so the speed falls linearly, and the time
    from 200 to 10 rad/s is ``I_p / T`` times the integral of ``1 / tanh(R_r Omega /
    v_eps)`` (the regularised law, a 4e-5 correction here), to 1e-6 over 30 s."""
    import math

    from scipy.integrate import quad

    mu, I_p, r_r, v_eps, c_r, m_r, g = 0.05, 5e-3, 0.015, 0.05, 5e-4, 4.25, 9.81
    phi = math.atan(mu)  # friction pushes the journal up the side the surface runs from
    doc = {
        "name": "linear", "system": "paper-table1", "metrics": {"final_window": 0.1},
        "parameters": {
            "rotor": {"spin": "free", "polar_inertia": I_p, "speed": 200.0, "eccentricity": 0.0},
            "magnetic_bearing": {"enabled": False},
            "contact": {"friction": mu, "friction_law": "regularized", "slip_velocity": v_eps},
            "environment": {"gravity": g, "gravity_direction_deg": -90},
        },
        "integration": {"method": "auto", "t_end": 60.0, "until": {"spin_speed": 10.0}},
        "cases": [{"name": "rest", "initial": {
            "rotor_position": [-c_r * math.sin(phi), -c_r * math.cos(phi)],
            "rotor_velocity": [0.0, 0.0]}}],
    }  # fmt: skip
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    r = simulate(case)
    torque = mu * m_r * g * r_r / math.sqrt(1 + mu**2)
    integral, _ = quad(lambda w: 1.0 / math.tanh(r_r * w / v_eps), 10.0, 200.0, epsabs=1e-13)
    assert r.metrics["rundown_time"] == pytest.approx(I_p * integral / torque, rel=1e-6)
    spin, t = r.state[:, L.SPIN], r.t
    mid = (t > 5.0) & (t < 25.0)  # well above v_eps: the decay rate is T / I_p
    rate = np.polyfit(t[mid], spin[mid], 1)[0]
    assert rate == pytest.approx(-torque / I_p, rel=1e-5)


def test_a_long_coast_down_holds_at_a_tenth_of_the_tolerance():
    """Ten simulated seconds of the flywheel-like coast-down (a 20 kg rotor rolling on a
    ball bearing at 3770 rad/s, its race turning against drag, a thermal network) at rtol
    1e-6 against 1e-7: the spin agrees to 1e-7 of itself, every temperature to 0.01 K, the
    friction heat to 1 %."""
    from tests.test_watch import ROLLING

    thermal = yaml.safe_load(open("studies/flywheel-coast.yaml"))["system"]["auxiliary_bearings"]
    finals = []
    for rtol in (1e-6, 1e-7):
        doc = yaml.safe_load(yaml.safe_dump(ROLLING))
        doc["integration"].update(t_end=10.0, rtol=rtol)
        doc["system"]["auxiliary_bearings"][0]["thermal"] = thermal[0]["thermal"]
        (case,) = load_study_text(yaml.safe_dump(doc)).cases()
        r = simulate(case)
        off = case.stations.model.offsets()
        f = r.final_state
        finals.append((f[off[SL.O_TH] + 1], f[off[SL.O_TEMP] : off[SL.O_TEMP] + 5],
                       r.metrics["AB.friction_energy"]))  # fmt: skip
    (spin, temps, heat), (spin_ref, temps_ref, heat_ref) = finals
    assert spin == pytest.approx(spin_ref, rel=1e-7) and spin_ref < 3769.0  # it ran down
    assert np.abs(temps - temps_ref).max() < 0.01 and temps_ref.max() > 300.0  # it heated
    assert heat == pytest.approx(heat_ref, rel=0.01)
