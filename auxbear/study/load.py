"""Loading a study (file, mapping or YAML text) and expanding it into resolved cases."""

from __future__ import annotations

import copy
import dataclasses
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError

from auxbear.errors import StudyError, from_validation_error
from auxbear.model.system import SYSTEMS
from auxbear.study.resolve import ResolvedCase, build_system, label, resolve_case, set_path
from auxbear.study.schema import MAX_CASES, Study, SweepRange
from auxbear.study.yamlio import parse_yaml, read_yaml


@dataclass
class LoadedStudy:
    study: Study
    text: str  # the YAML as written
    raw: dict
    source: str

    def cases(self) -> list[ResolvedCase]:
        return expand(self)


def load_study_text(text: str, source: str = "<study>") -> LoadedStudy:
    raw = parse_yaml(text, source)
    if not isinstance(raw, dict):
        raise StudyError(f"{source}: a study must be a YAML mapping with name, integration, cases")
    try:
        study = Study.model_validate(raw)
    except ValidationError as e:
        raise from_validation_error(e, Study, source) from None
    if study.system not in SYSTEMS:  # guarded by the schema too; kept for clarity
        raise StudyError(f"{source}: unknown system {study.system!r}")
    build_system(study.parameters, source)  # fail early on a bad override
    return LoadedStudy(study, text, raw, source)


def load_study(path: str | Path) -> LoadedStudy:
    text, _ = read_yaml(path)
    return load_study_text(text, str(path))


def expand(loaded: LoadedStudy, extra_axes: dict[str, list[float]] | None = None):
    """All cases of the study: each case crossed with the sweep (and any ``extra_axes``)."""
    study, source = loaded.study, loaded.source
    axes = {
        p: (v.values() if isinstance(v, SweepRange) else list(v)) for p, v in study.sweep.items()
    }
    axes.update(extra_axes or {})
    paths = list(axes)
    count = len(loaded.raw["cases"]) * math.prod(len(v) for v in axes.values())
    if count > MAX_CASES:
        raise StudyError(
            f"{source}: the study expands to {count} cases, more than {MAX_CASES}; split it, "
            "or use auxbear map with refinement"
        )
    out = []
    for i, raw_case in enumerate(loaded.raw["cases"]):
        for values in itertools.product(*(axes[p] for p in paths)):
            case = copy.deepcopy(raw_case)
            for p, v in zip(paths, values, strict=True):
                set_path(case, p, v)
            if paths:
                case["name"] = f"{raw_case['name']}[{label(paths, values)}]"
            out.append(
                resolve_case(
                    study, case, source, f"cases[{i}]", dict(zip(paths, values, strict=True))
                )
            )
    out = [dataclasses.replace(c, index=i) for i, c in enumerate(out)]
    names = [c.name for c in out]
    if len(set(names)) != len(names):
        raise StudyError(
            f"{source}: sweep values give duplicate case names; space them further apart"
        )
    return out
