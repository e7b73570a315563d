"""What happens when things go wrong: kills at random moments and --resume, Ctrl-C, a second
run on the same output, changed studies, impossible initial states, divergence, and a fuzz
test of the study loader."""

import os
import random
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from auxbear.errors import StudyError
from auxbear.study import load_study_text
from tests.helpers import run_one, start_until_saved

STUDY = textwrap.dedent(
    """
    name: crash-test
    integration: {method: rk4, dt: 2.0e-6, t_end: 0.12, save_every: 20, horizon: t_end}
    metrics: {final_window: 0.03}
    cases:
      - name: c
        initial: {V: 0.3, beta_deg: 135}
    sweep:
      initial.beta_deg: {start: -180, stop: 170, num: 36}
    """
)
ENV = {**os.environ, "AUXBEAR_BATCH_CASES": "1"}
IGNORED_ROOT_ATTRS = {"created_utc"}


def cmd(*args):
    return [sys.executable, "-m", "auxbear", *map(str, args)]


def assert_same_results(a_path, b_path):
    """Same datasets and attributes, bit for bit (only the creation time may differ)."""
    with h5py.File(a_path) as a, h5py.File(b_path) as b:
        assert {k for k in a.attrs} == {k for k in b.attrs}
        for key in a.attrs:
            if key not in IGNORED_ROOT_ATTRS:
                assert a.attrs[key] == b.attrs[key], key

        def visit(name, obj):
            other = b[name]
            if isinstance(obj, h5py.Dataset):
                np.testing.assert_array_equal(obj[()], other[()])
            assert set(obj.attrs) == set(other.attrs), name
            for key, value in obj.attrs.items():
                if key in ("DIMENSION_LIST", "REFERENCE_LIST"):
                    continue
                if isinstance(value, float) and np.isnan(value):
                    assert np.isnan(other.attrs[key])
                else:
                    assert np.all(value == other.attrs[key]), (name, key)

        a.visititems(visit)
        assert len(a["cases"]) == len(b["cases"])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    study = d / "study.yaml"
    study.write_text(STUDY)
    out = d / "ref.h5"
    subprocess.run(cmd("run", study, "-o", out, "-q"), check=True, env=ENV)
    return study, out


