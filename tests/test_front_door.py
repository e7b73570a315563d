"""The front door (issue 26): bounded YAML and ROSS files, paths and numbers through one door,
and the two easy cases (a rotor at rest, a study without ``integration:``). Each test here
failed before its fix: the alias bomb ran for minutes, t_end 1e308 and a 300-character name
were tracebacks, speed 0 and a missing integration block were refused."""

import os
import time
from pathlib import Path

import pytest

from auxbear.errors import StudyError
from auxbear.paths import input_file, output_file
from auxbear.study import load_study, load_study_text
from auxbear.study.yamlio import MAX_DEPTH, MAX_NODES, expanded_size, parse_yaml

STUDY = "name: s\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.2}\ncases: [{name: c}]\n"


def alias_bomb(levels: int = 9, fan: int = 9) -> str:
    """The issue's short file: ``levels`` of ``fan``-fold aliases, ``fan**levels`` values."""
    lines = [
        "name: bomb",
        "integration: {t_end: 0.2}",
        "x0: &a0 [" + ", ".join(["0.1"] * fan) + "]",
    ]
    for i in range(1, levels):
        lines.append(f"x{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * fan) + "]")
    lines += ["cases: [{name: c}]", f"sweep: {{initial.V: *a{levels - 1}}}"]
    return "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_in_one_line_at_once():
    text = alias_bomb()
    assert len(text.splitlines()) < 20
    t0 = time.perf_counter()
    with pytest.raises(StudyError) as info:
        load_study_text(text, "bomb.yaml")
    assert time.perf_counter() - t0 < 2.0
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("bomb.yaml") and "aliases" in msg


def values_in(obj) -> int:
    """Nodes of a built document: each mapping, list, key and scalar once."""
    if isinstance(obj, dict):
        return 1 + sum(values_in(k) + values_in(v) for k, v in obj.items())
    if isinstance(obj, list):
        return 1 + sum(values_in(v) for v in obj)
    return 1


@pytest.mark.parametrize("levels", [1, 3, 5])
def test_expanded_size_equals_the_built_documents_size(levels):
    import yaml

    text = alias_bomb(levels=levels, fan=4)
    node = yaml.compose(text, Loader=yaml.SafeLoader)
    assert expanded_size(node) == values_in(yaml.safe_load(text))


def test_a_document_within_the_bounds_loads():
    values = ", ".join(["0.3"] * 1000)
    loaded = load_study_text(STUDY + f"sweep: {{initial.V: [{values}]}}\n", "ok.yaml")
    assert len(loaded.study.sweep["initial.V"]) == 1000
    assert MAX_NODES >= 10**6  # a million-value sweep list is a study, not an attack


