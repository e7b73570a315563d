"""The supervisor under the adaptive methods: against fixed-step RK4 on the supervisor study
(same decisions at the same revolution boundaries, same class, close metrics), deciding
exactly at the boundaries k 2 pi / Omega, and equal to the same orbit prescribed open loop
over the interval the supervisor ran it."""

import math
from pathlib import Path

import pytest

from auxbear.execution.simulate import simulate
from auxbear.study import load_study_text

STUDY = (Path(__file__).resolve().parent.parent / "studies" / "control-supervisor.yaml").read_text()
RK4_LINE = "integration: {method: rk4, dt: 2.0e-6, t_end: 0.25, save_every: 5}"
PERIOD = 2 * math.pi / 1000.0  # one revolution of the Table 1 rotor [s]
ADAPTIVE = ("auto", "dopri5", "adams")
# (name, lines added to the supervisor section, outcome)
SCENARIOS = [
    ("estimated phase", "", "recovered"),
    ("wrong phase", "      phase_error_deg: 120\n", "transient_rub"),  # into the stator
]


def supervised_case(method, extra=""):
    assert RK4_LINE in STUDY
    dt = 2e-6 if method == "rk4" else 2e-5
    integration = f"integration: {{method: {method}, dt: {dt}, t_end: 0.25}}"
    text = STUDY.replace(RK4_LINE, integration)
    text = text.replace("      phase_deg: 180\n", "      phase_deg: 180\n" + extra)
    if "unbalance_phase" in extra:
        text = text.replace("      unbalance_phase: estimated\n", "")
    (case,) = load_study_text(text, "control-supervisor").cases()
    return case


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, extra, _ in SCENARIOS:
        for method in ("rk4", *ADAPTIVE):
            out[name, method] = simulate(supervised_case(method, extra)).metrics
    return out


def revolutions(t):
    return t / PERIOD


@pytest.mark.parametrize("method", ADAPTIVE)
@pytest.mark.parametrize("name, extra, outcome", SCENARIOS)
def test_adaptive_supervisor_decides_as_rk4_does(runs, method, name, extra, outcome):
    """RK4 decides at its first step on or after a boundary (within dt = 2 us of it), the
    adaptive methods at the boundary itself: the same boundary, for detection and for stop."""
    rk4, ad = runs[name, "rk4"], runs[name, method]
    assert rk4["outcome"] == ad["outcome"] == outcome
    assert rk4["supervisor_starts"] == ad["supervisor_starts"] == 1
    for key in ("supervisor_detect_time", "supervisor_stop_time"):
        if math.isnan(rk4[key]):
            assert math.isnan(ad[key]), key
            continue
        assert 0.0 <= rk4[key] - ad[key] <= 2e-6, key
        assert round(revolutions(rk4[key])) == round(revolutions(ad[key])), key
    assert ad["peak_stroke"] == pytest.approx(rk4["peak_stroke"], rel=1e-3)
    assert ad["actuator_energy"] == pytest.approx(rk4["actuator_energy"], rel=0.01)
    assert ad["last_contact_time"] == pytest.approx(rk4["last_contact_time"], abs=1e-4)
    for key in ("final_mean_contact_force", "sync_amplitude"):
        assert ad[key] == pytest.approx(rk4[key], rel=0.02, abs=1.0), key


@pytest.mark.parametrize("method", ADAPTIVE)
def test_adaptive_supervisor_acts_exactly_at_revolution_boundaries(runs, method):
    m = runs["estimated phase", method]
    for key in ("supervisor_detect_time", "supervisor_stop_time"):
        k = revolutions(m[key])
        assert abs(k - round(k)) < 1e-9, (key, k)
    # 5 revolutions of >= 90 % contact detect, 10 contact-free ones stop (the study's rule)
    assert revolutions(m["supervisor_detect_time"]) >= 5
    stop_after = revolutions(m["supervisor_stop_time"]) - revolutions(m["last_contact_time"])
    assert 10 <= stop_after < 11


def test_adaptive_supervisor_is_its_orbit_prescribed_open_loop():
    """The supervisor's orbit is one more rotating component of the actuation, switched on at
    detection and off at the stop. Prescribing that component open loop over the same
    interval (its own breakpoints, no supervisor) must give the same run, to the tolerance:
    the switched right-hand side applies from exactly the boundary, no earlier or later."""
    sup_case = supervised_case("auto", '      unbalance_phase: "true"\n')
    sup = simulate(sup_case).metrics
    t_on, t_off = sup["supervisor_detect_time"], sup["supervisor_stop_time"]
    amplitude = sup_case.supervisor.amplitude
    text = STUDY.replace(RK4_LINE, "integration: {method: auto, dt: 2.0e-5, t_end: 0.25}")
    head, _ = text.split("    supervisor:")
    text = head + (
        f"    actuation: {{kind: circular, amplitude: {amplitude!r}, phase_deg: 180, "
        f"start: {t_on!r}, stop: {t_off!r}}}\n"
        "    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}\n"
    )
    (open_case,) = load_study_text(text, "open-loop").cases()
    ol = simulate(open_case).metrics
    assert ol["outcome"] == sup["outcome"] == "recovered"
    # measured: 7e-5 apart in energy, 1e-6 in peak force; the open-loop orbit started 20 us
    # later is 8e-4 and 3e-3 apart, and its last contact 9 us earlier
    assert ol["last_contact_time"] == pytest.approx(sup["last_contact_time"], abs=5e-6)
    assert ol["actuator_energy"] == pytest.approx(sup["actuator_energy"], rel=2e-4)
    assert ol["peak_contact_force"] == pytest.approx(sup["peak_contact_force"], rel=5e-4)
    assert ol["contact_events"] == sup["contact_events"]
