"""Maps: axis syntax, the refinement planner, and small real maps (paper points, workers,
refined against full)."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from auxbear.errors import StudyError
from auxbear.execution.maps import (
    Axis,
    class_fractions,
    levels_for,
    parse_axis,
    parse_values,
    refine,
)
from tests.helpers import SHOW_JSON_KEYS
from tests.reference_refine import reference_refine


def test_range_syntax_includes_both_ends():
    assert parse_values("-180:175:72", "x")[0] == -180.0
    assert parse_values("-180:175:72", "x")[-1] == 175.0
    assert len(parse_values("-180:175:72", "x")) == 72
    assert parse_values("0.05:0.5:10", "x")[1] == pytest.approx(0.1)
    assert parse_values("1,2.5,4", "x") == (1.0, 2.5, 4.0)
    assert parse_axis("mount.damping=2500:20000:8") == Axis(
        "mount.damping", tuple(np.linspace(2500, 20000, 8))
    )


@pytest.mark.parametrize(
    "spec, message",
    [
        ("initial.beta_deg=1:2", "not a range"),
        ("initial.beta_deg=1:2:0", "not a range"),
        ("initial.beta_deg=a,b", "not a range"),
        ("beta=1:2:3", "must be <section>.<key>"),
        ("initial.beta_deg", "PATH=start:stop:num"),
    ],
)
def test_bad_axis_is_a_clean_error(spec, message):
    with pytest.raises(StudyError, match=message):
        parse_axis(spec)


def disk_labels(shape):
    """A known basin: a disk of one class (1) in a field of another (0), plus a band (2)."""
    i, j = np.indices(shape)
    inside = (i - 20) ** 2 + ((j - 8) * 2.0) ** 2 < 120
    band = (40 <= i) & (i <= 44)
    return np.where(inside, 1, np.where(band, 2, 0)).astype(np.int32)


def oracle(truth, calls=None):
    def sim(points):
        if calls is not None:
            calls.append(len(points))
        return truth[tuple(points.T)]

    return sim


@pytest.mark.parametrize("levels", [0, 1, 2, 3])
def test_refinement_reproduces_the_full_grid_with_fewer_simulations(levels):
    shape = (57, 17)
    truth = disk_labels(shape)
    calls = []
    labels, simulated = refine(shape, levels, oracle(truth, calls))
    np.testing.assert_array_equal(labels, truth)
    assert sum(calls) == simulated.sum()  # nothing simulated twice
    if levels == 0:
        assert simulated.sum() == 57 * 17
    else:
        assert simulated.sum() < 0.7 * 57 * 17


def test_refinement_in_one_dimension():
    truth = np.array([1 if 10 <= i <= 30 else 0 for i in range(50)], dtype=np.int32)
    labels, simulated = refine((50,), 3, oracle(truth))
    np.testing.assert_array_equal(labels, truth)
    assert simulated.sum() < 30


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("shape, levels", [((57, 17), 2), ((64, 33), 3), ((40,), 4), ((9, 130), 3)])
def test_vectorised_planner_equals_the_reference_planner(seed, shape, levels):
    """Same labels and the same simulated points as the point-by-point planner, on random
    basins (blobs of three classes, some smaller than a coarse cell: where refinement can
    miss them, both must miss them alike)."""
    rng = np.random.default_rng(seed)
    grid = np.indices(shape).reshape(len(shape), -1).T
    centres = rng.uniform(0, np.array(shape), size=(6, len(shape)))
    nearest = np.argmin(((grid[:, None, :] - centres[None]) ** 2).sum(-1), axis=1)
    truth = (nearest % 3).astype(np.int32).reshape(shape)
    labels, simulated = refine(shape, levels, oracle(truth))
    ref_labels, ref_simulated = reference_refine(
        shape, levels, lambda pts: {p: int(truth[p]) for p in pts}
    )
    np.testing.assert_array_equal(
        labels, np.vectorize(lambda *p: ref_labels[p])(*np.indices(shape))
    )
    assert set(map(tuple, np.argwhere(simulated))) == ref_simulated


def test_refinement_depth_fits_the_grid():
    from auxbear.execution.maps import level_points

    def coarse(n, levels):
        return len(level_points(n, 2**levels)) ** 2

    assert levels_for((72, 10)) == 2  # small grids: the validated default
    for n in (300, 1000, 3162):
        levels = levels_for((n, n))
        assert coarse(n, levels) <= 2500 < coarse(n, levels - 1)


def test_class_fractions_and_standard_error():
    p, err = class_fractions(np.array([0] * 30 + [1] * 10), 3)
    np.testing.assert_allclose(p, [0.75, 0.25, 0.0])
    np.testing.assert_allclose(err, np.sqrt(p * (1 - p) / 40))


def auxbear(*args, check=True):
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", *map(str, args)], capture_output=True, text=True
    )
    if check and proc.returncode != 0:
        raise AssertionError(proc.stderr)
    return proc


@pytest.mark.slow
def test_small_map_classifies_the_paper_points_for_1_and_2_workers(tmp_path):
    outs = []
    for j in (1, 2):
        out = tmp_path / f"m{j}.h5"
        auxbear(
            "map", "--beta-range", "-135:135:2", "--v-range", "0.3:0.3:1", "-o", out, "-j", j, "-q"
        )
        outs.append(out)
    recs = [json.loads(auxbear("show", o, "--cells", "--json").stdout) for o in outs]
    assert recs[0] == recs[1]
    by_beta = {r["parameters"]["initial.beta_deg"]: r for r in recs[0]}
    assert by_beta[-135.0]["outcome"] == "recovered"
    # the map's default horizon is asymptotic: the Figure 4 rub is transient and recovers
    assert (by_beta[135.0]["outcome"], by_beta[135.0]["whirl"]) == ("transient_rub", "forward")
    assert by_beta[135.0]["destination"] == "recovered"
    assert all(r["simulated"] for r in recs[0])
    with h5py.File(outs[0]) as a, h5py.File(outs[1]) as b:
        for name in ("class", "whirl", "final_mean_contact_force", "sync_phase_lag_deg"):
            np.testing.assert_array_equal(a["map"][name][()], b["map"][name][()])


@pytest.fixture(scope="module")
def full_and_refined(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps")
    base = d / "base.yaml"
    base.write_text(
        "name: quick\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.12, save_every: 5, horizon: t_end}\n"
        "metrics: {final_window: 0.04}\n"
        "cases:\n  - name: m\n    initial: {V: 0.3, beta_deg: 135}\n"
    )
    args = [
        "--beta-range",
        "-180:160:18",
        "--v-range",
        "0.1:0.5:5",
        "--base",
        base,
        "-q",
        "-j",
        "2",
    ]
    auxbear("map", *args, "--refine", "0", "-o", d / "full.h5")
    auxbear("map", *args, "--refine", "2", "-o", d / "refined.h5")
    return d / "full.h5", d / "refined.h5"


@pytest.mark.slow
def test_refined_and_full_maps_agree(full_and_refined):
    full, refined = full_and_refined
    with h5py.File(full) as a, h5py.File(refined) as b:
        np.testing.assert_array_equal(a["map/class"][()], b["map/class"][()])
        np.testing.assert_array_equal(a["map/whirl"][()], b["map/whirl"][()])
        assert b.attrs["simulated_count"] < a.attrs["simulated_count"] == 90
        sim = b["map/simulated"][()].astype(bool)
        # simulated cells carry the same metrics as in the full map; filled ones carry none
        np.testing.assert_array_equal(
            a["map/final_mean_contact_force"][()][sim], b["map/final_mean_contact_force"][()][sim]
        )
        assert np.all(np.isnan(b["map/peak_contact_force"][()][~sim]))


@pytest.mark.slow
def test_map_file_reads_as_xarray_and_shows_every_cell(full_and_refined):
    xr = pytest.importorskip("xarray")
    _, refined = full_and_refined
    ds = xr.open_dataset(refined, engine="h5netcdf", group="map")
    assert ds["class"].dims == ("initial.beta_deg", "initial.V")
    assert ds["class"].shape == (18, 5)
    assert ds["class_fraction"].sum() == pytest.approx(1.0)
    assert "persistent_rub" in ds["class"].attrs["flag_meanings"]
    assert ds["trapped_fraction_along_initial.V"].dims == ("initial.V",)
    ds.close()
    recs = json.loads(auxbear("show", refined, "--cells", "--json").stdout)
    assert len(recs) == 90
    # without --cells, a summary whose fractions are the cells' own counts
    summary = json.loads(auxbear("show", refined, "--json").stdout)
    assert (summary["grid_count"], summary["simulated_count"]) == (
        90,
        sum(r["simulated"] for r in recs),
    )
    for name, f in summary["class_fraction"].items():
        assert f["fraction"] == pytest.approx(sum(r["outcome"] == name for r in recs) / 90)
    assert summary["integration"]["method"] == "rk4"  # as the base study names it
    assert "class fractions:" in auxbear("show", refined).stdout
    assert {r["simulated"] for r in recs} == {True, False}
    filled = next(r for r in recs if not r["simulated"])
    assert filled["outcome"] and filled["peak_contact_force"] is None
    assert set(recs[0]["parameters"]) == {"initial.beta_deg", "initial.V"}
    assert set(SHOW_JSON_KEYS) <= set(recs[0])


@pytest.mark.slow
def test_map_report_writes_the_basin_figure(full_and_refined, tmp_path):
    _, refined = full_and_refined
    auxbear("report", refined, "-o", tmp_path)
    assert (tmp_path / "refined-basin.png").stat().st_size > 10_000


def test_map_rejects_three_axes(tmp_path):
    proc = auxbear(
        "map",
        "--beta-range",
        "0:1:2",
        "--v-range",
        "0.1:0.2:2",
        "--axis",
        "mount.damping=2500,5000",
        "-o",
        tmp_path / "x.h5",
        check=False,
    )
    assert proc.returncode == 2 and "one or two axes" in proc.stderr
    assert not (tmp_path / "x.h5").exists()


def test_show_cells_into_a_closed_pipe_is_not_a_damaged_file(full_and_refined):
    _, refined = full_and_refined
    cmd = f"{sys.executable} -m auxbear show {refined} --cells --json | head -c 100 >/dev/null"
    proc = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True)
    assert "damaged" not in proc.stderr, proc.stderr


def test_a_map_with_cells_without_a_destination_keeps_its_destination_grid(tmp_path):
    """A supervised or unresolved rub has no destination: its cell is -1, the grid and the
    fractions over the other cells stay (they were dropped whole before)."""
    import auxbear
    from auxbear.report.basin import basin_figure
    from auxbear.store.mapfile import GRID_METRICS, map_records, pack_label, write_map

    axes = [Axis("initial.beta_deg", (0.0, 90.0)), Axis("initial.V", (0.1, 0.2, 0.3))]
    cells = {
        0: {"outcome": "recovered", "whirl": "", "destination": "recovered"},
        1: {"outcome": "no_contact", "whirl": "", "destination": "no_contact"},
        2: {"outcome": "transient_rub", "whirl": "forward", "destination": "recovered"},
        3: {"outcome": "persistent_rub", "whirl": "forward", "destination": ""},  # supervised
        4: {"outcome": "recovered", "whirl": "", "destination": "recovered"},
        5: {"outcome": "recovered", "whirl": "", "destination": "recovered"},
    }
    records = {f: {**a, **dict.fromkeys(GRID_METRICS, 1.0)} for f, a in cells.items()}
    labels = np.array([pack_label(records[f]) for f in range(6)], dtype=np.int32).reshape(2, 3)
    path = tmp_path / "m.h5"
    with h5py.File(path, "w") as h5:
        h5.attrs.update({"file_kind": "map", "base_case": "m", "study_name": "s",
                         "axes": json.dumps([{"path": a.path, "values": list(a.values)}
                                             for a in axes])})  # fmt: skip
        write_map(h5, axes, labels, np.ones((2, 3), bool), records, [])
    with h5py.File(path, "r") as h5:
        dest = h5["map/destination"][()]
        assert dest[1, 0] == -1 and (np.delete(dest.ravel(), 3) >= 0).all()
        names = [n.decode() for n in h5["map/class_name"][()]]
        frac = dict(zip(names, h5["map/destination_fraction"][()], strict=True))
        assert frac["recovered"] == pytest.approx(4 / 5) and frac["no_contact"] == pytest.approx(
            1 / 5
        )
        assert [r["destination"] for r in map_records(h5)][3] == ""
    m = auxbear.open_results(path)
    assert m.destination[1, 0] == "" and m.destination[0, 0] == "recovered"
    assert basin_figure(path, tmp_path / "b.png").stat().st_size > 10_000
