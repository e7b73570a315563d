"""What a run will need, known before it starts: memory, disk and time.

A case's history is ``rows = steps // save_every + 1`` rows, each the full state, the time
and the contact force in the kernel (``(N_STATE + 2) * 8`` bytes), and in the stored file
the time, two centres and the force (48 bytes). A worker holds its case's kernel arrays and
a copy on the way to the parent; the parent holds the results in flight plus a batch not
yet written (at most ``checkpoint.FLUSH_BYTES``). The disk needs the batches and the final
file at once while the file is assembled. A run that cannot fit is refused with one line
before anything is written; a run that fits but takes long says how long it expects.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from auxbear.errors import StudyError
from auxbear.kernel import layout as L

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
MEMORY_SHARE = 0.8  # of the memory available when the run starts
PLANNER_CELL_BYTES = 40  # a map's refinement planner, per grid cell, at its peak (measured 35)
PROCESS_BYTES = 300 * 2**20  # numpy, numba, h5py and the compiled kernel, per process
ANNOUNCE_AFTER_S = 30.0  # expected kernel time above which a run says what it expects
# Kernel cost per simulated second [s], measured (README, Performance: Figure 4 rubbing, the
# slower of the paper's cases, on this 2-core machine): RK4 at 2 us, and the adaptive
# methods at rtol 1e-6. A rub followed past t_end (asymptotic horizon) costs more.
RK4_STEP_S = 1.0e-6
ADAPTIVE_S_PER_S = 0.1


def _gib(n: float) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**28 else f"{n / 2**20:.0f} MiB"


def available_memory() -> int:
    """Bytes of memory available now (Linux: MemAvailable; elsewhere physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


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
            f"t_end; memory {_gib(self.memory)}, disk {_gib(self.disk)}"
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
    rows = [c.n_steps // c.save_every + 1 for c in cases] if histories else [2] * len(cases)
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


def estimate_map(case, cells: int, planned: int, workers: int, histories: bool) -> Budget:
    """A map's budget from its first cell (every cell integrates alike): memory for the
    planner and the trajectories in flight, disk for every cell's history at most
    (refinement simulates fewer), time for the ``planned`` trajectories known to run (the
    coarse grid: refinement adds its boundaries)."""
    from auxbear.execution.checkpoint import FLUSH_BYTES

    rows = case.n_steps // case.save_every + 1 if histories else 2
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
    limit = MEMORY_SHARE * available_memory()
    if budget.memory > limit and budget.models > budget.memory / 2:
        raise StudyError(
            f"the rotor model goes with every case to each of the {workers} worker(s): "
            f"{_gib(budget.models)} of the run's {_gib(budget.memory)}, more than the "
            f"{_gib(limit)} this machine can give; use fewer workers (-j 1 keeps one copy) "
            "or fewer shaft elements"
        )
    if budget.memory > limit:
        per_case = budget.rows * KERNEL_ROW_BYTES * IN_FLIGHT_COPIES
        raise StudyError(
            f"case '{budget.case}' keeps {budget.rows:,} history rows ({_gib(per_case)} in "
            f"memory while it runs; the run {_gib(budget.memory)} in all): more than the "
            f"{_gib(limit)} this machine can give; raise integration.save_every, shorten "
            "t_end, or use fewer workers (-j)"
        )
    try:
        free = shutil.disk_usage(out.parent).free
    except OSError:
        return
    if budget.disk > free:
        raise StudyError(
            f"{out}: the run needs about {_gib(budget.disk)} of disk (batches and the "
            f"final file), {_gib(free)} is free there; free space, write elsewhere (-o), "
            "or raise integration.save_every"
        )


def announce_if_long(budget: Budget, workers: int, progress) -> None:
    if math.isfinite(budget.kernel_seconds) and budget.wall_seconds(workers) > ANNOUNCE_AFTER_S:
        progress.note(budget.describe(workers))


# The rotor model of a rotor description (``rotors.assembly``, ``rotors.reduction``), known
# from the description before anything is assembled (``model_size``). A shaft has 4 DOF a
# node. Up to ``assembly.DENSE_MAX_DOF`` it is dense: about a dozen n x n arrays at the
# eigensolve's peak, O(n^2) memory and O(n^3) time. Above it, sparse: the matrices, the
# banded Cholesky factor, the Lanczos vectors and the basis grow as n and with the reduced
# coordinates r. Measured on the 2-core machine (one BLAS thread, under load) from 1e5 to 1e6
# DOF and r = 18 to 90: peak 930 + 31 r bytes a DOF, time 9.5 + 0.0046 r^2 us a DOF; the
# constants below carry a margin. ``auxbear modes`` then finds each root's whirl from every
# node's (2, n) station row (``rotors.linearised._station_xy``): r roots x nodes x n, 4.1 ns
# each (measured: 30 s at 40k DOF), the cost that bounds a shaft's size now; computed from
# ``PhysicalRotor.node_xy`` instead it would be O(n) a root, and WHIRL_S would be 0.
#
# A description is accepted when its model's peak fits ``MEMORY_SHARE`` of the memory
# available, its assembly, reduction and one speed of modes take at most ``MODEL_SECONDS``,
# and its reduced model has at most ``MAX_REDUCED_STATES`` coordinates (the levitated
# modes' eigensolve, the RK4 step limit and every kernel step grow with them: ``auxbear
# modes`` takes about 2 s a speed there).
MODEL_SECONDS = 30.0
MAX_REDUCED_STATES = 500
SPARSE_DOF_BYTES = 1100
SPARSE_STATE_BYTES = 34  # per DOF and reduced coordinate
SPARSE_DOF_S = 1.0e-5
SPARSE_STATE2_S = 5.0e-9  # per DOF and reduced coordinate squared
DENSE_BYTES = 12 * 8  # per DOF^2
DENSE_S = 5.0e-10  # per DOF^3 (measured 32 s at 4036 DOF)
WHIRL_S = 4.5e-9  # per root, node and DOF
KEPT_DOF_BYTES = 250  # a sparse model's matrices, kept with it, per DOF (and 8 r for its basis)


@dataclass(frozen=True)
class ModelSize:
    """The size of a rotor description's model, from the description alone."""

    kind: str
    nodes: int
    dof: int  # physical degrees of freedom
    kept_modes: int  # flexible mode shapes kept (each plane counts); for max_frequency a guess
    static_shapes: int  # static correction shapes (fewer where shapes coincide)
    reduced: int  # reduced coordinates: the kernel's rotor state is twice that
    sparse: bool
    memory: int  # peak bytes while it is assembled and reduced, the process included
    seconds: float  # expected time to assemble and reduce it and find its modes at one speed
    kept: int  # bytes the built model keeps (its matrices and basis)
    field: str  # the description's field that sets the size

    def describe(self) -> str:
        return (
            f"{self.dof:,} DOF ({self.nodes:,} nodes, {self.reduced:,} reduced coordinates), "
            f"{'sparse' if self.sparse else 'dense'}: about {_gib(self.memory)} and "
            f"{_duration(self.seconds)} to assemble, reduce and analyse"
        )


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:,.0f} {unit}"
    return f"{seconds:.0f} s"


def _max_frequency_modes(rotor, dof: int) -> int:
    """A guess of the mode shapes (both planes) a ``max_frequency`` keeps: a free-free
    Euler-Bernoulli beam's count below it, ``beta_j L = (j + 1/2) pi``, with the most flexible
    section's E I / (rho A) along the whole length, and one more mode a disk. The reduction
    counts them (``model._check_reduced`` holds the result to the same limit)."""
    mat = rotor.material
    length = sum(s.length for s in rotor.sections)
    ratio = min(
        (s.outer_diameter**2 + s.inner_diameter**2) / 16 * mat.youngs_modulus / mat.density
        for s in rotor.sections
    )  # E I / (rho A) = E (D^2 + d^2) / (16 rho)
    w = 2 * math.pi * rotor.reduction.max_frequency
    beta_l = length * (w * w / ratio) ** 0.25
    count = max(int(beta_l / math.pi - 0.5), 0) + len(rotor.disks)
    return min(2 * count, max(dof - 4, 0))


def _sparse_cost(reduced: int):
    """``(bytes, seconds a DOF, seconds a DOF^2)`` of a sparse model of ``reduced``
    coordinates."""
    return (SPARSE_DOF_BYTES + SPARSE_STATE_BYTES * reduced,
            SPARSE_DOF_S + SPARSE_STATE2_S * reduced * reduced, WHIRL_S * reduced / 4)  # fmt: skip


def model_size(system, dof: int | None = None) -> ModelSize | None:
    """The model of ``system`` (a ``RotorSystem``), from the description: a ROSS rotor's DOF
    are its file's (``dof``, once loaded; None before)."""
    from auxbear.rotors.assembly import DENSE_MAX_DOF, shaft_node_count

    r = system.rotor
    positions = len(set(system.positions()))
    field = "rotor"
    if r.kind == "point":
        nodes, dof = 1, 2
    elif r.kind == "rigid":
        nodes, dof = 1, 4
    elif r.kind == "shaft":
        nodes = shaft_node_count(system)
        dof = 4 * nodes
        i = max(range(len(r.sections)), key=lambda k: r.sections[k].elements)
        field = f"rotor.sections[{i}].elements"
    else:
        if dof is None:
            return None
        nodes = dof // 4
        field = "rotor.file"
    red = getattr(r, "reduction", None)
    if red is None or red.method == "none":
        kept, static, reduced = max(dof - 4, 0), 0, dof
        if red is not None:
            field = "rotor.reduction.method"
    else:
        kept = 2 * red.modes if red.modes is not None else _max_frequency_modes(r, dof)
        kept = min(kept, max(dof - 4, 0))
        # two a station position, less the supports' rigid combinations (rotors.reduction)
        static = max(2 * positions - min(4, 2 * len(system.magnetic_bearings)), 0)
        reduced = min(4 + kept + static, dof)
    sparse = dof > DENSE_MAX_DOF
    whirl = WHIRL_S * reduced * nodes * dof
    if sparse:
        per_dof, per_dof_s, _ = _sparse_cost(reduced)
        memory = PROCESS_BYTES + dof * per_dof
        seconds = dof * per_dof_s + whirl
        kept_bytes = dof * (KEPT_DOF_BYTES + 8 * reduced)
    else:
        memory = PROCESS_BYTES + DENSE_BYTES * dof * dof
        seconds = DENSE_S * dof**3 + whirl
        kept_bytes = 5 * 8 * dof * dof + 8 * dof * reduced
    return ModelSize(r.kind, nodes, dof, kept, static, reduced, sparse, memory, seconds,
                     kept_bytes, field)  # fmt: skip


def largest_dof(reduced: int, memory_limit: float) -> int:
    """The most DOF a sparse shaft of ``reduced`` coordinates may have within the limits."""
    per_dof, a, b = _sparse_cost(reduced)
    by_memory = (memory_limit - PROCESS_BYTES) / per_dof
    by_time = (
        (math.sqrt(a * a + 4 * b * MODEL_SECONDS) - a) / (2 * b) if b > 0 else MODEL_SECONDS / a
    )
    return max(int(min(by_memory, by_time)), 0)


def _fewer_elements(system, i: int, size: ModelSize, limit: float) -> int:
    """The most elements section ``i`` may have for the model to fit (0: none), the other
    sections as they are: 4 DOF an element, then checked (a station that falls on an
    element's end saves a node, so the count of nodes moves by one or two)."""
    r = system.rotor
    sec = r.sections[i]
    fewer = sec.elements - -(-(size.dof - largest_dof(size.reduced, limit)) // 4)
    for _ in range(8):
        if fewer <= 0:
            return 0
        sections = list(r.sections)
        sections[i] = sec.model_copy(update={"elements": fewer})
        trial = system.model_copy(update={"rotor": r.model_copy(update={"sections": sections})})
        t = model_size(trial)
        if t.memory <= limit and t.seconds <= MODEL_SECONDS and t.reduced <= MAX_REDUCED_STATES:
            return fewer
        fewer -= 1
    return fewer


_ACCEPTED: set = set()


def check_model_size(system, source: str | None, where: str = "", dof: int | None = None):
    """Refuse, in one line naming the field, the estimate, the limit and the fix, a
    description whose model cannot be built here (``model_size``); return its size.
    ``source`` (the study's file) heads the line where it is known. A description once
    accepted is not refused later for the memory its own model then holds."""
    size = model_size(system, dof)
    if size is None:
        return None
    key = (system.model_dump_json(), dof)
    if key in _ACCEPTED:
        return size
    lead = f"{source}: {where}system" if source else f"{where}system"
    r = system.rotor
    if size.reduced > MAX_REDUCED_STATES:
        red = r.reduction
        head, fix = f"{lead}: rotor.reduction.method", "use method: modal_static"
        if red.method != "none" and 4 + size.static_shapes > MAX_REDUCED_STATES:
            head = f"{lead}: auxiliary_bearings, magnetic_bearings, unbalances"
            fix = "place fewer stations (each position adds two static shapes)"
        elif red.method != "none" and red.modes is not None:
            head = f"{lead}: rotor.reduction.modes = {red.modes:,}"
            fix = f"keep at most {(MAX_REDUCED_STATES - 4 - size.static_shapes) // 2} modes"
        elif red.method != "none":
            head = f"{lead}: rotor.reduction.max_frequency = {red.max_frequency:g}"
            fix = "lower it, or give reduction.modes"
        raise StudyError(
            f"{head}: the reduced rotor would have {size.reduced:,} coordinates ({size.dof:,} "
            f"DOF; {size.kept_modes:,} mode shapes and {size.static_shapes:,} static "
            f"shapes), more than the {MAX_REDUCED_STATES} auxbear integrates and analyses in "
            f"reasonable time; {fix}"
        )
    limit = MEMORY_SHARE * available_memory()
    if size.memory <= limit and size.seconds <= MODEL_SECONDS:
        _ACCEPTED.add(key)
        return size
    why = []
    if size.memory > limit:
        why.append(f"more than the {_gib(limit)} this machine can give")
    if size.seconds > MODEL_SECONDS:
        why.append(f"longer than the {MODEL_SECONDS:.0f} s allowed")
    head, fix = f"{lead}: {size.field}", "import a coarser rotor (fewer nodes)"
    if r.kind == "shaft":
        i = max(range(len(r.sections)), key=lambda k: r.sections[k].elements)
        sec = r.sections[i]
        fewer = _fewer_elements(system, i, size, limit)
        fix = (f"use at most {fewer:,} elements there" if fewer > 0
               else "use fewer elements in every section")  # fmt: skip
        head = f"{lead}: rotor.sections[{i}].elements = {sec.elements:,}"
    raise StudyError(f"{head}: the model would have {size.describe()}, {' and '.join(why)}; {fix}")
