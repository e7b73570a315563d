"""``auxbear show``: a results file's cases and metrics, as a table or JSON."""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from auxbear.analysis.classify import CLASS_CODES
from auxbear.store.runfile import case_records, file_info, open_results, plain

_COLUMNS = (
    ("outcome", "class at horizon", "{}"),
    ("whirl", "whirl", "{}"),
    ("peak_contact_force", "peak f_c [N]", "{:.0f}"),
    ("final_mean_contact_force", "mean f_c [N]", "{:.0f}"),
    ("final_contact_fraction", "contact frac", "{:.3f}"),
    ("sync_amplitude", "|sync| [mm]", "mm"),
    ("sync_phase_lag_deg", "lag [deg]", "{:.1f}"),
    ("max_bearing_deflection_cr", "max |z_b|/c_r", "{:.3f}"),
    ("last_contact_time", "last contact [s]", "{:.4f}"),
)
# shown only where some case has them: the orbit check of a rub (attractors.asymptotic)
_RUB_COLUMNS = (
    ("outcome_at_t_end", "class at t_end", "{}"),
    ("orbit_growth_rate", "orbit growth [1/s]", "{:.3g}"),
    ("rub_end_time", "rub ends [s]", "{:.4f}"),
)


def _fmt(value, fmt):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if fmt == "mm":
        return f"{value * 1e3:.4f}"
    return fmt.format(value)


def _fractions(h5, name: str = "class_fraction") -> dict:
    g = h5["map"]
    names = [n.decode() for n in g["class_name"][()]]
    return dict(zip(names, zip(g[name][()], g[f"{name}_stderr"][()], strict=True), strict=True))


def _fraction_sets(h5) -> list[tuple[str, str, dict]]:
    """A map's fractions, each with what it is a fraction of: ``(key, heading, fractions)``
    for the class at the map's horizon, the class at t_end before the orbit check and the
    destination, where the file holds them (``mapfile.class_layers``)."""
    from auxbear.store.mapfile import class_layers

    out = []
    for name, words in class_layers(h5).items():
        key = "class_fraction" if name == "class" else f"{name}_fraction"
        if key in h5["map"]:
            out.append((key, f"the {words['label']}, over {words['over']}", _fractions(h5, key)))
    return out


def _print_fractions(console, sets) -> None:
    for key, heading, fractions in sets:
        # "class fractions:" first, as before: what scripts read for the class at the horizon
        console.print(f"class fractions: {heading}" if key == "class_fraction"
                      else f"fractions of {heading}:")  # fmt: skip
        for name, (p, err) in fractions.items():
            console.print(f"  {name:15s} {p:7.3f} +- {err:.3f}")


def _horizon_caption(records, integration: dict | None) -> str:
    """What the table's class columns are: at which horizon, and the class at t_end."""
    if integration and integration.get("horizon"):
        horizons = {integration["horizon"]}
    else:
        horizons = {r.get("horizon") for r in records} - {None, ""}
    where = (f"the {horizons.pop()} horizon" if len(horizons) == 1
             else "each case's horizon (its horizon in --json)")  # fmt: skip
    return (f"class at horizon: the class at {where}, after the orbit check of a rub; "
            "class at t_end: the final window's class, before it")  # fmt: skip


