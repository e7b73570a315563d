"""Rotor descriptions through the commands and files a user meets: system files, ``auxbear
modes``, run and map files (h5py, xarray), ``show`` per bearing and the report's Campbell
diagram."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from auxbear.cli import app
from auxbear.model.linear import unbalance_response
from auxbear.model.system import System
from auxbear.rotors.campbell import paper_description
from auxbear.rotors.linearised import unbalance_orbits
from auxbear.rotors.model import station_model

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def rigid_study(tmp_path):
    """The repository's rigid rotor study, shortened, beside a copy of its system file."""
    (tmp_path / "systems").mkdir()
    shutil.copy(ROOT / "studies/systems/rigid-two-bearing.yaml", tmp_path / "systems")
    doc = yaml.safe_load((ROOT / "studies/rigid-conical.yaml").read_text())
    doc["integration"]["t_end"] = 0.06
    doc["metrics"] = {"final_window": 0.03}
    path = tmp_path / "rigid.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_point_description_unbalance_orbit_is_the_paper_closed_form():
    """The linearised multi-station model's steady orbit at the one station equals
    ``model.linear``'s analytic X = m e Omega^2 / (k_i K_p - k_s - m Omega^2 + i ...)."""
    orbit = unbalance_orbits(station_model(paper_description(System())))
    assert orbit[0] == pytest.approx(abs(unbalance_response(System())), rel=1e-10)


def test_run_file_holds_every_bearing_and_opens_in_xarray(rigid_study, tmp_path):
    out = tmp_path / "r.h5"
    res = invoke("run", rigid_study, "-o", out)
    assert res.exit_code == 0, res.output
    with h5py.File(out) as h5:
        g = h5["cases/conical"]
        assert g["station_rotor"].shape[1:] == (2, 2)
        assert [s.decode() for s in g["station"][()]] == ["A", "B"]
        # the one-station datasets are the first bearing's
        assert np.array_equal(g["rotor"][()], g["station_rotor"][:, 0, :])
        params = json.loads(g.attrs["parameters"])
        assert params["rotor"]["kind"] == "rigid"
        assert params["derived"]["reduction"]["coordinates"] == 4
        assert [m["mass_share"] for m in params["derived"]["magnetic_bearings"]] == pytest.approx(
            [4.25, 4.25]
        )
        assert g.attrs["A.outcome"] and g.attrs["governing_bearing"] in ("A", "B")
    xr = pytest.importorskip("xarray")
    ds = xr.open_dataset(out, engine="h5netcdf", group="cases/conical")
    assert ds["station_contact_force"].dims == ("t", "station")
    assert list(ds["station"].values.astype(str)) == ["A", "B"]
    shown = invoke("show", out)
    assert "per auxiliary bearing" in shown.output
    records = json.loads(invoke("show", out, "--json").output)
    assert {"A.outcome", "B.peak_contact_force"} <= set(records[0])


def test_report_draws_the_campbell_diagram(rigid_study, tmp_path):
    out = tmp_path / "r.h5"
    assert invoke("run", rigid_study, "-o", out).exit_code == 0
    res = invoke("report", out, "-o", tmp_path / "figs")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "figs" / "r-campbell.png").stat().st_size > 10_000


def test_map_over_a_rotor_description(rigid_study, tmp_path):
    out = tmp_path / "m.h5"
    res = invoke("map", "--base", rigid_study, "--case", "conical", "--beta-range", "-180:90:4",
                 "--v-range", "0.1:0.3:2", "--refine", "0", "-o", out, "-j", "1")  # fmt: skip
    assert res.exit_code == 0, res.output
    with h5py.File(out) as h5:
        assert h5["map/simulated"][()].all()
        assert h5["map/class"].shape == (4, 2)
        # each bearing's grids: the governing bearing's equal the case's
        a, b = h5["map/A.peak_contact_force"][()], h5["map/B.peak_contact_force"][()]
        assert np.array_equal(np.maximum(a, b), h5["map/peak_contact_force"][()])
        assert h5["map/A.final_contact_fraction"].attrs["units"] == "1"


def test_modes_json_has_one_object_per_mode_and_speed():
    path = ROOT / "studies/systems/rigid-two-bearing.yaml"
    res = invoke("modes", path, "--speed-range", "0:2000:3", "--json")
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)
    assert {tuple(sorted(r)) for r in rows} == {
        ("damping_ratio", "frequency_hz", "kept_share", "largest_real_part", "mode", "speed",
         "stable", "static_correction", "whirl")
    }  # fmt: skip
    # a rigid rotor has no static correction: every root is a mode
    assert all(r["kept_share"] == 1.0 and r["static_correction"] is False for r in rows)
    assert sorted({r["speed"] for r in rows}) == [0.0, 1000.0, 2000.0]
    at_speed = [r for r in rows if r["speed"] == 2000.0]
    # the conical pair splits: forward above backward, both between the rigid-body bounds
    fwd = max(r["frequency_hz"] for r in at_speed if r["whirl"] == "forward")
    bwd = [r["frequency_hz"] for r in at_speed if r["whirl"] == "backward"]
    assert fwd > max(bwd)


