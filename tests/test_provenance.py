"""Every documented attribute, read back from the file each command writes, and the
``integration`` record checked against what the kernel did (its step count)."""

import json
import subprocess
import sys
import textwrap

import h5py
import pytest

from auxbear.analysis.metrics import METRIC_UNITS

ROOT = {  # docs/guide/results-files.md: at the root of every file auxbear writes
    "file_kind", "format_version", "study_name", "study_yaml", "auxbear_version",
    "git_commit", "created_utc", "python_version", "numpy_version", "numba_version",
    "h5py_version",
}  # fmt: skip
CASE = {"units", "parameters", "swept", "definition", "integration", "index"}
INTEGRATION = {
    "method", "dt", "dt_meaning", "rtol", "atol", "early_exit", "horizon", "asymptotic_limit",
    "t_end", "save_every", "final_window_start",
}  # fmt: skip
MAP_ROOT = {"base_case", "axes", "refine_levels", "simulated_count", "grid_count", "integration"}


def auxbear(*args):
    proc = subprocess.run([sys.executable, "-m", "auxbear", *map(str, args)], capture_output=True,
                          text=True)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return proc


def study(tmp_path, integration: str, name: str) -> str:
    path = tmp_path / f"{name}.yaml"
    path.write_text(
        textwrap.dedent(f"""\
        name: {name}
        integration: {integration}
        metrics: {{final_window: 0.01}}
        cases:
          - name: recovers
            initial: {{V: 0.1, beta_deg: -135}}
        """)
    )
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("prov")
    rk4 = study(d, "{method: rk4, dt: 2.0e-6, t_end: 0.03, save_every: 10}", "rk4")
    default = study(d, "{t_end: 0.03}", "default")
    out = {"rk4": d / "rk4.h5", "default": d / "default.h5", "map": d / "map.h5",
           "map_rk4": d / "map-rk4.h5", "orbit": d / "orbit.h5", "branch": d / "branch.h5"}  # fmt: skip
    auxbear("run", rk4, "-o", out["rk4"], "-q")
    auxbear("run", default, "-o", out["default"], "-q")
    auxbear("map", "--beta-range", "-180:90:4", "--v-range", "0.1:0.1:1", "--t-end", "0.06",
            "--refine", "0", "-o", out["map"], "-q")  # fmt: skip
    auxbear("map", "--beta-range", "-180:90:4", "--v-range", "0.1:0.1:1", "--t-end", "0.06",
            "--refine", "0", "--method", "rk4", "-o", out["map_rk4"], "-q")  # fmt: skip
    auxbear("orbit", "studies/paper-fig4.yaml", "-o", out["orbit"])
    auxbear("continue", "studies/paper-fig4.yaml", "--param", "magnetic_bearing.w_I=10:9",
            "--max-points", "3", "-o", out["branch"])  # fmt: skip
    return out


def root_attrs(path) -> dict:
    with h5py.File(path, "r") as h5:
        return dict(h5.attrs)


def only_case(path) -> dict:
    with h5py.File(path, "r") as h5:
        (g,) = h5["cases"].values()
        return dict(g.attrs)


@pytest.mark.parametrize("kind", ["rk4", "default", "map", "map_rk4", "orbit", "branch"])
def test_root_attributes_of_every_file(files, kind):
    attrs = root_attrs(files[kind])
    assert ROOT <= set(attrs), ROOT - set(attrs)
    from auxbear.store.provenance import FORMAT_VERSION

    assert attrs["format_version"] == FORMAT_VERSION
    assert attrs["file_kind"] == {"rk4": "run", "default": "run"}.get(kind, kind.split("_")[0])


@pytest.mark.parametrize("kind", ["rk4", "default"])
def test_case_attributes_of_run_files(files, kind):
    attrs = only_case(files[kind])
    assert CASE <= set(attrs), CASE - set(attrs)
    assert set(METRIC_UNITS) - {"unbalance_phase_estimate_deg",
                                "unbalance_phase_estimate_std_deg"} <= set(attrs)  # fmt: skip
    assert INTEGRATION <= set(json.loads(attrs["integration"]))


def test_rk4_run_records_rk4_and_took_its_steps(files):
    attrs = only_case(files["rk4"])
    integ = json.loads(attrs["integration"])
    assert integ["method"] == "rk4" and integ["dt"] == 2e-6 and integ["dt_meaning"] == "step"
    assert integ["rtol"] is None and integ["atol"] is None and integ["early_exit"] is False
    assert attrs["integration_steps"] == round(0.03 / 2e-6)  # every fixed step, no early exit


def test_study_without_a_method_runs_and_records_the_fast_path(files):
    attrs = only_case(files["default"])
    integ = json.loads(attrs["integration"])
    assert integ["method"] == "auto" and integ["dt"] == 2e-5
    assert integ["dt_meaning"] == "sampling interval"
    assert integ["rtol"] == 1e-6 and integ["atol"] == 1e-6  # atol defaults to rtol (scaled)
    assert integ["save_every"] == 1 and integ["horizon"] == "asymptotic"
    # an adaptive method: far fewer steps than RK4's 15,000 at 2 us over the same 30 ms
    assert 0 < attrs["integration_steps"] < 0.2 * round(0.03 / 2e-6)
    with h5py.File(files["default"], "r") as h5:
        (g,) = h5["cases"].values()
        assert g["t"][1] - g["t"][0] == pytest.approx(2e-5)  # rows at the sampling interval


def test_map_files_record_the_integration_as_run(files):
    fast = root_attrs(files["map"])
    assert MAP_ROOT <= set(fast), MAP_ROOT - set(fast)
    integ = json.loads(fast["integration"])
    assert INTEGRATION <= set(integ)
    assert (integ["method"], integ["dt"], integ["early_exit"]) == ("auto", 2e-5, True)
    assert integ["t_end"] == 0.06  # the command-line override, as run
    rk4 = json.loads(root_attrs(files["map_rk4"])["integration"])
    # --method rk4 without --dt: RK4's own default step, not the base's sampling interval
    assert (rk4["method"], rk4["dt"], rk4["rtol"]) == ("rk4", 2e-6, None)
    assert root_attrs(files["map_rk4"])["simulated_count"] == 4  # --refine 0: every cell