def map_summary(h5) -> dict:
    """A map file in a few lines: grid, integration, class and destination fractions."""
    info = file_info(h5)
    g = h5["map"]
    axes = json.loads(h5.attrs["axes"])
    summary = {
        "file_kind": "map",
        "study_name": info.get("study_name"),
        "base_case": info.get("base_case"),
        "axes": [
            {
                "path": a["path"],
                "start": min(a["values"]),
                "stop": max(a["values"]),
                "count": len(a["values"]),
            }
            for a in axes
        ],  # fmt: skip
        "grid_count": info.get("grid_count"),
        "simulated_count": info.get("simulated_count"),
        "refine_levels": info.get("refine_levels"),
        "integration": json.loads(info["integration"]) if "integration" in info else None,
    }
    integration = summary["integration"] or {}
    summary["horizon"] = integration.get("horizon")  # the horizon class_fraction is at
    sets = _fraction_sets(h5)
    for key, _, fractions in sets:  # class_fraction, outcome_at_t_end_fraction, destination_
        summary[key] = {k: {"fraction": p, "stderr": e} for k, (p, e) in fractions.items()}
    summary["fraction_of"] = {key: heading for key, heading, _ in sets}
    diverged = int(np.sum(g["class"][()] == CLASS_CODES["diverged"]))
    summary["diverged_count"] = diverged
    for key in ("auxbear_version", "git_commit", "created_utc", "format_version"):
        summary[key] = info.get(key)
    return {k: plain(v) for k, v in summary.items()}


def _print_map_summary(path, s: dict) -> None:
    from rich.console import Console
    from rich.markup import escape

    console = Console(width=None if Console().is_terminal else 160)
    console.print(escape(f"{path}: map of study '{s['study_name']}', case '{s['base_case']}'"))
    for a in s["axes"]:
        console.print(f"  axis {a['path']}: {a['start']:g} to {a['stop']:g}, {a['count']} values")
    console.print(
        f"{s['simulated_count']} of {s['grid_count']} grid points simulated "
        f"(refinement levels {s['refine_levels']})"
    )
    if s["integration"]:
        i = s["integration"]
        tol = f", rtol {i['rtol']:g}" if i.get("rtol") is not None else ""
        console.print(
            f"integration: {i['method']}, dt {i['dt']:g} s ({i.get('dt_meaning', 'step')}){tol}, "
            f"t_end {i['t_end']:g} s, early exit {'on' if i['early_exit'] else 'off'}, "
            f"horizon {i['horizon']}"
        )
    _print_fractions(console, [
        (key, heading, {k: (f["fraction"], f["stderr"]) for k, f in s[key].items()})
        for key, heading in s["fraction_of"].items()
    ])  # fmt: skip
    if s["diverged_count"]:
        console.print(f"{s['diverged_count']} cells diverged; auxbear show --cells lists them")
    console.print(
        f"auxbear {s['auxbear_version']}, commit {s['git_commit']}, written {s['created_utc']}; "
        "every cell: auxbear show --cells"
    )


TABLE_CELLS = 20_000  # above this, --cells prints tab-separated lines as it reads


def _stream_json(records) -> None:
    """A JSON array, one element at a time."""
    out = sys.stdout
    out.write("[")
    for i, rec in enumerate(records):
        out.write(("," if i else "") + "\n" + json.dumps(rec))
    out.write("\n]\n")


def _stream_tsv(records) -> None:
    keys = (
        "case",
        "outcome",
        "whirl",
        "destination",
        "simulated",
        *(k for k, _, _ in _COLUMNS[2:]),
    )
    print("\t".join(keys))
    for rec in records:
        print("\t".join("" if rec.get(k) is None else str(rec.get(k)) for k in keys))


def sample_summary(h5) -> dict:
    """A sample file (Monte Carlo basin stability): per value of the swept parameter, the
    samples run and each class's fraction with its confidence interval."""
    info = file_info(h5)
    b = h5["basin_stability"]
    names = [n.decode() for n in b["class_name"][()]]
    sampling = json.loads(info["sampling"])
    over = sampling.get("over")
    rows = []
    for k in range(len(b["n"])):
        row = {"n": int(b["n"][k]), "stopped": b["stopped"][k].decode()}
        if over:
            row[over["path"]] = over["values"][k]
        row["basin_stability"] = {
            c: {"fraction": float(b["fraction"][k, j]), "ci": [float(b["ci_low"][k, j]),
                                                               float(b["ci_high"][k, j])]}
            for j, c in enumerate(names) if b["count"][k, j] > 0
        }  # fmt: skip
        row["success"] = {"classes": json.loads(info["success_classes"]),
                          "fraction": float(b["success_fraction"][k]),
                          "ci": [float(b["success_ci_low"][k]), float(b["success_ci_high"][k])]}  # fmt: skip
        rows.append(row)
    summary = {"file_kind": "sample", "study_name": info.get("study_name"),
               "base_case": info.get("base_case"), "sampling": sampling,
               "confidence": float(b.attrs["confidence"]), "steps": rows,
               "integration": json.loads(info["integration"])}  # fmt: skip
    for key in ("auxbear_version", "git_commit", "created_utc", "format_version"):
        summary[key] = info.get(key)
    return {k: plain(v) for k, v in summary.items()}