def test_modes_of_the_paper_study_and_free_free():
    res = invoke("modes", ROOT / "studies/paper-fig4.yaml", "--json")
    rows = json.loads(res.output)
    # the paper's levitated rotor: one forward and one backward mode near w_n = 440 rad/s
    assert sorted(r["whirl"] for r in rows) == ["backward", "forward"]
    assert all(abs(2 * math.pi * r["frequency_hz"] - 440) < 10 for r in rows)
    free = invoke("modes", ROOT / "studies/systems/flexible-shaft.yaml", "--free-free",
                  "--speed-range", "0:0:1", "--json")  # fmt: skip
    # at rest the rigid-body modes are left out: the first is bending (spinning, the free
    # rotor's nutation comes first); the note on the static-correction roots left out goes
    # to stderr, beside the JSON
    assert json.loads(free.stdout)[0]["frequency_hz"] > 100
    assert "static correction" in free.stderr


@pytest.mark.parametrize("bad", ["0:100", "a:b:c", "-5:10:3"])
def test_modes_bad_speed_range_is_one_line(bad):
    res = invoke("modes", ROOT / "studies/paper-fig4.yaml", "--speed-range", bad)
    assert res.exit_code != 0
    assert "--speed-range" in res.output and res.output.strip().count("\n") == 0


def test_missing_system_file_is_one_line(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: s\nsystem: nowhere.yaml\nintegration: {method: rk4, t_end: 0.1}\n"
                    "cases: [{name: c}]\n")  # fmt: skip
    res = invoke("run", path, "-o", tmp_path / "o.h5")
    assert res.exit_code != 0 and "nowhere.yaml" in res.output
    assert not (tmp_path / "o.h5").exists()


def test_sweep_of_one_bearing_orbit_by_name():
    from auxbear.study import load_study

    loaded = load_study(ROOT / "studies/rigid-recovery-base.yaml")
    raw = loaded.raw
    raw["sweep"] = {"actuation.B.phase_deg": [0.0, 90.0]}
    raw["cases"] = [c for c in raw["cases"] if c["name"] == "both-bearings"]
    from auxbear.study import load_study_text

    cases = load_study_text(
        yaml.safe_dump(raw), str(ROOT / "studies/rigid-recovery-base.yaml")
    ).cases()
    rows = [c.stations.actuation for c in cases]
    # bearing A's orbit unchanged; bearing B's turned by 90 deg
    assert np.allclose(rows[0][0], rows[1][0])
    a0, a1 = complex(*rows[0][1][0, :2]), complex(*rows[1][1][0, :2])
    assert np.angle(a1 / a0, deg=True) == pytest.approx(90.0)


@pytest.mark.slow
def test_refined_rotor_map_equals_the_full_grid(rigid_study, tmp_path):
    """Refinement fills cells between neighbours of one class; on the rigid rotor's conical
    map it must give the full grid's classes (measured on make figures' maps too: 0 of 360
    cells differ on the rigid rotor's, 0 of 240 on the flexible rotor's cylindrical map)."""
    grids = {}
    for levels in ("0", "2"):
        out = tmp_path / f"m{levels}.h5"
        res = invoke("map", "--base", rigid_study, "--case", "conical", "--beta-range",
                     "-180:160:18", "--v-range", "0.05:0.5:6", "--refine", levels, "-o", out,
                     "-j", "2")  # fmt: skip
        assert res.exit_code == 0, res.output
        with h5py.File(out) as h5:
            grids[levels] = (h5["map/class"][()], int(h5.attrs["simulated_count"]))
    assert grids["2"][1] < grids["0"][1]  # refinement saved runs ...
    assert np.array_equal(grids["2"][0], grids["0"][0])  # ... and changed no class


def test_a_map_cell_reruns_from_the_stored_study_anywhere(rigid_study, tmp_path, monkeypatch):
    """The study's system file is inlined as loaded: a map's cell reruns from the file
    alone, from another folder, and equals the map's own trajectory."""
    out = tmp_path / "m.h5"
    res = invoke("map", "--base", rigid_study, "--case", "conical", "--beta-range", "-180:90:4",
                 "--v-range", "0.1:0.3:2", "--refine", "0", "-o", out, "-j", "1",
                 "--keep-histories")  # fmt: skip
    assert res.exit_code == 0, res.output
    with h5py.File(out) as h5:
        assert "inlined as loaded" in h5.attrs["study_yaml"]
        name = sorted(h5["cases"])[0]
        index = int(h5["cases"][name].attrs["index"])
        mapped = h5["cases"][name]["station_rotor"][()]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    res = invoke("cell", out, "--index", index, "-o", "cell.h5")
    assert res.exit_code == 0, res.output
    with h5py.File(elsewhere / "cell.h5") as h5:
        (group,) = h5["cases"].values()
        assert np.array_equal(group["station_rotor"][()], mapped)


