"""The second fuzzer (issue #26): results files damaged after they were written.

Small valid files of every kind auxbear writes (a run, a map, a Monte Carlo sample, an
orbit and a branch file; a run and a map also as auxbear wrote them before checksums; an
interrupted run's parts folder) are made once per module, in about 10 s. Hypothesis then
damages copies of them: truncation at any length, or one to three byte flips or runs of
garbage, zeros or 0xff, each aimed at a region found in the file itself (the superblock, a
dataset's raw data, the stored bytes of an attribute's value or name, the rest of the
metadata, anywhere). Each damaged copy goes through ``auxbear show``, ``auxbear report``
(PNG and ``--html``), ``auxbear.open_results`` (and ``.to_xarray()``) and ``--resume``.

The property: exit 0 (the damage was harmless, or lay where nothing can check it) with the
command's output, or exit 2 with one ``error: ...`` line, the last on stderr (progress lines
may come before it); never a traceback, a crash (a signal: HDF5 can be made to crash or loop
by damaged metadata) or a hang. Each example runs the real command line
(``auxbear.cli.main`` with its arguments) in a child forked from the test process: isolated
as a subprocess is (a crash ends the child, a hang is killed after TIMEOUT), without a new
interpreter's imports, so an example takes a fraction of a second. One test checks that a
real subprocess gives what the forked child gives.

Profiles (``AUXBEAR_FUZZ=long`` or ``HYPOTHESIS_PROFILE=long`` for the long one): ``fast``
(the default, in ``make test``, about 45 s) runs a few derandomized examples per target, the
same each run; ``long`` (``make fuzz``, about 45 min) a few hundred random ones per target
and file kind, 150 to 300 each.
"""

from __future__ import annotations

import dataclasses
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

if os.environ.get("AUXBEAR_FUZZ", "fast") not in ("fast", "long"):
    raise ValueError(f"AUXBEAR_FUZZ={os.environ['AUXBEAR_FUZZ']!r}: give fast or long")
LONG = "long" in (os.environ.get("AUXBEAR_FUZZ"), os.environ.get("HYPOTHESIS_PROFILE"))
TIMEOUT = 60.0  # seconds per command: far above any of them on these files (a hang)
STALL_SECONDS = 5.0  # the read check's limit on no progress (20 s in use), for these files


def examples(fast: int, long: int = 300) -> settings:
    """Hypothesis settings for one target: ``fast`` examples, derandomized (the same every
    run of ``make test``), or ``long`` random ones."""
    return settings(
        max_examples=long if LONG else fast,
        deadline=None,
        derandomize=not LONG,
        database=None if not LONG else settings.default.database,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                               HealthCheck.function_scoped_fixture],
        print_blob=True,
    )  # fmt: skip


# --- the files ----------------------------------------------------------------------------
STUDY = """\
name: fuzz
integration: {method: rk4, dt: 2.0e-6, t_end: 0.02, save_every: 20, horizon: t_end}
metrics: {final_window: 0.01}
cases:
  - name: c
    initial: {V: 0.3, beta_deg: 135}
sweep:
  initial.beta_deg: [-135, 135]
"""
BASE = STUDY.split("sweep:")[0].replace("name: fuzz", "name: fuzz-base")
ORBIT_STUDY = Path(__file__).resolve().parents[1] / "studies" / "paper-fig4.yaml"
MAP_ARGS = ["--beta-range", "-180:90:4", "--v-range", "0.2:0.3:2", "--refine", "0", "-j", "1"]
SAMPLE_ARGS = ["--sample", "4", "--dist", "initial.beta_deg=uniform:-180:180", "-j", "1"]


@dataclasses.dataclass
class Outcome:
    """How a command ended: its exit code (None if killed by a signal or the timeout)."""

    code: int | None
    stdout: str
    stderr: str
    signal: int | None = None
    timed_out: bool = False
    seconds: float = 0.0

    def describe(self) -> str:
        how = (
            "hung (killed after the timeout)"
            if self.timed_out
            else f"killed by signal {self.signal}"
            if self.signal
            else f"exit {self.code}"
        )
        return (
            f"{how}\n--- stderr ---\n{self.stderr[-4000:]}\n--- stdout ---\n{self.stdout[-1500:]}"
        )


