"""Runs that end where the spin falls to a speed (``integration.until``, issue #28) and
histories bounded in memory whatever the duration (``integration.history_rows``)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import layout as L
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
