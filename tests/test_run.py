"""End to end: ``auxbear run`` / ``show`` on small studies, the HDF5 layout, xarray access,
worker-count independence, divergence handling and bad input at the command line."""

import json
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

from tests.helpers import SHOW_JSON_KEYS

STUDY = textwrap.dedent(
    """
    name: small
    integration: {method: rk4, dt: 2.0e-6, t_end: 0.02, save_every: 10}
    metrics: {final_window: 0.005}
    cases:
      - name: bounce
        initial: {V: 0.3, beta_deg: -135}
      - name: crash
        initial: {V: 100.0, beta_deg: 180}
      - name: damped
        initial: {V: 0.3, beta_deg: 135}
        events:
          - {t: 0.0, set: {mount.damping: 17500}}
    sweep:
      initial.V: [0.2, 0.3]
    """
)


def auxbear(*args, check=True):
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", *map(str, args)], capture_output=True, text=True
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"auxbear {args} failed ({proc.returncode}): {proc.stderr}")
    return proc


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("runs")
    study = d / "small.yaml"
    # V is swept, so the fixed V of "crash" is overridden: make it crash by speed instead
    study.write_text(
        STUDY.replace("initial.V: [0.2, 0.3]", "initial.beta_deg: [135, 180]").replace(
            "{V: 100.0, beta_deg: 180}", "{V: 100.0, beta_deg: 0}"
        )
    )
    one, two = d / "j1.h5", d / "j2.h5"
    auxbear("run", study, "-o", one, "-j", 1, "-q")
    auxbear("run", study, "-o", two, "-j", 2, "-q")
    return study, one, two


def test_file_layout_and_provenance(runs):
    study, one, _ = runs
    with h5py.File(one, "r") as h5:
        assert h5.attrs["file_kind"] == "run"
        assert h5.attrs["study_yaml"] == study.read_text()
        assert h5.attrs["auxbear_version"]
        assert h5.attrs["git_commit"]
        from auxbear.store.provenance import FORMAT_VERSION

        assert (
            h5.attrs["format_version"] == FORMAT_VERSION
        )  # the layout docs/guide/results-files.md documents
        names = list(h5["cases"])
        assert len(names) == 6
        g = h5["cases/bounce[beta_deg=135]"]
        n = g["t"].shape[0]
        assert n == 0.02 / 2e-6 / 10 + 1
        assert g["rotor"].shape == (n, 2) and g["bearing"].shape == (n, 2)
        assert g["contact_force"].shape == (n,)
        assert {g[k].attrs["units"] for k in ("t", "rotor", "bearing", "contact_force")} == {
            "s",
            "m",
            "N",
        }
        units = json.loads(g.attrs["units"])
        assert units["peak_contact_force"] == "N" and units["sync_amplitude"] == "m"
        params = json.loads(g.attrs["parameters"])
        assert params["rotor"]["mass"] == 4.25
        assert params["derived"]["magnetic_bearing"]["K_p"] > 0
        assert json.loads(g.attrs["swept"]) == {"initial.beta_deg": 135.0}


def test_opens_in_xarray(runs):
    xr = pytest.importorskip("xarray")
    _, one, _ = runs
    ds = xr.open_dataset(one, engine="h5netcdf", group="cases/bounce[beta_deg=135]")
    assert ds["rotor"].dims == ("t", "xy")
    assert list(ds["xy"].values.astype(str)) == ["x", "y"]
    assert ds["t"].attrs["units"] == "s"
    # a 5 ms final window is under one revolution: the classifier will not guess
    assert ds.attrs["outcome"] == "unresolved"
    assert "revolutions" in ds.attrs["outcome_reason"]
    with h5py.File(one, "r") as h5:
        np.testing.assert_array_equal(
            ds["rotor"].values, h5["cases/bounce[beta_deg=135]/rotor"][()]
        )
    ds.close()


