"""Study files: the issue's example shape, expansion and naming, and clean errors on bad input."""

import textwrap

import pytest

from auxbear.errors import StudyError
from auxbear.study import load_study, load_study_text

EXAMPLE = textwrap.dedent(
    """
    name: paper-fig4
    system: paper-table1
    parameters:               # optional overrides, SI units
      rotor: {eccentricity: 1.0e-4}
      magnetic_bearing: {w_I: 10.0}
    integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
    cases:
      - name: beta+135
        initial: {V: 0.3, beta_deg: 135}
      - name: beta+135-damped-late
        initial: {V: 0.3, beta_deg: 135}
        events:
          - {t: 0.05, set: {mount.damping: 17500}}
      - name: whirl-from-10ms
        initial: {V: 0.3, beta_deg: 135}
        actuation: {kind: circular, amplitude: 1.05e-4, phase_deg: 180, sign: +1, start: 0.01}
    sweep:                    # optional: cartesian product applied to every case
      initial.beta_deg: {start: -180, stop: 180, num: 72}
      initial.V: [0.2, 0.3]
    """
)


def test_issue_example_expands_to_the_cartesian_product():
    cases = load_study_text(EXAMPLE, "example").cases()
    assert len(cases) == 3 * 72 * 2
    names = [c.name for c in cases]
    assert len(set(names)) == len(names)
    assert "beta+135[beta_deg=-180,V=0.2]" in names
    assert "whirl-from-10ms[beta_deg=180,V=0.3]" in names
    first = cases[0]
    assert first.swept == {"initial.beta_deg": -180.0, "initial.V": 0.2}
    assert first.y0[2] == pytest.approx(-0.2)  # V cos(beta)
    damped = next(c for c in cases if c.name.startswith("beta+135-damped-late"))
    assert damped.mount[-1].tolist()[:3] == [0.05, 17500.0, 6e7]
    whirl = next(c for c in cases if c.name.startswith("whirl"))
    assert whirl.actuation.shape == (1, 5)
    assert whirl.actuation[0, 3] == 0.01


def test_parameter_sweep_paths_and_per_case_overrides():
    text = EXAMPLE.split("sweep:")[0] + "sweep:\n  mount.damping: [2500, 17500]\n"
    text = text.replace(
        "  - name: beta+135\n    initial: {V: 0.3, beta_deg: 135}\n",
        "  - name: beta+135\n    initial: {V: 0.3, beta_deg: 135}\n    parameters: {rotor: {speed: 900.0}}\n",
    )
    cases = load_study_text(text, "s").cases()
    assert [c.system.mount.damping for c in cases[:2]] == [2500.0, 17500.0]
    assert cases[0].system.rotor.speed == 900.0
    assert cases[2].system.rotor.speed == 1000.0


def test_paper_studies_load():
    for name in ("paper-fig3", "paper-fig4", "paper-fig6"):
        assert load_study(f"studies/{name}.yaml").cases()


def bad(replace_from: str, replace_to: str) -> str:
    assert replace_from in EXAMPLE
    return EXAMPLE.replace(replace_from, replace_to)


