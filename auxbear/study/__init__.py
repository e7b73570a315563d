"""Studies: what a study YAML may say (``schema``), how one case becomes what the kernel runs
(``resolve``), and loading and expansion (``load``). The names below are the package's
interface; modules outside it import from here."""

from auxbear.study.load import LoadedStudy, expand, load_study, load_study_text
from auxbear.study.resolve import (
    ResolvedCase,
    build_system,
    cached_step_limit,
    final_window,
    label,
    merge,
    resolve_case,
    set_path,
)
from auxbear.study.schema import (
    MAX_CASES,
    Case,
    Event,
    Initial,
    Integration,
    Study,
    SweepRange,
    check_path,
)

__all__ = [
    "MAX_CASES",
    "Case",
    "Event",
    "Initial",
    "Integration",
    "LoadedStudy",
    "ResolvedCase",
    "Study",
    "SweepRange",
    "build_system",
    "cached_step_limit",
    "check_path",
    "expand",
    "final_window",
    "label",
    "load_study",
    "load_study_text",
    "merge",
    "resolve_case",
    "set_path",
]