def in_child(fn, timeout: float = TIMEOUT, file_limit: int | None = None) -> Outcome:
    """Run ``fn()`` (returning an exit code) in a forked child with its own stdout and
    stderr; a crash or a hang ends there and is reported."""
    import resource

    with tempfile.TemporaryDirectory(prefix="auxbear-fuzz-") as tmp:
        out_path, err_path = Path(tmp) / "out", Path(tmp) / "err"
        sys.stdout.flush()
        sys.stderr.flush()
        start = time.monotonic()
        pid = os.fork()
        if pid == 0:  # the child: never returns into pytest
            code = 3
            try:
                os.setpgid(0, 0)  # its own group: its workers die with it on a timeout
                for fd, path in ((1, out_path), (2, err_path)):
                    f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
                    os.dup2(f, fd)
                    os.close(f)
                sys.stdout = io.TextIOWrapper(os.fdopen(1, "wb", closefd=False), write_through=True)
                sys.stderr = io.TextIOWrapper(os.fdopen(2, "wb", closefd=False), write_through=True)
                signal.signal(signal.SIGINT, signal.SIG_DFL)
                signal.signal(signal.SIGTERM, signal.SIG_DFL)
                if file_limit:
                    resource.setrlimit(resource.RLIMIT_FSIZE, (file_limit, file_limit))
                from auxbear.store import guarded

                guarded.READ_STALL_SECONDS = STALL_SECONDS
                try:
                    code = fn()
                except SystemExit as e:
                    code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
                except BaseException:  # noqa: BLE001 - an escaping exception is a finding
                    traceback.print_exc()
                    code = 3
            finally:
                try:
                    sys.stdout.flush()
                    sys.stderr.flush()
                finally:
                    os._exit(code if isinstance(code, int) else 3)
        status, timed_out = None, False
        deadline = start + timeout
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                break
            if time.monotonic() > deadline:
                timed_out = True
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                _, status = os.waitpid(pid, 0)
                break
            time.sleep(0.005)
        seconds = time.monotonic() - start
        stdout = out_path.read_text(errors="replace") if out_path.exists() else ""
        stderr = err_path.read_text(errors="replace") if err_path.exists() else ""
    if timed_out:
        return Outcome(None, stdout, stderr, timed_out=True, seconds=seconds)
    if os.WIFSIGNALED(status):
        return Outcome(None, stdout, stderr, signal=os.WTERMSIG(status), seconds=seconds)
    return Outcome(os.WEXITSTATUS(status), stdout, stderr, seconds=seconds)


def cli(*args, cwd: Path | None = None, file_limit: int | None = None,
        batch_cases: int | None = None, legacy: bool = False) -> Outcome:  # fmt: skip
    """``auxbear *args`` through the real entry point, in a forked child (``batch_cases``:
    at most that many cases per batch of a run's parts folder; ``legacy``: write files as
    auxbear did before checksums, HDF5's earliest format without Fletcher-32)."""

    def go():
        from auxbear.cli import main
        from auxbear.execution import checkpoint
        from auxbear.store import runfile

        if batch_cases is not None:
            checkpoint.FLUSH_CASES = batch_cases
        if legacy:
            runfile.CHECKSUMS = False
            checkpoint.LIBVER = ("earliest", "latest")
        if cwd is not None:
            os.chdir(cwd)
        sys.argv = ["auxbear", *map(str, args)]
        main()
        return 0

    return in_child(go, file_limit=file_limit)


