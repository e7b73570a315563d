"""Map cells as a study of their own: rerun any cell of a map file with its histories.

A map file keeps its base study (``study_yaml``, command-line integration overrides
included), the base case's name and the axes, so a cell's case is that case with the axis
paths set to the cell's values, exactly as the map resolved it. Trajectories do not depend
on how often a history row is saved (fixed steps, or the adaptive methods' dense output on
a uniform sampling grid), so the rerun is the map's trajectory, now with a history.
"""

from __future__ import annotations

import json

import numpy as np
import yaml

from auxbear.errors import StudyError
from auxbear.execution.maps import Axis


def map_axes(h5) -> list[Axis]:
    return [Axis(a["path"], tuple(a["values"])) for a in json.loads(h5.attrs["axes"])]


def cell_case_name(index: int) -> str:
    return f"cell-{index}"


def cell_study_text(h5, indices) -> str:
    """YAML of a study with one case per flat cell index of the map file ``h5``: the base
    case with the axis values of that cell, named ``cell-<index>``."""
    from auxbear.study import set_path

    if h5.attrs.get("file_kind") != "map":
        raise StudyError(f"{h5.filename}: not a map file (auxbear map writes them)")
    axes = map_axes(h5)
    shape = tuple(len(a.values) for a in axes)
    count = int(np.prod(shape))
    raw = yaml.safe_load(h5.attrs["study_yaml"])
    base = [c for c in raw["cases"] if c["name"] == h5.attrs["base_case"]]
    if not base:
        raise StudyError(f"{h5.filename}: its study has no case '{h5.attrs['base_case']}'")
    cases = []
    for index in indices:
        index = int(index)
        if not 0 <= index < count:
            raise StudyError(
                f"--index {index}: the map has cells 0 to {count - 1} (show --cells lists them)"
            )
        case = json.loads(json.dumps(base[0]))
        for a, i in zip(axes, np.unravel_index(index, shape), strict=True):
            set_path(case, a.path, a.values[int(i)])
        case["name"] = cell_case_name(index)
        cases.append(case)
    raw["cases"] = cases
    return yaml.safe_dump(raw, sort_keys=False)


def cell_index(case_name: str) -> int:
    return int(case_name.removeprefix("cell-"))


def rerun_command(map_path, index: int | str) -> str:
    """The command that reruns one cell with its histories (shown where a report has none)."""
    return f"auxbear cell {map_path} --index {index} -o cell-{index}.h5"
