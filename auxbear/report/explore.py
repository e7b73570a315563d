"""What an explorable HTML report shows, read from a results file as one JSON-able payload.

Trajectories are downsampled for display (every k-th saved row, the last row kept) and
quantised: each series is integers times one scale, ``QUANT`` steps of its largest value,
far finer than a plot's pixels, sent as differences. A map file without histories gets its simulated cells'
trajectories by rerunning them (``execution.cells``): the same cases, so the same
trajectories; a rerun whose class differs from the map's is marked on the page.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import numpy as np

from auxbear.analysis.classify import CLASSES
from auxbear.errors import StudyError
from auxbear.execution.progress import SILENT, Progress
from auxbear.report.basin import AXIS_LABELS, COLOURS, METRIC_TITLES
from auxbear.store.runfile import case_records, open_results, plain

QUANT = 2000  # quantisation steps of a series' largest magnitude
TIME_STEPS = 10**6  # ... and of a time axis's span
DEFAULT_POINTS = 800  # displayed rows per trajectory
DEFAULT_MAX_TRAJECTORIES = 400  # trajectories embedded in one map report
MAX_REPORT_CELLS = 10**6  # a page holds the class of every cell
KEY_METRICS = (
    "peak_contact_force",
    "final_mean_contact_force",
    "final_contact_fraction",
    "recovery_time",
    "rub_end_time",
    "escape_time_estimate",
    "max_bearing_deflection_cr",
)
PROVENANCE_KEYS = ("study_name", "study_file", "auxbear_version", "git_commit", "created_utc",
                   "format_version", "numba_version", "numpy_version", "python_version")  # fmt: skip


GREEK = {r"\beta": "β", r"\phi": "φ", r"\mu": "μ", r"\Omega": "Ω", r"\omega": "ω"}


def plain_label(path: str) -> str:
    """The figures' axis label for a study path without TeX (the page loads no MathJax)."""
    label = AXIS_LABELS.get(path, path)
    for tex, char in GREEK.items():
        label = label.replace(tex, char)
    return label.replace("$", "")


def quantise(values: np.ndarray, steps: int = QUANT, offset: float = 0.0) -> dict:
    """``{"o": offset, "s": scale, "d": [int]}`` with ``values ~= o + s * cumsum(d)``, to
    1 / ``steps`` of the largest ``|values - o|``: differences of consecutive samples
    compress to about two thirds the size."""
    values = np.asarray(values, dtype=float) - offset
    finite = np.isfinite(values)
    values = np.where(finite, values, 0.0)  # a non-finite row (a diverging run) drawn at 0
    top = float(np.max(np.abs(values))) if values.size else 0.0
    scale = top / steps if top > 0 and math.isfinite(top) else 1.0
    q = np.rint(np.nan_to_num(values / scale)).astype(np.int64)
    return {"o": offset, "s": scale, "d": np.diff(q, prepend=0).tolist()}


def quantise_time(t: np.ndarray) -> dict:
    """Times to a millionth of their span from the first: evenly spaced samples keep even
    spacing (and their differences compress to almost nothing)."""
    return quantise(t, TIME_STEPS, float(t[0]) if len(t) else 0.0)


def downsample_rows(n: int, points: int) -> tuple[np.ndarray, int]:
    """Row indices for at most about ``points`` rows of ``n`` (every k-th, the last kept)."""
    stride = max(1, math.ceil(n / points))
    rows = np.arange(0, n, stride)
    if n and rows[-1] != n - 1:
        rows = np.append(rows, n - 1)
    return rows, stride


def trajectory(g, points: int) -> dict:
    """One case group's histories for the four panels, downsampled; lengths in metres."""
    params = json.loads(g.attrs["parameters"])
    omega = float(params["rotor"]["speed"])
    n = g["t"].shape[0]
    rows, stride = downsample_rows(n, points)
    t = g["t"][()][rows]
    rotor = g["rotor"][()][rows]
    bearing = g["bearing"][()][rows]
    out = panels(t, rotor, bearing, g["contact_force"][()][rows], omega,
                 float(params["bearing"]["clearance"]), stride, n)  # fmt: skip
    return {**out, **drop_series(g, rows)}


