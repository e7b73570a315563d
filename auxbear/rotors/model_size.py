"""The size of a rotor description's model, known from the description before anything is
assembled, and the one-line refusal of one that cannot be built here (``check_model_size``).

The rotor model of a rotor description (``rotors.assembly``, ``rotors.reduction``), known
from the description before anything is assembled (``model_size``). A shaft has 4 DOF a
node. Up to ``assembly.DENSE_MAX_DOF`` it is dense: about a dozen n x n arrays at the
eigensolve's peak, O(n^2) memory and O(n^3) time. Above it, sparse: the matrices, the
banded Cholesky factor, the Lanczos vectors and the basis grow as n and with the reduced
coordinates r. Measured on the 2-core machine (one BLAS thread, under load) from 1e5 to 1e6
DOF and r = 18 to 90: peak 930 + 31 r bytes a DOF, time 9.5 + 0.0046 r^2 us a DOF; the
constants below carry a margin. ``auxbear modes`` then finds each root's whirl from every
node's (2, n) station row (``rotors.linearised._station_xy``): r roots x nodes x n, 4.1 ns
each (measured: 30 s at 40k DOF), the cost that bounds a shaft's size now; computed from
``PhysicalRotor.node_xy`` instead it would be O(n) a root, and WHIRL_S would be 0.

A description is accepted when its model's peak fits ``MEMORY_SHARE`` of the memory
available, its assembly, reduction and one speed of modes take at most ``MODEL_SECONDS``,
and its reduced model has at most ``MAX_REDUCED_STATES`` coordinates (the levitated
modes' eigensolve, the RK4 step limit and every kernel step grow with them: ``auxbear
modes`` takes about 2 s a speed there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import auxbear.machine as machine
from auxbear.errors import StudyError
from auxbear.machine import MEMORY_SHARE, PROCESS_BYTES, gib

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
            f"{'sparse' if self.sparse else 'dense'}: about {gib(self.memory)} and "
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
    limit = MEMORY_SHARE * machine.available_memory()
    if size.memory <= limit and size.seconds <= MODEL_SECONDS:
        _ACCEPTED.add(key)
        return size
    why = []
    if size.memory > limit:
        why.append(f"more than the {gib(limit)} this machine can give")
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
