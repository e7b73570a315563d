"""What a run or a map will do, decided before its first trajectory: the ``Plan``. ``run``
and ``map`` make one and carry it out; ``auxbear check`` makes the same one and reports it
(``describe``), writing nothing."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from auxbear.execution.budget import Budget


@dataclass(frozen=True)
class Plan:
    """A validated run (``kind`` "run": every case) or map ("map": its grid's first and
    last cells stand for the grid, every cell resolves alike), its output, its identity
    (what ``--resume`` matches), the file's root attributes and its budget."""

    kind: str
    loaded: object  # study.LoadedStudy
    cases: list  # ResolvedCase
    out: Path
    identity: str
    root: dict
    budget: Budget
    workers: int
    trajectories: int  # the cases, or the grid's cells
    planned: int  # trajectories known to run: the cases, or the map's coarse grid
    grid: object = None  # mapping.MapGrid
    levels: int = 0  # the map's refinement levels
    axes: list = field(default_factory=list)  # the map's (path, values)


def describe(plan: Plan, output: str, compile_state: dict) -> dict:
    """The plan as ``auxbear check`` reports it (JSON-ready): the study, what every case
    (or the grid's extremes) resolves to, the integration as it will run, the budget, what
    happens to the output, and the kernels' compile state."""
    from auxbear.store.runfile import integration_record

    b, w = plan.budget, plan.workers
    report = {
        "ok": True,
        "kind": plan.kind,
        "study": plan.loaded.study.name,
        "source": str(plan.loaded.source) if plan.loaded.source else None,
        "trajectories": plan.trajectories,
        "planned_trajectories": plan.planned,
        "cases": [_case(c) for c in plan.cases],
        "integration": integration_record(plan.cases[0]) if plan.cases else None,
        "budget": {
            "workers": w,
            "memory_bytes": int(b.memory),
            "disk_bytes": int(b.disk),
            "expected_seconds": _finite(b.wall_seconds(w)),
            "longest_case_seconds": _finite(b.longest_seconds),
            "largest_history_rows": int(b.rows),
        },
        "output": {"path": str(plan.out), "action": output},
        "compile": compile_state,
    }
    chain = plan.loaded.study.sequence if plan.kind == "run" else None
    if chain is not None:
        report["sequence"] = {"cooling": chain.cooling}
    if plan.kind == "map":
        report["map"] = {"axes": [{"path": p, "count": len(v), "first": v[0], "last": v[-1]}
                                  for p, v in plan.axes],
                         "refine_levels": plan.levels}  # fmt: skip
    return report


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _case(case) -> dict:
    """One resolved case: its name, the system it runs, and its start."""
    st = case.stations
    if st is None:
        system = {"kind": "paper-table1", "states": len(case.y0)}
    else:
        s = st.model.system
        system = {"kind": s.rotor.kind, "states": len(case.y0),
                  "rotor_coordinates": int(st.model.size),
                  "magnetic_bearings": [m.name for m in s.magnetic_bearings],
                  "auxiliary_bearings": [a.name for a in s.auxiliary_bearings]}  # fmt: skip
    start = "levitated" if case.levitated else "as given"
    return {"name": case.name, "system": system, "initial": case.definition.get("initial", {}),
            "start": start, "swept": dict(case.swept), "base_shock": case.shock is not None,
            "t_end": case.t_end}  # fmt: skip
