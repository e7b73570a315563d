"""Faults a user meets (issue: reliability): bad names, runs too big for the machine, a full
disk or a file-size limit, damaged batches, manifests and results files. Each gives one
line naming the problem and the fix, a non-zero exit, and nothing lost or half-written;
--resume then finishes to the file an uninterrupted run writes."""

import json
import os
import resource
import subprocess
import sys
import textwrap

import h5py
import pytest

from tests.test_reliability import STUDY as RELIABILITY_STUDY
from tests.test_reliability import assert_same_results

# the reliability tests' study, eight cases instead of 36
STUDY = RELIABILITY_STUDY.replace("name: crash-test", "name: faults").replace(
    "{start: -180, stop: 170, num: 36}", "{start: -180, stop: 135, num: 8}"
)
assert "num: 8" in STUDY
ENV = {**os.environ, "AUXBEAR_BATCH_CASES": "1"}


def auxbear(*args, cwd=None, file_limit=None):
    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (file_limit, file_limit))

    return subprocess.run(
        [sys.executable, "-m", "auxbear", *map(str, args)], capture_output=True, text=True,
        env=ENV, cwd=cwd, preexec_fn=limit if file_limit else None,
    )  # fmt: skip


def one_line_error(proc, *words):
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    (d / "study.yaml").write_text(STUDY)
    proc = auxbear("run", d / "study.yaml", "-o", d / "ref.h5", "-q")
    assert proc.returncode == 0, proc.stderr
    return d / "study.yaml", d / "ref.h5"


def leftovers(folder, stem):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(stem))