@pytest.mark.slow
def test_kill_9_at_random_moments_then_resume_equals_an_uninterrupted_run(reference, tmp_path):
    study, ref = reference
    out = tmp_path / "out.h5"
    rng = random.Random(20261213)
    kills = 0
    for attempt in range(8):
        args = ["run", study, "-o", out, "-q"] + (["--resume"] if attempt else [])
        proc = subprocess.Popen(
            cmd(*args), env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        time.sleep(rng.uniform(0.3, 2.5))
        if proc.poll() is None:
            proc.kill()  # SIGKILL: no handler runs
            kills += 1
        proc.wait()
        if out.exists():
            break
    assert kills >= 3
    final = subprocess.run(
        cmd("run", study, "-o", out, "-q", "--resume"), env=ENV, capture_output=True, text=True
    )
    assert final.returncode == 0, final.stderr
    assert out.exists()
    assert not (tmp_path / "out.h5.parts").exists() and not (tmp_path / "out.h5.partial").exists()
    assert_same_results(ref, out)


@pytest.mark.slow
def test_ctrl_c_keeps_completed_cases_and_resume_finishes(tmp_path):
    # Long enough (24 cases of 0.3 s) that the interrupt always lands mid-run.
    study = tmp_path / "long.yaml"
    study.write_text(STUDY.replace("t_end: 0.12", "t_end: 0.3").replace("num: 36", "num: 24"))
    ref = tmp_path / "ref.h5"
    subprocess.run(cmd("run", study, "-o", ref, "-q", "-j", "2"), env=ENV, check=True)
    out = tmp_path / "out.h5"
    parts = tmp_path / "out.h5.parts"
    proc = start_until_saved(["run", study, "-o", out, "-q", "-j", "2"], ENV, parts)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "--resume" in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and list(parts.glob("batch-*.h5"))
    again = subprocess.run(
        cmd("run", study, "-o", out, "-q"), env=ENV, capture_output=True, text=True
    )
    assert again.returncode == 2 and "--resume" in again.stderr  # no silent restart
    subprocess.run(cmd("run", study, "-o", out, "-q", "--resume", "-j", "2"), env=ENV, check=True)
    assert_same_results(ref, out)


@pytest.mark.slow
def test_second_run_on_the_same_output_is_refused(reference, tmp_path):
    study, _ = reference
    out = tmp_path / "out.h5"
    first = subprocess.Popen(
        cmd("run", study, "-o", out, "-q"),
        env=ENV,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    lock = tmp_path / "out.h5.lock"
    deadline = time.time() + 60
    while not (lock.exists() and lock.read_text().startswith("pid")) and time.time() < deadline:
        time.sleep(0.02)
    second = subprocess.run(
        cmd("run", study, "-o", out, "-q", "--resume"), env=ENV, capture_output=True, text=True
    )
    assert first.wait(timeout=120) == 0
    assert second.returncode == 2
    assert "another auxbear run" in second.stderr
    with h5py.File(out) as h5:  # the first run's file is complete and readable
        assert len(h5["cases"]) == 36


def test_resume_refuses_a_different_study_and_reports_a_complete_one(reference, tmp_path):
    study, ref = reference
    out = tmp_path / "ref.h5"
    out.write_bytes(ref.read_bytes())
    done = subprocess.run(
        cmd("run", study, "-o", out, "-q", "--resume"), capture_output=True, text=True
    )
    assert done.returncode == 0 and "already complete" in done.stdout
    changed = tmp_path / "changed.yaml"
    changed.write_text(STUDY.replace("num: 36", "num: 35"))
    proc = subprocess.run(
        cmd("run", changed, "-o", out, "-q", "--resume"), capture_output=True, text=True
    )
    assert proc.returncode == 2 and "different study definition" in proc.stderr
    assert out.read_bytes() == ref.read_bytes()


def test_a_run_killed_before_its_manifest_resumes(reference, tmp_path):
    # kill -9 between creating <out>.parts and writing its manifest leaves an empty folder
    study, ref = reference
    out = tmp_path / "out.h5"
    (tmp_path / "out.h5.parts").mkdir()
    proc = subprocess.run(
        cmd("run", study, "-o", out, "-q", "--resume"), capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out) as a, h5py.File(ref) as b:
        assert sorted(a["cases"]) == sorted(b["cases"])


def test_show_reports_provenance(reference):
    _, ref = reference
    from auxbear.version import __version__

    out = subprocess.run(cmd("show", ref), capture_output=True, text=True).stdout
    assert "crash-test" in out and "commit" in out and f"auxbear {__version__}" in out


@pytest.mark.parametrize(
    "initial, message",
    [
        ("{rotor_position: [0.0009, 0.0]}", "magnetic bearing clearance"),
        ("{rotor_position: [-0.0009, 0.0], bearing_position: [-0.0001, 0.0]}", "magnetic"),
        ("{rotor_position: [0.00088, 0.0], bearing_position: [0.0, 0.0]}", "magnetic"),
        ("{rotor_position: [0.0, -0.00079], bearing_position: [0.0, 0.0001]}", "delta*"),
    ],
)
def test_impossible_initial_states_are_refused(initial, message):
    text = f"name: s\nintegration: {{t_end: 0.01}}\nmetrics: {{final_window: 0.005}}\ncases:\n  - name: c\n    initial: {initial}\n"
    with pytest.raises(StudyError, match=message.replace("*", r"\*")):
        load_study_text(text, "s.yaml").cases()


def test_too_many_cases_is_refused_before_expansion():
    text = STUDY.replace("num: 36", "num: 2000000")
    with pytest.raises(StudyError, match="more than 1000000"):
        load_study_text(text, "s.yaml").cases()


def test_unstable_controller_is_recorded_as_diverged_with_reason_and_time():
    # An integral gain far too high for the PID loop: the rotor is thrown out to c_m.
    _, res = run_one(
        "parameters: {magnetic_bearing: {w_I: 1000}}\n"
        "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: -135}\n",
        t_end=0.1,
    )
    m = res.metrics
    assert (m["outcome"], m["status"]) == ("diverged", "stator_contact")
    assert 0 < m["status_time"] < 0.1 and "c_m" in m["status_reason"]


# --- fuzzing the loader -----------------------------------------------------------------------
VALID = {
    "name": "fuzz",
    "integration": {"dt": 2e-6, "t_end": 0.01, "save_every": 5},
    "metrics": {"final_window": 0.005},
    "parameters": {"rotor": {"eccentricity": 1e-4}},
    "cases": [{"name": "a", "initial": {"V": 0.3, "beta_deg": 135}}],
}
scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True),
    st.text(max_size=8),
    st.lists(st.floats(-1, 1), max_size=3),
)
keys = st.sampled_from(
    [
        "name",
        "integration",
        "dt",
        "t_end",
        "cases",
        "initial",
        "V",
        "beta_deg",
        "rotor",
        "mass",
        "parameters",
        "sweep",
        "initial.V",
        "actuation",
        "kind",
        "events",
        "t",
        "set",
        "mount.damping",
        "bogus",
    ]
)


