"""``auxbear report`` of any results file: the figures its kind calls for (a branch's
bifurcation diagram, a map's basin, a rotor description's Campbell diagram, and each case's
four panels). It sits above the figure modules, which do not import it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from auxbear.errors import StudyError
from auxbear.report.figures import (
    _save,
    bearing_panel,
    force_panel,
    load_traces,
    orbit_panels,
    plt,
)
from auxbear.store.runfile import open_results


def _rotor_description(results):
    """The rotor description a run file's first case ran (None for the paper's system)."""
    from auxbear.rotors.description import RotorSystem

    with open_results(results) as h5:
        if "cases" not in h5 or not len(h5["cases"]):
            return None
        params = json.loads(next(iter(h5["cases"].values())).attrs["parameters"])
    if "auxiliary_bearings" not in params:
        return None
    return RotorSystem.model_validate({k: params[k] for k in RotorSystem.model_fields})


def drop_summary(results, outdir: Path) -> list[Path]:
    """A file of drop cases (``analysis.drop_summary``): its summary table as CSV and the
    drop figure (orbit, contact force, speeds, temperatures against time); none otherwise."""
    import csv

    from auxbear.analysis.drop_summary import COLUMNS, drop_rows
    from auxbear.report.drop import drop_figure
    from auxbear.store.runfile import case_records

    with open_results(results) as h5:
        rows = drop_rows(case_records(h5)) if "cases" in h5 and len(h5["cases"]) else []
    if not rows:
        return []
    stem = Path(results).stem
    table = outdir / f"{stem}-drop-summary.csv"
    with open(table, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["case", "bearing", *(title for _, title, _ in COLUMNS), "whirl episodes"])
        for row in rows:
            out.writerow([row["case"], row["bearing"],
                          *("" if row[k] is None else f"{row[k]:.10g}" for k, _, _ in COLUMNS),
                          row["episodes"]])  # fmt: skip
    return [table, drop_figure(results, outdir / f"{stem}-drop.png")]


def report_run(results, outdir) -> list[Path]:
    """Figures for any results file: per case the paper's four panels (run files, and map
    files with histories), and for map files the basin map with class fractions."""
    outdir = Path(outdir)
    paths = []
    with open_results(results) as h5:  # a bad file fails before any folder is made
        kind = h5.attrs["file_kind"]
        has_cases = "cases" in h5 and len(h5["cases"]) > 0
    if outdir.exists() and not outdir.is_dir():
        raise StudyError(f"{outdir}: exists and is not a folder; give -o a folder for the figures")
    outdir.mkdir(parents=True, exist_ok=True)
    if kind == "branch":
        from auxbear.report.bifurcation import bifurcation_figure

        return [bifurcation_figure(results, outdir / f"{Path(results).stem}-bifurcation.png")]
    if kind == "map":
        from auxbear.report.basin import basin_figure

        paths.append(basin_figure(results, outdir / f"{Path(results).stem}-basin.png"))
        if not has_cases:
            return paths
    description = _rotor_description(results)
    if description is not None:
        from auxbear.report.campbell import campbell_figure
        from auxbear.rotors.campbell import mode_table

        speeds = np.linspace(0.0, 2.0 * description.rotor.speed, 41)
        title = f"{Path(results).stem}: Campbell diagram of the levitated rotor"
        out = outdir / f"{Path(results).stem}-campbell.png"
        paths.append(campbell_figure(mode_table(description, speeds), out, title))
    paths += drop_summary(results, outdir)
    for tr in load_traces(results):
        fig, axes = plt.subplots(2, 2, figsize=(9, 8.5), layout="constrained")
        orbit_panels(axes[0], tr)
        bearing_panel(axes[1, 0], tr, "(c) auxiliary bearing deflection")
        force_panel(axes[1, 1], tr, "(d) contact force")
        fig.suptitle(f"{tr.name}: {tr.outcome}", fontsize=11)
        safe = "".join(ch if ch.isalnum() or ch in "-_.+=," else "_" for ch in tr.name)
        paths.append(_save(fig, outdir / f"{safe}.png"))
    return paths
