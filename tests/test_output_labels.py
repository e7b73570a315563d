"""Outputs that say what they show (issue #26): the HTML map page, ``auxbear show``,
``auxbear basin`` and ``auxbear structure`` name the class they draw (the class at the map's
horizon, asymptotic or t_end as the file records it; the class at t_end before the orbit
check; the destination), and each fraction says what it is a fraction of.

On a real small map: at beta 135 deg, V 0.3 m/s and t_end 0.08 s the trajectory is a rub at
t_end (``outcome_at_t_end`` persistent_rub) whose periodic orbit is unstable, so its class
at the horizon is transient_rub. The page is drawn by its own script in node with a small
DOM and a Plotly stub (the Chromium tests in test_report_html.py need Debian's chromium)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import h5py
import pytest

import auxbear
from auxbear.analysis.classify import CLASSES

AXES = {"initial.beta_deg": [-135.0, 0.0, 135.0], "initial.V": [0.1, 0.3]}
RUB = 5  # flat index of beta 135, V 0.3: [2, 1]
SHORT = {"t_end": 0.08}
ASYMPTOTIC = "class at the asymptotic horizon"
T_END_HORIZON = "class at the t_end horizon (t_end = 0.08 s)"
AT_T_END = "class at t_end = 0.08 s, before the orbit check"
DESTINATION = "destination at the asymptotic horizon"


def cli(*args, check=True):
    proc = subprocess.run([sys.executable, "-m", "auxbear", *map(str, args)],
                          capture_output=True, text=True)  # fmt: skip
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc.stdout


def flat(text: str) -> str:
    """Terminal output with its line breaks and rich's box characters as single spaces."""
    return " ".join(re.sub(r"[│┃╭╮╰╯─]", " ", text).split())


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    """The same 3 x 2 map at the asymptotic horizon and at horizon t_end, every cell
    simulated."""
    d = tmp_path_factory.mktemp("labels")
    asym, tend = d / "asym.h5", d / "tend.h5"
    auxbear.run_map(AXES, output=asym, workers=2, refine=0, **SHORT)
    auxbear.run_map(AXES, output=tend, workers=2, refine=0, horizon="t_end", **SHORT)
    return asym, tend


def test_the_map_file_keeps_the_class_at_t_end_beside_the_class_at_its_horizon(maps):
    asym, tend = maps
    for path in (asym, tend):
        with h5py.File(path) as h5:
            g = h5["map"]
            assert CLASSES[g["class"][2, 1]] == "transient_rub"
            assert CLASSES[g["outcome_at_t_end"][2, 1]] == "persistent_rub"
            assert g["outcome_at_t_end"].attrs["flag_meanings"] == " ".join(CLASSES)
        cells = json.loads(cli("show", path, "--cells", "--json"))
        assert (cells[RUB]["outcome"], cells[RUB]["outcome_at_t_end"]) == (
            "transient_rub",
            "persistent_rub",
        )


def test_map_payload_names_each_class_layer_and_fraction(maps):
    from auxbear.report.explore import payload

    asym, tend = maps
    data = payload(asym, points=50, max_trajectories=1, workers=2)
    layers = data["layers"]
    assert list(layers)[:3] == ["class", "outcome_at_t_end", "destination"]
    assert layers["class"]["label"] == ASYMPTOTIC
    assert layers["outcome_at_t_end"]["label"] == AT_T_END
    assert layers["destination"]["label"] == DESTINATION
    assert CLASSES[layers["class"]["values"][RUB]] == "transient_rub"
    assert CLASSES[layers["outcome_at_t_end"]["values"][RUB]] == "persistent_rub"
    assert CLASSES[layers["destination"]["values"][RUB]] == "recovered"
    labels = {k: f["label"] for k, f in data["fractions"].items()}
    assert labels == {
        "class": f"{ASYMPTOTIC}: fraction of the 6 grid cells",
        "outcome_at_t_end": f"{AT_T_END}: fraction of the 6 simulated cells",
        "destination": f"{DESTINATION}: fraction of the 6 grid cells",
    }
    at_t_end = data["fractions"]["outcome_at_t_end"]["fraction"]
    assert at_t_end[CLASSES.index("persistent_rub")] == pytest.approx(1 / 6)
    assert data["fractions"]["class"]["fraction"][CLASSES.index("persistent_rub")] == 0
    assert data["heading"] == "Basin map over initial.beta_deg × initial.V"

    data = payload(tend, points=50, max_trajectories=1, workers=2)
    assert data["layers"]["class"]["label"] == T_END_HORIZON
    assert "destination" not in data["layers"] and "destination" not in data["fractions"]
    assert CLASSES[data["layers"]["class"]["values"][RUB]] == "transient_rub"


