"""What a run will need, known before it starts: memory, disk and time.

A case's history is ``rows = steps // save_every + 1`` rows, at most ``integration.history_rows``
(``kernel.pack.history_rows``), each the full state, the time
and the contact force in the kernel (``(N_STATE + 2) * 8`` bytes), and in the stored file
the time, two centres and the force (48 bytes). A worker holds its case's kernel arrays and
a copy on the way to the parent; the parent holds the results in flight plus a batch not
yet written (at most ``checkpoint.FLUSH_BYTES``). The disk needs the batches and the final
file at once while the file is assembled. A run that cannot fit is refused with one line
before anything is written; a run that fits but takes long says how long it expects.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import auxbear.machine as machine
from auxbear.errors import StudyError
from auxbear.kernel import layout as L
from auxbear.machine import MEMORY_SHARE, PROCESS_BYTES, gib

KERNEL_ROW_BYTES = (L.N_STATE + 2) * 8
STORED_ROW_BYTES = 48  # t, rotor (2), bearing (2), contact force: float64


def kernel_row_bytes(case) -> int:
    """A saved row in the kernel's output: state, time, contact force(s)."""
    if case.stations is None:
        return KERNEL_ROW_BYTES
    return (len(case.y0) + 1 + len(case.stations.ctrl)) * 8


def stored_row_bytes(case) -> int:
    """A saved row in the file: a rotor description adds each bearing's rotor, ring and force."""
    if case.stations is None:
        return STORED_ROW_BYTES
    return STORED_ROW_BYTES + 5 * 8 * len(case.stations.ctrl)


def step_seconds(case) -> float:
    """One RK4 step: the paper's rotor, or a rotor description of n coordinates, whose
    matrix products grow as n^2 (measured: 1.3 us at n = 4, 5.4 us at n = 18)."""
    if case.stations is None:
        return RK4_STEP_S
    n = case.stations.model.size
    return RK4_STEP_S * (1.0 + (n / 8.0) ** 2)


def case_seconds(case) -> float:
    return (
        case.n_steps * step_seconds(case) if case.method == "rk4" else case.t_end * ADAPTIVE_S_PER_S
    )


IN_FLIGHT_COPIES = 3  # kernel arrays, the result's arrays, the pickled copy to the parent
PLANNER_CELL_BYTES = 40  # a map's refinement planner, per grid cell, at its peak (measured 35)
ANNOUNCE_AFTER_S = 30.0  # expected kernel time above which a run says what it expects
# Kernel cost per simulated second [s], measured (docs/performance.md: Figure 4 rubbing, the
# slower of the paper's cases, on this 2-core machine): RK4 at 2 us, and the adaptive
# methods at rtol 1e-6. A rub followed past t_end (asymptotic horizon) costs more.
RK4_STEP_S = 1.0e-6
ADAPTIVE_S_PER_S = 0.1


@dataclass(frozen=True)
class Budget:
    rows: int  # history rows of the largest case
    case: str  # its name
    memory: int  # peak bytes of the whole run
    disk: int  # peak bytes on the output's disk
    kernel_seconds: float  # expected kernel time, all cases, one worker
    longest_seconds: float = 0.0  # ... of the longest case (no worker count shortens it)
    models: int = 0  # peak bytes of rotor description models (in ``memory``): see model_bytes

    def wall_seconds(self, workers: int) -> float:
        return max(self.kernel_seconds / max(workers, 1), self.longest_seconds)

    def describe(self, workers: int) -> str:
        t = self.wall_seconds(workers)
        when = f"{t / 60:.0f} min" if t >= 120 else f"{t:.0f} s"
        return (
            f"expected: about {when} on {workers} worker(s) before any rub is followed past "
            f"t_end; memory {gib(self.memory)}, disk {gib(self.disk)}"
        )


def model_bytes(cases, workers: int) -> int:
    """Bytes the rotor description models of ``cases`` hold during a run: each distinct one
    in the parent (its physical matrices and basis; descriptions that share a shaft share
    them), and, with a pool, the largest once more in each worker and in each pickled
    case on its way (a case carries its model to the worker)."""
    held, seen = 0, set()
    biggest = 0
    for c in cases:
        if c.stations is None:
            continue
        m = c.stations.model
        size = 0
        for part in (m.physical, m.basis):
            if id(part) not in seen:
                seen.add(id(part))
                held += _array_bytes(part)
            size += _array_bytes(part)
        biggest = max(biggest, size)
    if workers > 1:
        held += (2 * min(workers, len(cases)) + 1) * biggest
    return held


