"""Command-line interface. Thin: parse, call the library, print. Heavy imports (numba, h5py,
matplotlib) happen inside the commands so ``auxbear --help`` is instant."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from auxbear.paths import output_file

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_show_locals=False,
    no_args_is_help=True,
    help="auxbear: rotor / auxiliary bearing contact studies (magnetic bearing systems).",
)

EXIT_BAD_INPUT = 2


def _version(value: bool) -> None:
    if value:
        from auxbear import __version__
        from auxbear.store.provenance import git_commit

        typer.echo(f"auxbear {__version__} (commit {git_commit()})")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="print the version and exit"
    ),
):
    """auxbear: rotor / auxiliary bearing contact studies (magnetic bearing systems)."""


CLUSTER_HELP = "run on Dask: a scheduler address (tcp://host:8786) or local:N worker processes"


def _fail(message: str, code: int = EXIT_BAD_INPUT) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def _guard(fn):
    """Run ``fn`` turning ``StudyError`` into a one-line message and exit code 2 (130 when
    interrupted, with completed work kept)."""
    from auxbear.errors import StudyError
    from auxbear.execution import interrupt

    interrupt.install()
    try:
        return fn()
    except KeyboardInterrupt:
        _fail("interrupted", 130)
    except StudyError as e:
        from auxbear.execution.pipeline import Interrupted

        _fail(str(e), 130 if isinstance(e, Interrupted) else EXIT_BAD_INPUT)


def _emit(result, as_json: bool, printer) -> None:
    """Print a command's result as JSON or through its human-readable printer."""
    if as_json:
        import json

        typer.echo(json.dumps(result, indent=1))
    else:
        printer(result)


@app.command()
def run(
    study: Path = typer.Argument(..., help="study YAML file"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="HDF5 file [<name>.h5]"),
    workers: Optional[int] = typer.Option(
        None, "-j", "--workers", min=1, help="worker processes [all available cores]"
    ),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output"),
    resume: bool = typer.Option(False, "--resume", help="finish an interrupted run"),
    cluster: Optional[str] = typer.Option(None, "--cluster", help=CLUSTER_HELP),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="no progress bar"),
):
    """Run every case of a study and store trajectories and metrics in HDF5."""

    def go():
        from auxbear.cli.progress import RichProgress
        from auxbear.execution.checkpoint import AlreadyComplete
        from auxbear.execution.pipeline import run_study

        try:
            out = run_study(
                study,
                output,
                workers=workers,
                force=force,
                progress=RichProgress(enabled=not quiet),
                resume=resume,
                cluster=cluster,
            )
        except AlreadyComplete as done:
            typer.echo(str(done))
            return
        typer.echo(f"wrote {out}", err=True)

    _guard(go)


