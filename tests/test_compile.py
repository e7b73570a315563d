"""The first-run compile's bookkeeping: announced while it happens, its measured time
recorded, done once per cache. The kernels here come from the suite's warm Numba cache,
so what is timed is a load, not a compile (docs/getting-started.md gives a fresh cache's numbers)."""

import json

from auxbear.execution import compile as first_run
from auxbear.execution.progress import Progress
from tests.helpers import cases_from


class Notes(Progress):
    def __init__(self):
        self.notes = []

    def note(self, message):
        self.notes.append(message)


def test_compile_is_announced_once_and_measured(tmp_path, monkeypatch):
    monkeypatch.setattr(first_run, "cache_dir", lambda: tmp_path)  # a cache with no marker
    (case,) = cases_from("cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n")
    first = Notes()
    seconds = first_run.ensure_compiled(case, first)
    assert len(first.notes) == 2
    assert first.notes[0].startswith("compiling the integration kernels")
    assert first.notes[1].startswith(f"compiled in {seconds:.1f} s")
    marker = json.loads((tmp_path / first_run.MARKER).read_text())
    assert set(marker["seconds"]) == {"rk4", "auto", "orbit flow"}
    assert marker["total"] == seconds
    again = Notes()
    assert first_run.ensure_compiled(case, again) == 0.0 and again.notes == []


def test_kernels_already_in_numbas_cache_load_quietly(tmp_path, monkeypatch):
    """Kernels compiled by another path (in-process use, a worker) have Numba's index files
    but no marker: no announcement then, only the marker."""
    monkeypatch.setattr(first_run, "cache_dir", lambda: tmp_path)
    for name in first_run.KERNELS[first_run.MARKER]:
        (tmp_path / "kernel_x").mkdir(exist_ok=True)
        (tmp_path / "kernel_x" / f"{name}-30.py311.nbi").write_bytes(b"")
    (case,) = cases_from("cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n")
    notes = Notes()
    first_run.ensure_compiled(case, notes)
    assert notes.notes == []
    assert json.loads((tmp_path / first_run.MARKER).read_text())["from_cache"] is True
