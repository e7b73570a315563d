"use strict";
// auxbear's explorable report. The page holds Plotly and the payload gzip-compressed
// (page.py); both are unpacked here with the browser's DecompressionStream, so nothing is
// fetched. Lengths arrive in metres and are drawn in millimetres, as in the paper.

const MM = 1e3;
const CONFIG = { displaylogo: false, responsive: true };

async function gunzip(id) {
  const bin = atob(document.getElementById(id).textContent.trim());
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return await new Response(stream).text();
}

async function loadPlotly() {
  const script = document.createElement("script");
  script.textContent = await gunzip("plotly-gz");
  document.head.appendChild(script); // an inline script runs as it is inserted
}

function series(s, k = 1) { // explore.quantise: an offset, a scale, differences of integers
  let q = 0;
  return s.d.map((d) => (s.o + (q += d) * s.s) * k);
}

const withUnits = (v, units) => (units && units !== "1" && !units.startsWith("1 ") ? `${fmt(v)} ${units}` : fmt(v));

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function fmt(v) {
  if (v === null || v === undefined) return "";
  if (typeof v === "number") {
    if (Number.isInteger(v)) return String(v);
    const a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(4) : String(+v.toPrecision(5));
  }
  if (typeof v === "object") return JSON.stringify(v);
  return String(v);
}

function keyValueTable(obj, id) {
  const table = el("table", id ? { id } : {});
  for (const [k, v] of Object.entries(obj)) {
    const tr = el("tr");
    tr.append(el("th", {}, k), el("td", {}, fmt(v)));
    table.append(tr);
  }
  return table;
}

function provenance(data) {
  const sec = document.getElementById("provenance");
  const p = { ...data.provenance };
  const yaml = p.study_yaml;
  const integration = p.integration;
  delete p.study_yaml;
  delete p.integration;
  const row = el("div", { class: "side-by-side" });
  const block = (title, table) => {
    const div = el("div");
    div.append(el("h2", {}, title), table);
    row.append(div);
  };
  block("Provenance", keyValueTable({ file: data.file, ...p }, "provenance-table"));
  if (integration) block("Integration as it ran", keyValueTable(integration, "integration-table"));
  sec.append(row);
  if (yaml) {
    const details = el("details");
    details.append(el("summary", {}, "Study (YAML)"), el("pre", {}, yaml));
    sec.append(details);
  }
}

// --- trajectory panels -------------------------------------------------------------------

function circle(r) {
  const th = Array.from({ length: 201 }, (_, i) => (2 * Math.PI * i) / 200);
  return {
    x: th.map((a) => r * MM * Math.cos(a)),
    y: th.map((a) => r * MM * Math.sin(a)),
    mode: "lines",
    line: { dash: "dash", color: "#777", width: 1 },
    name: "clearance",
    hoverinfo: "skip",
  };
}

function orbitLayout(title, xlabel, ylabel, lim) {
  return {
    title: { text: title, font: { size: 13 } },
    xaxis: { title: { text: xlabel }, range: [-lim, lim], zeroline: false },
    yaxis: { title: { text: ylabel }, range: [-lim, lim], scaleanchor: "x", zeroline: false },
    showlegend: false,
    margin: { l: 60, r: 20, t: 40, b: 50 },
  };
}

