"""The linear rotor of a ``RotorSystem``: ``M q'' + (C + Omega G) q' + K q = f`` in physical
coordinates, and where each station sits in them.

- ``point``: q = (x, y); every station is the centre (the paper).
- ``rigid``: q = (x, y, theta_x, theta_y) of the centre of mass; a station at axial position
  p moves by ``x + (p - c) theta_y``, ``y - (p - c) theta_x`` (MODEL.md's tilt convention).
- ``shaft``/``ross``: ``model.shaft`` DOF (x, y, theta_x, theta_y) per node; a node sits at
  every section end, element division and station, so every station is a node. Above
  ``DENSE_MAX_DOF`` the matrices are ``scipy.sparse`` (a shaft's are banded), assembled
  from all its elements at once (``model.shaft.timoshenko_elements``).

How large a description's model may be is known before it is assembled
(``shaft_node_count``; ``rotors.model_size.check_model_size``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from auxbear.errors import StudyError
from auxbear.model import shaft as S
from auxbear.rotors.description import RotorSystem

NODE_TOLERANCE = 1e-9  # [m]: a station this close to a node is at it
# Above this many DOF a shaft is assembled sparse and reduced with a sparse eigensolver
# (``rotors.reduction``). The dense path's eigensolve grows as n^3 (measured on the 2-core
# machine, one BLAS thread: 0.08 s at 436 DOF, 0.78 s at 1036, 4.9 s at 2036, 32 s at 4036;
# the sparse path 0.02 to 0.05 s at all of these). Every shaft of up to about 120 elements
# keeps the dense path and its numbers.
DENSE_MAX_DOF = 500


@dataclass(frozen=True)
class PhysicalRotor:
    """Physical matrices and the positions of the translational DOF. A long shaft's matrices
    are ``scipy.sparse`` CSR arrays (``sparse``); ``@`` with them gives numpy arrays."""

    M: np.ndarray  # or scipy.sparse.csr_array (sparse)
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    kind: str
    nodes: np.ndarray  # axial positions of the nodes [m] (one for point and rigid rotors)
    center_of_mass: float

    @property
    def size(self) -> int:
        return self.M.shape[0]

    @property
    def sparse(self) -> bool:
        return not isinstance(self.M, np.ndarray)

    def station(self, position: float) -> np.ndarray:
        """(2, size): the x and y displacement at ``position`` [m] from q."""
        out = np.zeros((2, self.size))
        if self.kind == "point":
            out[0, 0] = out[1, 1] = 1.0
        elif self.kind == "rigid":
            arm = position - self.center_of_mass
            out[0, [S.X, S.TY]] = 1.0, arm
            out[1, [S.Y, S.TX]] = 1.0, -arm
        else:
            node = self.node_at(position)
            out[0, S.DOF * node + S.X] = out[1, S.DOF * node + S.Y] = 1.0
        return out

    def node_at(self, position: float) -> int:
        return node_index(self.nodes, position, self._ascending)

    @functools.cached_property
    def _ascending(self) -> bool:
        return bool(np.all(np.diff(self.nodes) > 0))

    def node_xy(self, A: np.ndarray) -> np.ndarray:
        """(nodes, 2, ...): the x and y rows of ``A`` (size, ...) at every node of a shaft,
        what ``station(node) @ A`` gives node by node, without a (2, size) row per node."""
        if self.kind != "shaft":
            raise ValueError("node_xy is for shaft rotors (their DOF are per node)")
        return np.stack([A[S.X :: S.DOF], A[S.Y :: S.DOF]], axis=1)

    def translation(self, angle: float) -> np.ndarray:
        """(size,): unit rigid translation of the whole rotor along direction ``angle`` [rad]."""
        u = np.zeros(self.size)
        c, s = math.cos(angle), math.sin(angle)
        if self.kind in ("point", "rigid"):
            u[S.X], u[S.Y] = c, s
        else:
            u[S.X :: S.DOF], u[S.Y :: S.DOF] = c, s
        return u

    def rigid_tilt(self, angle: float, pivot: float) -> np.ndarray:
        """(size,): rigid tilt about ``pivot`` [m] moving a point one metre beyond it by one
        metre along ``angle`` [rad] (zero for a point rotor)."""
        c, s = math.cos(angle), math.sin(angle)
        u = np.zeros(self.size)
        if self.kind == "point":
            return u
        if self.kind == "rigid":
            arm = self.center_of_mass - pivot
            u[[S.X, S.Y, S.TY, S.TX]] = arm * c, arm * s, c, -s
            return u
        arm = self.nodes - pivot
        u[S.X :: S.DOF], u[S.Y :: S.DOF] = arm * c, arm * s
        u[S.TY :: S.DOF], u[S.TX :: S.DOF] = c, -s
        return u

    def mass_and_center(self) -> tuple[float, float]:
        """Total mass [kg] and axial position of the centre of mass [m] from M."""
        tx = self.translation(0.0)
        m = float(tx @ self.M @ tx)
        if self.kind == "point":
            return m, 0.0
        first = float(tx @ self.M @ (self.rigid_tilt(0.0, 0.0)))
        return m, first / m


def build(system: RotorSystem) -> PhysicalRotor:
    r = system.rotor
    if r.kind == "point":
        M = np.diag([r.mass, r.mass])
        Z = np.zeros((2, 2))
        return PhysicalRotor(M, Z, Z.copy(), Z.copy(), "point", np.zeros(1), 0.0)
    if r.kind == "rigid":
        M = np.diag([r.mass, r.mass, r.transverse_inertia, r.transverse_inertia])
        G = np.zeros((4, 4))
        G[S.TY, S.TX], G[S.TX, S.TY] = -r.polar_inertia, r.polar_inertia  # as model.shaft's disks
        Z = np.zeros((4, 4))
        return PhysicalRotor(
            M, Z, Z.copy(), G, "rigid", np.array([r.center_of_mass]), r.center_of_mass
        )
    if r.kind == "ross":
        from pathlib import Path

        from auxbear.model.ross_import import load_ross

        path = Path(r.file)  # absolute once a study is loaded (study.load)
        try:
            model = load_ross(path)
        except (OSError, ValueError, ImportError) as e:
            why = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise StudyError(f"system: rotor.file {path}: {why}") from None
        n = model.M.shape[0]
        C = model.C if model.C is not None else np.zeros((n, n))
        mats = [model.M, model.K, C, model.G]
        if n > DENSE_MAX_DOF:
            import scipy.sparse as sp

            mats = [sp.csr_array(m) for m in mats]
        out = PhysicalRotor(*mats, "shaft", np.asarray(model.nodes), 0.0)
        return _with_center(out)
    return _with_center(_shaft(system))


def _with_center(rotor: PhysicalRotor) -> PhysicalRotor:
    _, c = rotor.mass_and_center()
    return PhysicalRotor(rotor.M, rotor.K, rotor.C, rotor.G, rotor.kind, rotor.nodes, c)


def shaft_node_count(system: RotorSystem) -> int:
    """How many nodes ``shaft_nodes`` will make, by arithmetic alone (no array of them): one
    per element end, and one more for each station or disk off those ends."""
    r = system.rotor
    count = 1 + sum(sec.elements for sec in r.sections)
    starts, start = [], 0.0
    for sec in r.sections:
        starts.append(start)
        start += sec.length
    for p in sorted(set(system.positions() + [d.position for d in r.disks])):
        for sec, a in zip(r.sections, starts, strict=True):
            if a - NODE_TOLERANCE <= p <= a + sec.length + NODE_TOLERANCE:
                k = round((p - a) / sec.length * sec.elements)
                if abs(a + sec.length * k / sec.elements - p) > NODE_TOLERANCE:
                    count += 1
                break
    return count


def shaft_nodes(system: RotorSystem):
    """``(nodes, section)``: the axial positions of a shaft's nodes [m] and the section of
    each element (index into ``rotor.sections``): each section's equal elements, split
    further wherever a station or disk falls inside one."""
    r = system.rotor
    parts, per = [np.zeros(1)], []
    start = 0.0
    for i, sec in enumerate(r.sections):
        k = np.arange(1, sec.elements + 1, dtype=float)
        parts.append(start + sec.length * k / sec.elements)
        per.append(np.full(sec.elements, i, dtype=np.int64))
        start = float(parts[-1][-1])
    cuts, section = np.concatenate(parts), np.concatenate(per)
    wanted = sorted(set(system.positions() + [d.position for d in r.disks]))
    for p in wanted:
        if p < -NODE_TOLERANCE or p > cuts[-1] + NODE_TOLERANCE:
            raise StudyError(
                f"system: a station or disk at {p:g} m is off the shaft (0 to {cuts[-1]:g} m)"
            )
        j = int(np.searchsorted(cuts, p))  # cuts[j - 1] < p <= cuts[j]
        near = min(abs(cuts[i] - p) for i in (j - 1, j) if 0 <= i < len(cuts))
        if near > NODE_TOLERANCE:
            cuts = np.insert(cuts, j, p)
            section = np.insert(section, j - 1, section[j - 1])
    return cuts, section


def _shaft(system: RotorSystem, sparse: bool | None = None) -> PhysicalRotor:
    """The shaft's matrices: dense up to ``DENSE_MAX_DOF`` (or as ``sparse`` says), else
    ``scipy.sparse`` CSR (banded: about 6 nonzeros a row, the planes and K and M apart)."""
    r = system.rotor
    nodes, section = shaft_nodes(system)
    n = S.DOF * len(nodes)
    if sparse is None:
        sparse = n > DENSE_MAX_DOF
    mat = r.material
    lengths = np.diff(nodes)
    ne = len(lengths)
    Me, Ke, Ge = (np.empty((ne, 2 * S.DOF, 2 * S.DOF)) for _ in range(3))
    for i, sec in enumerate(r.sections):
        at = np.flatnonzero(section == i)
        Me[at], Ke[at], Ge[at] = S.timoshenko_elements(
            lengths[at], sec.outer_diameter, sec.inner_diameter,
            mat.youngs_modulus, mat.poisson_ratio, mat.density,
        )  # fmt: skip
    disks = []
    for d in r.disks:
        b = S.DOF * node_index(nodes, d.position)
        disks.append((b, d))
    if not sparse:
        M, K, G = (np.zeros((n, n)) for _ in range(3))
        for e in range(ne):
            s = slice(S.DOF * e, S.DOF * (e + 2))
            M[s, s] += Me[e]
            K[s, s] += Ke[e]
            G[s, s] += Ge[e]
        for b, d in disks:
            S.add_disk(M, G, b, d.mass, d.polar_inertia, d.diametral_inertia)
        return PhysicalRotor(M, K, np.zeros((n, n)), G, "shaft", nodes, 0.0)
    import scipy.sparse as sp

    local = np.arange(2 * S.DOF)
    first = S.DOF * np.arange(ne)[:, None, None]
    rows = np.broadcast_to(first + local[None, :, None], Me.shape).ravel()
    cols = np.broadcast_to(first + local[None, None, :], Me.shape).ravel()
    del first

    def csr(values, rows, cols):
        out = sp.coo_array((values.ravel(), (rows, cols)), shape=(n, n)).tocsr()
        out.eliminate_zeros()  # the element blocks' zeros (the planes, K and M apart)
        return out

    M, K, G = (csr(v, rows, cols) for v in (Me, Ke, Ge))
    del Me, Ke, Ge, rows, cols
    if disks:
        rows_, cols_, vm, vg = [], [], [], []
        for b, d in disks:
            for i, v in ((S.X, d.mass), (S.Y, d.mass), (S.TX, d.diametral_inertia),
                         (S.TY, d.diametral_inertia)):  # fmt: skip
                rows_.append(b + i), cols_.append(b + i), vm.append(v), vg.append(0.0)
            rows_ += [b + S.TY, b + S.TX]  # as model.shaft.add_disk
            cols_ += [b + S.TX, b + S.TY]
            vm += [0.0, 0.0]
            vg += [-d.polar_inertia, d.polar_inertia]
        M = M + sp.coo_array((vm, (rows_, cols_)), shape=(n, n)).tocsr()
        G = G + sp.coo_array((vg, (rows_, cols_)), shape=(n, n)).tocsr()
    return PhysicalRotor(M, K, sp.csr_array((n, n)), G, "shaft", nodes, 0.0)


def node_index(nodes: np.ndarray, position: float, ascending: bool = False) -> int:
    """The node at ``position`` [m] (within ``NODE_TOLERANCE``): the nearest, the first of
    two as near; by bisection where ``nodes`` ascend."""
    if ascending:
        j = int(np.searchsorted(nodes, position))
        near = [i for i in (j - 1, j) if 0 <= i < len(nodes)]
        i = min(near, key=lambda k: (abs(nodes[k] - position), k))
    else:
        i = int(np.argmin(np.abs(nodes - position)))
    if abs(nodes[i] - position) > NODE_TOLERANCE:
        near = nodes[np.argsort(np.abs(nodes - position))[:2]]
        raise StudyError(
            f"system: position {position:g} m is not at a node of the rotor (nearest "
            f"{', '.join(f'{p:g}' for p in sorted(near))} m); a ROSS rotor needs a node at "
            "every station"
        )
    return i