def mutate(data, draw_path, value):
    """Replace or add the value at a random path of a copy of ``data``."""
    import copy

    out = copy.deepcopy(data)
    node = out
    for key in draw_path[:-1]:
        if isinstance(node, dict):
            node = node.setdefault(key, {}) if isinstance(node.get(key, {}), (dict, list)) else node
        elif isinstance(node, list) and node:
            node = node[0]
    if isinstance(node, dict):
        node[draw_path[-1]] = value
    elif isinstance(node, list):
        node.append(value)
    return out


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(path=st.lists(keys, min_size=1, max_size=4), value=scalars)
def test_fuzzed_studies_give_clean_errors_only(path, value):
    import yaml

    text = yaml.safe_dump(mutate(VALID, path, value))
    try:
        load_study_text(text, "fuzz.yaml").cases()
    except StudyError as e:
        assert "\n" not in str(e) and str(e).startswith("fuzz.yaml")


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=200))
def test_arbitrary_text_gives_clean_errors_only(text):
    try:
        load_study_text(text, "t.yaml").cases()
    except StudyError as e:
        assert "\n" not in str(e)


@pytest.mark.slow
def test_killed_refined_map_resumes_to_the_uninterrupted_map(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(STUDY.split("sweep:")[0])
    args = [
        "map",
        "--base",
        base,
        "--beta-range",
        "-180:170:36",
        "--v-range",
        "0.2:0.4:3",
        "--refine",
        "1",
        "-q",
    ]
    ref = tmp_path / "ref.h5"
    subprocess.run(cmd(*args, "-o", ref), env=ENV, check=True)
    out = tmp_path / "out.h5"
    rng = random.Random(7)
    kills = 0
    for attempt in range(6):
        proc = subprocess.Popen(
            cmd(*args, "-o", out, *(["--resume"] if attempt else [])),
            env=ENV,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(rng.uniform(0.5, 3.0))
        if proc.poll() is None:
            proc.kill()
            kills += 1
        proc.wait()
        if out.exists():
            break
    assert kills >= 2
    subprocess.run(
        cmd(*args, "-o", out, "--resume"), env=ENV, check=True, stdout=subprocess.DEVNULL
    )
    with h5py.File(ref) as a, h5py.File(out) as b:
        for name in a["map"]:
            np.testing.assert_array_equal(a["map"][name][()], b["map"][name][()])
        assert a.attrs["simulated_count"] == b.attrs["simulated_count"]