def _print_sample_summary(path, s: dict) -> None:
    draws = ", ".join(
        f"{d['path']} ~ {d['kind']}({', '.join(f'{v:g}' for k, v in d.items() if k not in ('path', 'kind'))})"
        if "path" in d else f"rows of {d['file']}"
        for d in s["sampling"]["draws"]
    )  # fmt: skip
    print(f"{path}: Monte Carlo basin stability of '{s['base_case']}' ({s['study_name']})")
    print(f"  samples: {draws}; seed {s['sampling']['seed']}, at most {s['sampling']['count']}")
    level = f"{100 * s['confidence']:g} %"
    for row in s["steps"]:
        over = s["sampling"].get("over")
        head = f"  {over['path']} = {row[over['path']]:g}: " if over else "  "
        print(f"{head}{row['n']} samples ({row['stopped']}); {level} Clopper-Pearson intervals")
        for c, v in row["basin_stability"].items():
            lo, hi = v["ci"]
            print(f"    {c:16s} {100 * v['fraction']:6.2f} %  [{100 * lo:.2f}, {100 * hi:.2f}]")
        sc = row["success"]
        print(f"    success ({'+'.join(sc['classes'])}): {100 * sc['fraction']:.2f} % "
              f"[{100 * sc['ci'][0]:.2f}, {100 * sc['ci'][1]:.2f}]")  # fmt: skip
    print(f"  auxbear {s['auxbear_version']}, commit {s['git_commit']}, written {s['created_utc']}")


_STATION_COLUMNS = (
    ("outcome", "outcome", "{}"),
    ("whirl", "whirl", "{}"),
    ("peak_contact_force", "peak f_c [N]", "{:.0f}"),
    ("final_mean_contact_force", "mean f_c [N]", "{:.0f}"),
    ("final_contact_fraction", "contact frac", "{:.3f}"),
    ("max_orbit_cr", "max orbit/c_r", "{:.3f}"),
    ("last_contact_time", "last contact [s]", "{:.4f}"),
)


def _station_table(records, escape, Table):
    """Each auxiliary bearing of rotor-description cases (metrics ``<name>.<metric>``)."""
    rows = [r for r in records if r.get("auxiliary_bearings")]
    if not rows:
        return None
    table = Table(title="per auxiliary bearing (the case's outcome is the most severe)")
    table.add_column("case")
    table.add_column("bearing")
    for _, title, _ in _STATION_COLUMNS:
        table.add_column(escape(title), justify="right")  # a unit [s] is not markup
    for rec in rows:
        names = rec["auxiliary_bearings"]
        names = json.loads(names) if isinstance(names, str) else names
        for name in names:
            table.add_row(escape(rec["case"]), escape(name),
                          *(_fmt(rec.get(f"{name}.{k}"), f) for k, _, f in _STATION_COLUMNS))  # fmt: skip
    return table


def _natural_width(table) -> int:
    """The width ``table`` takes unwrapped (a console measures within its own width)."""
    import io

    from rich.console import Console

    return Console(width=10_000, file=io.StringIO()).measure(table).maximum