@pytest.mark.parametrize(
    "name, words",
    [
        ("left/right", ["'/'", "names may not hold"]),
        ("../escaped", ["'/'"]),
        ("tab\there", ["'\\t'"]),
        ("..", ["is not a name"]),
        ("x" * 101, ["at most 100 characters"]),
    ],
)
def test_bad_names_are_refused_and_nothing_is_written(tmp_path, name, words):
    for where in ("study", "case"):
        study = tmp_path / f"{where}.yaml"
        study_name = name if where == "study" else "fine"
        case_name = name if where == "case" else "fine"
        study.write_text(
            f"name: {json.dumps(study_name)}\nintegration: {{t_end: 0.1}}\n"
            f"cases:\n  - name: {json.dumps(case_name)}\n    initial: {{V: 0.1, beta_deg: 0}}\n"
        )
        one_line_error(auxbear("run", study, "-q", cwd=tmp_path), *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml", "study.yaml"]
    assert not (tmp_path.parent / "escaped.h5").exists()


def test_default_output_goes_in_the_working_folder(tmp_path):
    (tmp_path / "studies").mkdir()
    (tmp_path / "work").mkdir()
    study = tmp_path / "studies" / "s.yaml"
    study.write_text(STUDY.replace("num: 8", "num: 1").replace("name: faults", "name: here"))
    proc = auxbear("run", study, "-q", cwd=tmp_path / "work")
    assert proc.returncode == 0, proc.stderr
    assert [p.name for p in (tmp_path / "work").iterdir()] == ["here.h5"]


def test_a_run_too_big_for_memory_is_refused_up_front(tmp_path):
    study = tmp_path / "long.yaml"
    study.write_text(  # the t_end: 2000 typo for 2.0 of the issue, with every step kept
        "name: long\nintegration: {method: rk4, t_end: 2000, save_every: 1}\n"
        "cases:\n  - name: a\n    initial: {V: 0.3, beta_deg: 135}\n"
    )
    proc = auxbear("run", study, cwd=tmp_path)
    one_line_error(proc, "1,000,000,001 history rows", "GiB", "save_every", "t_end")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.yaml"]  # no lock, no parts


def test_a_file_size_limit_at_assembly_keeps_every_batch_and_resume_finishes(reference, tmp_path):
    study, ref = reference
    out = tmp_path / "out.h5"
    # each one-case batch fits under the limit; the assembled file of 8 cases does not
    proc = auxbear("run", study, "-o", out, "-q", file_limit=400_000)
    one_line_error(proc, "writing the results file failed", "file size limit", "--resume")
    parts = tmp_path / "out.h5.parts"
    assert len(list(parts.glob("batch-*.h5"))) == 8 and not out.exists()
    assert not (tmp_path / "out.h5.partial").exists()
    done = auxbear("run", study, "-o", out, "-q", "--resume")
    assert done.returncode == 0, done.stderr
    assert_same_results(out, ref)
    assert leftovers(tmp_path, "out.h5") == ["out.h5"]


def test_a_file_size_limit_at_the_first_batch_then_resume(reference, tmp_path):
    study, ref = reference
    out = tmp_path / "out.h5"
    proc = auxbear("run", study, "-o", out, "-q", file_limit=20_000)
    one_line_error(proc, "writing a batch failed", "file size limit", "--resume")
    assert not out.exists()
    done = auxbear("run", study, "-o", out, "-q", "--resume")
    assert done.returncode == 0, done.stderr
    assert_same_results(out, ref)


@pytest.fixture
def interrupted(reference, tmp_path):
    """A run whose 8 batches are complete but whose final file could not be written."""
    study, ref = reference
    out = tmp_path / "out.h5"
    auxbear("run", study, "-o", out, "-q", file_limit=400_000)
    batches = sorted((tmp_path / "out.h5.parts").glob("batch-*.h5"))
    assert len(batches) == 8
    return study, ref, out, batches


def test_a_damaged_batch_is_computed_again_not_trusted(interrupted):
    study, ref, out, batches = interrupted
    data = bytearray(batches[3].read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(64)  # silently wrong numbers, still valid HDF5
    batches[3].write_bytes(bytes(data))
    done = auxbear("run", study, "-o", out, "--resume")
    assert done.returncode == 0, done.stderr
    assert f"{batches[3].name} was damaged" in done.stderr
    assert_same_results(out, ref)


def test_a_damaged_manifest_is_rewritten_from_its_batches(interrupted):
    study, ref, out, _ = interrupted
    (out.parent / "out.h5.parts" / "manifest.json").write_text("{not json")
    done = auxbear("run", study, "-o", out, "-q", "--resume")
    assert done.returncode == 0, done.stderr
    assert_same_results(out, ref)


def test_a_damaged_manifest_with_a_foreign_batch_is_refused(interrupted):
    study, _, out, batches = interrupted
    (out.parent / "out.h5.parts" / "manifest.json").write_text("{not json")
    with h5py.File(batches[0], "r+") as h5:
        h5.attrs["identity"] = "another study"
    proc = auxbear("run", study, "-o", out, "-q", "--resume")
    one_line_error(proc, "manifest.json: damaged", "--force")
    assert len(list((out.parent / "out.h5.parts").glob("batch-*.h5"))) == 8  # nothing removed


def test_damaged_results_files_give_one_line(reference, tmp_path):
    _, ref = reference
    data = ref.read_bytes()
    truncated, corrupted = tmp_path / "truncated.h5", tmp_path / "corrupted.h5"
    truncated.write_bytes(data[: len(data) // 2])
    bad = bytearray(data)
    third = len(data) // 3
    bad[third : third + 50_000] = bytes(b ^ 0xFF for b in bad[third : third + 50_000])
    corrupted.write_bytes(bytes(bad))
    for args in (
        ["show", truncated],
        ["report", truncated, "-o", tmp_path / "figs"],
        ["figure", "4", truncated, "-o", tmp_path / "f.png"],
    ):
        one_line_error(auxbear(*args), "truncated.h5", "not a readable HDF5 file")
    proc = auxbear("report", corrupted, "-o", tmp_path / "figs")
    one_line_error(proc, "corrupted.h5: damaged or incomplete results file")


def test_report_into_a_file_that_is_not_a_folder(reference, tmp_path):
    _, ref = reference
    (tmp_path / "figs").write_text("a file")
    one_line_error(auxbear("report", ref, "-o", tmp_path / "figs"), "not a folder")


def test_a_write_that_fails_inside_hdf5_ends_in_one_error_not_a_crash(tmp_path):
    # The preflight is told the file is small, so only the write itself meets the limit:
    # unguarded, HDF5 fails in a destructor and the process dies (signal 11, seen here).
    script = textwrap.dedent(f"""
        import resource, h5py, numpy as np
        from pathlib import Path
        from auxbear.store.guarded import WriteError, write_guarded
        resource.setrlimit(resource.RLIMIT_FSIZE, (400_000, 400_000))
        path = Path({str(tmp_path / "big.h5")!r})
        def write():
            with h5py.File(path, "w") as f:
                for i in range(20):
                    f.create_dataset(f"x{{i}}", data=np.random.rand(10_000), compression="gzip")
        try:
            write_guarded(path, 1000, write)
        except WriteError as e:
            print("WriteError:", e.reason)
        print("parent alive")
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "WriteError: file size limit reached" in proc.stdout and "parent alive" in proc.stdout


@pytest.mark.slow
def test_a_long_study_with_histories_stays_within_its_memory_estimate(tmp_path):
    """Four 10 s trajectories with every sample kept (500,001 rows each): the peak resident
    memory of the parent and its workers, read from /proc, against the up-front estimate."""
    import time

    from auxbear.api import load_study
    from auxbear.execution import budget

    study = tmp_path / "long.yaml"
    study.write_text(
        "name: long\nintegration: {t_end: 10.0}\ncases:\n  - name: c\n"
        "    initial: {V: 0.3, beta_deg: 135}\n"
        "sweep:\n  initial.V: [0.1, 0.3]\n  initial.beta_deg: [-135, 135]\n"
    )

    def peak(pid):
        try:
            with open(f"/proc/{pid}/status") as f:
                return next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmHWM:"))
        except (OSError, StopIteration):
            return 0

    proc = subprocess.Popen(
        [sys.executable, "-m", "auxbear", "run", study, "-o", tmp_path / "long.h5", "-q",
         "-j", "2"], env=ENV,
    )  # fmt: skip
    parent, workers, seen, polls = 0, {}, {}, 0
    while proc.poll() is None:
        polls += 1
        parent = max(parent, peak(proc.pid))
        try:
            with open(f"/proc/{proc.pid}/task/{proc.pid}/children") as f:
                for child in map(int, f.read().split()):
                    workers[child] = max(workers.get(child, 0), peak(child))
                    seen[child] = seen.get(child, 0) + 1
        except OSError:
            pass
        time.sleep(0.02)
    assert proc.returncode == 0
    # the pool's two workers live through the run; other children (git for the provenance,
    # the forked batch and file writers) only briefly
    pool = [workers[c] for c in workers if seen[c] > polls / 2]
    assert len(pool) == 2, sorted(seen.values())
    measured = parent + sum(pool)
    estimate = budget.estimate(load_study(study).cases(), 2).memory
    assert 0 < measured < estimate, (measured / 2**20, estimate / 2**20)
    with h5py.File(tmp_path / "long.h5") as h5:
        assert all(g["t"].shape == (500_001,) for g in h5["cases"].values())


def test_refused_runs_leave_no_lock_behind(reference, tmp_path):
    study, ref = reference
    out = tmp_path / "ref.h5"
    out.write_bytes(ref.read_bytes())
    assert auxbear("run", study, "-o", out, "-q", "--resume").returncode == 0  # complete
    one_line_error(auxbear("run", study, "-o", out, "-q"), "output exists")
    assert leftovers(tmp_path, "ref.h5") == ["ref.h5"]
