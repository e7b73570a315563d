"""The linear rotor of a ``RotorSystem``: ``M q'' + (C + Omega G) q' + K q = f`` in physical
coordinates, and where each station sits in them.

- ``point``: q = (x, y); every station is the centre (the paper).
- ``rigid``: q = (x, y, theta_x, theta_y) of the centre of mass; a station at axial position
  p moves by ``x + (p - c) theta_y``, ``y - (p - c) theta_x`` (MODEL.md's tilt convention).
- ``shaft``/``ross``: ``model.shaft`` DOF (x, y, theta_x, theta_y) per node; a node sits at
  every section end, element division and station, so every station is a node.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.errors import StudyError
from auxbear.model import shaft as S
from auxbear.rotors.description import RotorSystem

NODE_TOLERANCE = 1e-9  # [m]: a station this close to a node is at it


@dataclass(frozen=True)
class PhysicalRotor:
    """Physical matrices and the positions of the translational DOF."""

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    kind: str
    nodes: np.ndarray  # axial positions of the nodes [m] (one for point and rigid rotors)
    center_of_mass: float

    @property
    def size(self) -> int:
        return self.M.shape[0]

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
        i = int(np.argmin(np.abs(self.nodes - position)))
        if abs(self.nodes[i] - position) > NODE_TOLERANCE:
            near = self.nodes[np.argsort(np.abs(self.nodes - position))[:2]]
            raise StudyError(
                f"system: position {position:g} m is not at a node of the rotor (nearest "
                f"{', '.join(f'{p:g}' for p in sorted(near))} m); a ROSS rotor needs a node at "
                "every station"
            )
        return i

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
        out = PhysicalRotor(model.M, model.K, C, model.G, "shaft", np.asarray(model.nodes), 0.0)
        return _with_center(out)
    return _with_center(_shaft(system))


def _with_center(rotor: PhysicalRotor) -> PhysicalRotor:
    _, c = rotor.mass_and_center()
    return PhysicalRotor(rotor.M, rotor.K, rotor.C, rotor.G, rotor.kind, rotor.nodes, c)


def _shaft(system: RotorSystem) -> PhysicalRotor:
    """Elements of each section, split further wherever a station or disk falls inside one."""
    r = system.rotor
    cuts, per = [0.0], []
    for sec in r.sections:
        start = cuts[-1]
        for k in range(1, sec.elements + 1):
            cuts.append(start + sec.length * k / sec.elements)
            per.append(sec)
    wanted = sorted(set(system.positions() + [d.position for d in r.disks]))
    for p in wanted:
        if p < -NODE_TOLERANCE or p > cuts[-1] + NODE_TOLERANCE:
            raise StudyError(
                f"system: a station or disk at {p:g} m is off the shaft (0 to {cuts[-1]:g} m)"
            )
        if min(abs(c - p) for c in cuts) > NODE_TOLERANCE:
            e = next(i for i in range(len(per)) if cuts[i] < p < cuts[i + 1])
            cuts.insert(e + 1, p)
            per.insert(e, per[e])
    nodes = np.array(cuts)
    n = S.DOF * len(nodes)
    M, K, G = (np.zeros((n, n)) for _ in range(3))
    mat = r.material
    for e, sec in enumerate(per):
        m, k, g = S.timoshenko_element(
            nodes[e + 1] - nodes[e], sec.outer_diameter, sec.inner_diameter,
            mat.youngs_modulus, mat.poisson_ratio, mat.density,
        )  # fmt: skip
        s = slice(S.DOF * e, S.DOF * (e + 2))
        M[s, s] += m
        K[s, s] += k
        G[s, s] += g
    rotor = PhysicalRotor(M, K, np.zeros((n, n)), G, "shaft", nodes, 0.0)
    for d in r.disks:
        b = S.DOF * rotor.node_at(d.position)
        S.add_disk(M, G, b, d.mass, d.polar_inertia, d.diametral_inertia)
    return rotor