def test_resume_sees_a_changed_system_file(rigid_study):
    from auxbear.study import load_study

    before = load_study(rigid_study).raw
    system = rigid_study.parent / "systems/rigid-two-bearing.yaml"
    system.write_text(system.read_text().replace("mass: 8.5", "mass: 9.0"))
    after = load_study(rigid_study).raw
    assert before["system"] != after["system"]  # the identity hashes raw


def test_overall_metrics_span_both_bearings(rigid_study, tmp_path):
    out = tmp_path / "r.h5"
    assert invoke("run", rigid_study, "-o", out).exit_code == 0
    with h5py.File(out) as h5:
        a = h5["cases/conical"].attrs
        assert a["contact_events"] == a["A.contact_events"] + a["B.contact_events"]
        assert a["last_contact_time"] == max(a["A.last_contact_time"], a["B.last_contact_time"])
        assert a["peak_contact_force"] == max(a["A.peak_contact_force"], a["B.peak_contact_force"])


@pytest.mark.parametrize(
    "change, message",
    [
        ({"rotor": {"kind": "ross", "file": "missing.toml"}}, "missing.toml"),
        ({"magnetic_bearings": [{"name": "A", "position": 0.05, "gains": {"K_p": 1.0}}]}, "K_d"),
    ],
)
def test_bad_system_files_are_one_line_errors(tmp_path, change, message):
    system = yaml.safe_load((ROOT / "studies/systems/rigid-two-bearing.yaml").read_text())
    system.update(change)
    (tmp_path / "sys.yaml").write_text(yaml.safe_dump(system))
    res = invoke("modes", tmp_path / "sys.yaml")
    assert res.exit_code != 0 and message in res.output, res.output
    assert res.output.strip().count("\n") == 0


def test_small_clearances_and_gains_by_path():
    """A magnetic bearing tighter than Table 1's ring is valid when its own rings are
    tighter still; explicit gains can be set by path."""
    from auxbear.study import load_study_text

    system = yaml.safe_load((ROOT / "studies/systems/rigid-two-bearing.yaml").read_text())
    for mb in system["magnetic_bearings"]:
        mb["clearance"] = 4e-4
    for ab in system["auxiliary_bearings"]:
        ab["bearing"] = {"clearance": 2.5e-4}
    doc = {"name": "s", "system": system, "integration": {"method": "rk4", "t_end": 0.1},
           "parameters": {"magnetic_bearings": {"A.gains": {"K_p": 2.0e4, "K_d": 2.0, "K_i": 1.0e5}}},
           "cases": [{"name": "c", "initial": {"V": 0.1, "beta_deg": 0}}]}  # fmt: skip
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    gains = case.stations.model.gains
    assert (gains[0].K_p, gains[0].K_d, gains[0].K_i) == (2.0e4, 2.0, 1.0e5)
    assert gains[1].K_p != 2.0e4  # B keeps the rule


def test_a_description_is_classed_at_the_horizon_its_study_asks_for():
    """The asymptotic horizon (the default) is every rotor's: a description's run records
    the horizon asked for, and says nothing about it."""
    from auxbear.api import run
    from auxbear.execution.progress import Progress

    class Notes(Progress):
        def __init__(self):
            self.lines = []

        def note(self, message):
            self.lines.append(message)

    system = yaml.safe_load((ROOT / "studies/systems/rigid-two-bearing.yaml").read_text())
    for horizon in ("asymptotic", "t_end"):
        doc = {"name": "h", "system": system, "cases": [{"name": "c", "initial": {"V": 0.1, "beta_deg": 0}}],
               "integration": {"method": "auto", "t_end": 0.02, "horizon": horizon},
               "metrics": {"final_window": 0.01}}  # fmt: skip
        notes = Notes()
        res = run(doc, workers=1, progress=notes)
        assert not [x for x in notes.lines if "horizon" in x]
        assert res["c"].metrics["horizon"] == horizon


def test_estimate_phase_on_a_description_gives_every_bearing(tmp_path):
    """``auxbear estimate-phase --base`` on a description: one estimate per auxiliary
    bearing, each near the true phase (0 here) within the linear model's bias on this
    rotor (measured 0.12 and 0.46 deg noise-free: its 0.49 c_r orbit)."""
    import re

    (tmp_path / "systems").mkdir()
    shutil.copy(ROOT / "studies/systems/rigid-two-bearing.yaml", tmp_path / "systems")
    shutil.copy(ROOT / "studies/rigid-conical.yaml", tmp_path / "s.yaml")
    res = invoke("estimate-phase", "--base", tmp_path / "s.yaml")
    assert res.exit_code == 0, res.output
    found = re.findall(r"bearing (\w+): unbalance phase estimate (-?[\d.]+) deg", res.output)
    assert [name for name, _ in found] == ["A", "B"]
    assert all(abs(float(value)) < 1.0 for _, value in found)