def subprocess_cli(*args, cwd: Path | None = None) -> Outcome:
    """``python -m auxbear *args`` in a new interpreter."""
    start = time.monotonic()
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "auxbear", *map(str, args)], capture_output=True, text=True,
            timeout=TIMEOUT, cwd=cwd, env={**os.environ, "AUXBEAR_BATCH_CASES": "1"},
        )  # fmt: skip
    except subprocess.TimeoutExpired as e:
        return Outcome(None, str(e.stdout or ""), str(e.stderr or ""), timed_out=True)
    seconds = time.monotonic() - start
    if proc.returncode < 0:
        return Outcome(None, proc.stdout, proc.stderr, signal=-proc.returncode, seconds=seconds)
    return Outcome(proc.returncode, proc.stdout, proc.stderr, seconds=seconds)


def assert_clean(outcome: Outcome, what: str, done: str | None = None) -> None:
    """The property: exit 0 (with ``done`` in its output, where given), or exit 2 with one
    ``error: ...`` line, the last on stderr (a command's progress lines may come before
    it); never a traceback, a signal or a hang."""
    note = f"{what}: {outcome.describe()}"
    assert not outcome.timed_out, note
    assert outcome.signal is None, note
    assert outcome.code in (0, 2), note
    assert "Traceback" not in outcome.stderr and "Traceback" not in outcome.stdout, note
    lines = [line for line in outcome.stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("error: ")]
    if outcome.code == 2:
        assert len(errors) == 1 and lines[-1] == errors[0], note
    else:
        assert not errors, note
        assert done is None or done in outcome.stdout + outcome.stderr, note


# --- regions of a file --------------------------------------------------------------------
@dataclasses.dataclass
class Original:
    """A valid file and where its parts lie: ``regions`` maps a region's name to a list of
    ``(start, stop)`` byte ranges."""

    path: Path
    data: bytes = dataclasses.field(repr=False)
    regions: dict[str, list[tuple[int, int]]] = dataclasses.field(repr=False)

    def _repr_pretty_(self, printer, cycle) -> None:  # what Hypothesis prints of a failure
        printer.text(f"Original({self.path.name!r}, {len(self.data)} bytes)")


def _occurrences(data: bytes, needle: bytes, limit: int = 8) -> list[tuple[int, int]]:
    out, start = [], 0
    while needle and len(out) < limit:
        i = data.find(needle, start)
        if i < 0:
            break
        out.append((i, i + len(needle)))
        start = i + 1
    return out


def regions_of(path: Path) -> dict[str, list[tuple[int, int]]]:
    """Byte ranges of ``path``: its superblock, the raw data of each dataset (contiguous or
    each chunk), the stored bytes of attribute values and names, and the rest (metadata:
    object headers, B-trees, heaps)."""
    data = path.read_bytes()
    raw, values, names = [], [], set()
    with h5py.File(path, "r") as h5:

        def note_attrs(obj):
            for key, value in obj.attrs.items():
                names.add(key)
                if isinstance(value, bytes):
                    value = value.decode(errors="replace")
                if isinstance(value, str) and len(value) >= 4:
                    values.extend(_occurrences(data, value.encode()[:256], 2))
                elif isinstance(value, (float, np.floating)) and value not in (0.0, 1.0):
                    values.extend(_occurrences(data, np.float64(value).tobytes(), 2))

        def visit(_, obj):
            note_attrs(obj)
            if isinstance(obj, h5py.Dataset):
                dsid = obj.id
                layout = dsid.get_create_plist().get_layout()
                if layout == h5py.h5d.CONTIGUOUS:
                    offset, size = dsid.get_offset(), dsid.get_storage_size()
                    if offset is not None and size:
                        raw.append((offset, offset + size))
                elif layout == h5py.h5d.CHUNKED:
                    for i in range(dsid.get_num_chunks()):
                        info = dsid.get_chunk_info(i)
                        raw.append((info.byte_offset, info.byte_offset + info.size))

        note_attrs(h5)
        h5.visititems(visit)
    name_ranges = [r for n in sorted(names) for r in _occurrences(data, n.encode(), 2)]
    taken = np.zeros(len(data), bool)
    for a, b in raw + values + name_ranges:
        taken[a:b] = True
    taken[:96] = True
    rest, i = [], 96
    while i < len(data):  # the complement, in runs
        if taken[i]:
            i += 1
            continue
        j = i
        while j < len(data) and not taken[j]:
            j += 1
        rest.append((i, j))
        i = j
    out = {
        "superblock": [(0, min(96, len(data)))],
        "dataset": raw,
        "attribute": values,
        "attribute_name": name_ranges,
        "metadata": rest,
        "anywhere": [(0, len(data))],
    }
    return {k: v for k, v in out.items() if v}