def _drop_table(records, escape, Table, console):
    """The drop-test summary, a row per case and bearing; where that is wider than the
    console and the transposed table is not (a few drops), a column per case and bearing."""
    from auxbear.analysis.drop_summary import COLUMNS, drop_rows, formatted

    rows = drop_rows(records)
    if not rows:
        return None
    title = ("drop test: per auxiliary bearing (time to rest: to integration.until's speed or "
             "rotor.rundown_speed)")  # fmt: skip
    table = Table(title=title)
    table.add_column("case")
    table.add_column("bearing")
    for _, heading, _ in COLUMNS:
        table.add_column(escape(heading), justify="right")
    cells = [[escape(v) for v in formatted(row)] for row in rows]
    for line in cells:
        table.add_row(*line)
    if _natural_width(table) > console.width:
        turned = Table(title=title)
        turned.add_column("")
        for line in cells:
            turned.add_column(f"{line[0]} {line[1]}", justify="right")  # escaped cells
        for k, (_, heading, _) in enumerate(COLUMNS):
            turned.add_row(escape(heading), *(line[2 + k] for line in cells))
        if _natural_width(turned) <= console.width:
            table = turned
    listed = [
        f"{row['case']} {row['bearing']}: {row['episodes']}" for row in rows if row["episodes"]
    ]
    if listed:  # under the table: each bearing's backward whirl episodes
        table.caption = (
            "backward whirl episodes (start-last backward turn, peak speed): " + "; ".join(listed)
        )
    return table


def show_results(path, as_json: bool = False, cells: bool = False) -> None:
    with open_results(path) as h5:
        info = file_info(h5)
        if info.get("file_kind") in ("orbit", "branch"):  # not a damaged run file: say so
            from auxbear.errors import StudyError

            raise StudyError(
                f"{path}: a file of kind {info['file_kind']!r}; auxbear show reads run, map "
                "and sample files (auxbear report draws this one)"
            )
        if info.get("file_kind") == "sample":
            summary = sample_summary(h5)
            if as_json:
                print(json.dumps(summary, indent=2))
            else:
                _print_sample_summary(path, summary)
            return
        is_map = info.get("file_kind") == "map"
        if is_map and not cells:
            summary = map_summary(h5)
        elif is_map and as_json:  # streamed: any map in bounded memory
            from auxbear.store.mapfile import map_records

            _stream_json(map_records(h5))
            return
        elif is_map:
            from auxbear.store.mapfile import map_records

            if int(info.get("grid_count", 0)) > TABLE_CELLS:
                _stream_tsv(map_records(h5))
                return
            records = list(map_records(h5))
            fractions = _fraction_sets(h5)
        else:
            records = case_records(h5)
            fractions = None
    if is_map and not cells:
        if as_json:
            print(json.dumps(summary, indent=2))
        else:
            _print_map_summary(path, summary)
        return
    if as_json:
        print(json.dumps(records, indent=2))
        return
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    integration = json.loads(info["integration"]) if is_map and "integration" in info else None
    table = Table(title=escape(f"{path}: study '{info.get('study_name')}'"),
                  caption=escape(_horizon_caption(records, integration)))  # fmt: skip
    table.add_column("case")
    rubs = any(r.get("outcome") in ("persistent_rub", "transient_rub") for r in records)
    columns = _COLUMNS + (_RUB_COLUMNS if rubs else ())
    for _, title, _ in columns:
        table.add_column(escape(title), justify="right")  # a unit [s] is not markup
    for rec in records:
        table.add_row(escape(rec["case"]), *(_fmt(rec.get(k), f) for k, _, f in columns))
    console = Console(width=None if Console().is_terminal else 160)
    console.print(table)
    stations = _station_table(records, escape, Table)
    if stations is not None:
        console.print(stations)
    drops = _drop_table(records, escape, Table, console)
    if drops is not None:
        console.print(drops)
    console.print(
        f"auxbear {info.get('auxbear_version')}, commit {info.get('git_commit')}, "
        f"written {info.get('created_utc')}"
    )
    diverged = [r for r in records if r.get("outcome") == "diverged"]
    if fractions:
        console.print(
            f"{info.get('simulated_count')} of {info.get('grid_count')} grid points simulated "
            f"(refinement levels {info.get('refine_levels')})"
        )
        _print_fractions(console, fractions)
    for r in diverged:
        console.print(
            escape(
                f"diverged: {r['case']} at t = {r.get('status_time')} s: {r.get('status_reason')}"
            )
        )