def drop_series(g, rows: np.ndarray) -> dict:
    """A drop's speeds [rad/s] and its first touchdown bearing's five temperatures [K] at
    ``rows``, quantised, where the case has them (the drop panels)."""
    out = {}
    if "spin_speed" in g:
        out["spin"] = quantise(g["spin_speed"][()][rows])
    race = g["race_speed"] if "race_speed" in g else g.get("station_race_speed")
    if race is not None:
        out["race"] = quantise((race[()] if race.ndim == 1 else race[:, 0])[rows])
    if "station_temperature" in g:
        T = g["station_temperature"][:, 0, :][rows]
        out["temperature"] = [quantise(T[:, i]) for i in range(T.shape[1])]
    return out


def panels(t, rotor, bearing, force, omega: float, clearance, stride: int, rows: int) -> dict:
    """The four panels' series, quantised: rotor orbit in the stationary and the rotating
    frame (eq. 8), bearing deflection, contact force; lengths in metres."""
    z = (rotor[:, 0] + 1j * rotor[:, 1]) * np.exp(-1j * omega * t)
    return {
        "stride": stride,
        "rows": rows,
        "clearance": clearance,
        "t": quantise_time(t),
        "x": quantise(rotor[:, 0]),
        "y": quantise(rotor[:, 1]),
        "u": quantise(z.real),
        "v": quantise(z.imag),
        "xb": quantise(bearing[:, 0]),
        "yb": quantise(bearing[:, 1]),
        "f": quantise(force),
    }


def provenance_of(h5) -> dict:
    info = {k: plain(h5.attrs[k]) for k in PROVENANCE_KEYS if k in h5.attrs}
    if "integration" in h5.attrs:
        info["integration"] = json.loads(h5.attrs["integration"])
    elif "cases" in h5:  # a run file records the integration per case: the first's, as it ran
        first = next((g for g in h5["cases"].values() if "integration" in g.attrs), None)
        if first is not None:
            info["integration"] = json.loads(first.attrs["integration"])
    info["study_yaml"] = plain(h5.attrs.get("study_yaml", ""))
    return info


def payload(path, points: int = DEFAULT_POINTS, max_trajectories: int = DEFAULT_MAX_TRAJECTORIES,
            workers: int | None = None, progress: Progress = SILENT) -> dict:  # fmt: skip
    """Everything the page draws from the results file ``path``."""
    if points < 2:
        raise StudyError(f"--points {points}: give at least 2 displayed rows per trajectory")
    with open_results(path) as h5:
        kind = h5.attrs["file_kind"]
        common = {"kind": kind, "file": Path(path).name, "provenance": provenance_of(h5),
                  "points": points, "colours": COLOURS, "classes": list(CLASSES)}  # fmt: skip
        if kind == "run":
            return json_ready({**common, **run_part(h5, points)})
        if kind == "orbit":
            return json_ready({**common, **orbit_part(h5, points)})
        if kind == "branch":
            return json_ready({**common, **branch_part(h5)})
        if kind != "map":
            raise StudyError(
                f"{path}: a {kind} file; --html draws run, map, orbit and branch files "
                "(auxbear show and auxbear basin read sample files)"
            )
        part = map_part(h5, path)
    traj, note = map_trajectories(path, part, points, max_trajectories, workers, progress)
    return json_ready({**common, **part, "trajectories": traj, "trajectory_note": note})


# parts of a payload built finite already (metric() and quantise()): large, left as they are
BUILT_FINITE = ("layers", "trajectories", "orbit", "simulated", "whirl")


