"""Watching a long trajectory (issue #28: progress shows simulated time and speed): the
kernel reports its time and spin to a watch array and stops when asked; watched, it runs
in a thread of its own and gives the same bits; Ctrl-C and SIGTERM stop a long run within
one report, and the command line exits with what it had saved."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import yaml

import auxbear.kernel.adaptive as adaptive_module
from auxbear.execution.progress import Progress
from auxbear.execution.simulate import simulate
from auxbear.execution.watch import watching
from auxbear.kernel import layout as L
from auxbear.study import load_study_text

# a 20 kg rotor at 3770 rad/s dropped onto a ball bearing whose race the friction spins up:
# steady rolling at the bottom, about 0.1 s of wall time per simulated second
ROLLING = {
    "name": "rolling",
    "system": {
        "rotor": {"kind": "point", "mass": 20.0, "speed": 3770.0, "spin": "free",
                  "spin_inertia": 0.1},
        "unbalances": [{"magnitude": 4.0e-5}],
        "magnetic_bearings": [{"name": "MB"}],
        "auxiliary_bearings": [{"name": "AB", "bearing": {
            "kind": "ball", "race_inertia": 1.2e-5, "race_drag": 3.0e-6,
            "balls": {"count": 9, "ball_diameter": 7.938e-3, "pitch_diameter": 38.5e-3}},
            "contact": {"friction": 0.1, "friction_law": "regularized", "slip_velocity": 0.05}}],
        "environment": {"gravity": 9.81, "gravity_direction_deg": -90},
    },
    "integration": {"method": "auto", "t_end": 4.0, "history_rows": 2000},
    "metrics": {"final_window": 0.1},
    "cases": [{"name": "drop", "initial": {"levitated": True},
               "events": [{"t": 0.01, "set": {"magnetic_bearings.MB.enabled": False}}]}],
}  # fmt: skip


def rolling(t_end: float = 4.0):
    doc = yaml.safe_load(yaml.safe_dump(ROLLING))
    doc["integration"]["t_end"] = t_end
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    return case


@pytest.mark.parametrize("system", ["paper", "description"])
def test_a_watched_run_gives_the_same_bits(system):
    """Watched (its kernel in a thread, polled) and unwatched: the same history, metrics and
    final state, bit for bit; on the paper's rotor under RK4 and on a description under
    auto."""
    if system == "paper":
        doc = yaml.safe_load(open("studies/paper-fig4.yaml"))
        doc["integration"].update(t_end=0.3, horizon="t_end")
        doc["metrics"] = {"final_window": 0.1}
        doc["cases"] = doc["cases"][:1]
        (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    else:
        case = rolling(0.6)
    plain = simulate(case)
    with watching(lambda t, t_end, spin: None):
        watched = simulate(case)
    assert np.array_equal(plain.state, watched.state)
    assert np.array_equal(plain.final_state, watched.final_state, equal_nan=True)
    same = {k: v for k, v in plain.metrics.items() if isinstance(v, float) and v == v}
    assert all(watched.metrics[k] == v for k, v in same.items())


def test_the_watcher_sees_the_time_advance_and_the_spin_run_down():
    seen = []
    case = rolling(12.0)
    with watching(lambda t, t_end, spin: seen.append((t, t_end, spin))):
        result = simulate(case)
    assert len(seen) >= 2  # about 1 s of wall time, polled every 0.25 s
    t = np.array([s[0] for s in seen])
    spin = np.array([s[2] for s in seen])
    assert (np.diff(t) > 0).all() and 0 < t[0] and t[-1] < 12.0
    assert all(s[1] == 12.0 for s in seen)
    assert (np.diff(spin) < 0).all() and 3700 < spin[-1] < 3770  # friction and race drag
    assert result.metrics["status"] == "ok"


def test_ctrl_c_stops_the_kernel_at_its_next_report(monkeypatch):
    """A KeyboardInterrupt in the watching thread (Ctrl-C, or SIGTERM through
    ``execution.interrupt``) sets the stop request: the kernel returns STATUS_INTERRUPTED
    before its horizon and the interrupt goes on to the caller; no kernel thread is left."""
    statuses, real = [], adaptive_module.adaptive_run

    def spy(*args):
        out = real(*args)
        statuses.append((out[0], args[-1][L.W_TIME]))
        return out

    monkeypatch.setattr(adaptive_module, "adaptive_run", spy)

    def interrupt(t, t_end, spin):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt), watching(interrupt):
        simulate(rolling(40.0))
    ((status, stopped_at),) = statuses
    assert status == L.STATUS_INTERRUPTED and stopped_at < 40.0
    assert not any(t.name == "auxbear-kernel" and t.is_alive() for t in threading.enumerate())


def test_a_stop_requested_before_the_start_stops_at_once():
    """The kernel's side alone: ``W_STOP`` set before the call, RK4 stops at its first
    report (t = 0) with the start as its final state."""
    from auxbear.kernel.pack import pack_parameters
    from auxbear.kernel.rk4 import integrate_rk4

    (case,) = load_study_text(open("studies/paper-fig4.yaml").read()).cases()[:1]
    watch = np.zeros(L.N_WATCH)
    watch[L.W_STOP] = 1.0
    n = case.n_steps // case.save_every + 1
    acc = np.empty(L.N_ACCUM)
    status, saved = integrate_rk4(
        case.y0, pack_parameters(case.system), case.mount, case.actuation, case.ctrl, case.dt,
        case.n_steps, case.save_every, case.window_start, case.window_mid, np.empty(n),
        np.empty((n, L.N_STATE)), np.empty(n), acc, watch,
    )  # fmt: skip
    assert status == L.STATUS_INTERRUPTED and saved == 1 and watch[L.W_TIME] == 0.0
    assert acc[L.A_STATUS_TIME] == 0.0


def test_sigterm_stops_a_long_run_from_the_command_line(tmp_path):
    """``auxbear run`` of one trajectory that would take minutes: SIGTERM a few seconds in,
    and the command exits within seconds, non-zero, saying it was interrupted, with no
    results file."""
    doc = yaml.safe_load(yaml.safe_dump(ROLLING))
    doc["integration"]["t_end"] = 3600.0
    study = tmp_path / "long.yaml"
    study.write_text(yaml.safe_dump(doc))
    warm = tmp_path / "warm.yaml"  # the kernels compiled (and the cache loaded) first
    doc["integration"]["t_end"] = 0.05
    doc["metrics"]["final_window"] = 0.01
    warm.write_text(yaml.safe_dump(doc))
    cli = [sys.executable, "-m", "auxbear", "run"]
    subprocess.run([*cli, str(warm), "-o", str(tmp_path / "warm.h5")], check=True,
                   capture_output=True)  # fmt: skip
    out = tmp_path / "long.h5"
    proc = subprocess.Popen([*cli, str(study), "-o", str(out)], stderr=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)  # fmt: skip
    time.sleep(6.0)
    assert proc.poll() is None  # still integrating
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - sent < 20.0  # not the minutes the trajectory would take
    assert proc.returncode != 0 and "interrupted" in err
    assert not out.exists()


class Seen(Progress):
    def __init__(self):
        self.calls = []

    def trajectory(self, t, t_end, spin):
        self.calls.append((t, t_end, spin))


def test_a_pools_workers_report_to_the_parent(tmp_path):
    """Two long trajectories on a pool of two workers: each worker's kernel reports into its
    row of the pool's shared board, and the parent's thread calls the watcher with the
    least advanced one's time and spin; the file is the one-worker run's, bit for bit."""
    import h5py

    from auxbear.execution.pipeline import run_study

    doc = yaml.safe_load(yaml.safe_dump(ROLLING))
    doc["integration"]["t_end"] = 12.0
    doc["cases"] = [{**doc["cases"][0], "name": name} for name in ("a", "b")]
    study = tmp_path / "two.yaml"
    study.write_text(yaml.safe_dump(doc))
    seen = Seen()
    pooled = run_study(study, tmp_path / "pooled.h5", workers=2, progress=seen)
    alone = run_study(study, tmp_path / "alone.h5", workers=1)
    assert len(seen.calls) >= 2
    t = np.array([c[0] for c in seen.calls])
    assert ((t >= 0) & (t < 12.0)).all() and t.max() > 0 and all(c[1] == 12.0 for c in seen.calls)
    assert all(3700 < c[2] <= 3770 for c in seen.calls if c[0] > 0)
    with h5py.File(pooled) as p, h5py.File(alone) as a:
        for name in ("a", "b"):
            assert np.array_equal(
                p["cases"][name]["spin_speed"][()], a["cases"][name]["spin_speed"][()]
            )
