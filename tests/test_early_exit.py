"""Early exit must not change any class: on a grid of disturbances (and damping changes),
stopping once the detector says the class is settled gives the classes of running to t_end."""

import h5py
import numpy as np
import pytest

from auxbear.execution.simulate import simulate
from auxbear.study import load_study_text

pytestmark = pytest.mark.slow

GRID = """
name: early
integration: {{method: {method}, dt: {dt}, t_end: 0.2, save_every: 100, early_exit: {ee}, horizon: t_end}}
cases:
  - name: plain
    initial: {{V: 0.3, beta_deg: 135}}
  - name: damped-late
    initial: {{V: 0.3, beta_deg: 135}}
    events:
      - {{t: 0.05, set: {{mount.damping: 17500}}}}
sweep:
  initial.beta_deg: {{start: -180, stop: 160, num: 18}}
  initial.V: [0.15, 0.3, 0.5]
"""


@pytest.mark.parametrize(
    "method, dt", [("rk4", 2e-6), ("dopri5", 2e-5), ("adams", 2e-5), ("auto", 2e-5)]
)
def test_early_exit_gives_the_same_classes(method, dt):
    full = load_study_text(GRID.format(method=method, dt=dt, ee="false"), "g").cases()
    early = load_study_text(GRID.format(method=method, dt=dt, ee="true"), "g").cases()
    exits = 0
    for a, b in zip(full, early, strict=True):
        ra, rb = simulate(a), simulate(b)
        assert (ra.metrics["outcome"], ra.metrics["whirl"]) == (
            rb.metrics["outcome"],
            rb.metrics["whirl"],
        ), a.name
        if not np.isnan(rb.metrics["early_exit_time"]):
            exits += 1
            assert rb.t[-1] < 0.2 and rb.metrics["early_exit_reason"]
            if rb.metrics["outcome"] in ("persistent_rub", "transient_rub"):
                assert rb.metrics["final_mean_contact_force"] == pytest.approx(
                    ra.metrics["final_mean_contact_force"], rel=0.02
                )
    assert exits > len(full) // 2  # the detector does act on most of the grid


def test_early_exit_waits_for_the_last_mount_change():
    text = GRID.format(method="rk4", dt=2e-6, ee="true").split("sweep:")[0]
    case = load_study_text(text, "g").cases()[1]
    res = simulate(case)
    assert res.metrics["early_exit_time"] > 0.05 or np.isnan(res.metrics["early_exit_time"])


@pytest.fixture(scope="module")
def long_maps(tmp_path_factory):
    """A 10 x 10 beta x V map at t_end = 3 s (past the Figure 4 rub's end near 2.2 s): run
    to t_end, with the early exit, and at the asymptotic horizon from t_end = 0.2 s."""
    import subprocess
    import sys

    d = tmp_path_factory.mktemp("long")
    common = ["--beta-range", "-180:144:10", "--v-range", "0.1:0.5:10", "--method", "auto",
              "--dt", "2e-5", "-q", "-j", "2"]  # fmt: skip
    runs = {
        "brute": ["--t-end", "3", "--refine", "0", "--horizon", "t_end", "--no-early-exit"],
        "early": ["--t-end", "3", "--refine", "0", "--horizon", "t_end", "--early-exit"],
        "asymptotic": ["--refine", "2", "--horizon", "asymptotic", "--early-exit"],
        "asymptotic-1": ["--refine", "2", "--horizon", "asymptotic", "--early-exit", "-j", "1"],
    }
    out = {}
    for name, extra in runs.items():
        path = d / f"{name}.h5"
        cmd = [sys.executable, "-m", "auxbear", "map", *common, *extra, "-o", str(path)]
        subprocess.run(cmd, check=True, capture_output=True)
        with h5py.File(path) as h5:
            out[name] = {k: h5["map"][k][()] for k in h5["map"] if h5["map"][k].ndim == 2}
    return out


def test_early_exit_gives_the_classes_of_running_to_a_long_t_end(long_maps):
    brute, early = long_maps["brute"], long_maps["early"]
    np.testing.assert_array_equal(early["class"], brute["class"])
    np.testing.assert_array_equal(early["whirl"], brute["whirl"])


def test_asymptotic_destinations_are_where_brute_force_ends(long_maps):
    from auxbear.analysis.classify import CLASS_CODES

    brute, asym = long_maps["brute"], long_maps["asymptotic"]
    np.testing.assert_array_equal(asym["destination"], brute["class"])
    transient = asym["class"] == CLASS_CODES["transient_rub"]
    assert transient.sum() >= 10  # the map does hold rubs at 0.2 s, all of them transient
    # the rubs' ends, from the orbits' manifold or integrated on, against brute force
    ends = asym["rub_end_time"][transient & (asym["simulated"] == 1)]
    brute_ends = brute["last_contact_time"][transient & (asym["simulated"] == 1)]
    assert np.all(np.abs(ends - brute_ends) < 0.25)
    assert np.median(np.abs(ends - brute_ends)) < 0.06


def test_asymptotic_map_is_the_same_for_1_and_2_workers(long_maps):
    # the manifold cache is per worker: its canonical orbit makes the numbers agree
    a, b = long_maps["asymptotic"], long_maps["asymptotic-1"]
    assert sorted(a) == sorted(b)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