def test_identical_for_one_and_two_workers(runs):
    _, one, two = runs
    with h5py.File(one, "r") as a, h5py.File(two, "r") as b:
        assert sorted(a["cases"]) == sorted(b["cases"])
        for name in a["cases"]:
            ga, gb = a["cases"][name], b["cases"][name]
            for ds in ("t", "rotor", "bearing", "contact_force"):
                np.testing.assert_array_equal(ga[ds][()], gb[ds][()])
            for key, value in ga.attrs.items():
                other = gb.attrs[key]
                if isinstance(value, float) and np.isnan(value):
                    assert np.isnan(other)
                else:
                    assert value == other, key


def test_diverging_case_is_recorded_and_the_study_goes_on(runs):
    _, one, _ = runs
    records = json.loads(auxbear("show", one, "--json").stdout)
    by_name = {r["case"]: r for r in records}
    crash = by_name["crash[beta_deg=135]"]
    assert crash["outcome"] == "diverged"
    assert crash["status"] == "contact_law_limit"
    assert "delta*" in crash["status_reason"]
    others = [r for r in records if not r["case"].startswith("crash")]
    assert len(others) == 4 and all(r["outcome"] != "diverged" for r in others)


def test_show_json_keys(runs):
    _, one, _ = runs
    records = json.loads(auxbear("show", one, "--json").stdout)
    assert [r["case"] for r in records][:2] == ["bounce[beta_deg=135]", "bounce[beta_deg=180]"]
    for r in records:
        assert set(SHOW_JSON_KEYS) <= set(r)
        assert set(r["parameters"]) == {"initial.beta_deg"}
    table = auxbear("show", one).stdout
    assert "bounce[beta_deg=135]" in table and "diverged" in table


def test_bad_study_at_the_command_line_writes_nothing(tmp_path):
    study = tmp_path / "bad.yaml"
    study.write_text(STUDY.replace("beta_deg: -135", "beta_dg: -135"))
    out = tmp_path / "out.h5"
    proc = auxbear("run", study, "-o", out, check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "did you mean 'beta_deg'" in lines[0]
    assert not out.exists() and not list(tmp_path.glob("*.partial"))


def test_existing_output_is_not_overwritten_without_force(runs, tmp_path):
    study, one, _ = runs
    target = tmp_path / "keep.h5"
    target.write_bytes(one.read_bytes())
    before = target.read_bytes()
    proc = auxbear("run", study, "-o", target, "-q", check=False)
    assert proc.returncode == 2 and "--force" in proc.stderr
    assert target.read_bytes() == before


@pytest.mark.parametrize("content", [None, b"not hdf5 at all"])
def test_show_on_missing_or_unreadable_file(tmp_path, content):
    path = tmp_path / "x.h5"
    if content is not None:
        path.write_bytes(content)
    proc = auxbear("show", path, check=False)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1


def test_help_does_not_import_numba_or_the_report_libraries():
    code = (
        "import sys, runpy\n"
        "sys.argv = ['auxbear', '--help']\n"
        "try:\n    runpy.run_module('auxbear', run_name='__main__')\n"
        "except SystemExit:\n    pass\n"
        "print([m in sys.modules for m in ('numba', 'matplotlib', 'h5py', 'plotly', 'playwright')])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    assert out.strip().splitlines()[-1] == "[False, False, False, False, False]"


def test_report_and_figures(runs, tmp_path):
    _, one, _ = runs
    auxbear("report", one, "-o", tmp_path / "rep")
    assert len(list((tmp_path / "rep").glob("*.png"))) == 6
    auxbear("figure", 4, one, "-o", tmp_path / "f4.png", "--case", "bounce[beta_deg=135]")
    assert (tmp_path / "f4.png").stat().st_size > 10_000
    proc = auxbear("figure", 4, one, "-o", tmp_path / "x.png", "--case", "nope", check=False)
    assert proc.returncode == 2 and "no case 'nope'" in proc.stderr
