"""A study from YAML to a finished HDF5 file: load, validate, run, collect, assemble."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

import auxbear
from auxbear.errors import StudyError
from auxbear.execution import interrupt
from auxbear.execution.checkpoint import ResultSink
from auxbear.execution.progress import SILENT, Progress
from auxbear.store.provenance import provenance
from auxbear.store.runfile import CaseRecord, copy_cases, integration_record
from auxbear.study import LoadedStudy, load_study


def default_workers() -> int:
    """The cores this process may use (its CPU affinity where the OS has one)."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows
        return max(1, os.cpu_count() or 1)


def _loaded(study) -> LoadedStudy:
    return study if isinstance(study, LoadedStudy) else load_study(study)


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
    if isinstance(cause, MemoryError):  # the up-front estimate was passed, but not by enough
        why = "out of memory (raise integration.save_every or use fewer workers, -j)"
        return StudyError(
            f"{why}; {done_count} of {total} {what} are saved in {sink.parts}; rerun with "
            "--resume to finish"
        )
    return Interrupted(
        f"{why}; {done_count} of {total} {what} are saved in {sink.parts}; rerun with "
        "--resume to finish"
    )


def run_study(
    study,
    output=None,
    workers: int | None = None,
    force: bool = False,
    progress: Progress = SILENT,
    resume: bool = False,
    cluster: str | None = None,
) -> Path:
    """Run every case of ``study`` (a ``LoadedStudy`` or a YAML path) into the HDF5 file
    ``output`` [``<name>.h5``] on ``workers`` processes [all cores]; returns its path."""
    loaded = _loaded(study)
    workers = workers or default_workers()
    cases = loaded.cases()  # every case validated before anything runs or is written
    # the default output is in the working folder whatever the name holds (names are
    # checked to hold no path separators, and .name keeps only the last part regardless)
    out = Path(output) if output is not None else Path.cwd() / Path(f"{loaded.study.name}.h5").name
    root = {
        "file_kind": "run",
        "study_name": loaded.study.name,
        "study_yaml": loaded.text,
        "study_file": loaded.source,
        **provenance(),
    }
    from auxbear.execution import budget

    need = budget.estimate(cases, workers)
    budget.check(need, workers, out)  # refused before anything is written
    # --resume of a finished file raises checkpoint.AlreadyComplete: the caller decides
    sink = ResultSink(out, identity("run", loaded.raw), resume=resume, force=force)
    for line in sink.notes:
        progress.note(line)
    from auxbear.execution.cluster import ClusterLost, make_runner
    from auxbear.execution.compile import ensure_compiled

    if cases:
        ensure_compiled(cases[0], progress)
    budget.announce_if_long(need, workers, progress)
    warm = {"warm_case": cases[0], "parent_fds": (sink.lock_file.fileno(),)} if cases else {}
    with sink, make_runner(workers, cluster, **warm) as runner:
        finished = sink.done()
        todo = [c for c in cases if c.name not in finished]
        progress.start(loaded.study.name, len(cases), len(finished))
        try:
            for case, result in runner.run(todo):
                sink.add(CaseRecord.from_result(case, result))
                progress.advance()
                interrupt.check()
        except (KeyboardInterrupt, ClusterLost, MemoryError) as e:
            raise _stopped(sink, len(sink.done()), len(cases), "cases", e) from None
        finally:
            progress.close()
        return sink.finish(copy_cases, root)


# --- maps ------------------------------------------------------------------------------------
DEFAULT_MAP_BASE = """\
name: map
description: "Table 1 system, eq. 15 initial conditions (built-in base of auxbear map)"
system: paper-table1
integration: {method: auto, dt: 2.0e-5, t_end: 0.2, early_exit: true}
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
    workers: int | None = None,
    refine_levels=0,
    keep_histories=False,
    force=False,
    resume=False,
    progress: Progress = SILENT,
    cluster: str | None = None,
    integration: dict | None = None,
) -> Path:
    """A basin map over ``axes`` (``maps.Axis``) of one case of ``base`` (a
    ``LoadedStudy``, a YAML path, or None: Table 1 with eq. 15's disturbance and the fast
    validated integration) into the HDF5 map file ``output``; returns its path."""
    import dataclasses

    from auxbear.execution.maps import check_axes, flat_index, refine, shape_of
    from auxbear.store.mapfile import cell_name, write_map
    from auxbear.study import load_study_text, resolve_case, set_path

    check_axes(axes)
    workers = workers or default_workers()
    loaded = _loaded(base) if base is not None else load_study_text(DEFAULT_MAP_BASE, "map")
    if integration:  # command-line overrides of the base study's integration settings
        import yaml

        raw = json.loads(json.dumps(loaded.raw))
        base_integ = dict(raw.get("integration", {}))
        if "method" in integration and "dt" not in integration:
            # a method without a step: that method's own default, not the base's step
            base_integ.pop("dt", None)
            base_integ.pop("save_every", None)
        raw["integration"] = {**base_integ, **integration}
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
        "integration": json.dumps(integration_record(next(iter(grid.values())))),
        **provenance(),
    }

    def describe(case, result):
        return CaseRecord.from_result(case, result, history=keep_histories, describe=keep_histories)

    from auxbear.execution import budget

    need = budget.estimate(list(grid.values()), workers, histories=keep_histories)
    budget.check(need, workers, out)
    sink = ResultSink(out, ident, resume=resume, force=force)  # may raise AlreadyComplete
    for line in sink.notes:
        progress.note(line)
    from auxbear.execution.cluster import ClusterLost, make_runner
    from auxbear.execution.compile import ensure_compiled

    ensure_compiled(next(iter(grid.values())), progress)
    budget.announce_if_long(need, workers, progress)
    progress.start(loaded.study.name, 0)
    with (
        sink,
        make_runner(
            workers,
            cluster,
            warm_case=next(iter(grid.values())),
            parent_fds=(sink.lock_file.fileno(),),
        ) as runner,
    ):
        bar = progress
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
        except (KeyboardInterrupt, ClusterLost, MemoryError) as e:
            raise _stopped(sink, len(records), len(grid), "trajectories", e) from None
        finally:
            progress.close()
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
