"""Loading a study (file, mapping or YAML text) and expanding it into resolved cases."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import yaml
from pydantic import ValidationError

from auxbear.errors import StudyError, from_validation_error
from auxbear.model.ross_import import ROSS_MAX_BYTES, check_ross_file
from auxbear.model.system import SYSTEMS
from auxbear.paths import input_file, read_bytes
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
    if isinstance(study.system, str) and study.system in SYSTEMS:
        build_system(study.parameters, source)  # fail early on a bad override
        return LoadedStudy(study, text, raw, source)
    named = study.system if isinstance(study.system, str) else None
    if named is not None:
        description = system_file(named, source)
    else:
        description = _with_files(_description(study.system, source), _base_dir(source))
    from auxbear.rotors.resolve import build_rotor_system

    build_rotor_system(description.model_dump(mode="json"), study.parameters, source, "")
    study = study.model_copy(update={"system": description})
    if named is not None or description.rotor.kind == "ross":
        # Self-contained from here on: the description (and a ROSS file's absolute path and
        # digest) replace the reference, so a map's cells rerun from the stored study, and
        # --resume sees a changed system file as a changed study.
        raw = {**raw, "system": description.model_dump(mode="json", exclude_none=True)}
        header = f"# auxbear: system {named} inlined as loaded\n" if named else ""
        text = header + yaml.safe_dump(raw, sort_keys=False)
    return LoadedStudy(study, text, raw, source)


def _base_dir(source: str) -> Path:
    path = Path(source)
    return path.parent if path.suffix in (".yaml", ".yml") and path.exists() else Path.cwd()


def system_file(name: str, source: str):
    """A rotor description from the YAML file ``name`` (relative to the study's folder); a
    ROSS file it names is relative to the system file's own folder."""
    path = Path(name) if Path(name).is_absolute() else _base_dir(source) / name
    try:
        input_file(path, "system file")
    except StudyError as e:
        if "no such file" not in str(e):
            raise StudyError(f"{source}: system: {e}") from None
        raise StudyError(
            f"{source}: system: '{name}' is neither paper-table1 nor a file ({path} does not "
            "exist); give paper-table1, a rotor description mapping, or its YAML file"
        ) from None
    text, _ = read_yaml(path)
    return _with_files(_description(parse_yaml(text, str(path)), str(path), ""), path.parent)


def _description(raw, source: str, where: str = "system"):
    from auxbear.rotors.description import RotorSystem

    if not isinstance(raw, dict):
        raise StudyError(f"{source}: {where or 'system'}: a rotor description is a mapping "
                         "with rotor, magnetic_bearings and auxiliary_bearings")  # fmt: skip
    try:
        return RotorSystem.model_validate(raw)
    except ValidationError as e:
        raise from_validation_error(e, RotorSystem, source, where) from None


def _with_files(system, folder: Path):
    """A ROSS rotor's file made absolute (relative to ``folder``), with its SHA-256."""
    rotor = system.rotor
    if rotor.kind != "ross":
        return system
    path = Path(rotor.file) if Path(rotor.file).is_absolute() else folder / rotor.file
    data = read_bytes(path, "system: rotor.file", max_bytes=ROSS_MAX_BYTES)
    path = path.resolve()
    check_ross_file(data, path)
    digest = hashlib.sha256(data).hexdigest()
    if rotor.sha256 is not None and rotor.sha256 != digest:
        raise StudyError(
            f"system: rotor.file {path} has changed since this study was recorded (SHA-256 "
            f"{digest[:12]}..., recorded {rotor.sha256[:12]}...); rerun from the original study"
        )
    update = {"file": str(path), "sha256": digest}
    return system.model_copy(update={"rotor": rotor.model_copy(update=update)})


def load_study(path: str | Path) -> LoadedStudy:
    text, _ = read_yaml(path)
    return load_study_text(text, str(path))


def expand(loaded: LoadedStudy, extra_axes: dict[str, list[float]] | None = None):
    """All cases of the study: each case crossed with the sweep (and any ``extra_axes``)."""
    study, source = loaded.study, loaded.source
    sizes = [v.num if isinstance(v, SweepRange) else len(v) for v in study.sweep.values()]
    sizes += [len(v) for v in (extra_axes or {}).values()]
    count = len(loaded.raw["cases"]) * math.prod(sizes)
    if count > MAX_CASES:  # counted before any range is built (num may be 10^12)
        raise StudyError(
            f"{source}: the study expands to {count} cases, more than {MAX_CASES}; split it, "
            "or use auxbear map with refinement"
        )
    axes = {
        p: (v.values() if isinstance(v, SweepRange) else list(v)) for p, v in study.sweep.items()
    }
    axes.update(extra_axes or {})
    paths = list(axes)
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
