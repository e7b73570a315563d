"""A fuzzed front door (issue 26): the repository's own studies mutated with hostile values,
dropped and added keys, emptied and blown-up lists, wrong types and deep nesting, driven
through everything ``run`` does before it simulates (load, resolve every case, budget); and
hostile arguments for ``map``, ``map --sample``, ``continue`` and ``orbit`` driven through
the CLI up to the first trajectory.

The property: each input either gets through, or ends in one line of auxbear's own error,
within a time bound. Never another exception, never a hang.

Profiles (``tests/conftest.py``): ``fast`` runs in ``make test``; ``make fuzz`` runs the long
one (``HYPOTHESIS_PROFILE=long``).
"""

from __future__ import annotations

import copy
import signal
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from auxbear.errors import StudyError

STUDIES = sorted(Path("studies").glob("*.yaml"))
SECONDS = 20  # per input: loading, resolving and budgeting a few thousand cases at most
MAX_CASES_HERE = 2000  # the expansion limit, lowered so that every input stays quick


class TookTooLong(Exception):
    pass


@contextmanager
def time_bound(seconds: int = SECONDS):
    def expire(*_):
        raise TookTooLong(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture(autouse=True)
def small_expansion_limit(monkeypatch):
    """The expansion limit is itself tested in test_study.py; here it keeps inputs quick."""
    import auxbear.study.load as load

    monkeypatch.setattr(load, "MAX_CASES", MAX_CASES_HERE)


def seeds() -> list[tuple[str, dict]]:
    """Every study of the repository, and each rotor description inlined into its study (so
    that the fuzzer mutates system files too)."""
    from auxbear.study.yamlio import read_yaml

    out = []
    for path in STUDIES:
        _, raw = read_yaml(path)
        out.append((str(path), raw))
        system = raw.get("system")
        if isinstance(system, str) and system.endswith((".yaml", ".yml")):
            _, described = read_yaml(path.parent / system)
            out.append((str(path), {**raw, "system": described}))
    return out


SEEDS = seeds()

HOSTILE = st.one_of(
    st.sampled_from(
        [
            None,
            True,
            False,
            0,
            -1,
            1,
            2**31,
            2**63,
            10**30,
            -(10**30),
            0.0,
            -0.0,
            1e-320,
            1e308,
            -1e308,
            "1e+308",
            "-1e+308",
            "nan",
            ".inf",
            "",
            " ",
            "abc",
            "0x10",
            "\u202e\u0000",
            "../../etc/passwd",
            "x" * 5000,
            "/" * 300,
            [],
            {},
            [[[]]],
            {"a": {"b": {"c": None}}},
        ]
    ),  # fmt: skip
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.text(max_size=30),
)


def nested(depth: int):
    value: object = 0.1
    for _ in range(depth):
        value = [value]
    return value


def children(node) -> list:
    if isinstance(node, dict):
        return list(node)
    if isinstance(node, list):
        return list(range(len(node)))
    return []


@st.composite
def mutated(draw):
    """One of the seeds with one to three mutations at random places."""
    source, raw = draw(st.sampled_from(SEEDS))
    doc = copy.deepcopy(raw)
    for _ in range(draw(st.integers(1, 3))):
        # walk down from the root to a random container
        parent, key, node = None, None, doc
        while children(node) and draw(st.booleans()):
            parent, key = node, draw(st.sampled_from(children(node)))
            node = node[key]
        kind = draw(st.sampled_from(
            ["replace", "drop", "add", "empty", "blow_up", "retype", "deep"]
        ))  # fmt: skip
        if kind == "replace" and parent is not None:
            parent[key] = draw(HOSTILE)
        elif kind == "drop" and parent is not None:
            del parent[key]
        elif kind == "add" and isinstance(node, dict):
            node[draw(st.sampled_from(["speed", "typo", "t_end", "elements", "name", "x"]))] = draw(
                HOSTILE
            )
        elif kind == "empty" and parent is not None and isinstance(node, (list, dict)):
            parent[key] = type(node)()
        elif kind == "blow_up" and isinstance(node, list) and node:
            node.extend(copy.deepcopy(node[-1]) for _ in range(draw(st.sampled_from([10, 300]))))
        elif kind == "retype" and parent is not None:
            parent[key] = {"as": node} if not isinstance(node, dict) else list(node.values())
        elif kind == "deep" and parent is not None:
            parent[key] = nested(draw(st.sampled_from([5, 60, 200])))
    return source, doc


def assert_one_line(message: str, source: str | None = None) -> None:
    assert message and "\n" not in message, repr(message)
    assert "Traceback" not in message
    if source is not None:
        assert message.startswith(source) or ": " in message, message


def before_simulation(text: str, source: str, out: Path) -> None:
    """What ``auxbear run`` does before its first trajectory: load, resolve, budget."""
    from auxbear.execution import budget
    from auxbear.study import load_study_text

    loaded = load_study_text(text, source)
    cases = loaded.cases()
    budget.check(budget.estimate(cases, 2), 2, out)


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(study=mutated())
def test_mutated_studies_load_or_fail_in_one_line(study, tmp_path_factory):
    source, doc = study
    try:
        text = yaml.safe_dump(doc, sort_keys=False)
    except (yaml.YAMLError, RecursionError):
        return  # not writable as YAML: no user could give it
    out = tmp_path_factory.mktemp("out") / "out.h5"
    try:
        with time_bound():
            before_simulation(text, source, out)
        event("got through")
    except StudyError as e:
        assert_one_line(str(e), source)
        event(f"error at {str(e).split(': ')[1][:24]}")


# --- the CLI's argument parsing, up to the first trajectory -------------------------------
class Reached(Exception):
    """The command got through its parsing and checks, to where it would simulate."""


@pytest.fixture
def stop_before_simulating(monkeypatch):
    """Everything a command does before its first trajectory runs; then ``Reached``."""
    import auxbear.execution.cluster as cluster
    import auxbear.execution.compile as compile_
    import auxbear.execution.simulate as simulate

    def reached(*_, **__):
        raise Reached

    monkeypatch.setattr(cluster, "make_runner", reached)
    monkeypatch.setattr(simulate, "integrate", reached)
    monkeypatch.setattr(simulate, "simulate", reached)
    monkeypatch.setattr(compile_, "ensure_compiled", lambda *a, **k: None)


# Mostly values a user would type, so that inputs get past the first checks, and some hostile.
ENDS = st.sampled_from(
    ["-180", "175", "0.05", "0.5", "0.3", "0", "1", "2500", "20000", "1000", "-1", "1e308",
     "-1e308", "nan", "inf", "1e-320", "abc", ""]
)  # fmt: skip
COUNTS = st.sampled_from(["1", "2", "3", "4", "10", "0", "-1", "1e12", "1000000000000", "2.5", "x"])
NUMBERS = st.one_of(ENDS, COUNTS)
PATHS = st.sampled_from(
    ["initial.beta_deg", "initial.V", "mount.damping", "rotor.speed", "rotor.eccentricity",
     "magnetic_bearing.w_I", "contact.friction", "actuation.phase_deg", "initial.beta_deg",
     "initial.V", "mount.damping", "disturbance.peak_g", "rotor.unbalance_phase_deg",
     "auxiliary_bearings.A.mount.damping", "nope.x", "initial", "", "rotor.speed.x"]
)  # fmt: skip


@st.composite
def ranges(draw):
    shape = draw(st.sampled_from(["range", "range", "range", "list", "odd"]))
    if shape == "range":
        return f"{draw(ENDS)}:{draw(ENDS)}:{draw(COUNTS)}"
    if shape == "list":
        return ",".join(draw(st.lists(ENDS, min_size=1, max_size=4)))
    return ":".join(draw(st.lists(NUMBERS, min_size=1, max_size=5)))


@st.composite
def axis_spec(draw):
    return f"{draw(PATHS)}={draw(ranges())}"


@st.composite
def dist_spec(draw):
    law = draw(st.sampled_from(["uniform", "uniform", "normal", "beta", ""]))
    return f"{draw(PATHS)}={law}:{draw(ENDS)}:{draw(ENDS)}"


def path_choice(tmp: Path):
    good = str(tmp / "out.h5")
    return st.sampled_from(
        [good, good, good, good, str(tmp), str(tmp / "missing" / "out.h5"), "x" * 300 + ".h5",
         "/" + "y/" * 2100 + "z.h5"]
    )  # fmt: skip


def base_choice(tmp: Path):
    return st.sampled_from(
        [None, None, "studies/paper-fig4.yaml", "studies/rigid-conical.yaml",
         "studies/shock.yaml", "studies/flexible-shaft.yaml", "studies/drop.yaml", str(tmp),
         "nope.yaml", "x" * 300 + ".yaml"]
    )  # fmt: skip


@st.composite
def map_args(draw, tmp: Path):
    args = ["map", "-q", "-o", draw(path_choice(tmp))]
    base = draw(base_choice(tmp))
    if base is not None:
        args += ["--base", base]
    sampling = draw(st.booleans())
    if not sampling:
        for flag in draw(st.sampled_from([["--beta-range"], ["--beta-range", "--v-range"], []])):
            args += [flag, draw(ranges())]
    options = {
        "--refine": COUNTS,
        "--t-end": NUMBERS, "--dt": NUMBERS, "--rtol": NUMBERS, "-j": NUMBERS,
        "--method": st.sampled_from(["rk4", "auto", "euler", ""]),
        "--horizon": st.sampled_from(["asymptotic", "t_end", "later"]),
        "--case": st.sampled_from(["conical", "nope", ""]),
    }  # fmt: skip
    if sampling:
        options = {
            "--precision": NUMBERS, "--confidence": NUMBERS,
            "--seed": NUMBERS, "--over": axis_spec(), "--success": st.sampled_from(
                ["no_contact,recovered", "", "nope", ",,,"]),
            "-j": NUMBERS, "--t-end": NUMBERS,
        }  # fmt: skip
        args += ["--sample", draw(COUNTS)] if draw(st.integers(0, 4)) else []
        for _ in range(draw(st.sampled_from([0, 1, 2, 2, 3]))):
            args += ["--dist", draw(dist_spec())]
    for name in draw(st.lists(st.sampled_from(sorted(options)), max_size=5, unique=True)):
        args += [name, draw(options[name])]
    if not sampling:
        for _ in range(draw(st.sampled_from([0, 1, 1, 2]))):
            args += ["--axis", draw(axis_spec())]
    return args


@st.composite
def attractor_args(draw, tmp: Path):
    study = draw(base_choice(tmp)) or "studies/paper-fig4.yaml"
    if draw(st.booleans()):
        args = ["orbit", study, "--periods", draw(COUNTS)]
    else:
        stop = draw(st.sampled_from(["", f":{draw(ENDS)}"]))
        args = ["continue", study, "--param", f"{draw(PATHS)}={draw(ENDS)}{stop}"]
        for name in draw(st.lists(
            st.sampled_from(["--step", "--max-step", "--max-points"]), max_size=3, unique=True
        )):  # fmt: skip
            args += [name, draw(NUMBERS)]
    if draw(st.booleans()):
        args += ["--case", draw(st.sampled_from(["beta+135", "nope"]))]
    if draw(st.booleans()):
        args += ["-o", draw(path_choice(tmp))]
    return args


def run_cli(args: list[str]) -> None:
    from auxbear.cli import app

    with time_bound():
        result = CliRunner().invoke(app, args, catch_exceptions=True)
    if isinstance(result.exception, Reached):
        event("reached the first trajectory")
        return
    err = result.stderr.strip()
    if result.exit_code == 2 and err.startswith("error:"):
        assert_one_line(err)  # auxbear's own error
        event(f"auxbear error: {err.split(':')[1].strip()[:20]}")
        return
    if (
        result.exit_code == 2
        and isinstance(result.exception, SystemExit)
        and not err.startswith("error:")
    ):
        assert "Traceback" not in err  # the option parser's own usage error (click)
        event("usage error")
        return
    raise AssertionError(f"{args}: exit {result.exit_code}, {result.exception!r}\n{err}")


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                HealthCheck.function_scoped_fixture])  # fmt: skip
@given(data=st.data())
def test_hostile_map_and_sample_arguments(data, stop_before_simulating, tmp_path):
    run_cli(data.draw(map_args(tmp_path)))


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                HealthCheck.function_scoped_fixture])  # fmt: skip
@given(data=st.data())
def test_hostile_orbit_and_continue_arguments(data, stop_before_simulating, tmp_path):
    run_cli(data.draw(attractor_args(tmp_path)))