@app.command("map")
def map_(
    ctx: typer.Context,
    beta_range: Optional[str] = typer.Option(
        None, "--beta-range", help="initial.beta_deg axis, start:stop:num [deg]"
    ),
    v_range: Optional[str] = typer.Option(
        None, "--v-range", help="initial.V axis, start:stop:num [m/s]"
    ),
    axis: Optional[list[str]] = typer.Option(
        None, "--axis", help="any study path as an axis: PATH=start:stop:num or PATH=v1,v2"
    ),
    base: Optional[Path] = typer.Option(None, "--base", help="base study [Table 1, t_end 0.2 s]"),
    case: Optional[str] = typer.Option(None, "--case", help="case of the base study [first]"),
    output: Path = typer.Option(Path("map.h5"), "-o", "--output", help="HDF5 map file"),
    workers: Optional[int] = typer.Option(
        None, "-j", "--workers", min=1, help="worker processes [all available cores]"
    ),
    refine_levels: Optional[int] = typer.Option(
        None,
        "--refine",
        min=0,
        max=12,
        help="boundary refinement levels: coarse grid every 2**N points, refined where classes "
        "disagree; 0 = full grid [from the grid size: at least 2, a coarse grid of <= 2500 points]",
    ),
    keep_histories: bool = typer.Option(False, "--keep-histories", help="store every trajectory"),
    method: Optional[str] = typer.Option(
        None,
        "--method",
        help="override the base study's integrator: rk4, dopri5, adams or auto (the built-in "
        "base's: auto, sampling every 2e-5 s, early exit); without --dt, that method's default step",
    ),
    dt: Optional[float] = typer.Option(
        None, "--dt", help="override integration.dt (rk4 step, adaptive sampling interval) [s]"
    ),
    rtol: Optional[float] = typer.Option(
        None, "--rtol", help="override integration.rtol (adaptive methods)"
    ),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="override integration.t_end [s]"),
    early_exit: Optional[bool] = typer.Option(
        None, "--early-exit/--no-early-exit", help="override integration.early_exit"
    ),
    horizon: Optional[str] = typer.Option(
        None,
        "--horizon",
        help="asymptotic (the default: rubs checked against their orbit's stability and "
        "followed to where they end) or t_end (rubs checked against their orbit, not followed)",
    ),
    sample: Optional[int] = typer.Option(
        None,
        "--sample",
        min=1,
        help="Monte Carlo basin stability: at most N random samples of the --dist "
        "distributions (or --samples-file rows) instead of a grid",
    ),
    dist: Optional[list[str]] = typer.Option(
        None, "--dist", help="--sample: PATH=uniform:low:high or PATH=normal:mean:std"
    ),
    samples_file: Optional[Path] = typer.Option(
        None,
        "--samples-file",
        help="--sample: a CSV file, a header of study paths, a row per sample",
    ),
    precision: Optional[float] = typer.Option(
        None, "--precision", help="--sample: stop once every class's interval half-width is this"
    ),
    confidence: float = typer.Option(0.95, "--confidence", help="--sample: interval level"),
    seed: int = typer.Option(1, "--seed", help="--sample: random seed"),
    over: Optional[str] = typer.Option(
        None, "--over", help="--sample: the fractions along a parameter, PATH=start:stop:num"
    ),
    success: str = typer.Option(
        "no_contact,recovered", "--success", help="--sample: classes that count as success"
    ),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output"),
    resume: bool = typer.Option(False, "--resume", help="finish an interrupted map"),
    cluster: Optional[str] = typer.Option(None, "--cluster", help=CLUSTER_HELP),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="no progress bar"),
):
    """Basin-of-attraction map over one or two study parameters (beta x V by default), or
    with --sample the basin stability of random disturbances, with confidence intervals."""

    def go():
        from auxbear.cli.progress import RichProgress
        from auxbear.execution.checkpoint import AlreadyComplete

        _, runner, options = _map_job(ctx.params)
        try:
            out = runner(**options, force=force, resume=resume,
                         progress=RichProgress(enabled=not quiet), cluster=cluster)  # fmt: skip
        except AlreadyComplete as done:
            typer.echo(str(done))
            return
        typer.echo(f"wrote {out}", err=True)

    _guard(go)


INTEGRATION_OPTIONS = ("method", "dt", "rtol", "t_end", "early_exit", "horizon")


def _map_job(p: dict):
    """``(planner, runner, options)`` of the options ``p`` as ``map`` parses them: a grid
    (``execution.mapping.plan_map`` and ``run_map``) or, with --sample, a Monte Carlo
    (``execution.montecarlo.plan_sample`` and ``run_sample``); ``options`` are their common
    arguments."""
    from auxbear.errors import StudyError
    from auxbear.execution.maps import Axis, parse_axis, parse_values

    integration = {k: p[k] for k in INTEGRATION_OPTIONS if p[k] is not None}
    axes = []
    if p["beta_range"] is not None:
        axes.append(Axis("initial.beta_deg", parse_values(p["beta_range"], "--beta-range")))
    if p["v_range"] is not None:
        axes.append(Axis("initial.V", parse_values(p["v_range"], "--v-range")))
    axes += [parse_axis(spec) for spec in p["axis"] or []]
    common = {"output": p["output"], "base": p["base"], "case_name": p["case"],
              "workers": p["workers"], "integration": integration}  # fmt: skip
    if p["sample"] is None and not p["dist"] and p["samples_file"] is None:
        from auxbear.execution.mapping import plan_map, run_map

        grid = {"axes": axes, "refine_levels": p["refine_levels"],
                "keep_histories": p["keep_histories"]}  # fmt: skip
        return plan_map, run_map, {**common, **grid}
    from auxbear.execution.montecarlo import Draws, parse_distribution, plan_sample, run_sample

    if axes or p["refine_levels"] is not None or p["keep_histories"]:
        raise StudyError(
            "--sample draws random points: give --dist or --samples-file, not grid axes, "
            "--refine or --keep-histories"
        )
    if p["samples_file"] is not None:
        if p["dist"]:
            raise StudyError("give --dist or --samples-file, not both")
        draws = Draws.from_file(p["samples_file"], p["sample"])
    else:
        if p["sample"] is None:
            raise StudyError("--dist needs --sample N (the most samples to run)")
        dists = [parse_distribution(d) for d in p["dist"] or []]
        draws = Draws.from_distributions(dists, p["sample"], p["seed"])
    success = tuple(c.strip() for c in p["success"].split(",") if c.strip())
    sampling = {"draws": draws, "precision": p["precision"], "confidence": p["confidence"],
                "over": parse_axis(p["over"]) if p["over"] else None, "success": success}  # fmt: skip
    return plan_sample, run_sample, {**common, **sampling}