def _array_bytes(part) -> int:
    """The bytes of the arrays (dense or sparse) a PhysicalRotor or Basis holds."""
    out = 0
    for value in vars(part).values():
        if hasattr(value, "nbytes"):
            out += int(value.nbytes)
        elif hasattr(value, "data") and hasattr(value, "indices"):  # scipy.sparse CSR
            out += int(value.data.nbytes + value.indices.nbytes + value.indptr.nbytes)
    return out


def estimate(cases, workers: int, histories: bool = True) -> Budget:
    """The budget of running ``cases`` (``ResolvedCase``) on ``workers`` processes."""
    from auxbear.execution.checkpoint import FLUSH_BYTES

    if not cases:
        return Budget(0, "", 0, 0, 0.0)
    rows = [_rows(c) for c in cases] if histories else [2] * len(cases)
    big = max(range(len(cases)), key=rows.__getitem__)
    per_case = rows[big] * kernel_row_bytes(cases[big]) * IN_FLIGHT_COPIES
    in_flight = min(workers, len(cases)) + 1  # one more arriving at the parent
    stored = sum(r * stored_row_bytes(c) for r, c in zip(rows, cases, strict=True))
    pending = min(FLUSH_BYTES, stored)
    seconds = [case_seconds(c) for c in cases]
    processes = (min(workers, len(cases)) + 1) * PROCESS_BYTES if workers > 1 else PROCESS_BYTES
    models = model_bytes(cases, workers)
    memory = processes + in_flight * per_case + pending + models
    return Budget(rows[big], cases[big].name, memory, 2 * stored, sum(seconds), max(seconds),
                  models)  # fmt: skip


def _rows(case) -> int:
    from auxbear.kernel.pack import history_rows

    return history_rows(case.n_steps, case.save_every, case.history_rows)


def estimate_map(case, cells: int, planned: int, workers: int, histories: bool) -> Budget:
    """A map's budget from its first cell (every cell integrates alike): memory for the
    planner and the trajectories in flight, disk for every cell's history at most
    (refinement simulates fewer), time for the ``planned`` trajectories known to run (the
    coarse grid: refinement adds its boundaries)."""
    from auxbear.execution.checkpoint import FLUSH_BYTES

    rows = _rows(case) if histories else 2
    per_case = rows * kernel_row_bytes(case) * IN_FLIGHT_COPIES
    processes = (workers + 1) * PROCESS_BYTES if workers > 1 else PROCESS_BYTES
    pending = min(FLUSH_BYTES, cells * rows * stored_row_bytes(case)) if histories else 0
    models = model_bytes([case] * min(cells, workers + 1), workers)
    memory = processes + cells * PLANNER_CELL_BYTES + (workers + 1) * per_case + pending + models
    seconds = case_seconds(case)
    disk = 2 * cells * rows * stored_row_bytes(case) if histories else 0
    return Budget(rows, case.name, memory, disk, seconds * planned, seconds, models)


def check(budget: Budget, workers: int, out: Path) -> None:
    """Refuse, with one line naming the estimate, the limit and the fix, what cannot fit."""
    limit = MEMORY_SHARE * machine.available_memory()
    if budget.memory > limit and budget.models > budget.memory / 2:
        raise StudyError(
            f"the rotor model goes with every case to each of the {workers} worker(s): "
            f"{gib(budget.models)} of the run's {gib(budget.memory)}, more than the "
            f"{gib(limit)} this machine can give; use fewer workers (-j 1 keeps one copy) "
            "or fewer shaft elements"
        )
    if budget.memory > limit:
        per_case = budget.rows * KERNEL_ROW_BYTES * IN_FLIGHT_COPIES
        raise StudyError(
            f"case '{budget.case}' keeps {budget.rows:,} history rows ({gib(per_case)} in "
            f"memory while it runs; the run {gib(budget.memory)} in all): more than the "
            f"{gib(limit)} this machine can give; raise integration.save_every, shorten "
            "t_end, bound it (integration.history_rows), or use fewer workers (-j)"
        )
    try:
        free = shutil.disk_usage(out.parent).free
    except OSError:
        return
    if budget.disk > free:
        raise StudyError(
            f"{out}: the run needs about {gib(budget.disk)} of disk (batches and the "
            f"final file), {gib(free)} is free there; free space, write elsewhere (-o), "
            "or raise integration.save_every"
        )


def announce_if_long(budget: Budget, workers: int, progress) -> None:
    if math.isfinite(budget.kernel_seconds) and budget.wall_seconds(workers) > ANNOUNCE_AFTER_S:
        progress.note(budget.describe(workers))
