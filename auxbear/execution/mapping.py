"""A basin map from its axes to a finished HDF5 map file.

What the parent holds grows with the basin boundaries, not with the grid: the class grid as
an int32 label per cell (the planner's), and the attributes of the simulated points only.
Cases are resolved when they are about to run. Before anything runs, the grid is validated
as a whole: every value of each axis, with the other axes at each of their extremes, so a
bad value still fails in the first second without resolving every cell.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from pathlib import Path

import numpy as np

from auxbear.errors import StudyError
from auxbear.execution.batches import (
    MANIFOLD_MIN_POINTS,
    keeps_the_system,
    run_batch,
    sharing_manifolds,
    storing,
)
from auxbear.execution.checkpoint import ResultSink
from auxbear.execution.maps import check_axes, level_points, levels_for, refine
from auxbear.execution.pipeline import as_loaded, default_workers, identity, stopped_error
from auxbear.execution.plan import Plan
from auxbear.execution.progress import SILENT, Progress
from auxbear.paths import output_file
from auxbear.store.mapfile import pack_label
from auxbear.store.provenance import file_root
from auxbear.store.runfile import integration_record

DEFAULT_MAP_BASE = """\
name: map
description: "Table 1 system, eq. 15 initial conditions (built-in base of auxbear map)"
system: paper-table1
integration: {method: auto, dt: 2.0e-5, t_end: 0.2, early_exit: true}
cases:
  - name: map
    initial: {V: 0.3, beta_deg: 135}
"""
MAX_CELLS = 5 * 10**7  # the planner peaks at about 35 bytes a cell: under 2 GB


class MapGrid:
    """The base case over the axes: any cell's resolved case, and the grid's validation."""

    def __init__(self, loaded, case_name, axes, keep_histories: bool):
        from auxbear.store.mapfile import cell_name
        from auxbear.study import resolve_case, set_path

        names = [c["name"] for c in loaded.raw["cases"]]
        if case_name is None:
            self.k = 0
        elif case_name in names:
            self.k = names.index(case_name)
        else:
            raise StudyError(f"--case {case_name}: no such case in the base study; cases: {names}")
        self.loaded, self.axes, self.keep_histories = loaded, axes, keep_histories
        self.base_raw = loaded.raw["cases"][self.k]
        self.shape = tuple(len(a.values) for a in axes)
        self.paths = [a.path for a in axes]
        # An orbit's manifold (manifold.N_PHASES trajectories followed to where they end)
        # pays only where many points share one system: the start and disturbance axes.
        per_system = math.prod(len(a.values) for a in axes if keeps_the_system(a.path))
        self.reuse_manifold = per_system >= MANIFOLD_MIN_POINTS  # built by the parent
        self._cell_name, self._resolve, self._set_path = cell_name, resolve_case, set_path

    @property
    def count(self) -> int:
        return math.prod(self.shape)

    def case_at(self, idx) -> object:
        raw = json.loads(json.dumps(self.base_raw))
        values = tuple(a.values[i] for a, i in zip(self.axes, idx, strict=True))
        for p, v in zip(self.paths, values, strict=True):
            self._set_path(raw, p, v)
        raw["name"] = self._cell_name(self.base_raw["name"], self.axes, idx)
        study = self.loaded.study
        swept = dict(zip(self.paths, values, strict=True))
        case = self._resolve(study, raw, self.loaded.source, f"cases[{self.k}]", swept)
        flat = int(np.ravel_multi_index(tuple(int(i) for i in idx), self.shape))
        case = sharing_manifolds(dataclasses.replace(case, index=flat), self.reuse_manifold)
        if not self.keep_histories:  # two saved rows: the kernel needs somewhere to write
            case = dataclasses.replace(case, save_every=case.n_steps)
        return case

    def validate(self) -> object:
        """Resolve every value of each axis with the other axes at each of their extremes
        (the values a cell can combine); returns the first cell's case."""
        for d, n in enumerate(self.shape):
            others = [(0, m - 1) if e != d else None for e, m in enumerate(self.shape)]
            for i in range(n):
                choices = [(i,) if o is None else tuple(set(o)) for o in others]
                for idx in itertools.product(*choices):
                    self.case_at(idx)
        return self.case_at((0,) * len(self.shape))


def base_study(base, integration: dict | None = None):
    """The study a map (or a Monte Carlo sample) varies: ``base`` (a ``LoadedStudy`` or a
    YAML path; None: the built-in ``DEFAULT_MAP_BASE``) with command-line overrides of its
    integration settings."""
    from auxbear.study import load_study_text

    loaded = as_loaded(base) if base is not None else load_study_text(DEFAULT_MAP_BASE, "map")
    if integration:
        import yaml

        raw = json.loads(json.dumps(loaded.raw))
        base_integ = dict(raw.get("integration", {}))
        if "method" in integration and "dt" not in integration:
            # a method without a step: that method's own default, not the base's step
            base_integ.pop("dt", None)
            base_integ.pop("save_every", None)
        raw["integration"] = {**base_integ, **integration}
        loaded = load_study_text(yaml.safe_dump(raw, sort_keys=False), loaded.source)
    return loaded


