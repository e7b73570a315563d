"""The examples in examples/ run as a user would run them (in a fresh folder), and print
what they claim."""

import re
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run_example(name: str, cwd: Path, *args) -> str:
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args], cwd=cwd, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_every_example_is_tested():
    assert {p.name for p in EXAMPLES.glob("*.py")} == {
        "quick_start.py",
        "custom_map.py",
        "reading_results.py",
    }


@pytest.mark.slow
def test_quick_start(tmp_path):
    out = run_example("quick_start.py", tmp_path)
    assert re.search(r"fig4\[V=0.1\]\s+recovered", out)
    # Figure 4's rub at the fast path ends where RK4 at 2 us puts it (docs/guide/attractors.md: 2.153 s)
    rub = re.search(r"fig4\[V=0.3\]\s+transient_rub .* rub ends at (\d\.\d+) s", out)
    assert rub and float(rub.group(1)) == pytest.approx(2.153, abs=1.5e-3)
    assert "method as run: auto" in out


@pytest.mark.slow
def test_custom_map(tmp_path):
    out = run_example("custom_map.py", tmp_path)
    assert (tmp_path / "custom-map.png").stat().st_size > 10_000
    with h5py.File(tmp_path / "custom-map.h5", "r") as h5:
        assert h5["map/class"].shape == (12, 3)
    shares = [float(s) for s in re.findall(r"N s/m: (\d\.\d+) of launches recover", out)]
    assert len(shares) == 3 and all(0.0 <= s <= 1.0 for s in shares)


def test_reading_results(tmp_path):
    out = run_example("reading_results.py", tmp_path)
    assert (tmp_path / "fig3.h5").exists()
    assert "beta-135: recovered, integration rk4 dt 2e-06 s" in out
    peak = re.search(r"saved history ([\d.]+) N, metric \(every step\) ([\d.]+) N", out)
    # the saved rows (every 5th step) cannot exceed the every-step peak, and come close
    saved, every_step = float(peak.group(1)), float(peak.group(2))
    assert saved <= every_step and saved > 0.95 * every_step