BAD = {
    "unknown key with suggestion": (
        bad(
            "initial: {V: 0.3, beta_deg: 135}\n  - name: beta+135-damped",
            "initial: {V: 0.3, beta_dg: 135}\n  - name: beta+135-damped",
        ),
        "cases[0].initial.beta_dg: unknown key; did you mean 'beta_deg'?",
    ),
    "unknown parameter": (
        bad("rotor: {eccentricity: 1.0e-4}", "rotor: {eccentrcity: 1.0e-4}"),
        "parameters.rotor.eccentrcity: unknown key; did you mean 'eccentricity'?",
    ),
    "unknown section": (
        bad("magnetic_bearing: {w_I: 10.0}", "magnetic_bearings: {w_I: 10.0}"),
        "parameters.magnetic_bearings: unknown key; did you mean 'magnetic_bearing'?",
    ),
    "wrong type": (bad("save_every: 5", "save_every: five"), "integration.save_every"),
    "negative mass": (
        bad("rotor: {eccentricity: 1.0e-4}", "rotor: {mass: -4.0}"),
        "parameters.rotor.mass: Input should be greater than 0",
    ),
    "c_m <= c_r": (
        bad("magnetic_bearing: {w_I: 10.0}", "magnetic_bearing: {clearance: 4.0e-4}"),
        "must exceed bearing.clearance",
    ),
    "negative friction": (
        bad("magnetic_bearing: {w_I: 10.0}", "contact: {friction: -0.1}"),
        "parameters.contact.friction",
    ),
    "negative eccentricity": (
        bad("rotor: {eccentricity: 1.0e-4}", "rotor: {eccentricity: -1.0e-4}"),
        "parameters.rotor.eccentricity",
    ),
    "nan": (bad("rotor: {eccentricity: 1.0e-4}", "rotor: {eccentricity: .nan}"), "finite"),
    "dt too large": (
        bad("dt: 2.0e-6, t_end: 0.2", "dt: 1.0e-4, t_end: 0.2"),
        "above the RK4 stability limit",
    ),
    "dt too large after a damping change": (
        bad("dt: 2.0e-6, t_end: 0.2", "dt: 3.5e-5, t_end: 0.21"),
        "above the RK4 stability limit",
    ),
    "t_end <= 0": (bad("t_end: 0.2", "t_end: 0"), "integration.t_end"),
    "t_end not a multiple of dt": (bad("t_end: 0.2", "t_end: 0.2000001"), "whole number of steps"),
    "duplicate case names": (
        bad("name: whirl-from-10ms", "name: beta+135"),
        "duplicate case names",
    ),
    "empty case name": (bad("name: whirl-from-10ms", "name: ''"), "cases[2].name"),
    "no cases": (EXAMPLE.split("cases:")[0] + "cases: []\n", "cases"),
    "empty sweep": (bad("initial.V: [0.2, 0.3]", "initial.V: []"), "no values"),
    "sweep with zero points": (bad("num: 72", "num: 0"), "sweep"),
    "bad sweep path": (bad("initial.V: [0.2, 0.3]", "foo.V: [0.2, 0.3]"), "sweep path 'foo.V'"),
    "sweep of unknown initial key": (
        bad("initial.V: [0.2, 0.3]", "initial.speed: [0.2, 0.3]"),
        "initial.speed: unknown key",
    ),
    "V without beta": (
        bad(
            "initial: {V: 0.3, beta_deg: 135}\n  - name: beta+135-damped",
            "initial: {V: 0.3}\n  - name: beta+135-damped",
        ),
        "V and beta_deg together",
    ),
    "bad actuation kind": (bad("kind: circular", "kind: square"), "cases[2].actuation"),
    "stop before start": (bad("start: 0.01}", "start: 0.01, stop: 0.005}"), "stop"),
    "event sets unknown field": (
        bad("mount.damping: 17500", "mount.dampin: 17500"),
        "cases[1].events[0].set",
    ),
    "final window too long": (EXAMPLE + "metrics: {final_window: 0.5}\n", "final_window"),
    "yaml syntax": (bad("cases:\n", "cases:\n  - name: [unclosed\n"), "YAML syntax error at line"),
    "duplicate yaml key": (EXAMPLE + "name: again\n", "duplicate key 'name'"),
    "not a mapping": ("- just\n- a list\n", "must be a YAML mapping"),
}


@pytest.mark.parametrize("label", BAD)
def test_bad_study_gives_one_line_error(label):
    text, expected = BAD[label]
    with pytest.raises(StudyError) as info:
        load_study_text(text, "study.yaml").cases()
    msg = str(info.value)
    assert expected in msg, msg
    assert msg.startswith("study.yaml") and "\n" not in msg


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(StudyError, match="no such file"):
        load_study(tmp_path / "nope.yaml")
    with pytest.raises(StudyError, match="is a directory"):
        load_study(tmp_path)
    binary = tmp_path / "b.yaml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(StudyError, match="cannot read"):
        load_study(binary)