function drawPanels(traj, container) {
  container.replaceChildren();
  const ids = ["panel-stationary", "panel-rotating", "panel-bearing", "panel-force"];
  const box = el("div", { class: "panels" });
  for (const id of ids) box.append(el("div", { id, class: "panel" }));
  container.append(box);
  const c = traj.clearance;
  const lim = c ? 1.3 * c * MM : undefined;
  const line = { color: "#111", width: 1 };
  const orbit = (x, y) => ({ x, y, mode: "lines", line, name: "orbit" });
  const sx = series(traj.x, MM), sy = series(traj.y, MM);
  const extra = c ? [circle(c)] : [];
  Plotly.newPlot(ids[0], [orbit(sx, sy), ...extra],
    orbitLayout("(a) stationary frame", "x_r [mm]", "y_r [mm]", lim), CONFIG);
  Plotly.newPlot(ids[1], [orbit(series(traj.u, MM), series(traj.v, MM)), ...extra],
    orbitLayout("(b) synchronously rotating frame", "u_r [mm]", "v_r [mm]", lim), CONFIG);
  const bx = series(traj.xb, MM), by = series(traj.yb, MM);
  const blim = Math.max(c ? 0.3 * c * MM : 0, 1.1 * Math.max(...bx.map(Math.abs), ...by.map(Math.abs)));
  Plotly.newPlot(ids[2], [orbit(bx, by)],
    orbitLayout("(c) auxiliary bearing deflection", "x_b [mm]", "y_b [mm]", blim || undefined), CONFIG);
  Plotly.newPlot(ids[3], [{ x: series(traj.t), y: series(traj.f), mode: "lines", line, name: "f_c" }], {
    title: { text: "(d) contact force", font: { size: 13 } },
    xaxis: { title: { text: "t [s]" } },
    yaxis: { title: { text: "f_c [N]" }, rangemode: "tozero" },
    showlegend: false,
    margin: { l: 60, r: 20, t: 40, b: 50 },
  }, CONFIG);
  if (traj.spin || traj.race || traj.temperature) drawDropPanels(traj, container);
  const note = traj.stride > 1
    ? `Drawn from every ${traj.stride}th of ${traj.rows} saved rows (downsampled for display).`
    : `All ${traj.rows} saved rows drawn.`;
  container.append(el("p", { class: "note", id: "panel-note" }, note));
}

const BODIES = ["journal", "inner race", "elements", "outer race", "housing"];

function timeLayout(title, ylabel) {
  return {
    title: { text: title, font: { size: 13 } },
    xaxis: { title: { text: "t [s]" } },
    yaxis: { title: { text: ylabel } },
    margin: { l: 60, r: 20, t: 40, b: 50 },
  };
}

function drawDropPanels(traj, container) { // a drop: speeds and temperatures against time
  const box = el("div", { class: "panels" });
  box.append(el("div", { id: "panel-speed", class: "panel" }),
    el("div", { id: "panel-temperature", class: "panel" }));
  container.append(box);
  const t = series(traj.t);
  const speeds = [];
  if (traj.spin) speeds.push({ x: t, y: series(traj.spin), mode: "lines", name: "rotor spin", line: { color: "#111" } });
  if (traj.race) speeds.push({ x: t, y: series(traj.race), mode: "lines", name: "race", line: { color: "#1f77b4" } });
  Plotly.newPlot("panel-speed", speeds, timeLayout("(e) spin and race speeds", "speed [rad/s]"), CONFIG);
  const heat = (traj.temperature || []).map((s, i) => ({ x: t, y: series(s), mode: "lines", name: BODIES[i] }));
  Plotly.newPlot("panel-temperature", heat,
    timeLayout("(f) touchdown bearing temperatures", "T [K]"), CONFIG);
}

function dropTable(drops) { // analysis.drop_summary: per auxiliary bearing of every drop case
  const table = el("table", { id: "drop-summary" });
  const head = el("tr");
  const keys = ["case", "bearing", ...drops.columns.map((c) => c[0]), "episodes"];
  for (const title of ["case", "bearing", ...drops.columns.map((c) => c[1]), "backward whirl episodes"]) head.append(el("th", {}, title));
  const thead = el("thead");
  thead.append(head);
  const body = el("tbody");
  for (const row of drops.rows) {
    const tr = el("tr");
    for (const key of keys) tr.append(el("td", {}, fmt(row[key])));
    body.append(tr);
  }
  table.append(thead, body);
  return table;
}

// --- maps --------------------------------------------------------------------------------

function mapGeometry(data) {
  const [n0, n1] = data.shape.length === 2 ? data.shape : [data.shape[0], 1];
  return { n0, n1 };
}

function gridZ(data, values) {
  const { n0, n1 } = mapGeometry(data);
  const z = [];
  for (let j = 0; j < n1; j++) {
    const row = [];
    for (let i = 0; i < n0; i++) row.push(values[i * n1 + j]);
    z.push(row);
  }
  return z;
}

function cellParameters(data, index) {
  const { n1 } = mapGeometry(data);
  const idx = data.axes.length === 2 ? [Math.floor(index / n1), index % n1] : [index];
  return data.axes.map((a, k) => [a.path, a.values[idx[k]]]);
}

const WHIRLS = ["", "forward", "backward"];

const CLASS_LAYERS = ["class", "outcome_at_t_end", "destination"]; // explore.map_part