@app.command(context_settings={"ignore_unknown_options": True})
def check(
    args: Optional[list[str]] = typer.Argument(
        None,
        metavar="[STUDY] [MAP-OPTIONS]",
        help="study YAML file; with --map, the map's base study (optional) and map's options",
    ),  # every word in order: map's options are parsed by map's own parser
    as_map: bool = typer.Option(
        False,
        "--map",
        help="check the map (or --sample) that `auxbear map` would run with the "
        "options given, as `map` takes them",
    ),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="the output to check"),
    workers: Optional[int] = typer.Option(
        None, "-j", "--workers", min=1, help="worker processes the budget is for [all cores]"
    ),
    force: bool = typer.Option(
        False, "--force", help="as run's: an existing output is overwritten"
    ),
    resume: bool = typer.Option(False, "--resume", help="as run's: an interrupted run is finished"),
    as_json: bool = typer.Option(False, "--json", help="the report as JSON"),
):
    """Check a study (or a map) before running it, writing nothing: it validates, resolves
    every case (a map: its grid's first and last cells), and reports the integration as it
    will run, the memory, disk and time it needs, what happens to the output, and whether
    the kernels are compiled. Exit code 0 when `run` (or `map`) would start, else 2."""
    from auxbear.errors import StudyError

    def go():
        from auxbear.cli.check import report_plan

        planner, options = _check_job(list(args or []), as_map, output, workers)
        return report_plan(planner(**options), force=force, resume=resume)

    if not as_json:
        from auxbear.cli.check import print_report

        print_report(_guard(go))
        return
    import json

    try:
        report = go()
    except StudyError as e:
        report = {"ok": False, "error": str(e)}
    typer.echo(json.dumps(report, indent=1))
    if not report["ok"]:
        raise typer.Exit(EXIT_BAD_INPUT)


def _check_job(words: list[str], as_map: bool, output, workers):
    """``(planner, options)`` of ``auxbear check``: the run's, or with --map the map's from
    the words after the study, parsed by ``map``'s own parser."""
    from auxbear.errors import StudyError

    study = Path(words.pop(0)) if words and not words[0].startswith("-") else None
    if not as_map:
        if words:
            raise StudyError(f"unknown option(s) {' '.join(words)}: map options need --map")
        if study is None:
            raise StudyError("give the study to check (auxbear check STUDY), or --map")
        from auxbear.execution.pipeline import plan_run

        return plan_run, {"study": study, "output": output, "workers": workers}
    command = typer.main.get_command(app).commands["map"]
    try:
        p = command.make_context("auxbear check --map", words).params
    except typer.exceptions.TyperException as e:  # click's usage errors, in typer's copy
        message = e.format_message() if hasattr(e, "format_message") else str(e)
        raise StudyError(f"--map: {message}") from None
    if study is not None:
        if p["base"] is not None:
            raise StudyError("give the base study once: as STUDY or as --base")
        p["base"] = study
    p["output"] = output if output is not None else p["output"]
    p["workers"] = workers if workers is not None else p["workers"]
    planner, _, options = _map_job(p)
    return planner, options


@app.command()
def orbit(
    study: Path = typer.Argument(..., help="study YAML file"),
    case: Optional[str] = typer.Option(None, "--case", help="case of the study [the first]"),
    periods: int = typer.Option(
        1, "--periods", min=1, help="forcing periods per orbit (subharmonics)"
    ),
    as_json: bool = typer.Option(False, "--json", help="print the result as JSON"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="HDF5 orbit file"),
    every: bool = typer.Option(False, "--all", help="every case of the study: one row each"),
):
    """Periodic orbit a case's trajectory settles on (Newton shooting), with its Floquet
    multipliers and stability."""

    def go():

        from auxbear.attractors.orbit_file import case_orbit, orbit_table, write_orbit
        from auxbear.store.provenance import provenance
        from auxbear.study import load_study

        if output is not None:
            output_file(output, "-o")  # before the solve, so nothing computed is lost
        loaded = load_study(study)
        if every:
            from auxbear.cli.show import print_orbit_table

            _emit(orbit_table(loaded, periods), as_json, print_orbit_table)
            return
        summary, check = case_orbit(loaded, case, periods)
        if output is not None:
            root = {"study_name": loaded.study.name, "study_yaml": loaded.text, **provenance()}
            typer.echo(f"wrote {write_orbit(output, summary, check, root)}", err=True)
        from auxbear.cli.show import print_orbit

        _emit(summary, as_json, print_orbit)

    _guard(go)


