"""``auxbear check``'s report: the plan of a run or map (``execution.plan``), what happens
to its output, the kernels' compile state; as a dictionary (``--json``) and as text."""

from __future__ import annotations

import typer

SHOWN_CASES = 8  # cases listed by name in the text report; the rest are counted


def report_plan(plan, *, force: bool, resume: bool) -> dict:
    """The report of ``plan``: ``ok`` False (with ``error``) where the output refuses it,
    as ``run`` would before its first trajectory."""
    from auxbear.errors import StudyError
    from auxbear.execution.checkpoint import AlreadyComplete, output_action
    from auxbear.execution.compile import compile_state
    from auxbear.execution.plan import describe

    error = None
    try:
        action = output_action(plan.out, plan.identity, resume=resume, force=force)
    except AlreadyComplete:
        action = "complete"  # --resume of a finished output: run says so and stops
    except StudyError as e:
        action, error = "refused", str(e)
    state = compile_state(plan.cases[0]) if plan.cases else None
    report = describe(plan, action, state)
    if error is not None:
        report["ok"], report["error"] = False, error
    return report


ACTIONS = {"new": "a new file", "overwrite": "overwritten (--force)",
           "resume": "the interrupted run is finished (--resume)",
           "complete": "already complete: nothing to run", "refused": "refused"}  # fmt: skip


def print_report(report: dict) -> None:
    """The report as text; a refused output is the one-line error, exit code 2."""
    from auxbear.machine import gib

    what = {"run": "study", "map": "map of", "sample": "Monte Carlo of"}[report["kind"]]
    source = f" ({report['source']})" if report["source"] else ""
    typer.echo(f"{what} '{report['study']}'{source}: valid")
    count = report["trajectories"]
    if report["kind"] == "map":
        axes = ", ".join(f"{a['path']} {a['first']:g} .. {a['last']:g} ({a['count']})"
                         for a in report["map"]["axes"])  # fmt: skip
        typer.echo(f"  grid: {axes}; {count:,} cells, "
                   f"{report['planned_trajectories']:,} on the coarse grid "
                   f"(refine {report['map']['refine_levels']})")  # fmt: skip
    cases = report["cases"]
    label = "first and last cells" if report["kind"] == "map" else f"{count} case(s)"
    typer.echo(f"  {label}:")
    for c in cases[:SHOWN_CASES]:
        s = c["system"]
        typer.echo(f"    {c['name']}: {s['kind']} rotor, {s['states']} states; start "
                   f"{c['start']} {c['initial'] or ''}".rstrip())  # fmt: skip
    if len(cases) > SHOWN_CASES:
        typer.echo(f"    ... and {len(cases) - SHOWN_CASES} more")
    if report.get("sequence") is not None:
        typer.echo(f"  sequence: the cases in order, one at a time, each from the temperatures "
                   f"the one before left, cooled {report['sequence']['cooling']:g} s between")  # fmt: skip
    i = report["integration"]
    if i is not None:
        tol = f", rtol {i['rtol']:g}" if i["rtol"] is not None else ""
        until = (f", until the spin falls to {i['until_spin_speed']:g} rad/s"
                 if i.get("until_spin_speed") is not None else "")  # fmt: skip
        rows = (f", history bounded to {i['history_rows']:,} rows"
                if i.get("history_rows") is not None else "")  # fmt: skip
        typer.echo(f"  integration: {i['method']}, {i['dt_meaning']} {i['dt']:g} s{tol}, t_end "
                   f"{i['t_end']:g} s{until}, horizon {i['horizon']}, early exit "
                   f"{'on' if i['early_exit'] else 'off'}{rows}")  # fmt: skip
    b = report["budget"]
    t = b["expected_seconds"]
    when = "unknown" if t is None else (f"{t / 60:.0f} min" if t >= 120 else f"{t:.0f} s")
    when = "under a second" if t is not None and t < 1 else f"about {when}"
    coarse = " for the coarse grid (refinement adds to it)" if report["kind"] != "run" else ""
    typer.echo(
        f"  budget: {when} on {b['workers']} worker(s){coarse} before any rub is followed "
        f"past t_end; memory {gib(b['memory_bytes'])}, disk {gib(b['disk_bytes'])}"
    )
    out = report["output"]
    typer.echo(f"  output: {out['path']}: {ACTIONS[out['action']]}")
    c = report["compile"]
    if c is not None:
        state = "compiled" if c["compiled"] else "not compiled: the first run compiles them"
        if c["measured"]:
            state += f" (in {c['measured']['total']:.0f} s)"
        where = "" if c["cache_writable"] else "; the cache is read-only: every run compiles"
        typer.echo(f"  kernels ({c['kernels']}): {state}; cache {c['cache_dir']}{where}")
    if not report["ok"]:
        typer.echo(f"error: {report['error']}", err=True)
        raise typer.Exit(2)