function cellSummary(data, index) {
  const out = {};
  for (const name of CLASS_LAYERS) { // each under the name of what it is (mapfile.class_layers)
    const layer = data.layers[name];
    if (!layer) continue;
    const c = layer.values[index];
    out[layer.label] = c === null ? (name === "outcome_at_t_end" ? "not simulated" : "none") : data.classes[c];
  }
  out.whirl = WHIRLS[data.whirl[index]] || "none";
  out.simulated = data.simulated[index] ? "yes" : "no (filled by refinement from its neighbours)";
  for (const m of data.key_metrics) {
    const layer = data.layers[m];
    if (layer && layer.values[index] !== null) out[m] = withUnits(layer.values[index], layer.units);
  }
  return out;
}

function hoverText(data) {
  const { n0, n1 } = mapGeometry(data);
  const flat = new Array(n0 * n1);
  for (let index = 0; index < n0 * n1; index++) {
    const lines = cellParameters(data, index).map(([p, v]) => `${p} = ${fmt(v)}`);
    lines.push(`cell ${index}`);
    for (const [k, v] of Object.entries(cellSummary(data, index))) lines.push(`${k}: ${v}`);
    flat[index] = lines.join("<br>");
  }
  return gridZ(data, flat);
}

function heatmap(data, layerName, text) {
  const layer = data.layers[layerName];
  const { n1 } = mapGeometry(data);
  const trace = {
    type: "heatmap",
    x: data.axes[0].values,
    y: data.axes.length === 2 ? data.axes[1].values : [0],
    z: gridZ(data, layer.values),
    text,
    hovertemplate: "%{text}<extra></extra>",
    xgap: 0,
    ygap: 0,
  };
  if (layer.discrete) {
    const k = data.classes.length;
    const scale = [];
    data.classes.forEach((c, i) => {
      scale.push([i / k, data.colours[c]], [(i + 1) / k, data.colours[c]]);
    });
    Object.assign(trace, {
      colorscale: scale, zmin: -0.5, zmax: k - 0.5,
      colorbar: { tickvals: data.classes.map((_, i) => i), ticktext: data.classes },
    });
  } else {
    Object.assign(trace, { colorscale: "Viridis", colorbar: { title: { text: layer.units } } });
  }
  const layout = {
    title: { text: layer.label, font: { size: 14 } },
    xaxis: { title: { text: data.axes[0].label } },
    yaxis: data.axes.length === 2 ? { title: { text: data.axes[1].label } } : { visible: false },
    margin: { l: 70, r: 20, t: 40, b: 50 },
  };
  if (n1 === 1) layout.height = 260;
  return [trace, layout];
}

function fractionsTable(data) {
  const table = el("table", { id: "fractions" });
  const head = el("tr");
  head.append(el("th", {}, "class"));
  const kinds = Object.keys(data.fractions);
  for (const k of kinds) head.append(el("th", { "data-layer": k }, data.fractions[k].label));
  table.append(head);
  data.classes.forEach((c, i) => {
    const tr = el("tr");
    tr.append(el("td", {}, c));
    for (const k of kinds) {
      const { fraction: f, stderr: e } = data.fractions[k];
      tr.append(el("td", {}, `${(100 * f[i]).toFixed(1)} ± ${(100 * e[i]).toFixed(1)} %`));
    }
    table.append(tr);
  });
  return table;
}

function showCell(data, index) {
  const sec = document.getElementById("detail");
  sec.replaceChildren();
  const params = cellParameters(data, index).map(([p, v]) => `${p} = ${fmt(v)}`).join(", ");
  sec.append(el("h2", { id: "cell-title" }, `Cell ${index}: ${params}`));
  sec.append(keyValueTable(cellSummary(data, index), "cell-info"));
  const traj = data.trajectories[String(index)];
  const panels = el("div", { id: "cell-panels" });
  const command = data.rerun_command.replaceAll("{index}", String(index));
  if (traj) {
    if (traj.matches_map === false) {
      sec.append(el("p", { class: "warn" },
        `The rerun of this cell ended as ${traj.outcome}, not as the map's ` +
        `${data.layers.class.label} (${data.classes[data.layers.class.values[index]]}).`));
    }
    sec.append(panels);
    drawPanels(traj, panels);
  } else {
    const why = data.simulated[index]
      ? "This cell was simulated, but its trajectory is not embedded in this page."
      : "This cell was not simulated: refinement filled its class from its neighbours.";
    const p = el("p", { id: "rerun" }, `${why} To simulate it with its histories: `);
    p.append(el("code", {}, command));
    sec.append(p);
  }
  sec.dataset.cell = String(index);
  sec.dataset.trajectory = traj ? "shown" : "none";
}