def print_orbit(summary: dict) -> None:
    """``auxbear orbit``'s human-readable summary."""
    s = summary
    mults = [complex(re, im) for re, im in s.get("floquet_multipliers", [])]
    trivial = s.get("trivial_multipliers", [])
    # an orbit Newton did not converge on has multipliers of its last iterate, no verdict
    # (as print_orbit_table says)
    verdict = (
        ("stable" if s.get("stable") else "UNSTABLE")
        if s.get("converged")
        else "not converged (multipliers at the last iterate)"
    )
    print(f"case {s['case']}: periodic orbit of {s['periods']} period(s), T = {s['period']:.6g} s")
    print(
        f"  converged {s['converged']} in {s['iterations']} Newton iterations "
        f"(last step {s['newton_step']:.2g}, residual {s['residual']:.2g} state scales)"
    )
    print(
        f"  mean contact force {s['mean_contact_force']:.1f} N (peak {s['peak_contact_force']:.0f} N), "
        f"contact fraction {s['contact_fraction']:.3f} {s['whirl']}"
    )
    print(
        f"  synchronous vector {s['sync_amplitude'] * 1e3:.4f} mm, lag {s['sync_phase_lag_deg']:.1f} deg"
    )
    if mults:
        print(
            f"  {verdict}: max |mu| = {s['max_multiplier']:.6f}, growth rate {s['growth_rate']:.4g} 1/s"
        )
        for m, t in zip(mults, trivial, strict=True):
            tag = "  (trivial: nothing feeds back)" if t else ""
            print(f"    mu = {m.real:+.6f} {m.imag:+.6f}i   |mu| = {abs(m):.6f}{tag}")
    if "escape_time_estimate" in s:
        print(
            f"  escape time estimate from t0 = {s['t0']:.4f} s: {s['escape_time_estimate']:.3g} s"
        )


def print_orbit_table(rows: list[dict]) -> None:
    """``auxbear orbit --all``: one row per case."""
    head = f"{'case':<40} {'at t_end':<15} {'mean f_c [N]':>12} {'contact':>8} {'max |mu|':>10} {'growth [1/s]':>12}  verdict"
    print(head)
    for r in rows:
        if "error" in r:
            print(f"{r['case']:<40} {r['error']}")
            continue
        verdict = ("stable" if r["stable"] else "unstable") if r["converged"] else "not converged"
        mu = r["max_multiplier"]
        print(
            f"{r['case']:<40} {r['outcome_at_t_end']:<15} {r['mean_contact_force']:>12.1f} "
            f"{r['contact_fraction']:>8.3f} {mu if mu is not None else float('nan'):>10.6f} "
            f"{r['growth_rate'] if r['growth_rate'] is not None else float('nan'):>12.4g}  {verdict}"
        )


def print_branch(summary: dict) -> None:
    """``auxbear continue``: the branch, point by point, and what was found on it."""
    print(f"{summary['param']:>24} {'mean f_c [N]':>12} {'contact':>8} {'max |mu|':>10}  stable")
    for r in summary["branch"]:
        print(
            f"{r['p']:>24.6g} {r['mean_contact_force']:>12.1f} {r['contact_fraction']:>8.3f} "
            f"{r['max_multiplier']:>10.6f}  {'yes' if r['stable'] else 'no'}"
        )
    for b in summary["bifurcations"]:
        print(
            f"{b['kind']} at {summary['param']} = {b['p']:.6g} (between points {b['index'] - 1} and {b['index']})"
        )
    print(f"{summary['points']} points; stopped: {summary['stop']}")