@app.command("continue")
def continue_(
    study: Path = typer.Argument(..., help="study YAML file"),
    param: str = typer.Option(..., "--param", help="study path and range: PATH=start:stop"),
    case: Optional[str] = typer.Option(None, "--case", help="case of the study [the first]"),
    step: float = typer.Option(0.02, help="first arclength step [scales]"),
    max_step: float = typer.Option(0.1, help="largest arclength step [scales]"),
    max_points: int = typer.Option(200, min=2, help="most branch points"),
    as_json: bool = typer.Option(False, "--json", help="print the branch as JSON"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="HDF5 branch file"),
):
    """Pseudo-arclength continuation of a case's periodic orbit over a study path, with
    folds, period doublings and Neimark-Sacker points from the Floquet multipliers."""

    def go():

        from auxbear.attractors.branch import branch_summary, continue_case, write_branch
        from auxbear.errors import StudyError
        from auxbear.execution.maps import parse_values
        from auxbear.store.provenance import provenance
        from auxbear.study import load_study

        if output is not None:
            output_file(output, "-o")  # before the branch is traced, so nothing is lost
        path, sep, rng = param.partition("=")
        parts = rng.split(":")
        if not sep or len(parts) != 2:
            raise StudyError(
                f"--param {param}: give PATH=start:stop, e.g. magnetic_bearing.w_I=10:2"
            )
        start, stop = (
            parse_values(parts[0], "--param start")[0],
            parse_values(parts[1], "--param stop")[0],
        )
        loaded = load_study(study)
        problem, branch = continue_case(
            loaded, case, path, start, stop, step=step, max_step=max_step, max_points=max_points
        )
        summary = branch_summary(problem, branch)
        if output is not None:
            root = {
                "study_name": loaded.study.name,
                "study_yaml": loaded.text,
                "case": case or loaded.raw["cases"][0]["name"],
                **provenance(),
            }
            typer.echo(f"wrote {write_branch(output, problem, branch, root)}", err=True)
        from auxbear.cli.show import print_branch

        _emit(summary, as_json, print_branch)

    _guard(go)


@app.command()
def show(
    results: Path = typer.Argument(..., help="HDF5 results file"),
    as_json: bool = typer.Option(False, "--json", help="print JSON (a map: its summary)"),
    cells: bool = typer.Option(
        False, "--cells", help="a map file: every grid cell, one row (or JSON object) each"
    ),
):
    """Print the cases of a run file with their metrics, or a map file's summary (class
    fractions, grid, integration), and where the file came from."""

    def go():
        from auxbear.cli.show import show_results

        show_results(results, as_json, cells)

    _guard(go)


@app.command()
def report(
    results: Path = typer.Argument(..., help="HDF5 results file (run, map, orbit or branch)"),
    output: Optional[Path] = typer.Option(
        None,
        "-o",
        "--output",
        "--outdir",
        help="PNG: the folder [results/figures]; --html: the page [<file stem>.html]",
    ),
    as_html: bool = typer.Option(
        False, "--html", help="one self-contained, explorable HTML page (needs auxbear[report])"
    ),
    points: int = typer.Option(800, help="--html: displayed rows per trajectory, at most"),
    max_trajectories: int = typer.Option(
        400, help="--html, a map: trajectories embedded in the page, at most"
    ),
    workers: Optional[int] = typer.Option(
        None,
        "-j",
        "--workers",
        min=1,
        help="--html, a map without histories: workers rerunning its cells [all available cores]",
    ),
):
    """Figures of a results file: the paper's four panels per case as PNGs, or with --html
    one page to explore (a map's cells by hover and click, a run's cases in a table)."""

    def go():
        if as_html:
            from auxbear.cli.progress import RichProgress
            from auxbear.report.explore import payload
            from auxbear.report.page import write_page

            out = output if output is not None else Path(f"{results.stem}.html")
            data = payload(results, points, max_trajectories, workers, RichProgress())
            path = write_page(data, out)
            typer.echo(f"wrote {path} ({path.stat().st_size / 2**20:.1f} MiB)", err=True)
            return
        from auxbear.report.results_figures import report_run

        for path in report_run(results, output or Path("results/figures")):
            typer.echo(f"wrote {path}", err=True)

    _guard(go)


