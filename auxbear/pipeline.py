"""A study from YAML to a finished HDF5 file: load, validate, run, write."""

from __future__ import annotations

from pathlib import Path

from auxbear.provenance import provenance
from auxbear.runner import iterate_with_progress, run_cases
from auxbear.store import RunWriter
from auxbear.study import load_study


def run_study(study_path, output=None, workers: int = 1, force: bool = False, progress=True):
    loaded = load_study(study_path)
    cases = loaded.cases()  # every case validated before anything runs or is written
    out = Path(output) if output is not None else Path(f"{loaded.study.name}.h5")
    attrs = {
        "file_kind": "run",
        "study_name": loaded.study.name,
        "study_yaml": loaded.text,
        "study_file": str(study_path),
        **provenance(),
    }
    with RunWriter(out, attrs, overwrite=force) as writer:
        results = iterate_with_progress(
            run_cases(cases, workers), len(cases), loaded.study.name, enabled=progress
        )
        for case, result in results:
            writer.add(case, result)
        writer.commit()
    return out