def test_a_refined_maps_class_at_t_end_is_its_simulated_cells_only(tmp_path):
    from auxbear.report.explore import payload

    path = tmp_path / "refined.h5"
    axes = {"initial.beta_deg": [120.0, 125.0, 130.0, 135.0, 140.0], "initial.V": [0.3]}
    auxbear.run_map(axes, output=path, workers=2, refine=2, **SHORT)
    data = payload(path, points=50, max_trajectories=1, workers=2)
    values = data["layers"]["outcome_at_t_end"]["values"]
    simulated = data["simulated"]
    assert 0 < sum(simulated) < len(simulated)
    assert [v is None for v in values] == [not s for s in simulated]
    assert data["fractions"]["outcome_at_t_end"]["label"] == (
        f"{AT_T_END}: fraction of the {sum(simulated)} simulated cells "
        "(not a fair sample: refinement simulates boundary cells)"
    )


# --- the page, drawn by its own script --------------------------------------------------

HARNESS = r"""
"use strict";
// explore.js from a written page, in node: a minimal DOM and a Plotly stub.
const fs = require("fs");
const vm = require("vm");
const html = fs.readFileSync(process.argv[2], "utf8");
const byId = new Map();
class Element {
  constructor(tag) {
    this.tagName = tag.toUpperCase(); this.attrs = {}; this.children = []; this.text = "";
    this.dataset = {}; this.listeners = {}; this.value = ""; this.classList = { toggle() {} };
  }
  setAttribute(k, v) {
    this.attrs[k] = String(v);
    if (k === "id") byId.set(String(v), this);
    if (k === "value") this.value = String(v);
  }
  getAttribute(k) { return this.attrs[k]; }
  append(...kids) {
    for (const k of kids) {
      if (typeof k === "string") { const t = new Element("#text"); t.text = k; this.children.push(t); }
      else this.children.push(k);
    }
    if (this.tagName === "SELECT" && !this.value && this.children.length) this.value = this.children[0].value;
  }
  appendChild(k) { this.append(k); return k; }
  replaceChildren(...kids) { this.children = []; this.append(...kids); }
  set textContent(t) { this.text = String(t); this.children = []; }
  get textContent() { return this.text + this.children.map((c) => c.textContent).join(""); }
  addEventListener(ev, f) { (this.listeners[ev] ||= []).push(f); }
  on(ev, f) { this.addEventListener(ev, f); }
  scrollIntoView() {}
}
const document = {
  createElement: (tag) => new Element(tag),
  getElementById: (id) => byId.get(id) || null,
  querySelectorAll: () => [],
  head: { appendChild(script) { vm.runInThisContext(script.textContent); } },
  body: new Element("body"),
};
for (const m of html.matchAll(/<(section|p|script)[^>]*id="([^"]+)"[^>]*>([^<]*)</g)) {
  const e = new Element(m[1]); e.setAttribute("id", m[2]); e.text = m[3];
}
document.body.dataset.ready = "0";
globalThis.document = document;
globalThis.window = globalThis;
const plots = [];
globalThis.Plotly = {
  newPlot(id, traces, layout) { plots.push({ id, traces, layout }); },
  react(id, traces, layout) { plots.push({ id, traces, layout }); },
};
const errors = [];
console.error = (...a) => { errors.push(a.map(String).join(" ")); };
vm.runInThisContext(html.match(/<script>\n([\s\S]*)<\/script>\n<\/body>/)[1]);
function walk(e, out = []) {
  if (e.tagName !== "#text") out.push({ tag: e.tagName.toLowerCase(), id: e.attrs.id || null, text: e.textContent });
  for (const c of e.children) walk(c, out);
  return out;
}
(async () => {
  for (let i = 0; i < 600 && document.body.dataset.ready === "0"; i++) await new Promise((r) => setTimeout(r, 50));
  const out = { ready: document.body.dataset.ready, errors, layers: {} };
  out.elements = ["overview", "detail"].flatMap((id) => walk(byId.get(id)));
  const first = plots.find((p) => p.id === "map-plot");
  out.first = first ? { title: first.layout.title.text, text: first.traces[0].text, z: first.traces[0].z } : null;
  const select = byId.get("layer");
  for (const opt of select ? select.children : []) {
    select.value = opt.value;
    for (const f of select.listeners.change || []) f();
    const p = plots[plots.length - 1];
    out.layers[opt.value] = { option: opt.textContent, title: p.layout.title.text, z: p.traces[0].z,
      note: byId.get("layer-note") ? byId.get("layer-note").textContent : null };
  }
  process.stdout.write(JSON.stringify(out));
})();
"""


