"""The explorable HTML report: its payload against the HDF5 files, map cells rerun as the
map ran them, and the page itself in headless Chromium (Debian's package), offline."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import auxbear
from auxbear.report.explore import QUANT, downsample_rows, payload, quantise, quantise_time
from auxbear.report.page import write_page

AXES = {"initial.beta_deg": [-135.0, 0.0, 135.0], "initial.V": [0.1, 0.3]}
SHORT = {"t_end": 0.08}  # long enough for contact and a rub at beta 135, V 0.3
CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--no-first-run",
                  "--disable-quic"]  # fmt: skip


def decode(s: dict) -> np.ndarray:
    return s["o"] + np.cumsum(s["d"]) * s["s"]


def test_quantise_round_trip_is_within_half_a_step():
    rng = np.random.default_rng(3)
    values = rng.normal(size=1000) * 3e-4
    step = np.max(np.abs(values)) / QUANT
    assert np.max(np.abs(decode(quantise(values)) - values)) <= 0.5 * step + 1e-18
    assert decode(quantise(np.zeros(5))).tolist() == [0.0] * 5
    t = 0.2 + np.arange(800) * 2.5e-4  # an orbit's times: far from zero, evenly spaced
    back = decode(quantise_time(t))
    assert np.max(np.abs(back - t)) <= 0.5 * (t[-1] - t[0]) * 1e-6 + 1e-15
    assert np.allclose(np.diff(back), 2.5e-4, rtol=1e-3, atol=0)  # a quantum: 1/1250 of one


@pytest.mark.parametrize("n,points", [(10001, 800), (5, 800), (801, 800), (2, 2)])
def test_downsample_keeps_the_last_row_and_about_points_rows(n, points):
    rows, stride = downsample_rows(n, points)
    assert rows[0] == 0 and rows[-1] == n - 1
    assert len(rows) <= points + 1
    assert np.all(np.diff(rows)[:-1] == stride)


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    """The same small map with and without its histories."""
    d = tmp_path_factory.mktemp("maps")
    kept = d / "kept.h5"
    bare = d / "bare.h5"
    auxbear.run_map(AXES, output=kept, workers=2, refine=0, keep_histories=True, **SHORT)
    auxbear.run_map(AXES, output=bare, workers=2, refine=0, **SHORT)
    return kept, bare


def test_a_rerun_cell_is_the_map_trajectory_bit_for_bit(maps, tmp_path):
    kept, bare = maps
    index = 5  # beta 135, V 0.3: the rub
    out = tmp_path / "cell.h5"
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "cell", str(bare), "--index", str(index), "-o", str(out)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    with h5py.File(kept) as a, h5py.File(out) as b:
        (ga,) = [g for g in a["cases"].values() if int(g.attrs["index"]) == index]
        gb = b["cases"]["cell-5"]
        assert (
            json.loads(gb.attrs["parameters"])["bearing"]
            == json.loads(ga.attrs["parameters"])["bearing"]
        )
        for key in ("t", "rotor", "bearing", "contact_force"):
            assert np.array_equal(ga[key][()], gb[key][()]), key
        assert gb.attrs["outcome"] == ga.attrs["outcome"] == "transient_rub"
        assert (
            b["cases"]["cell-5"].attrs["outcome"]
            == a["map"]["class"].attrs["flag_meanings"].split()[a["map"]["class"][2, 1]]
        )


def test_cell_index_out_of_range_is_one_line(maps, tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "cell", str(maps[1]), "--index", "6",
         "-o", str(tmp_path / "c.h5")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 2
    assert (
        proc.stderr.strip()
        == "error: --index 6: the map has cells 0 to 5 (show --cells lists them)"
    )
    assert not (tmp_path / "c.h5").exists()


def test_map_payload_rerun_equals_the_kept_histories(maps):
    """Without histories the report reruns the simulated cells: what it draws is what the
    map file with histories holds."""
    kept, bare = maps
    a, b = payload(kept, points=300), payload(bare, points=300, workers=2)
    assert sorted(a["trajectories"]) == sorted(b["trajectories"]) == [str(i) for i in range(6)]
    for key, ta in a["trajectories"].items():
        tb = b["trajectories"][key]
        for s in ("t", "x", "y", "u", "v", "xb", "yb", "f"):
            assert ta[s] == tb[s], (key, s)
        assert tb["matches_map"]
    with h5py.File(kept) as h5:
        g = [g for g in h5["cases"].values() if int(g.attrs["index"]) == 5][0]
        rows, _ = downsample_rows(g["t"].shape[0], 300)
        x = g["rotor"][()][rows, 0]
        step = np.max(np.abs(x)) / QUANT
        assert np.max(np.abs(decode(a["trajectories"]["5"]["x"]) - x)) <= 0.5 * step * 1.0001
        assert a["layers"]["class"]["values"] == h5["map"]["class"][()].reshape(-1).tolist()
        assert a["provenance"]["git_commit"] == h5.attrs["git_commit"]
        assert a["provenance"]["integration"] == json.loads(h5.attrs["integration"])


def test_report_errors_are_one_line(maps, tmp_path):
    bad = tmp_path / "not.h5"
    bad.write_text("not hdf5")
    for args in (
        [str(maps[0]), "--html", "-o", str(tmp_path / "missing" / "r.html")],
        [str(bad), "--html", "-o", str(tmp_path / "r.html")],
        [str(maps[0]), "--html", "--points", "1", "-o", str(tmp_path / "r.html")],
    ):
        proc = subprocess.run([sys.executable, "-m", "auxbear", "report", *args],
                              capture_output=True, text=True)  # fmt: skip
        assert proc.returncode == 2, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1 and proc.stderr.startswith("error: ")
        assert not (tmp_path / "r.html").exists()


# --- in the browser ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    path = shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(path).exists():
        if os.environ.get("AUXBEAR_REQUIRE_BROWSER"):
            pytest.fail("AUXBEAR_REQUIRE_BROWSER is set but Debian's chromium is not installed")
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, args=CHROMIUM_FLAGS)
        yield b
        b.close()


def open_offline(browser, page_path: Path):
    """The page in a fresh offline context that refuses any request but the file itself;
    returns the page, its console errors and the requests it tried."""
    context = browser.new_context(offline=True, viewport={"width": 1300, "height": 1000})
    page = context.new_page()
    errors, requests = [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))

    def route(r):
        requests.append(r.request.url)
        if r.request.url == page_path.as_uri():
            r.continue_()
        else:
            r.abort()

    page.route("**/*", route)
    page.goto(page_path.as_uri())
    page.wait_for_function("document.body.dataset.ready !== '0'", timeout=60_000)
    return page, errors, requests


def click_cell(page, x: float, y: float) -> None:
    """A real mouse click at the map's data coordinates (x, y)."""
    pos = page.evaluate(
        """([x, y]) => { const gd = document.getElementById('map-plot'), L = gd._fullLayout;
            gd.scrollIntoView();
            const r = gd.getBoundingClientRect();
            return [L.xaxis.l2p(x) + L.xaxis._offset + r.left,
                    L.yaxis.l2p(y) + L.yaxis._offset + r.top]; }""",
        [x, y],
    )
    page.mouse.click(*pos)


