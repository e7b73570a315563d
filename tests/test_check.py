"""``auxbear check`` (issue #27): everything ``run`` or ``map`` does before its first
trajectory, writing nothing. Checked against what the run and the map then do: the cases
they run, the integration their files record, the output they refuse or overwrite."""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from auxbear.cli import app
from auxbear.execution.mapping import run_map
from auxbear.execution.maps import Axis
from auxbear.execution.pipeline import run_study
from auxbear.study import load_study

STUDY = """\
name: chk
integration: {method: rk4, dt: 2.0e-6, t_end: 0.03, save_every: 10, horizon: t_end}
metrics: {final_window: 0.01}
cases:
  - {name: a, initial: {V: 0.3, beta_deg: 135}}
  - {name: b, initial: {V: 0.1, beta_deg: -135}}
"""


def check(*args):
    result = CliRunner().invoke(app, ["check", *map(str, args)])
    return result.exit_code, result.output


def check_json(*args) -> tuple[int, dict]:
    code, out = check(*args, "--json")
    return code, json.loads(out)


def listing(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture
def study(tmp_path):
    path = tmp_path / "chk.yaml"
    path.write_text(STUDY)
    return path


def test_check_reports_what_the_run_then_does_and_writes_nothing(study, tmp_path):
    out = tmp_path / "out.h5"
    before = listing(tmp_path)
    code, report = check_json(study, "-o", out, "-j", 1)
    assert code == 0 and report["ok"], report
    assert listing(tmp_path) == before  # no output, lock or parts folder
    assert [c["name"] for c in report["cases"]] == [c.name for c in load_study(study).cases()]
    assert report["output"]["action"] == "new"
    b = report["budget"]
    assert b["workers"] == 1 and b["memory_bytes"] > 0 and b["disk_bytes"] > 0
    assert b["largest_history_rows"] == 15000 // 10 + 1  # t_end / dt steps, every 10th saved
    run_study(study, out, workers=1)
    with h5py.File(out, "r") as h5:
        recorded = {n: json.loads(h5["cases"][n].attrs["integration"]) for n in h5["cases"]}
    for case in report["cases"]:
        assert recorded[case["name"]] == report["integration"]
    # the output now exists: run refuses it, and so does check, in the same words
    code, report = check_json(study, "-o", out)
    assert code == 2 and not report["ok"] and "output exists" in report["error"]
    assert check_json(study, "-o", out, "--force")[1]["output"]["action"] == "overwrite"
    assert check_json(study, "-o", out, "--resume")[1]["output"]["action"] == "complete"


def test_check_of_a_map_resolves_its_grid_as_the_map_runs_it(study, tmp_path):
    out = tmp_path / "map.h5"
    args = ("--axis", "initial.beta_deg=-90:90:3", "--axis", "initial.V=0.1,0.3", "--refine", 0)
    code, report = check_json(study, "--map", *args, "-o", out, "-j", 1)
    assert code == 0 and report["ok"], report
    assert not out.exists()
    assert report["trajectories"] == report["planned_trajectories"] == 6  # refine 0: all
    first, last = report["cases"]
    assert (first["initial"]["beta_deg"], first["initial"]["V"]) == (-90, 0.1)
    assert (last["initial"]["beta_deg"], last["initial"]["V"]) == (90, 0.3)
    axes = [Axis("initial.beta_deg", (-90.0, 0.0, 90.0)), Axis("initial.V", (0.1, 0.3))]
    run_map(axes, out, base=study, workers=1, refine_levels=0)
    with h5py.File(out, "r") as h5:
        assert json.loads(h5.attrs["integration"]) == report["integration"]
        assert int(h5.attrs["simulated_count"]) == report["planned_trajectories"]


def test_check_of_a_monte_carlo_takes_maps_sampling_options():
    code, report = check_json(
        "--map", "--sample", 40, "--dist", "initial.beta_deg=uniform:-180:180"
    )
    assert code == 0 and report["kind"] == "sample" and report["trajectories"] == 40


@pytest.mark.parametrize(
    "args, words",
    [
        (("nothere.yaml",), "no such file"),
        (("--map", "--axis", "initial.V=1:2:x"), "not a range"),
        (("--map", "--axis", "initial.bogus=1,2"), "bogus"),
        (("--map", "--frobnicate", 3), "No such option"),
        (("STUDY", "--beta-range", "0:90:4"), "need --map"),
        ((), "give the study"),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(study, args, words):
    args = tuple(study if a == "STUDY" else a for a in args)
    code, text = check(*args)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), text
    assert words in lines[0]
    code, report = check_json(*args)
    assert code == 2 and report == {"ok": False, "error": lines[0].removeprefix("error: ")}


def test_a_typo_in_the_study_is_refused_before_anything(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(STUDY.replace("save_every", "save_evry"))
    code, text = check(bad)
    assert code == 2 and "save_evry" in text


def test_the_compile_state_is_the_caches(study, tmp_path):
    """An empty cache says the kernels are not compiled; the repository's cache, after a
    run has compiled them, says they are."""
    run_study(study, tmp_path / "warm.h5", workers=1)
    assert check_json(study, "-o", tmp_path / "x.h5")[1]["compile"]["compiled"]
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty-cache")}
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "check", str(study), "--json"],
        env=env, capture_output=True, text=True, cwd=tmp_path,
    )  # fmt: skip
    report = json.loads(proc.stdout)
    assert proc.returncode == 0 and report["compile"]["compiled"] is False
    assert report["compile"]["cache_dir"] == str(tmp_path / "empty-cache")
    assert not (tmp_path / "empty-cache").exists()  # check compiles nothing


def test_the_kernel_cache_goes_where_this_user_may_write(tmp_path, monkeypatch):
    """Beside the sources where they are writable (a checkout); else the user's cache folder
    (an install in a read-only site-packages: .ci/wheel-check runs one); AUXBEAR_CACHE_DIR
    over both."""
    from auxbear import kernel

    here = tmp_path / "kernel"
    here.mkdir()
    monkeypatch.delenv("AUXBEAR_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert kernel._cache_root(here) == here / "__pycache__"
    monkeypatch.setattr(os, "access", lambda path, mode: False)  # as a read-only install
    assert kernel._cache_root(here) == tmp_path / "xdg" / "auxbear"
    monkeypatch.setenv("AUXBEAR_CACHE_DIR", str(tmp_path / "mine"))
    assert kernel._cache_root(here) == tmp_path / "mine"


# --- check agrees with run on every study of the repository, and refuses what run refuses -----
class _Started(Exception):
    """Raised where a run would compile and start its first trajectory."""


def _run_until_started(monkeypatch, study, out) -> dict:
    """Run ``study`` with ``run_study`` up to its first trajectory, and return what it
    decided: the budget it checked and the cases it would run."""
    from auxbear.execution import budget, compile, pipeline

    seen = {}
    real_check = budget.check

    def checking(need, workers, path):
        seen["budget"] = need
        return real_check(need, workers, path)

    def started(case, progress=None):
        raise _Started

    real_plan = pipeline.plan_run

    def planning(*args, **kwargs):
        plan = real_plan(*args, **kwargs)
        seen["cases"] = plan.cases
        return plan

    monkeypatch.setattr(budget, "check", checking)
    monkeypatch.setattr(compile, "ensure_compiled", started)
    monkeypatch.setattr(pipeline, "plan_run", planning)
    with pytest.raises(_Started):
        run_study(study, out, workers=2)
    for leftover in out.parent.glob(out.name + "*"):  # the run's lock and parts folder
        if leftover.is_dir():
            import shutil

            shutil.rmtree(leftover)
        else:
            leftover.unlink()
    return seen


# studies that show a design auxbear refuses (docs/guide/notch.md: a notch at the flexible
# rotor's bending mode leaves it unstable); every other one runs
REFUSED = {"flexible-notch": "leave the levitated rotor unstable"}
ALL_STUDIES = sorted((Path(__file__).resolve().parents[1] / "studies").glob("*.yaml"))
STUDIES = [p for p in ALL_STUDIES if p.stem not in REFUSED]


@pytest.mark.parametrize("study", [p for p in ALL_STUDIES if p.stem in REFUSED],
                         ids=lambda p: p.stem)  # fmt: skip
def test_check_refuses_the_studies_that_show_a_refusal(study, tmp_path):
    code, report = check_json(study, "-o", tmp_path / "out.h5")
    assert code == 2 and not report["ok"] and REFUSED[study.stem] in report["error"], report
    assert not (tmp_path / "out.h5").exists()


@pytest.mark.parametrize("study", STUDIES, ids=lambda p: p.stem)
def test_check_agrees_with_what_run_decides_on_every_study(study, tmp_path, monkeypatch):
    from auxbear.store.runfile import integration_record

    out = tmp_path / "out.h5"
    code, report = check_json(study, "-o", out, "-j", 2)
    assert code == 0 and report["ok"], report
    seen = _run_until_started(monkeypatch, study, out)
    need, cases = seen["budget"], seen["cases"]
    b = report["budget"]
    assert (b["memory_bytes"], b["disk_bytes"], b["largest_history_rows"]) == (
        need.memory, need.disk, need.rows)  # fmt: skip
    assert b["workers"] == (1 if report.get("sequence") else 2)  # a sequence: one at a time
    assert b["expected_seconds"] == pytest.approx(need.wall_seconds(b["workers"]), rel=1e-12)
    assert [c["name"] for c in report["cases"]] == [c.name for c in cases]
    assert report["integration"] == integration_record(cases[0])
    assert [c["system"]["states"] for c in report["cases"]] == [len(c.y0) for c in cases]


def _bad_studies():
    from tests.test_study import BAD

    return BAD


@pytest.mark.parametrize("label", list(_bad_studies()))
def test_check_refuses_what_run_refuses_in_the_same_words(label, tmp_path):
    from auxbear.errors import StudyError

    text, _ = _bad_studies()[label]
    study = tmp_path / "study.yaml"
    study.write_text(text)
    with pytest.raises(StudyError) as refused:
        run_study(study, tmp_path / "out.h5", workers=1)
    code, report = check_json(study, "-o", tmp_path / "out.h5")
    assert code == 2 and report == {"ok": False, "error": str(refused.value)}
    assert listing(tmp_path) == ["study.yaml"]  # neither wrote anything