@app.command()
def cell(
    results: Path = typer.Argument(..., help="HDF5 map file"),
    index: int = typer.Option(
        ..., "--index", help="the cell's flat index (show --cells lists them)"
    ),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", help="run file [cell-<index>.h5]"
    ),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output"),
):
    """Rerun one cell of a map with its histories, into a run file (report, figure, show
    read it): the map's own case for that cell."""

    def go():
        from auxbear.cli.progress import RichProgress
        from auxbear.execution.cells import cell_study_text
        from auxbear.execution.pipeline import run_study
        from auxbear.store.runfile import open_results
        from auxbear.study import load_study_text

        with open_results(results) as h5:
            text = cell_study_text(h5, [index])
        loaded = load_study_text(text, f"{results} cell {index}")
        out = output if output is not None else Path(f"cell-{index}.h5")
        path = run_study(loaded, out, 1, force, RichProgress())
        typer.echo(f"wrote {path}", err=True)

    _guard(go)


@app.command()
def figure(
    number: str = typer.Argument(
        ..., help="paper figure 3 to 8, 'forces' (every case) or 'drop' (orbit, force, speeds)"
    ),
    results: Path = typer.Argument(..., help="HDF5 run file of that figure's study"),
    output: Path = typer.Option(..., "-o", "--output", help="PNG file"),
    case: Optional[str] = typer.Option(None, help="case to draw [the first]"),
):
    """Draw one of the paper's figures in its layout from a run file."""

    def go():
        from auxbear.errors import StudyError
        from auxbear.report.figures import forces_figure, paper_figure

        if number == "forces":
            typer.echo(f"wrote {forces_figure(results, output)}", err=True)
        elif number == "drop":
            from auxbear.report.drop import drop_figure

            typer.echo(f"wrote {drop_figure(results, output)}", err=True)
        elif number.isdigit():
            typer.echo(f"wrote {paper_figure(int(number), results, output, case)}", err=True)
        else:
            raise StudyError(
                f"figure '{number}': give a paper figure number (3-8), 'forces' or 'drop'"
            )

    _guard(go)


@app.command()
def basin(
    results: Path = typer.Argument(..., help="HDF5 map file"),
    output: Path = typer.Option(..., "-o", "--output", help="PNG file"),
    title: Optional[str] = typer.Option(None, help="figure title"),
    metric: Optional[str] = typer.Option(
        None,
        "--metric",
        help="draw this grid metric instead of the classes, e.g. rub_end_time (the escape-time map)",
    ),
):
    """Draw a map file's basin of attraction (classes coloured) and class fractions, or a
    sample file's basin stability with its intervals."""

    def go():
        from auxbear.report.basin import basin_figure, metric_figure
        from auxbear.store.runfile import open_results

        with open_results(results) as h5:
            kind = h5.attrs["file_kind"]
        if kind == "sample":
            from auxbear.report.stability import stability_figure

            typer.echo(f"wrote {stability_figure(results, output, title)}", err=True)
            return
        if metric is not None:
            typer.echo(f"wrote {metric_figure(results, output, metric)}", err=True)
            return
        typer.echo(f"wrote {basin_figure(results, output, title)}", err=True)

    _guard(go)


@app.command()
def structure(
    results: Path = typer.Argument(..., help="HDF5 map file"),
    box: int = typer.Option(5, "--box", help="basin entropy box side [cells]"),
    layer: str = typer.Option(
        "class",
        "--layer",
        help="class (the class at the map's horizon, after the orbit check) or destination",
    ),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
):
    """A map's basin structure: basin entropy and boundary basin entropy (the ln 2 test
    for a fractal boundary), the uncertainty exponent, and the fraction recovered within T."""

    def go():
        from auxbear.analysis.map_structure import print_structure, structure_summary
        from auxbear.store.runfile import open_results

        with open_results(results) as h5:
            summary = structure_summary(h5, box, layer=layer)
        _emit(summary, as_json, lambda s: print_structure(results, s))

    _guard(go)