function renderMap(data) {
  const sec = document.getElementById("overview");
  const select = el("select", { id: "layer" });
  for (const [name, layer] of Object.entries(data.layers)) {
    select.append(el("option", { value: name }, layer.label));
  }
  const label = el("label", {}, "Layer: ");
  label.append(select);
  const about = el("p", { class: "note", id: "layer-note" });
  const describe = (name) => {
    const layer = data.layers[name];
    about.textContent = `Drawn: ${layer.label}: ${layer.about}.`;
  };
  describe("class");
  sec.append(
    el("h2", { id: "map-heading" }, data.heading),
    el("p", { class: "note" },
      `${data.summary} Hover for a cell's parameters and metrics; click it for its trajectory.`),
    label,
    about,
    el("div", { id: "map-plot" }),
    el("h2", {}, "Fractions of each class (± binomial standard error over the cells)"),
    fractionsTable(data),
    el("p", { class: "note", id: "trajectory-note" }, `Trajectories: ${data.trajectory_note}.`),
  );
  const text = hoverText(data);
  const [trace, layout] = heatmap(data, "class", text);
  Plotly.newPlot("map-plot", [trace], layout, CONFIG);
  const gd = document.getElementById("map-plot");
  gd.on("plotly_click", (ev) => {
    const [row, col] = ev.points[0].pointIndex;
    showCell(data, col * mapGeometry(data).n1 + row);
  });
  select.addEventListener("change", () => {
    const [t, l] = heatmap(data, select.value, text);
    describe(select.value);
    Plotly.react("map-plot", [t], l, CONFIG);
  });
  const first = Object.keys(data.trajectories)[0];
  document.getElementById("detail").append(el("p", { class: "note" },
    first === undefined ? "Click a cell." : "Click a cell to see its trajectory."));
}

// --- runs --------------------------------------------------------------------------------

function renderRun(data) {
  const sec = document.getElementById("overview");
  const swept = [...new Set(data.cases.flatMap((c) => Object.keys(c.parameters || {})))];
  const metrics = ["outcome", "whirl", "peak_contact_force", "final_mean_contact_force",
    "final_contact_fraction", "recovery_time", "rub_end_time", "max_bearing_deflection_cr"];
  const columns = ["case", ...swept, ...metrics.filter((m) => data.cases.some((c) => m in c))];
  const value = (c, col) => (swept.includes(col) ? c.parameters[col] : c[col]);
  const table = el("table", { id: "cases" });
  const head = el("tr");
  const body = el("tbody");
  let sortState = { col: null, dir: 1 };
  const fill = (rows) => {
    body.replaceChildren();
    for (const c of rows) {
      const tr = el("tr", { class: "case-row", "data-case": c.case });
      for (const col of columns) tr.append(el("td", {}, fmt(value(c, col))));
      tr.addEventListener("click", () => showCase(data, c.case));
      body.append(tr);
    }
  };
  for (const col of columns) {
    const th = el("th", { class: "sortable", "data-column": col, title: "sort" }, col);
    th.addEventListener("click", () => {
      sortState = { col, dir: sortState.col === col ? -sortState.dir : 1 };
      const rows = [...data.cases].sort((a, b) => {
        const x = value(a, col), y = value(b, col);
        if (x === y) return 0;
        if (x === null || x === undefined) return 1;
        if (y === null || y === undefined) return -1;
        return (typeof x === "number" && typeof y === "number" ? x - y : String(x).localeCompare(String(y))) * sortState.dir;
      });
      fill(rows);
    });
    head.append(th);
  }
  const thead = el("thead");
  thead.append(head);
  table.append(thead, body);
  fill(data.cases);
  sec.append(el("h2", {}, `${data.cases.length} cases (click a column to sort, a row for its panels)`), table);
  if (data.drops && data.drops.rows.length) {
    sec.append(el("h2", {}, "Drop test, per auxiliary bearing"), dropTable(data.drops));
  }
  if (data.cases.length) showCase(data, data.cases[0].case);
}