@pytest.mark.parametrize("which", ["kept", "bare"])
def test_map_page_offline_click_shows_that_cells_trajectory(browser, maps, tmp_path, which):
    kept, bare = maps
    out = tmp_path / "map.html"
    write_page(payload(kept if which == "kept" else bare, points=400, workers=2), out)
    page, errors, requests = open_offline(browser, out)
    assert page.evaluate("document.body.dataset.ready") == "1"
    assert errors == []
    assert requests == [out.as_uri()]  # nothing fetched: it works offline
    assert "git_commit" in page.inner_text("#provenance-table")
    assert "method" in page.inner_text("#integration-table")
    click_cell(page, 135.0, 0.3)
    page.wait_for_selector("#detail[data-cell='5']", timeout=10_000)
    assert page.inner_text("#cell-title") == "Cell 5: initial.beta_deg = 135, initial.V = 0.3"
    assert "transient_rub" in page.inner_text("#cell-info")
    drawn = np.array(page.evaluate("document.getElementById('panel-stationary').data[0].x"))
    with h5py.File(kept) as h5:
        g = [g for g in h5["cases"].values() if int(g.attrs["index"]) == 5][0]
        rows, _ = downsample_rows(g["t"].shape[0], 400)
        x_mm = g["rotor"][()][rows, 0] * 1e3
        force = g["contact_force"][()][rows]
    assert np.max(np.abs(drawn - x_mm)) <= np.max(np.abs(x_mm)) / QUANT
    drawn_force = np.array(page.evaluate("document.getElementById('panel-force').data[0].y"))
    assert np.max(np.abs(drawn_force - force)) <= np.max(force) / QUANT
    page.wait_for_timeout(500)  # Plotly takes two clicks within 300 ms as a double click
    click_cell(page, -135.0, 0.1)  # another cell: the panels follow
    page.wait_for_selector("#detail[data-cell='0']", timeout=10_000)
    assert page.inner_text("#cell-title").startswith("Cell 0: initial.beta_deg = -135")
    page.screenshot(path=str(tmp_path / "map.png"))
    assert errors == []