@app.command()
def modes(
    file: Path = typer.Argument(..., help="study or system YAML (paper-table1 too)"),
    speed_range: Optional[str] = typer.Option(
        None, "--speed-range", help="start:stop:num [rad/s]; default the rotor's speed"
    ),
    free_free: bool = typer.Option(
        False, "--free-free", help="the bare rotor, unsupported (as modal-tested on soft supports)"
    ),
    as_json: bool = typer.Option(False, "--json", help="one JSON object per mode and speed"),
    plot: Optional[Path] = typer.Option(
        None, "--plot", help="also draw the Campbell diagram (PNG)"
    ),
    static_correction: bool = typer.Option(
        False,
        "--static-correction",
        help="also list a reduced shaft's static-correction roots, marked (they are not modes)",
    ),
):
    """Natural frequencies, damping ratios and whirl directions of the linearised levitated
    rotor (magnetic bearings linearised at the centre, auxiliary bearings out of contact).
    A reduced shaft's static correction adds roots that are not modes of the shaft: they are
    left out, and a note says how many."""

    def go():
        import json

        from auxbear.errors import StudyError
        from auxbear.rotors.campbell import load_description, root_table, static_correction_note
        from auxbear.rotors.model import station_model

        system = load_description(file)
        if speed_range is None:
            speeds = [system.rotor.speed]
        else:
            try:
                start, stop, num = speed_range.split(":")
                import numpy as np

                speeds = np.linspace(float(start), float(stop), int(num)).tolist()
            except ValueError:
                raise StudyError(
                    f"--speed-range '{speed_range}': give start:stop:num, e.g. 0:2000:21"
                )
            if int(num) < 1 or float(start) < 0:
                raise StudyError("--speed-range: num >= 1 and speeds >= 0 [rad/s]")
        every = root_table(system, speeds, free_free)
        rows = every if static_correction else [r for r in every if not r["static_correction"]]
        margins = {} if free_free else _margins(system, speeds)
        for r in rows:
            r.update({k: margins[r["speed"]][k] for k in ("stable", "largest_real_part")}
                     if margins else {})  # fmt: skip
        shapes = station_model(system).basis.static_shapes
        note = static_correction_note(every, shapes, static_correction)
        if as_json:
            typer.echo(json.dumps(rows, indent=1))
        else:
            typer.echo(f"{'speed [rad/s]':>14} {'mode':>5} {'f [Hz]':>10} {'zeta':>8}  whirl")
            for r in rows:
                mode = "-" if r["mode"] is None else str(r["mode"])
                whirl = (
                    f"{r['whirl']:<8}  static correction" if r["static_correction"] else r["whirl"]
                )
                typer.echo(f"{r['speed']:14.1f} {mode:>5} {r['frequency_hz']:10.2f} "
                           f"{r['damping_ratio']:8.4f}  {whirl}")  # fmt: skip
        if not as_json:
            for m in margins.values():
                roots = ", ".join(f"{r:.1f}" for r in m["real_roots"])
                roots = (f"real roots {roots} 1/s (the controllers' and the rotor's: a PID's "
                         "integrals, a low-pass's poles)" if roots else "no real roots")  # fmt: skip
                typer.echo(f"at {m['speed']:g} rad/s the closed loop is "
                           f"{'stable' if m['stable'] else 'UNSTABLE'}: largest real part "
                           f"{m['largest_real_part']:.2f} 1/s, least damping ratio "
                           f"{m['least_damping_ratio']:.4f}; {roots}")  # fmt: skip
        if note is not None:
            typer.echo(note, err=as_json)  # beside the JSON, not in it
        if not free_free and any(mb.digital is not None for mb in system.magnetic_bearings):
            typer.echo("note: the modes listed are the digital controllers' continuous designs'; "
                       "the stability line is the sampled loop's (its exact roots at the "
                       "samples, with the hold and the delay)", err=as_json)  # fmt: skip
        if plot is not None:
            from auxbear.report.campbell import campbell_figure

            kind = "free-free rotor" if free_free else "levitated rotor"
            path = campbell_figure(rows, plot, f"{file.stem}: Campbell diagram, {kind}")
            typer.echo(f"wrote {path}", err=True)

    _guard(go)