def drawn(path, tmp_path, monkeypatch) -> tuple[dict, str]:
    """What the map page of ``path`` draws (its script run in node), and its HTML."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the page's script is not run")
    from auxbear.report import page
    from auxbear.report.explore import payload

    monkeypatch.setattr(page, "plotly_bundle", lambda: "globalThis.plotlyStubLoaded = true;")
    out = tmp_path / f"{path.stem}.html"
    page.write_page(payload(path, points=50, max_trajectories=1, workers=2), out)
    harness = tmp_path / "harness.js"
    harness.write_text(HARNESS)
    proc = subprocess.run([node, str(harness), str(out)], capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["ready"] == "1" and result["errors"] == [], result["errors"]
    return result, out.read_text()


def texts(result, tag, id=None):
    return [
        e["text"] for e in result["elements"] if e["tag"] == tag and (id is None or e["id"] == id)
    ]


def test_map_page_headings_are_sentences_and_it_names_the_class_it_draws(maps, tmp_path,
                                                                         monkeypatch):  # fmt: skip
    result, html = drawn(maps[0], tmp_path, monkeypatch)
    headings = texts(result, "h2")
    assert headings[0] == "Basin map over initial.beta_deg × initial.V"
    assert not any(h.startswith("Map of") for h in headings)
    assert "<h1>auxbear report: a basin map of study &#x27;map&#x27; (asym.h5)</h1>" in html
    # the class map as first drawn is the class at the horizon, and says so
    assert result["first"]["title"] == ASYMPTOTIC
    assert CLASSES[result["first"]["z"][1][2]] == "transient_rub"  # z rows: V; columns: beta
    hover = result["first"]["text"][1][2].split("<br>")
    assert f"{ASYMPTOTIC}: transient_rub" in hover
    assert f"{AT_T_END}: persistent_rub" in hover
    assert f"{DESTINATION}: recovered" in hover
    # each class grid the file holds is a layer, titled for what it is
    layers = result["layers"]
    for name, label in (("class", ASYMPTOTIC), ("outcome_at_t_end", AT_T_END),
                        ("destination", DESTINATION)):  # fmt: skip
        assert layers[name]["option"] == layers[name]["title"] == label
        assert layers[name]["note"].startswith(f"Drawn: {label}: ")
    assert CLASSES[layers["outcome_at_t_end"]["z"][1][2]] == "persistent_rub"
    assert CLASSES[layers["class"]["z"][1][2]] == "transient_rub"
    assert layers["rub_end_time"]["title"] == "end of the transient rub (last contact) [s]"
    # each fraction says what it is a fraction of
    assert texts(result, "th")[:4] == [
        "class",
        f"{ASYMPTOTIC}: fraction of the 6 grid cells",
        f"{AT_T_END}: fraction of the 6 simulated cells",
        f"{DESTINATION}: fraction of the 6 grid cells",
    ]
    for text in [e["text"] for e in result["elements"]] + [v["title"] for v in layers.values()]:
        assert "fraction at t_end" not in text and text != "class at t_end"


def test_map_page_at_horizon_t_end_says_so(maps, tmp_path, monkeypatch):
    result, _ = drawn(maps[1], tmp_path, monkeypatch)
    assert result["first"]["title"] == T_END_HORIZON
    assert CLASSES[result["first"]["z"][1][2]] == "transient_rub"
    assert list(result["layers"])[:2] == ["class", "outcome_at_t_end"]
    assert "destination" not in result["layers"]
    assert texts(result, "th")[1:3] == [f"{T_END_HORIZON}: fraction of the 6 grid cells",
                                        f"{AT_T_END}: fraction of the 6 simulated cells"]  # fmt: skip


# --- show, basin, structure ---------------------------------------------------------------


def test_show_names_the_class_of_each_fraction(maps):
    asym, tend = maps
    text = cli("show", asym)
    assert f"class fractions: the {ASYMPTOTIC}, over the 6 grid cells" in text
    assert f"fractions of the {AT_T_END}, over the 6 simulated cells:" in text
    assert f"fractions of the {DESTINATION}, over the 6 grid cells:" in text
    summary = json.loads(cli("show", asym, "--json"))
    assert summary["horizon"] == "asymptotic"
    at_t_end = summary["outcome_at_t_end_fraction"]
    assert at_t_end["persistent_rub"]["fraction"] == pytest.approx(1 / 6)
    assert summary["class_fraction"]["transient_rub"]["fraction"] == pytest.approx(1 / 6)
    assert summary["fraction_of"]["class_fraction"] == f"the {ASYMPTOTIC}, over the 6 grid cells"
    text = cli("show", tend)
    assert f"class fractions: the {T_END_HORIZON}, over the 6 grid cells" in text
    assert json.loads(cli("show", tend, "--json"))["horizon"] == "t_end"
    cells = flat(cli("show", asym, "--cells"))
    assert "class at horizon: the class at the asymptotic horizon, after the orbit check" in cells
    assert f"class fractions: the {ASYMPTOTIC}" in cells


def test_show_keeps_each_columns_unit(tmp_path):
    """``auxbear show``'s headings keep their units: "[s]", "[deg]" and "[mm]" are not read
    as rich markup (they had been dropped: "last contact", "lag", "|sync|")."""
    study = tmp_path / "s.yaml"
    study.write_text("name: s\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.02, "
                     "horizon: t_end}\nmetrics: {final_window: 0.01}\n"
                     "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n")  # fmt: skip
    cli("run", study, "-o", tmp_path / "s.h5", "-q")
    text = cli("show", tmp_path / "s.h5")
    for unit in ("[s]", "[deg]", "[mm]", "[N]"):
        assert unit in text, unit


def test_basin_figure_title_names_the_class_it_draws(maps, monkeypatch):
    from auxbear.report import basin

    titles = []
    monkeypatch.setattr(basin.plt, "close",
                        lambda fig: titles.append([ax.get_title() for ax in fig.axes]))  # fmt: skip
    for path in maps:
        basin.basin_figure(path, path.with_suffix(".png"))
    assert titles[0][0] == f"map: {ASYMPTOTIC} (6 of 6 simulated, dots)"
    assert titles[1][0] == f"map: {T_END_HORIZON} (6 of 6 simulated, dots)"


def test_structure_names_its_layer(maps):
    asym, tend = maps
    first = cli("structure", asym, "--box", "2").splitlines()[0]
    assert first == f"{asym}: basin structure of the {ASYMPTOTIC} (grid /map/class, 3 x 2 cells)"
    first = cli("structure", asym, "--box", "2", "--layer", "destination").splitlines()[0]
    assert f"basin structure of the {DESTINATION} (grid /map/destination" in first
    assert (
        json.loads(cli("structure", tend, "--box", "2", "--json"))["layer_label"] == T_END_HORIZON
    )
    helptext = flat(cli("structure", "--help"))
    assert (
        "class (the class at the map's horizon, after the orbit check) or destination" in helptext
    )
    assert "(at t_end)" not in helptext