def test_map_page_filled_cells_give_the_rerun_command(browser, tmp_path):
    out_map = tmp_path / "refined.h5"
    axes = {"initial.beta_deg": [120.0, 125.0, 130.0, 135.0, 140.0], "initial.V": [0.3]}
    auxbear.run_map(axes, output=out_map, workers=2, refine=2, **SHORT)
    with h5py.File(out_map) as h5:
        filled = np.flatnonzero(h5["map"]["simulated"][()].reshape(-1) == 0)
    assert len(filled), "refinement filled no cell: the test needs one"
    out = tmp_path / "refined.html"
    write_page(payload(out_map, workers=2), out)
    page, errors, _ = open_offline(browser, out)
    beta = axes["initial.beta_deg"][int(filled[0])]
    click_cell(page, beta, 0)
    page.wait_for_selector(f"#detail[data-cell='{filled[0]}']", timeout=10_000)
    assert page.evaluate("document.getElementById('detail').dataset.trajectory") == "none"
    assert f"auxbear cell refined.h5 --index {filled[0]} -o cell-{filled[0]}.h5" in page.inner_text(
        "#rerun"
    )
    assert errors == []


def test_run_page_sorts_cases_and_shows_a_rows_panels(browser, tmp_path):
    results = tmp_path / "fig4.h5"
    study = Path("studies/paper-fig3.yaml").read_text()
    auxbear.run(study, workers=2, output=results)
    out = tmp_path / "run.html"
    write_page(payload(results, points=500), out)
    page, errors, requests = open_offline(browser, out)
    assert errors == [] and requests == [out.as_uri()]
    names = page.eval_on_selector_all("tr.case-row", "rows => rows.map(r => r.dataset.case)")
    with h5py.File(results) as h5:
        expected = sorted(h5["cases"], key=lambda n: int(h5["cases"][n].attrs["index"]))
        peaks = {n: float(h5["cases"][n].attrs["peak_contact_force"]) for n in expected}
    assert names == expected
    page.click("th[data-column='peak_contact_force']")
    names = page.eval_on_selector_all("tr.case-row", "rows => rows.map(r => r.dataset.case)")
    assert names == sorted(expected, key=lambda n: peaks[n])
    page.click("th[data-column='peak_contact_force']")  # again: descending
    names = page.eval_on_selector_all("tr.case-row", "rows => rows.map(r => r.dataset.case)")
    assert names == sorted(expected, key=lambda n: -peaks[n])
    last = names[-1]
    page.click(f"tr.case-row[data-case='{last}']")
    page.wait_for_selector(f"#detail[data-cell='{last}']")
    drawn = np.array(page.evaluate("document.getElementById('panel-bearing').data[0].x"))
    with h5py.File(results) as h5:
        b = h5["cases"][last]["bearing"][()]
        rows, _ = downsample_rows(b.shape[0], 500)
    assert np.max(np.abs(drawn - b[rows, 0] * 1e3)) <= np.max(np.abs(b[rows, 0] * 1e3)) / QUANT
    assert errors == []