@app.command()
def sensitivity(
    file: Path = typer.Argument(..., help="study or system YAML (paper-table1 too)"),
    speed: Optional[float] = typer.Option(
        None, "--speed", min=0.0, help="rotor speed [rad/s] [the rotor's]"
    ),
    f_min: float = typer.Option(1.0, "--f-min", min=1e-3, help="lowest frequency [Hz]"),
    f_max: float = typer.Option(10_000.0, "--f-max", help="highest frequency [Hz]"),
    as_json: bool = typer.Option(False, "--json", help="the peaks as JSON"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="also draw |S| over frequency (PNG)"),
    measure: bool = typer.Option(
        False,
        "--measure",
        help="also measure S in the time domain, as at commissioning: a "
        "multisine injected at each controller output in the nonlinear kernel (seconds each)",
    ),
):
    """Each magnetic bearing's closed-loop sensitivity S = 1 / (1 + G C) per axis, the others'
    loops closed, from the linearised levitated rotor (every mode and bearing coupled): its
    peak, the frequency of the peak and the ISO 14839-3 zone (A < 3, B < 4, C < 5, D)."""

    def go():
        import json

        from auxbear.errors import StudyError
        from auxbear.rotors.campbell import load_description
        from auxbear.rotors.loop_stability import stability
        from auxbear.rotors.model import station_model
        from auxbear.rotors.sensitivity import loop, peaks

        if not f_min < f_max:
            raise StudyError(f"--f-min {f_min:g} Hz must be below --f-max {f_max:g} Hz")
        system = load_description(file)
        if speed is not None:  # the linear loop and the measured one at the same speed
            rotor = system.rotor.model_copy(update={"speed": speed})
            system = system.model_copy(update={"rotor": rotor})
        w = system.rotor.speed
        model = station_model(system)
        lp = loop(model, w)
        if not lp.channels:
            raise StudyError(f"{file}: no working magnetic bearing, so no loop to measure")
        _warn_unstable(model, w, file)
        top = f_max
        if model.sample_period is not None and f_max > 0.5 / model.sample_period:
            top = 0.5 / model.sample_period  # past Nyquist S(jw) is no sampled loop's response
            typer.echo(f"note: the peak is sought up to the digital controllers' Nyquist "
                       f"frequency, {top:.6g} Hz (--f-max {f_max:g} Hz is above it)", err=True)  # fmt: skip
        if not f_min < top:
            raise StudyError(f"--f-min {f_min:g} Hz must be below the Nyquist frequency "
                             f"{top:.6g} Hz of the digital controllers")  # fmt: skip
        found = [p.as_dict() for p in peaks(lp, f_min, top)]
        # an unstable loop has no steady response to an injection: |S| on the jw axis is
        # then no measured sensitivity, and ISO 14839-3's zones grade nothing
        margin = stability(model, w)
        if not margin.stable:
            for p in found:
                p["zone"] = "unstable"
        measured = _measured(system, lp) if measure else None
        if as_json:
            report = {
                "speed": w,
                "f_min_hz": f_min,
                "f_max_hz": top,
                "stable": margin.stable,
                "largest_real_part": margin.largest_real_part,
                "channels": found,
            }
            typer.echo(json.dumps(report | ({"measured": measured} if measure else {}),
                                  indent=1))  # fmt: skip
        else:
            typer.echo(f"sensitivity at {w:g} rad/s, {f_min:g} to {top:g} Hz (ISO 14839-3)")
            typer.echo(f"{'bearing':>8} {'axis':>4} {'peak |S|':>9} {'dB':>6} {'f [Hz]':>9}  zone")
            for p in found:
                typer.echo(f"{p['bearing']:>8} {p['axis']:>4} {p['peak']:9.3f} "
                           f"{p['peak_db']:6.1f} {p['frequency_hz']:9.2f}  {p['zone']}")  # fmt: skip
            if not margin.stable:
                typer.echo(f"the closed loop is UNSTABLE at {w:g} rad/s (largest real part "
                           f"{margin.largest_real_part:.2f} 1/s, auxbear modes): |S| on the "
                           "jw axis is no sensitivity a measurement would see, and no zone "
                           "applies")  # fmt: skip
            if measure:
                _print_measured(measured)
        if plot is not None:
            from auxbear.report.sensitivity import sensitivity_figure

            title = f"{file.stem} at {w:g} rad/s" + ("" if margin.stable else ": UNSTABLE loop")
            out = sensitivity_figure(lp, f_min, top, plot, title)
            typer.echo(f"wrote {out}", err=True)

    _guard(go)