def _original(path: Path) -> Original:
    return Original(path, path.read_bytes(), regions_of(path))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The valid files, made once (about 5 s): kind -> Original, and the study to resume."""
    return make_originals(tmp_path_factory.mktemp("fuzz-originals"))


def preload() -> None:
    """Import what the commands import, once, so that each forked child starts warm."""
    import xarray  # noqa: F401

    import auxbear.api  # noqa: F401
    import auxbear.cli.progress  # noqa: F401
    import auxbear.cli.show  # noqa: F401
    import auxbear.execution.mapping  # noqa: F401
    import auxbear.execution.montecarlo  # noqa: F401
    import auxbear.execution.pipeline  # noqa: F401
    import auxbear.report.basin  # noqa: F401
    import auxbear.report.explore  # noqa: F401
    import auxbear.report.figures  # noqa: F401
    import auxbear.report.page  # noqa: F401


def make_originals(d: Path) -> dict:
    preload()
    (d / "study.yaml").write_text(STUDY)
    (d / "base.yaml").write_text(BASE)
    made = {
        "run": ["run", d / "study.yaml", "-q", "-j", "1"],
        "map": ["map", "--base", d / "base.yaml", *MAP_ARGS, "-q"],
        "sample": ["map", "--base", d / "base.yaml", *SAMPLE_ARGS, "-q"],
        "orbit": ["orbit", ORBIT_STUDY],
        "branch": ["continue", ORBIT_STUDY, "--param",
                   "magnetic_bearing.w_I=10:9", "--max-points", "3"],
    }  # fmt: skip
    made["run-legacy"], made["map-legacy"] = made["run"], made["map"]
    out = {}
    for kind, args in made.items():
        path = d / f"{kind}.h5"
        outcome = cli(*args, "-o", path, legacy=kind.endswith("-legacy"))
        assert outcome.code == 0 and path.exists(), outcome.describe()
        out[kind] = _original(path)
    # an interrupted run: both batches written, the final file refused by a file-size limit
    parts_out = d / "parts" / "run.h5"
    parts_out.parent.mkdir()
    outcome = cli("run", d / "study.yaml", "-o", parts_out, "-q", "-j", "1",
                  file_limit=200_000, batch_cases=1)  # fmt: skip
    assert outcome.code == 2 and "--resume" in outcome.stderr, outcome.describe()
    parts = parts_out.with_name("run.h5.parts")
    assert len(list(parts.glob("batch-*.h5"))) == 2, sorted(parts.iterdir())
    out["parts"] = parts
    out["parts_files"] = {p.name: _original(p) for p in sorted(parts.glob("batch-*.h5"))}
    manifest = parts / "manifest.json"
    text = manifest.read_bytes()
    out["parts_files"]["manifest.json"] = Original(manifest, text, {"anywhere": [(0, len(text))]})
    out["study"] = d / "study.yaml"
    out["base"] = d / "base.yaml"
    return out


# --- damage -------------------------------------------------------------------------------
@st.composite
def damage(draw, original: Original) -> tuple:
    """How to damage ``original``, as a short description (what Hypothesis prints):
    ``("truncate", n)``, or 1-3 of ``(region, offset, how, bytes)``, each at an offset in a
    region drawn from those the file has; ``how`` is ``xor`` (one bit or a whole byte)
    or ``put`` (a run of garbage, zeros or 0xff)."""
    size = len(original.data)
    if draw(st.integers(0, 4)) == 0:  # truncation: anywhere, also into the superblock
        return (("truncate", draw(st.integers(0, size - 1))),)
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        region = draw(st.sampled_from(sorted(original.regions)))
        start, stop = draw(st.sampled_from(original.regions[region]))
        at = draw(st.integers(start, max(start, stop - 1)))
        how = draw(st.sampled_from(["xor", "xor", "garbage", "zeros", "ones"]))
        if how == "xor":
            ops.append(
                (region, at, "xor", draw(st.sampled_from([1, 2, 4, 8, 16, 32, 64, 128, 255])))
            )
            continue
        n = min(draw(st.integers(1, 64)), size - at)
        if how == "garbage":
            fill = draw(st.binary(min_size=n, max_size=n))
        else:
            fill = (b"\x00" if how == "zeros" else b"\xff") * n
        ops.append((region, at, "put", fill))
    return tuple(ops)


def apply(data: bytes, ops: tuple) -> bytes:
    """``data`` damaged as ``ops`` (from ``damage``) say; never unchanged."""
    if ops[0][0] == "truncate":
        return data[: ops[0][1]]
    bad = bytearray(data)
    for _, at, how, what in ops:
        if how == "xor":
            bad[at] ^= what
        else:
            bad[at : at + len(what)] = what
    if bad == data:  # a run that rewrote what was there
        bad[ops[0][1]] ^= 0xFF
    return bytes(bad)


def damaged(data, original: Original) -> bytes:
    return apply(original.data, data.draw(damage(original), label="damage"))


def damaged_copy(tmp_path: Path, original: Original, data: bytes, name: str | None = None):
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    path = folder / (name or original.path.name)
    path.write_bytes(data)
    return path


KINDS = ("run", "map", "sample", "orbit", "branch")
# files as auxbear wrote them before checksums: the readers' own robustness, without HDF5's
LEGACY = ("run-legacy", "map-legacy")


# --- show -----------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS + LEGACY)
@examples(fast=6)
@given(data=st.data())
def test_show_of_a_damaged_file_gives_one_line_or_a_table(files, tmp_path, kind, data):
    original = files[kind]
    path = damaged_copy(tmp_path, original, damaged(data, original))
    flags = data.draw(
        st.sampled_from([[], ["--json"], ["--cells"], ["--cells", "--json"]]), "flags"
    )
    outcome = cli("show", path, *flags)
    assert_clean(outcome, f"show {kind} {flags}")
    assert outcome.code != 0 or outcome.stdout.strip(), outcome.describe()  # a table, JSON


# --- report ---------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ("run", "map", "sample", *LEGACY))
@examples(fast=3, long=150)
@given(data=st.data())
def test_report_of_a_damaged_file_gives_one_line_or_figures(files, tmp_path, kind, data):
    original = files[kind]
    path = damaged_copy(tmp_path, original, damaged(data, original))
    assert_clean(cli("report", path, "-o", path.parent / "figs"), f"report {kind}", "wrote ")


@pytest.mark.parametrize("kind", KINDS + LEGACY)
@examples(fast=3, long=200)
@given(data=st.data())
def test_html_report_of_a_damaged_file_gives_one_line_or_a_page(files, tmp_path, kind, data):
    original = files[kind]
    path = damaged_copy(tmp_path, original, damaged(data, original))
    outcome = cli("report", path, "--html", "-o", path.with_suffix(".html"), "-j", "1",
                  "--max-trajectories", "1")  # fmt: skip
    assert_clean(outcome, f"report --html {kind}", "wrote ")


# --- open_results -----------------------------------------------------------------------------
def _open_and_convert(path: Path):
    def go():
        import auxbear
        from auxbear.errors import StudyError

        try:
            results = auxbear.open_results(path)
            results.to_xarray()
            if hasattr(results, "cases") and results.cases is not None:
                for case in results.cases:
                    np.asarray(case.rotor).sum()
        except StudyError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        return 0

    return in_child(go)


@pytest.mark.parametrize("kind", KINDS + LEGACY)
@examples(fast=6)
@given(data=st.data())
def test_open_results_of_a_damaged_file_raises_study_error_only(files, tmp_path, kind, data):
    original = files[kind]
    path = damaged_copy(tmp_path, original, damaged(data, original))
    assert_clean(_open_and_convert(path), f"open_results {kind}")


# --- --resume ---------------------------------------------------------------------------------
RESUME_ARGS = {
    "run": lambda f, out: ["run", f["study"], "-o", out, "-q", "-j", "1", "--resume"],
    "map": lambda f, out: ["map", "--base", f["base"], *MAP_ARGS, "-o", out, "-q", "--resume"],
    "sample": lambda f, out: ["map", "--base", f["base"], *SAMPLE_ARGS, "-o", out, "-q",
                              "--resume"],
}  # fmt: skip


@pytest.mark.parametrize("kind", ("run", "map", "sample"))
@examples(fast=3, long=150)
@given(data=st.data())
def test_resume_onto_a_damaged_output_gives_one_line_or_is_complete(files, tmp_path, kind, data):
    original = files[kind]
    out = damaged_copy(tmp_path, original, damaged(data, original), "out.h5")
    outcome = cli(*RESUME_ARGS[kind](files, out))
    assert_clean(outcome, f"--resume onto a damaged {kind} file")


@examples(fast=4, long=200)
@given(data=st.data())
def test_resume_from_damaged_parts_gives_one_line_or_the_same_results(files, tmp_path, data):
    """A batch (or the manifest) of an interrupted run's parts folder damaged, then
    ``--resume``: a batch whose bytes no longer match its name is removed and its cases
    run again, so the result is the uninterrupted run's. A batch named as before names
    carried a hash (``legacy``) can only show its damage by not reading."""
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    parts = folder / "out.h5.parts"
    shutil.copytree(files["parts"], parts)
    victims = files["parts_files"]
    victim = victims[data.draw(st.sampled_from(sorted(victims)), label="damaged file")]
    target = parts / victim.path.name
    target.write_bytes(damaged(data, victim))
    legacy = target.suffix == ".h5" and data.draw(st.booleans(), label="legacy name")
    if legacy:
        target.rename(target.with_name("-".join(target.stem.split("-")[:2]) + ".h5"))
    out = folder / "out.h5"
    outcome = cli(*RESUME_ARGS["run"](files, out))
    assert_clean(outcome, f"--resume with {victim.path.name} damaged")
    if outcome.code == 0 and not legacy:  # the damage was found and its cases run again
        assert_same_results(out, files["run"].path)


def assert_same_results(a_path: Path, b_path: Path) -> None:
    """The same datasets and attributes, bit for bit; of the root's attributes, the time
    written and the commit may differ (others commit to this tree while tests run)."""
    with h5py.File(a_path) as a, h5py.File(b_path) as b:
        ignored = {"created_utc", "git_commit", "DIMENSION_LIST", "REFERENCE_LIST"}

        def same_attrs(x, y, where):
            assert set(x.attrs) == set(y.attrs), where
            for key in set(x.attrs) - ignored:
                np.testing.assert_array_equal(x.attrs[key], y.attrs[key], err_msg=f"{where} {key}")

        same_attrs(a, b, "/")
        names = []

        def visit(name, obj):
            names.append(name)
            other = b[name]
            same_attrs(obj, other, name)
            if isinstance(obj, h5py.Dataset):
                np.testing.assert_array_equal(obj[()], other[()], err_msg=name)

        a.visititems(visit)
        counted = []
        b.visit(counted.append)
        assert sorted(names) == sorted(counted)


# --- what the long profile found, kept as fixed cases -------------------------------------------
def unguarded(path: Path, code: str, timeout: float) -> subprocess.CompletedProcess | None:
    """h5py reading ``path`` as ``code`` does (``f`` the open file) in a subprocess, without
    auxbear's check; None if it does not finish in ``timeout`` s."""
    script = f"import h5py\nf = h5py.File({str(path)!r}, 'r')\n{code}\n"
    try:
        return subprocess.run(
            [sys.executable, "-c", script], capture_output=True, timeout=timeout,
            env={k: v for k, v in os.environ.items() if k != "PYTHONFAULTHANDLER"},
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        return None


def test_a_file_that_crashes_hdf5_gives_one_line(files, tmp_path):
    """Found by the long profile: one byte of the attribute message of ``axes`` in a map
    written in HDF5's earliest format (as auxbear wrote files before checksums, and still
    writes orbit and branch files): a variable-length string type whose type field is 5,
    neither sequence nor string. Reading the attribute crashes the HDF5 library (signal 11);
    the check in a child process reports it in one line, also with Python's fault handler
    on."""
    data = bytearray(files["map-legacy"].data)
    data[data.index(b"axes\x00\x00\x00\x00\x19\x01") + 9] = 0x05
    path = tmp_path / "crashes.h5"
    path.write_bytes(bytes(data))
    crash = unguarded(path, "f.attrs['axes']", 60)
    assert crash is not None and crash.returncode == -signal.SIGSEGV, crash
    for args in (["show", path], ["report", path, "-o", tmp_path / "figs"]):
        outcome = cli(*args)
        assert_clean(outcome, " ".join(map(str, args)))
        assert outcome.code == 2 and "crashed the HDF5 library (signal 11)" in outcome.stderr
    outcome = _open_and_convert(path)
    assert outcome.code == 2 and "crashed the HDF5 library" in outcome.stderr, outcome.describe()
    real = subprocess.run(
        [sys.executable, "-X", "faulthandler", "-m", "auxbear", "show", path],
        capture_output=True, text=True, timeout=TIMEOUT,
    )  # fmt: skip
    assert real.returncode == 2 and len(real.stderr.strip().splitlines()) == 1, real.stderr


def test_a_file_that_hangs_hdf5_gives_one_line(files, tmp_path):
    """Found by the long profile: 28 zero bytes over the end of one string in the global
    heap (a case's ``integration`` JSON) and the header of the next. Reading the
    attribute sends the HDF5 library into an endless loop; the check in a child process
    stops it after READ_STALL_SECONDS without progress and reports it in one line. (That
    the unguarded read hangs is checked by the long profile only: it costs its timeout.)"""
    data = bytearray(files["run"].data)
    at = data.index(b'"until_spin_speed": null}') + len(b'"until_spin_speed"')  # its last key
    data[at : at + 28] = bytes(28)
    path = tmp_path / "hangs.h5"
    path.write_bytes(bytes(data))
    if LONG:
        code = "[g.attrs['integration'] for g in f['cases'].values()]"
        assert unguarded(path, code, 2 * STALL_SECONDS) is None, "the damage no longer hangs"
    outcome = cli("show", path)
    assert_clean(outcome, "show")
    assert outcome.code == 2 and "made no progress reading it" in outcome.stderr, outcome.stderr


def test_show_of_an_orbit_file_says_what_reads_it(files):
    """Found on the way: ``show`` of a valid orbit or branch file called it damaged."""
    for kind in ("orbit", "branch"):
        outcome = cli("show", files[kind].path)
        assert_clean(outcome, f"show {kind}")
        assert outcome.code == 2 and "auxbear report draws this one" in outcome.stderr


# --- the forked child and a real subprocess agree -----------------------------------------------
def test_a_subprocess_gives_what_the_forked_child_gives(files, tmp_path):
    original = files["run"]
    truncated = damaged_copy(tmp_path, original, original.data[: len(original.data) // 2])
    for args in (["show", truncated], ["report", truncated, "-o", tmp_path / "figs"]):
        forked, real = cli(*args), subprocess_cli(*args)
        assert_clean(real, f"{args[0]} in a subprocess")
        assert (forked.code, forked.stderr) == (real.code, real.stderr)
