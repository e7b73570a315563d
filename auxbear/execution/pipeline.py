"""A study from YAML to a finished HDF5 file: load, validate, run, collect, assemble."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from auxbear.errors import StudyError
from auxbear.execution import interrupt
from auxbear.execution.checkpoint import ResultSink
from auxbear.execution.plan import Plan
from auxbear.execution.progress import SILENT, Progress
from auxbear.paths import output_file
from auxbear.store.provenance import file_root
from auxbear.store.runfile import CaseRecord, copy_cases
from auxbear.study import LoadedStudy, load_study
from auxbear.version import __version__


def default_workers() -> int:
    """The cores this process may use (its CPU affinity where the OS has one)."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows
        return max(1, os.cpu_count() or 1)


def as_loaded(study) -> LoadedStudy:
    return study if isinstance(study, LoadedStudy) else load_study(study)


class Interrupted(StudyError):
    """The run was stopped (Ctrl-C, SIGTERM); completed cases are kept for ``--resume``."""


def identity(kind: str, raw_study: dict, extra=None) -> str:
    """Hash of what defines the results: a resumed run must have the same one."""
    blob = json.dumps(
        {"kind": kind, "study": raw_study, "extra": extra, "version": __version__},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def stopped_error(sink, done_count: int, total: int, what: str, cause: BaseException):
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


def plan_run(study, output=None, workers: int | None = None) -> Plan:
    """What ``run_study`` will do, decided and checked before anything is written: every
    case validated and resolved, the output's path, the budget (refused where it cannot
    fit)."""
    from auxbear.execution import budget

    loaded = as_loaded(study)
    workers = workers or default_workers()
    cases = loaded.cases()  # every case validated before anything runs or is written
    if loaded.study.sequence is not None:  # one case after another, in this process
        from auxbear.execution import sequence

        sequence.check(loaded, cases)
        workers = 1
    # the default output is in the working folder whatever the name holds (names are
    # checked to hold no path separators, and .name keeps only the last part regardless)
    out = Path(output) if output is not None else Path.cwd() / Path(f"{loaded.study.name}.h5").name
    output_file(out, "output")
    need = budget.estimate(cases, workers)
    budget.check(need, workers, out)  # refused before anything is written
    return Plan("run", loaded, cases, out, identity("run", loaded.raw),
                file_root("run", loaded, study_file=loaded.source), need, workers, len(cases),
                len(cases))  # fmt: skip


def _results(loaded, cases, finished: dict, todo: list, runner):
    """``(case, result)`` of every case still to run: as they finish, or, in a study's
    ``sequence``, one after another, each from the temperatures the one before left."""
    chain = loaded.study.sequence
    if chain is None:
        yield from runner.run(todo)
        return
    from auxbear.execution.sequence import carried

    previous = None
    for k, case in enumerate(cases):
        if case.name in finished:  # --resume: a saved case's metrics carry on
            previous = finished[case.name]
            continue
        if k > 0:
            case = carried(case, previous, chain.cooling)
        ((case, result),) = runner.run([case])
        if k > 0:
            result.metrics["cooling_before"] = chain.cooling
        previous = result.metrics
        yield case, result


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
    plan = plan_run(study, output, workers)
    loaded, cases, workers, need = plan.loaded, plan.cases, plan.workers, plan.budget
    # --resume of a finished file raises checkpoint.AlreadyComplete: the caller decides
    sink = ResultSink(plan.out, plan.identity, resume=resume, force=force)
    for line in sink.notes:
        progress.note(line)
    from auxbear.execution import budget
    from auxbear.execution.cluster import ClusterLost, make_runner
    from auxbear.execution.compile import ensure_compiled

    if cases:
        ensure_compiled(cases[0], progress)
    budget.announce_if_long(need, workers, progress)
    warm = {"warm_case": cases[0], "parent_fds": (sink.lock_file.fileno(),)} if cases else {}
    warm["watcher"] = progress.trajectory
    from auxbear.execution.watch import watching

    with sink, make_runner(workers, cluster, **warm) as runner, watching(progress.trajectory):
        finished = sink.done()
        todo = [c for c in cases if c.name not in finished]
        progress.start(loaded.study.name, len(cases), len(finished))
        try:
            for case, result in _results(loaded, cases, finished, todo, runner):
                sink.add(CaseRecord.from_result(case, result))
                progress.advance()
                interrupt.check()
        except (KeyboardInterrupt, ClusterLost, MemoryError) as e:
            raise stopped_error(sink, len(sink.done()), len(cases), "cases", e) from None
        finally:
            progress.close()
        return sink.finish(copy_cases, plan.root)
