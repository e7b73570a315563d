"""A study from YAML to a finished HDF5 file: load, validate, run, collect, assemble."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

import auxbear
from auxbear.errors import StudyError
from auxbear.run import interrupt
from auxbear.run.checkpoint import AlreadyComplete, ResultSink
from auxbear.run.executors import ProgressReporter, iterate_with_progress
from auxbear.store.provenance import provenance
from auxbear.store.runfile import CaseRecord, copy_cases
from auxbear.study import load_study


class Interrupted(StudyError):
    """The run was stopped (Ctrl-C, SIGTERM); completed cases are kept for ``--resume``."""


def identity(kind: str, raw_study: dict, extra=None) -> str:
    """Hash of what defines the results: a resumed run must have the same one."""
    blob = json.dumps(
        {"kind": kind, "study": raw_study, "extra": extra, "version": auxbear.__version__},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _stopped(sink, done_count: int, total: int, what: str, cause: BaseException):
    """The error for a run that stopped early (Ctrl-C, lost cluster), after saving its work."""
    sink.flush()
    why = "interrupted" if isinstance(cause, KeyboardInterrupt) else str(cause)
    return Interrupted(
        f"{why}; {done_count} of {total} {what} are saved in {sink.parts}; rerun with "
        "--resume to finish"
    )


def run_study(
    study_path,
    output=None,
    workers: int = 1,
    force: bool = False,
    progress=True,
    resume: bool = False,
    cluster: str | None = None,
) -> Path:
    loaded = load_study(study_path)
    cases = loaded.cases()  # every case validated before anything runs or is written
    out = Path(output) if output is not None else Path(f"{loaded.study.name}.h5")
    root = {
        "file_kind": "run",
        "study_name": loaded.study.name,
        "study_yaml": loaded.text,
        "study_file": str(study_path),
        **provenance(),
    }
    try:
        sink = ResultSink(out, identity("run", loaded.raw), resume=resume, force=force)
    except AlreadyComplete as done:
        print(f"{done}")
        return out
    from auxbear.run.cluster import ClusterLost, make_runner

    warm = {"warm_case": cases[0], "parent_fds": (sink.lock_file.fileno(),)} if cases else {}
    with sink, make_runner(workers, cluster, **warm) as runner:
        finished = sink.done()
        todo = [c for c in cases if c.name not in finished]
        results = iterate_with_progress(
            runner.run(todo),
            len(cases),
            loaded.study.name,
            enabled=progress,
            completed=len(finished),
        )
        try:
            for case, result in results:
                sink.add(CaseRecord.from_result(case, result))
                interrupt.check()
        except (KeyboardInterrupt, ClusterLost) as e:
            raise _stopped(sink, len(sink.done()), len(cases), "cases", e) from None
        return sink.finish(copy_cases, root)


# --- maps ------------------------------------------------------------------------------------
DEFAULT_MAP_BASE = """\
name: map
description: "Table 1 system, eq. 15 initial conditions (built-in base of auxbear map)"
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: map
    initial: {V: 0.3, beta_deg: 135}