@pytest.mark.parametrize("name", ["orbit", "branch"])
def test_orbit_and_branch_pages_draw(browser, tmp_path, name):
    """Orbit and branch files (auxbear orbit, auxbear continue) from the study the paper's
    Figure 4 uses; a short branch keeps it quick."""
    src = tmp_path / f"{name}.h5"
    cmd = (["orbit", "studies/paper-fig4.yaml", "-o", str(src)] if name == "orbit" else
           ["continue", "studies/paper-fig4.yaml", "--param", "rotor.speed=1000:1040",
            "--max-points", "4", "-o", str(src)])  # fmt: skip
    proc = subprocess.run([sys.executable, "-m", "auxbear", *cmd], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / f"{name}.html"
    write_page(payload(src), out)
    page, errors, requests = open_offline(browser, out)
    assert page.evaluate("document.body.dataset.ready") == "1"
    assert errors == [] and requests == [out.as_uri()]
    plots = page.evaluate("[...document.querySelectorAll('.js-plotly-plot')].length")
    assert plots == (5 if name == "orbit" else 3)


def test_layer_select_draws_the_escape_time_map(browser, maps, tmp_path):
    kept, _ = maps
    out = tmp_path / "layers.html"
    write_page(payload(kept, points=200), out)
    page, errors, _ = open_offline(browser, out)
    page.select_option("#layer", "escape_time_estimate")
    z = page.evaluate("document.getElementById('map-plot').data[0].z")
    with h5py.File(kept) as h5:
        grid = h5["map"]["escape_time_estimate"][()]
    drawn = np.array([[np.nan if v is None else v for v in row] for row in z]).T
    assert np.array_equal(np.isnan(drawn), np.isnan(grid))
    assert np.allclose(drawn[~np.isnan(grid)], grid[~np.isnan(grid)], rtol=1e-12)
    assert errors == []


@pytest.mark.slow
def test_a_72_by_10_map_report_is_a_few_megabytes(tmp_path):
    """The issue's size goal on the docs' beta x V map (docs/guide/maps.md) (the built-in base, refined as
    make figures runs it), its simulated cells rerun for their trajectories."""
    out_map = tmp_path / "map.h5"
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "map", "--beta-range", "-180:175:72", "--v-range",
         "0.05:0.5:10", "-o", str(out_map), "-j", "2", "-q"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "map.html"
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "report", str(out_map), "--html", "-o", str(out), "-j", "2"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    size = out.stat().st_size / 2**20
    print(f"72 x 10 map report: {size:.2f} MiB")
    assert size < 5.0
    data = embedded_payload(out)
    with h5py.File(out_map) as h5:  # every simulated cell's trajectory is on the page
        assert len(data["trajectories"]) == int(h5.attrs["simulated_count"]) > 200
    assert all(t["matches_map"] for t in data["trajectories"].values())


def embedded_payload(page_path: Path) -> dict:
    import base64
    import gzip
    import re

    text = page_path.read_text()
    packed = re.search(r'id="payload-gz">([^<]*)<', text).group(1)
    return json.loads(gzip.decompress(base64.b64decode(packed)))


def test_drop_page_draws_speeds_temperatures_and_the_summary(browser, tmp_path):
    """A drop sequence's page (issue 28): the drop summary table, one row per case, and for
    a case its spin and temperature panels, the journal's the file's history at the drawn
    rows (within the quantisation)."""
    from auxbear.execution.pipeline import run_study
    from tests.test_drop_sequence import sequence_study

    study = tmp_path / "seq.yaml"
    study.write_text(sequence_study(5.0, cases=2))
    results = run_study(study, tmp_path / "seq.h5", workers=1)
    out = tmp_path / "seq.html"
    write_page(payload(results, points=300), out)
    page, errors, _ = open_offline(browser, out)
    assert errors == []
    cases = page.eval_on_selector_all(
        "#drop-summary tbody tr", "rows => rows.map(r => r.cells[0].textContent)"
    )
    assert cases == ["drop-1", "drop-2"]
    page.click("tr.case-row[data-case='drop-2']")
    page.wait_for_selector("#detail[data-cell='drop-2']")
    journal = np.array(page.evaluate("document.getElementById('panel-temperature').data[0].y"))
    spin = np.array(page.evaluate("document.getElementById('panel-speed').data[0].y"))
    with h5py.File(results) as h5:
        g = h5["cases"]["drop-2"]
        rows, _ = downsample_rows(g["t"].shape[0], 300)
        T = g["station_temperature"][:, 0, 0][rows]
        w = g["spin_speed"][()][rows]
    assert np.max(np.abs(journal - T)) <= np.max(np.abs(T)) / QUANT
    assert np.max(np.abs(spin - w)) <= np.max(np.abs(w)) / QUANT
    assert errors == []
