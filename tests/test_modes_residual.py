"""``auxbear modes`` on a reduced shaft: the roots that the static correction (the reduction's
residual-flexibility vectors) adds are not modes of the shaft. They are told apart by the
share of each root's shape in the kept modes, left out by default (a note says how many)
and listed marked with ``--static-correction``; what is listed as a mode is the full
model's, root for root.

The shaft is the repository's flexible rotor (``studies/systems/flexible-shaft.yaml``: 16
Timoshenko elements once its stations split them, stepped 30 / 25 / 30 mm, a 6 kg disk)
with 6 bending modes kept: 22 coordinates (4 rigid-body, 12 bending, 6 static-correction
shapes) against the full model's 68 DOF."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from auxbear.cli import app
from auxbear.rotors import campbell as tables
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.model import station_model

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()
KEPT = 6
MODES = 4 + 2 * KEPT  # the levitated rigid-body modes and both planes of each bending mode
TOL = 0.01  # a reported mode within 1 % of the full model's root of the same rank
SPEEDS = "0:3000:4"


def shaft(reduction: dict, **magnet) -> dict:
    d = yaml.safe_load((ROOT / "studies/systems/flexible-shaft.yaml").read_text())
    d["rotor"]["reduction"] = {**reduction, "modal_damping": 0.005}
    for mb in d["magnetic_bearings"]:
        mb.update(magnet)
    return d


def write(tmp_path: Path, name: str, d: dict) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def by_speed(rows: list[dict]) -> dict[float, list[float]]:
    out: dict[float, list[float]] = {}
    for r in sorted(rows, key=lambda r: (r["speed"], r["frequency_hz"])):
        out.setdefault(r["speed"], []).append(r["frequency_hz"])
    return out


def modes_json(*args) -> list[dict]:
    res = runner.invoke(app, ["modes", *map(str, args), "--speed-range", SPEEDS, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("shafts")
    return (write(tmp, "reduced", shaft({"modes": KEPT})),
            write(tmp, "full", shaft({"method": "none"})))  # fmt: skip


def test_the_shaft_is_the_16_element_stepped_shaft_reduced_to_22_coordinates():
    red = station_model(RotorSystem.model_validate(shaft({"modes": KEPT})))
    full = station_model(RotorSystem.model_validate(shaft({"method": "none"})))
    assert len(red.physical.nodes) == 17 and full.size == 68
    assert (red.size, red.basis.kept_modes, red.basis.static_shapes) == (22, 2 * KEPT, 6)


def test_every_reported_mode_is_a_mode_of_the_full_model(files):
    """At every speed (gyroscopics split each pair) the modes listed are the full model's
    lowest ones, rank for rank, within 1 %; nothing is listed between or above them."""
    reduced, full = files
    red, ref = by_speed(modes_json(reduced)), by_speed(modes_json(full))
    assert sorted(red) == sorted(ref) == [0.0, 1000.0, 2000.0, 3000.0]
    for speed, f in red.items():
        assert len(f) == MODES, (speed, f)
        assert f == pytest.approx(ref[speed][:MODES], rel=TOL), speed


def test_the_marked_roots_are_the_static_corrections_and_match_no_mode(files):
    """``--static-correction`` lists every root: those marked are the ones that do not match
    the full model's root of their rank (measured: 6.1 kHz, 21 % above the next bending
    modes at 5.0 kHz, and 17.7 kHz where the full model has 8.1 kHz), and hold almost nothing
    of the kept modes (a share of 4e-4 at most)."""
    reduced, full = files
    rows = modes_json(reduced, "--static-correction")
    ref = by_speed(modes_json(full))
    for speed in ref:
        at = sorted((r for r in rows if r["speed"] == speed), key=lambda r: r["frequency_hz"])
        assert len(at) == MODES + 2 * 3
        for rank, r in enumerate(at):
            f_full = ref[speed][rank]
            matches = abs(r["frequency_hz"] - f_full) <= TOL * f_full
            assert r["static_correction"] is (not matches), (speed, rank, r, f_full)
            assert (r["mode"] is None) is r["static_correction"]
            assert (r["kept_share"] < 0.05) if r["static_correction"] else r["kept_share"] > 0.95


def test_gyroscopics_and_stiff_magnetic_bearings_couple_but_do_not_confuse():
    """Bearings 46 times stiffer (w_n 3000 rad/s instead of 440: they hold the shaft nearly
    like pins), up to 5000 rad/s: the roots mix kept and static-correction coordinates more
    (measured: the modes keep 0.999 of their shape in the kept modes, the static-correction
    roots 0.013 at most), and the split still leaves exactly the full model's modes (within
    6e-4)."""
    speeds = [0.0, 2500.0, 5000.0]
    stiff = {"w_n": 3000.0, "zeta": 0.1}
    red = RotorSystem.model_validate(shaft({"modes": KEPT}, **stiff))
    full = RotorSystem.model_validate(shaft({"method": "none"}, **stiff))
    got, ref = by_speed(tables.mode_table(red, speeds)), by_speed(tables.mode_table(full, speeds))
    every = tables.root_table(red, speeds)
    for speed in speeds:
        assert got[speed] == pytest.approx(ref[speed][: len(got[speed])], rel=TOL)
        assert len(got[speed]) == MODES
        marked = [r for r in every if r["speed"] == speed and r["static_correction"]]
        assert len(marked) == 6
        assert all(r["frequency_hz"] > 1.1 * ref[speed][MODES - 1] for r in marked)


def test_free_free_leaves_them_out_too(files):
    reduced, full = files
    res = runner.invoke(app, ["modes", str(reduced), "--free-free", "--speed-range", "0:0:1"])
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()[:1].isdigit()]
    # at rest the rigid-body modes are left out: the 12 bending roots
    assert len(lines) == 2 * KEPT
    assert "6 roots" in res.stdout and "static correction" in res.stdout


def test_the_table_says_what_it_left_out_and_marks_them_on_request(files, tmp_path):
    reduced, _ = files
    plain = runner.invoke(app, ["modes", str(reduced)])
    assert plain.exit_code == 0, plain.output
    rows = [ln for ln in plain.stdout.splitlines() if ln.strip()[:1].isdigit()]
    assert len(rows) == MODES
    assert max(float(ln.split()[2]) for ln in rows) < 3000  # nothing from the static correction
    note = plain.stdout.strip().splitlines()[-1]
    assert "6 roots" in note and "not modes of the shaft" in note and "--static-correction" in note
    png = tmp_path / "campbell.png"
    shown = runner.invoke(app, ["modes", str(reduced), "--static-correction", "--plot", png,
                                "--speed-range", "0:2000:3"])  # fmt: skip
    assert shown.exit_code == 0, shown.output
    marked = [ln for ln in shown.stdout.splitlines() if "static correction" in ln and ln[:1] == " "]
    assert len(marked) == 3 * 6 and all(ln.split()[1] == "-" for ln in marked)
    assert png.stat().st_size > 10_000


def test_json_stays_json_and_the_note_goes_to_stderr(files):
    reduced, _ = files
    res = runner.invoke(app, ["modes", str(reduced), "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert len(rows) == MODES and not any(r["static_correction"] for r in rows)
    assert "6 roots" in res.stderr


def test_a_rotor_without_static_correction_has_no_note():
    res = runner.invoke(app, ["modes", str(ROOT / "studies/systems/rigid-two-bearing.yaml")])
    assert res.exit_code == 0, res.output
    assert "static correction" not in res.output


def test_campbell_figure_draws_marked_roots_apart(tmp_path):
    """``campbell_figure`` puts a row marked ``static_correction`` in its own grey series."""
    import matplotlib.pyplot as plt

    from auxbear.report import campbell

    d = shaft({"modes": KEPT})
    rows = tables.root_table(RotorSystem.model_validate(d), [0.0, 1000.0])
    seen = {}
    real = plt.Axes.scatter

    def spy(self, x, y, *a, **k):
        seen[k.get("label")] = len(x)
        return real(self, x, y, *a, **k)

    plt.Axes.scatter = spy
    try:
        campbell.campbell_figure(rows, tmp_path / "c.png")
    finally:
        plt.Axes.scatter = real
    assert seen["static correction (not a mode)"] == 2 * 6
    assert seen["forward whirl"] + seen["backward whirl"] == 2 * MODES


def test_a_forward_whirl_veering_through_them_leaves_the_count_of_kept_modes():
    """The repository's shaft as it is (4 bending modes kept) run far past its speed: its
    highest forward whirl, stiffened by the spin, crosses the static-correction roots near
    10000 rad/s, and the two roots mix (each holds 0.5 to 0.8 of the kept modes). No more
    roots than the kept coordinates (4 rigid-body + 8 bending) are modes at any speed: the
    one with the larger share is."""
    d = yaml.safe_load((ROOT / "studies/systems/flexible-shaft.yaml").read_text())
    rows = tables.root_table(RotorSystem.model_validate(d), [250.0 * k for k in range(81)])
    for speed in {r["speed"] for r in rows}:
        at = [r for r in rows if r["speed"] == speed]
        assert sum(not r["static_correction"] for r in at) == 12, speed
        assert sum(r["static_correction"] for r in at) == 6, speed
    mixed = [r for r in rows if 0.5 <= r["kept_share"] < 0.9 and r["static_correction"]]
    assert mixed and all(9000 < r["speed"] < 12000 for r in mixed)