"""


MANIFOLD_MIN_POINTS = 100


def run_map(
    axes,
    output,
    base=None,
    case_name=None,
    workers=1,
    refine_levels=0,
    keep_histories=False,
    force=False,
    resume=False,
    progress=True,
    cluster: str | None = None,
    integration: dict | None = None,
) -> Path:
    import dataclasses

    from auxbear.run.maps import check_axes, flat_index, refine, shape_of
    from auxbear.store.mapfile import cell_name, write_map
    from auxbear.study import load_study_text, resolve_case, set_path

    check_axes(axes)
    loaded = load_study(base) if base is not None else load_study_text(DEFAULT_MAP_BASE, "map")
    if integration:  # command-line overrides of the base study's integration settings
        import yaml

        raw = json.loads(json.dumps(loaded.raw))
        raw["integration"] = {**raw.get("integration", {}), **integration}
        loaded = load_study_text(yaml.safe_dump(raw, sort_keys=False), loaded.source)
    raw_cases = loaded.raw["cases"]
    names = [c["name"] for c in raw_cases]
    if case_name is None:
        k = 0
    elif case_name in names:
        k = names.index(case_name)
    else:
        raise StudyError(f"--case {case_name}: no such case in the base study; cases: {names}")
    base_raw = raw_cases[k]
    shape = shape_of(axes)
    from auxbear.study import MAX_CASES

    if math.prod(shape) > MAX_CASES:
        raise StudyError(f"the map grid has {math.prod(shape)} points, more than {MAX_CASES}")
    paths = [a.path for a in axes]
    # An orbit's manifold (12 trajectories followed to where they end) pays only where many
    # points share one system: the initial-condition axes. Fewer than MANIFOLD_MIN_POINTS
    # per system, and each transient rub is followed by itself.
    per_system = math.prod(len(a.values) for a in axes if a.path.startswith("initial."))
    reuse_manifold = per_system >= MANIFOLD_MIN_POINTS

    def case_at(idx):
        raw = json.loads(json.dumps(base_raw))
        values = tuple(a.values[i] for a, i in zip(axes, idx, strict=True))
        for p, v in zip(paths, values, strict=True):
            set_path(raw, p, v)
        raw["name"] = cell_name(base_raw["name"], axes, idx)
        case = resolve_case(
            loaded.study, raw, loaded.source, f"cases[{k}]", dict(zip(paths, values, strict=True))
        )
        case = dataclasses.replace(
            case, index=flat_index(idx, shape), manifold_reuse=reuse_manifold
        )
        if not keep_histories:  # two saved rows: the kernel needs somewhere to write
            case = dataclasses.replace(case, save_every=case.n_steps)
        return case

    # Validate every point before anything runs (a bad value fails in the first second).
    grid = {idx: case_at(idx) for idx in np.ndindex(*shape)}
    out = Path(output)
    axes_json = [{"path": a.path, "values": list(a.values)} for a in axes]
    ident = identity(
        "map",
        loaded.raw,
        {
            "axes": axes_json,
            "case": base_raw["name"],
            "refine": refine_levels,
            "histories": keep_histories,
        },
    )
    root = {
        "file_kind": "map",
        "study_name": loaded.study.name,
        "study_yaml": loaded.text,
        "base_case": base_raw["name"],
        "axes": json.dumps(axes_json),
        "refine_levels": refine_levels,
        "grid_count": len(grid),
        **provenance(),
    }

    def describe(case, result):
        return CaseRecord.from_result(case, result, history=keep_histories, describe=keep_histories)

    try:
        sink = ResultSink(out, ident, resume=resume, force=force)
    except AlreadyComplete as done:
        print(f"{done}")
        return out
    from auxbear.run.cluster import ClusterLost, make_runner

    with (
        sink,
        make_runner(
            workers,
            cluster,
            warm_case=next(iter(grid.values())),
            parent_fds=(sink.lock_file.fileno(),),
        ) as runner,
        ProgressReporter(0, loaded.study.name, enabled=progress) as bar,
    ):
        done = {int(a["index"]): a for a in sink.done().values()}
        by_flat = {flat_index(idx, shape): idx for idx in grid}
        records = {by_flat[i]: a for i, a in done.items()}
        planned = 0

        def simulate_points(points):
            nonlocal planned
            planned += len(points)
            bar.set_total(planned)
            todo = []
            for p in points:
                if p in records:
                    bar.advance()
                else:
                    todo.append(grid[p])
            for case, result in runner.run(todo):
                idx = by_flat[case.index]
                rec = describe(case, result)
                records[idx] = rec.attrs
                sink.add(rec)
                interrupt.check()
                bar.advance()
            return {
                p: "|".join(str(records[p].get(k, "")) for k in ("outcome", "whirl", "destination"))
                for p in points
            }

        try:
            labels, simulated = refine(shape, refine_levels, simulate_points)
        except (KeyboardInterrupt, ClusterLost) as e:
            raise _stopped(sink, len(records), len(grid), "trajectories", e) from None
        cells = {idx: tuple(lbl.split("|")) for idx, lbl in labels.items()}
        root["simulated_count"] = len(simulated)

        def assemble(h5, entries):
            write_map(
                h5,
                axes,
                cells,
                {i: records[i] for i in simulated},
                entries if keep_histories else [],
            )

        return sink.finish(assemble, root)