function showCase(data, name) {
  const sec = document.getElementById("detail");
  sec.replaceChildren();
  for (const tr of document.querySelectorAll("tr.case-row")) {
    tr.classList.toggle("selected", tr.dataset.case === name);
  }
  const c = data.cases.find((x) => x.case === name);
  sec.append(el("h2", { id: "cell-title" }, `${name}: ${c.outcome}`));
  const traj = data.trajectories[name];
  const panels = el("div", { id: "cell-panels" });
  sec.append(panels);
  if (traj) drawPanels(traj, panels);
  else panels.append(el("p", {}, "This case kept no history."));
  sec.dataset.cell = name;
  sec.dataset.trajectory = traj ? "shown" : "none";
}

// --- orbits and branches -----------------------------------------------------------------

function renderOrbit(data) {
  const sec = document.getElementById("overview");
  sec.append(el("h2", {}, "Periodic orbit"), keyValueTable(data.summary, "orbit-summary"),
    el("div", { id: "multipliers", class: "panel" }));
  const th = Array.from({ length: 201 }, (_, i) => (2 * Math.PI * i) / 200);
  Plotly.newPlot("multipliers", [
    { x: th.map(Math.cos), y: th.map(Math.sin), mode: "lines", line: { dash: "dash", color: "#777" }, name: "|mu| = 1" },
    { x: data.multipliers.re, y: data.multipliers.im, mode: "markers", name: "Floquet multipliers" },
  ], {
    title: { text: "Floquet multipliers", font: { size: 13 } },
    xaxis: { title: { text: "Re" } }, yaxis: { title: { text: "Im" }, scaleanchor: "x" },
  }, CONFIG);
  const panels = el("div", { id: "cell-panels" });
  document.getElementById("detail").append(el("h2", {}, "One period"), panels);
  drawPanels(data.orbit, panels);
}

function renderBranch(data) {
  const sec = document.getElementById("overview");
  sec.append(el("h2", {}, `Periodic orbit branch over ${data.param} (stopped: ${data.stop})`));
  const names = { mean_contact_force: ["mean contact force [N]", 1],
    max_rotor_radius: ["largest rotor radius [mm]", MM], max_multiplier: ["max |Floquet multiplier|", 1] };
  for (const [key, [label, k]] of Object.entries(names)) {
    const id = `branch-${key}`;
    sec.append(el("div", { id, class: "panel" }));
    const y = data.series[key].map((v) => (v === null ? null : v * k));
    const part = (stable) => ({
      x: data.p, y: y.map((v, i) => (data.stable[i] === stable || (i > 0 && data.stable[i - 1] === stable) ? v : null)),
      mode: "lines+markers", name: stable ? "stable" : "unstable",
      line: { dash: stable ? "solid" : "dash", color: stable ? "#1f77b4" : "#d62728" },
    });
    const bif = { x: data.bifurcations.map((b) => b.p), y: data.bifurcations.map(() => null),
      mode: "markers", name: "bifurcation", marker: { color: "black", size: 9, symbol: "diamond" } };
    bif.y = data.bifurcations.map((b) => {
      let best = 0;
      data.p.forEach((p, i) => { if (Math.abs(p - b.p) < Math.abs(data.p[best] - b.p)) best = i; });
      return y[best];
    });
    Plotly.newPlot(id, [part(true), part(false), bif], {
      xaxis: { title: { text: data.param_label } }, yaxis: { title: { text: label } },
      margin: { l: 70, r: 20, t: 20, b: 50 },
    }, CONFIG);
  }
}

async function main() {
  try {
    await loadPlotly();
    const data = JSON.parse(await gunzip("payload-gz"));
    window.auxbearReport = data;
    provenance(data);
    if (data.kind === "map") renderMap(data);
    else if (data.kind === "run") renderRun(data);
    else if (data.kind === "orbit") renderOrbit(data);
    else if (data.kind === "branch") renderBranch(data);
    document.getElementById("display-note").textContent =
      `Trajectories are downsampled for display: at most about ${data.points} rows each ` +
      "(every k-th saved row, the last kept), values to 1/2000 of each series' largest. " +
      "The HDF5 file holds the full histories.";
    document.body.dataset.ready = "1";
  } catch (err) {
    document.body.dataset.ready = "error";
    document.getElementById("overview").append(el("p", { class: "warn" }, `The report failed to draw: ${err}`));
    console.error(err);
  }
}

main();