def json_ready(data: dict) -> dict:
    """``data`` with every NaN or infinity outside ``BUILT_FINITE`` as None: JSON has
    neither, and a damaged file (or a JSON attribute holding NaN) would otherwise fail the
    page's encoding with a traceback."""

    def finite(value):
        if isinstance(value, float):
            return value if math.isfinite(value) else None
        if isinstance(value, dict):
            return {k: finite(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [finite(v) for v in value]
        return value

    return {k: v if k in BUILT_FINITE else finite(v) for k, v in data.items()}


def run_part(h5, points: int) -> dict:
    if "cases" not in h5 or not len(h5["cases"]):
        raise StudyError(f"{h5.filename}: holds no cases")
    records = case_records(h5)
    trajectories = {}
    for rec in records:
        g = h5["cases"][rec["case"]]
        if "t" in g:
            trajectories[rec["case"]] = trajectory(g, points)
    from auxbear.analysis.drop_summary import COLUMNS, drop_rows

    drops = {"columns": [[k, title] for k, title, _ in COLUMNS], "rows": drop_rows(records)}
    return {"cases": records, "trajectories": trajectories, "drops": drops}


def map_part(h5, path) -> dict:
    from auxbear.execution.cells import map_axes, rerun_command
    from auxbear.store.mapfile import GRID_METRICS, checked_codes, class_layers

    axes = map_axes(h5)
    shape = tuple(len(a.values) for a in axes)
    if math.prod(shape) > MAX_REPORT_CELLS:
        raise StudyError(
            f"{path}: {math.prod(shape):,} cells; an HTML report draws at most "
            f"{MAX_REPORT_CELLS:,} (use auxbear basin for a PNG, or map a coarser grid)"
        )
    g = h5["map"]

    def grid(name):
        return np.asarray(g[name][()]).reshape(-1).tolist()

    def metric(name):
        data = np.asarray(g[name][()], dtype=float).reshape(-1)
        return [None if not math.isfinite(v) else v for v in data.tolist()]

    # each class grid the file holds, named for what it is: the class at the map's horizon,
    # the class at t_end before the orbit check, the destination
    named = class_layers(h5)
    layers, fractions = {}, {}
    for name, words in named.items():
        codes = checked_codes(g[name][()], name, missing=name != "class").reshape(-1)
        layers[name] = {"values": [None if c < 0 else int(c) for c in codes.tolist()],
                        "units": "", "discrete": True, "label": words["label"],
                        "about": words["about"]}  # fmt: skip
        frac = "class_fraction" if name == "class" else f"{name}_fraction"
        if frac in g:
            fractions[name] = {"fraction": g[frac][()].tolist(),
                               "stderr": g[f"{frac}_stderr"][()].tolist(),
                               "label": f"{words['label']}: fraction of {words['over']}"}  # fmt: skip
    for m in GRID_METRICS:
        units = plain(g[m].attrs.get("units", ""))
        bare = not units or units == "1" or units.startswith("1 ")  # a ratio: no unit shown
        label = METRIC_TITLES.get(m, m if bare else f"{m} [{units}]")
        layers[m] = {"values": metric(m), "units": units, "discrete": False, "label": label,
                     "about": f"grid metric {m}, in simulated cells only"}  # fmt: skip
    paths = [a.path for a in axes]
    simulated = int(np.sum(g["simulated"][()]))
    base_case = plain(h5.attrs["base_case"])
    return {
        "heading": f"Basin map over {' × '.join(paths)}",
        "summary": (
            f"Each cell is case '{base_case}' at its {' and '.join(paths)}: "
            f"{math.prod(shape)} cells, {simulated} simulated "
            f"(refinement depth {int(h5.attrs['refine_levels'])})."
        ),
        "axes": [
            {"path": a.path, "label": plain_label(a.path), "values": list(a.values)} for a in axes
        ],  # fmt: skip
        "shape": list(shape),
        "base_case": base_case,
        "simulated": grid("simulated"),
        "whirl": grid("whirl"),
        "layers": layers,
        "fractions": fractions,
        "refine_levels": int(h5.attrs["refine_levels"]),
        "rerun_command": rerun_command(Path(path).name, "{index}"),
        "key_metrics": list(KEY_METRICS),
    }


def _spread(indices: np.ndarray, k: int) -> np.ndarray:
    """``k`` of ``indices`` evenly spread over them (all of them when there are fewer)."""
    if len(indices) <= k:
        return indices
    return indices[np.unique(np.linspace(0, len(indices) - 1, k).round().astype(int))]


def map_trajectories(path, part, points, max_trajectories, workers, progress):
    """Trajectories of simulated cells, keyed by flat index, and the page's note on them:
    the map's own histories where it kept them, otherwise its cells rerun."""
    simulated = np.flatnonzero(np.asarray(part["simulated"], dtype=bool))
    out = {}
    with open_results(path) as h5:
        if "cases" in h5 and len(h5["cases"]):
            for g in h5["cases"].values():
                if "t" in g and len(out) < max_trajectories:
                    out[str(int(g.attrs["index"]))] = trajectory(g, points)
            return out, f"{len(out)} trajectories from the map file's histories"
        chosen = _spread(simulated, max_trajectories)
        if not len(chosen):
            return out, "no simulated cells"
        from auxbear.execution.cells import cell_study_text

        text = cell_study_text(h5, chosen)
    from auxbear.execution.cells import cell_index
    from auxbear.execution.pipeline import run_study
    from auxbear.study import load_study_text

    loaded = load_study_text(text, f"{path} (cells rerun for the report)")
    with tempfile.TemporaryDirectory(prefix="auxbear-report-") as tmp:
        progress.note(f"rerunning {len(chosen)} simulated cells for their trajectories")
        rerun = run_study(loaded, Path(tmp) / "cells.h5", workers, progress=progress)
        classes = part["layers"]["class"]["values"]
        with open_results(rerun) as h5:
            for g in h5["cases"].values():
                index = cell_index(g.name.rsplit("/", 1)[1])
                traj = trajectory(g, points)
                traj["outcome"] = str(g.attrs["outcome"])
                traj["matches_map"] = traj["outcome"] == CLASSES[classes[index]]
                out[str(index)] = traj
    note = (f"{len(out)} of the map's {len(simulated)} simulated cells, rerun for this page "
            "from the map file's study (the same cases, so the same trajectories)")  # fmt: skip
    return out, note


def orbit_part(h5, points: int) -> dict:
    g = h5["orbit"]
    rows, stride = downsample_rows(g["t"].shape[0], points)
    summary = json.loads(h5.attrs["summary"])
    system = _case_system(h5, summary["case"])
    mult = g["floquet_multipliers"][()]
    return {
        "summary": {k: plain(v) for k, v in g.attrs.items()},
        "orbit": panels(
            g["t"][()][rows],
            g["rotor"][()][rows],
            g["bearing"][()][rows],
            g["contact_force"][()][rows],
            system.rotor.speed,
            system.bearing.clearance,
            stride,
            g["t"].shape[0],
        ),  # fmt: skip
        "multipliers": {"re": mult[:, 0].tolist(), "im": mult[:, 1].tolist()},
    }


def branch_part(h5) -> dict:
    param = plain(h5.attrs["param"])
    g = h5["branch"]
    series = {k: [plain(v) for v in g[k][()].tolist()]
              for k in ("mean_contact_force", "max_rotor_radius", "max_multiplier")}  # fmt: skip
    return {
        "param": param,
        "param_label": plain_label(param),
        "p": g[param][()].tolist(),
        "series": series,
        "stable": g["stable"][()].astype(bool).tolist(),
        "bifurcations": json.loads(h5.attrs["bifurcations"]),
        "stop": plain(h5.attrs["stop"]),
    }


def _case_system(h5, case_name: str):
    """The system of an orbit file's case, resolved from its study."""
    from auxbear.study import load_study_text

    for case in load_study_text(h5.attrs["study_yaml"], h5.filename).cases():
        if case.name == case_name:
            return case.system
    raise StudyError(f"{h5.filename}: its study has no case '{case_name}'")
