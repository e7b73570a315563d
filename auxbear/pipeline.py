"""A study from YAML to a finished HDF5 file: load, validate, run, collect, assemble."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import auxbear
from auxbear.checkpoint import AlreadyComplete, ResultSink
from auxbear.errors import StudyError
from auxbear.provenance import provenance
from auxbear.runner import iterate_with_progress, run_cases
from auxbear.store import CaseRecord, copy_cases, write_record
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


def run_study(
    study_path,
    output=None,
    workers: int = 1,
    force: bool = False,
    progress=True,
    resume: bool = False,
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
        sink = ResultSink(
            out, identity("run", loaded.raw), resume=resume, force=force, write_case=write_record
        )
    except AlreadyComplete as done:
        print(f"{done}")
        return out
    with sink:
        finished = sink.done()
        todo = [c for c in cases if c.name not in finished]
        results = iterate_with_progress(
            run_cases(todo, workers),
            len(cases),
            loaded.study.name,
            enabled=progress,
            completed=len(finished),
        )
        try:
            for case, result in results:
                sink.add(CaseRecord.from_result(case, result))
        except KeyboardInterrupt:
            sink.flush()
            raise Interrupted(
                f"interrupted; {len(sink.done())} of {len(cases)} cases are saved in "
                f"{sink.parts}; rerun with --resume to finish"
            ) from None
        return sink.finish(copy_cases, root)