def _warn_unstable(model, speed: float, file: Path) -> None:
    """``auxbear sensitivity``: a warning, beside the output, where the levitated loop is
    unstable: S = 1 / (1 + G C) is then no sensitivity, and its zone means nothing."""
    from auxbear.rotors.loop_stability import stability

    st = stability(model, speed)
    if not st.stable:
        typer.echo(
            f"warning: {file}: the levitated loop is UNSTABLE at {speed:g} rad/s (largest real "
            f"part {st.largest_real_part:.3g} 1/s; auxbear modes): the S of an unstable loop "
            "is not its sensitivity, and the zone below does not apply",
            err=True,
        )


def _measured(system, lp) -> list[dict]:
    """``auxbear sensitivity --measure``: each channel's S measured at the tones
    (``rotors.sensitivity_measure``) beside the linear one, a row per tone."""
    from auxbear.rotors.sensitivity import sensitivities
    from auxbear.rotors.sensitivity_measure import levitated_case, measure

    stations = levitated_case(system)
    names = [mb.name for mb in system.magnetic_bearings]
    rows = []
    for c, (bearing, axis) in enumerate(lp.channels):
        f, got = measure(stations, names.index(bearing), "xy".index(axis))
        lin = sensitivities(lp, f)[:, c]
        rows += [{"bearing": bearing, "axis": axis, "frequency_hz": float(fi),
                  "measured": float(abs(a)), "linear": float(abs(b))}
                 for fi, a, b in zip(f, got, lin, strict=True)]  # fmt: skip
    return rows


def _print_measured(rows: list[dict]) -> None:
    typer.echo("measured in the time domain (multisine at the controller output):")
    typer.echo(f"{'bearing':>8} {'axis':>4} {'f [Hz]':>9} {'|S| measured':>13} {'|S| linear':>11}")
    for r in rows:
        typer.echo(f"{r['bearing']:>8} {r['axis']:>4} {r['frequency_hz']:9.2f} "
                   f"{r['measured']:13.3f} {r['linear']:11.3f}")  # fmt: skip
    worst = max(abs(r["measured"] / r["linear"] - 1) for r in rows)
    typer.echo(
        f"largest difference {100 * worst:.1f} % (the linear loop is the centre's; an "
        f"unbalance orbit moves the measured one)"
    )


def _margins(system, speeds) -> dict:
    """``auxbear modes``: the closed loop's stability at each speed
    (``rotors.linearised.stability``), by speed."""
    from auxbear.rotors.loop_stability import stability
    from auxbear.rotors.model import station_model

    model = station_model(system)
    return {float(w): stability(model, float(w)).as_dict() for w in speeds}


@app.command("estimate-phase")
def estimate_phase(
    base: Optional[Path] = typer.Option(None, "--base", help="study whose system to use [Table 1]"),
    sensor_noise: float = typer.Option(1e-6, help="position sensor noise per axis [m]"),
    duration: float = typer.Option(0.1, help="levitated record length [s]"),
    seed: int = typer.Option(12345, help="noise seed"),
):
    """Estimate the unbalance phase from the levitated synchronous response, with its error."""

    def go():
        import math

        from auxbear.model.estimate import estimate_unbalance_phase
        from auxbear.study import build_system, load_study, merge

        def line(est, true_deg, where=""):
            typer.echo(
                f"{where}unbalance phase estimate {math.degrees(est.phase):.3f} deg "
                f"+- {math.degrees(est.std):.3f} deg (standard error, {est.samples} samples); "
                f"true {true_deg:g} deg"
            )

        system = build_system({}, "table1")
        if base is not None:
            loaded = load_study(base)
            if not isinstance(loaded.study.system, str):  # a description: every bearing's
                from auxbear.rotors.phase_estimate import estimate_phases

                st = loaded.cases()[0].stations
                ests = estimate_phases(st, sensor_noise, duration, seed)
                for a, s, est in zip(st.model.system.auxiliary_bearings,
                                     st.model.bearing_systems, ests, strict=True):  # fmt: skip
                    line(est, s.rotor.unbalance_phase_deg, f"bearing {a.name}: ")
                return
            first = loaded.raw["cases"][0].get("parameters", {})
            system = build_system(merge(loaded.study.parameters, first), str(base))
        est = estimate_unbalance_phase(system, sensor_noise, duration, seed)
        line(est, system.rotor.unbalance_phase_deg)

    _guard(go)


def main() -> None:  # console-script entry point
    try:
        app()
    except BrokenPipeError:
        sys.exit(1)


if __name__ == "__main__":
    main()