def plan_map(
    axes,
    output,
    base=None,
    case_name=None,
    workers: int | None = None,
    refine_levels: int | None = None,
    keep_histories=False,
    integration: dict | None = None,
) -> Plan:
    """What ``run_map`` will do, decided and checked before anything is written: the axes,
    the grid (its first cell validated, and its last: every cell resolves alike), the
    refinement depth, the output's path and the budget (refused where it cannot fit)."""
    from auxbear.execution import budget

    check_axes(axes)
    workers = workers or default_workers()
    loaded = base_study(base, integration)
    grid = MapGrid(loaded, case_name, axes, keep_histories)
    if grid.count > MAX_CELLS:
        raise StudyError(
            f"the map grid has {grid.count:,} points, more than {MAX_CELLS:,}; coarsen an axis"
        )
    first = grid.validate()  # a bad value fails in the first second
    last = grid.case_at(tuple(n - 1 for n in grid.shape))
    levels = levels_for(grid.shape) if refine_levels is None else refine_levels
    out = output_file(output, "output")
    axes_json = [{"path": a.path, "values": list(a.values)} for a in axes]
    ident = identity(
        "map",
        loaded.raw,
        {"axes": axes_json, "case": grid.base_raw["name"], "refine": levels,
         "histories": keep_histories},
    )  # fmt: skip
    root = file_root(
        "map",
        loaded,
        base_case=grid.base_raw["name"],
        axes=json.dumps(axes_json),
        refine_levels=levels,
        grid_count=grid.count,
        integration=json.dumps(integration_record(first)),
    )
    coarse = math.prod(len(level_points(n, 2**levels)) for n in grid.shape)
    need = budget.estimate_map(first, grid.count, coarse, workers, keep_histories)
    budget.check(need, workers, out)
    return Plan("map", loaded, [first, last] if grid.count > 1 else [first], out, ident, root,
                need, workers, grid.count, coarse, grid=grid, levels=levels,
                axes=[(a.path, list(a.values)) for a in axes])  # fmt: skip


def run_map(
    axes,
    output,
    base=None,
    case_name=None,
    workers: int | None = None,
    refine_levels: int | None = None,
    keep_histories=False,
    force=False,
    resume=False,
    progress: Progress = SILENT,
    cluster: str | None = None,
    integration: dict | None = None,
) -> Path:
    """A basin map over ``axes`` (``maps.Axis``) of one case of ``base`` (a
    ``LoadedStudy``, a YAML path, or None: Table 1 with eq. 15's disturbance and the fast
    validated integration) into the HDF5 map file ``output``; returns its path.
    ``refine_levels`` None picks the depth from the grid size (``maps.levels_for``)."""
    from auxbear.execution import budget
    from auxbear.store.mapfile import write_map

    plan = plan_map(axes, output, base, case_name, workers, refine_levels, keep_histories,
                    integration)  # fmt: skip
    loaded, grid, first, levels = plan.loaded, plan.grid, plan.cases[0], plan.levels
    workers, need, root = plan.workers, plan.budget, plan.root
    # may raise AlreadyComplete
    sink = ResultSink(plan.out, plan.identity, resume=resume, force=force)
    for line in sink.notes:
        progress.note(line)
    from auxbear.execution.cluster import ClusterLost, make_runner
    from auxbear.execution.compile import ensure_compiled

    ensure_compiled(first, progress)
    budget.announce_if_long(need, workers, progress)
    progress.start(loaded.study.name, 0)
    runner = make_runner(workers, cluster, warm_case=first, parent_fds=(sink.lock_file.fileno(),))
    with sink, runner:
        records = {int(a["index"]): a for a in sink.done().values()}  # flat index -> attrs
        planned = 0

        def simulate_points(points: np.ndarray) -> np.ndarray:
            nonlocal planned
            planned += len(points)
            progress.set_total(planned)
            flat = np.ravel_multi_index(tuple(points.T), grid.shape)
            todo = []
            for idx, f in zip(points, flat, strict=True):
                if int(f) in records:
                    progress.advance()
                else:
                    todo.append(grid.case_at(tuple(idx)))
            keep = storing(sink, records, progress, history=keep_histories)
            run_batch(runner, todo, keep)
            return np.array([pack_label(records[int(f)]) for f in flat], dtype=np.int32)

        try:
            labels, simulated = refine(grid.shape, levels, simulate_points)
        except (KeyboardInterrupt, ClusterLost, MemoryError) as e:
            raise stopped_error(sink, len(records), planned, "planned trajectories", e) from None
        finally:
            progress.close()
        root["simulated_count"] = int(simulated.sum())
        kept = {f: records[f] for f in np.flatnonzero(simulated).tolist()}

        def assemble(h5, entries):
            write_map(h5, axes, labels, simulated, kept, entries if keep_histories else [])

        return sink.finish(assemble, root)