def test_deep_nesting_is_refused_without_recursion():
    deep = "x: " + "[" * 100_000 + "]" * 100_000 + "\n"
    with pytest.raises(StudyError, match=f"nested more than {MAX_DEPTH}"):
        parse_yaml(deep, "deep.yaml")
    parse_yaml("x: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1) + "\n", "ok.yaml")


def test_a_recursive_alias_is_an_error_not_a_hang():
    with pytest.raises(StudyError) as info:
        load_study_text(STUDY + "sweep: {initial.V: &a [0.1, *a]}\n", "rec.yaml").cases()
    assert "\n" not in str(info.value)


def test_t_end_at_the_edge_of_the_float_range_is_one_line():
    text = STUDY.replace("t_end: 0.2", 't_end: "1e+308"')
    with pytest.raises(StudyError, match="t_end / dt = inf steps"):
        load_study_text(text, "big.yaml").cases()


def test_a_sweep_of_a_trillion_points_is_refused_before_it_is_built():
    text = STUDY + "sweep: {initial.V: {start: 0, stop: 1, num: 1000000000000}}\n"
    t0 = time.perf_counter()
    with pytest.raises(StudyError, match="1000000000000 cases, more than 1000000"):
        load_study_text(text, "huge.yaml").cases()
    assert time.perf_counter() - t0 < 2.0


@pytest.mark.parametrize("where", ["system", "output", "orbit"])
def test_a_path_too_long_for_the_file_system_is_one_line(tmp_path, where):
    long = tmp_path / ("x" * 300 + ".yaml")
    if where == "system":
        study = tmp_path / "s.yaml"
        study.write_text(STUDY.replace("name: s\n", f"name: s\nsystem: {long.name}\n"))
        with pytest.raises(StudyError, match="too long|shorten it") as info:
            load_study(study)
    elif where == "output":
        with pytest.raises(StudyError, match="shorten it") as info:
            output_file(long.with_suffix(".h5"))
    else:
        with pytest.raises(StudyError, match="shorten it") as info:
            input_file(Path("/") / ("y" * 5000))
    assert "\n" not in str(info.value)


def test_output_paths_are_checked_before_anything_runs(tmp_path):
    with pytest.raises(StudyError, match="does not exist"):
        output_file(tmp_path / "missing" / "out.h5")
    with pytest.raises(StudyError, match="is a directory"):
        output_file(tmp_path)
    assert output_file(tmp_path / "out.h5") == tmp_path / "out.h5"


def test_input_paths_name_the_problem(tmp_path):
    with pytest.raises(StudyError, match="no such file"):
        input_file(tmp_path / "nope.csv", "--samples-file")
    with pytest.raises(StudyError, match="is a directory"):
        input_file(tmp_path, "--samples-file")
    if os.geteuid() != 0:  # root reads everything
        locked = tmp_path / "locked.csv"
        locked.write_text("a\n1\n")
        locked.chmod(0)
        with pytest.raises(StudyError, match="permission denied"):
            input_file(locked)


def test_a_system_file_that_is_a_directory_is_one_line(tmp_path):
    (tmp_path / "sys.yaml").mkdir()
    study = tmp_path / "s.yaml"
    study.write_text(STUDY.replace("name: s\n", "name: s\nsystem: sys.yaml\n"))
    with pytest.raises(StudyError, match="is a directory"):
        load_study(study)


@pytest.mark.parametrize(
    "suffix, body, expected",
    [
        (".toml", b"not = [valid", "not a readable TOML"),
        (".json", b"[" * 100_000, "nested"),
        (".toml", b"a = " + b"[" * 40 + b"]" * 40, "nested more than"),
        (".txt", b"", "toml or .json"),
    ],
)
def test_a_damaged_ross_file_is_refused_before_ross_reads_it(tmp_path, suffix, body, expected):
    path = tmp_path / f"rotor{suffix}"
    path.write_bytes(body)
    text = STUDY.replace(
        "name: s\n",
        f"name: s\nsystem:\n  rotor: {{kind: ross, file: {path.name}}}\n"
        "  magnetic_bearings: [{name: A, position: 0}]\n"
        "  auxiliary_bearings: [{name: A, position: 0}]\n",
    )
    study = tmp_path / "s.yaml"
    study.write_text(text)
    with pytest.raises(StudyError, match=expected) as info:
        load_study(study)
    assert "\n" not in str(info.value)


def test_a_study_without_integration_runs_with_the_documented_defaults():
    loaded = load_study_text("name: s\ncases: [{name: c, initial: {V: 0.3, beta_deg: 135}}]\n")
    integ = loaded.study.integration
    assert (integ.method, integ.dt, integ.rtol, integ.t_end) == ("auto", 2.0e-5, 1.0e-6, 0.2)
    (case,) = loaded.cases()
    assert case.t_end == 0.2 and case.method == "auto"


def test_a_rotor_description_at_rest_is_accepted_for_modes():
    from auxbear.rotors.campbell import mode_table
    from auxbear.rotors.description import RotorSystem
    from auxbear.study.yamlio import read_yaml

    _, raw = read_yaml("studies/systems/rigid-two-bearing.yaml")
    raw["rotor"]["speed"] = 0
    rows = mode_table(RotorSystem.model_validate(raw), [0.0])
    # at rest there is no gyroscopic splitting: each whirl pair has one frequency
    freqs = sorted(r["frequency_hz"] for r in rows)
    assert len(freqs) >= 4 and freqs[0] == pytest.approx(freqs[1], rel=1e-9)


@pytest.mark.parametrize("system", ["paper", "rigid"])
def test_a_time_run_at_rest_says_why_in_one_line(tmp_path, system):
    text = STUDY.replace("cases:", "parameters: {rotor: {speed: 0}}\ncases:")
    if system == "rigid":
        rigid = Path("studies/systems/rigid-two-bearing.yaml").read_text()
        (tmp_path / "rigid.yaml").write_text(rigid)
        text = text.replace("name: s\n", "name: s\nsystem: rigid.yaml\n")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(StudyError, match="rotor.speed is 0") as info:
        load_study(path).cases()
    assert "\n" not in str(info.value)
