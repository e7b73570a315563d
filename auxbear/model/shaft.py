"""Timoshenko shaft elements, rigid disks and isotropic supports: the linear matrices of a
flexible rotor (``rotors.assembly`` builds a study's shaft from them).

Elements follow Friswell et al., *Dynamics of Rotating Machines* (2010), ch. 5, and Nelson
and McVaugh (1976): shear deformation (``phi = 12 E I / (kappa G A L^2)``), consistent
translational and rotary inertia, and the gyroscopic matrix, which has the rotary inertia's
form with the polar moment in place of the diametral one. Shear coefficient of a hollow
circular section: Hutchinson (2001),
``kappa = 6 (1 + nu)^2 (1 + m^2)^2 / ((7 + 12 nu + 4 nu^2)(1 + m^2)^2 + 4 (5 + 6 nu + 2 nu^2) m^2)``
with ``m = inner / outer`` diameter (for a solid section ``6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2)``).

Degrees of freedom per node: ``(x, y, theta_x, theta_y)`` (MODEL.md: theta_y = dx/dz moves a
point at positive axial position towards +x; theta_x = -dy/dz). The equations are
``M q'' + Omega G q' + K q = f`` with the spin ``Omega`` turning from +x towards +y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

DOF = 4  # per node
X, Y, TX, TY = range(DOF)


def hutchinson_shear_coefficient(nu: float, inner: float, outer: float) -> float:
    m = inner / outer
    a = (1 + m * m) ** 2
    return (
        6
        * (1 + nu) ** 2
        * a
        / ((7 + 12 * nu + 4 * nu * nu) * a + 4 * (5 + 6 * nu + 2 * nu * nu) * m * m)
    )


# The x plane's (w, w') are (x, theta_y); the y plane's are (y, -theta_x).
_X_PLANE = ((0, X, 1.0), (1, TY, 1.0), (2, DOF + X, 1.0), (3, DOF + TY, 1.0))
_Y_PLANE = ((0, Y, 1.0), (1, TX, -1.0), (2, DOF + Y, 1.0), (3, DOF + TX, -1.0))


def timoshenko_element(length, outer, inner, E, nu, rho):
    """``(M, K, G)`` (8 x 8) of one shaft element, DOF per node ``(x, y, theta_x, theta_y)``:
    the one-element case of ``timoshenko_elements``."""
    M, K, G = timoshenko_elements([length], outer, inner, E, nu, rho)
    return M[0], K[0], G[0]


@dataclass(frozen=True)
class Section:
    length: float
    outer_diameter: float
    inner_diameter: float = 0.0
    elements: int = 1


@dataclass(frozen=True)
class Disk:
    node: int
    mass: float
    polar_inertia: float
    diametral_inertia: float


@dataclass
class ShaftModel:
    """``M q'' + (C + Omega G) q' + K q = f``, DOF per node ``(x, y, theta_x, theta_y)``."""

    nodes: np.ndarray  # axial positions [m]
    M: np.ndarray
    K: np.ndarray
    G: np.ndarray
    C: np.ndarray | None = None  # speed-independent damping [N s/m]; None: none

    def dof(self, node: int, which: int) -> int:
        return DOF * node + which


def add_disk(M, G, b, mass, polar, diametral):
    """A rigid disk's mass, diametral inertia and gyroscopic terms at the node whose first
    DOF is ``b``."""
    M[b + X, b + X] += mass
    M[b + Y, b + Y] += mass
    M[b + TX, b + TX] += diametral
    M[b + TY, b + TY] += diametral
    # in slopes x' = theta_y, y' = -theta_x: I_d x'' + I_p Omega y'_dot, so the theta_y
    # row gets -I_p Omega theta_x_dot and the theta_x row +I_p Omega theta_y_dot
    G[b + TY, b + TX] -= polar
    G[b + TX, b + TY] += polar


def assemble(sections, E, nu, rho, disks=(), supports=()) -> ShaftModel:
    """Global matrices of a shaft of ``sections`` (material E, nu, rho), with rigid
    ``disks`` and isotropic ``supports`` ``(node, stiffness)`` in x and y."""
    lengths = [s.length / s.elements for s in sections for _ in range(s.elements)]
    per = [(s.outer_diameter, s.inner_diameter) for s in sections for _ in range(s.elements)]
    n = len(lengths) + 1
    nodes = np.concatenate([[0.0], np.cumsum(lengths)])
    M, K, G = (np.zeros((DOF * n, DOF * n)) for _ in range(3))
    for e, (L, (od, idi)) in enumerate(zip(lengths, per, strict=True)):
        m, k, g = timoshenko_element(L, od, idi, E, nu, rho)
        s = slice(DOF * e, DOF * (e + 2))
        M[s, s] += m
        K[s, s] += k
        G[s, s] += g
    for d in disks:
        add_disk(M, G, DOF * d.node, d.mass, d.polar_inertia, d.diametral_inertia)
    for node, k in supports:
        b = DOF * node
        K[b + X, b + X] += k
        K[b + Y, b + Y] += k
    return ShaftModel(nodes, M, K, G)


def free_free_frequencies(model: ShaftModel, count: int) -> np.ndarray:
    """The lowest ``count`` flexible natural frequencies [rad/s] at rest of an unsupported
    rotor: its four rigid-body modes (two shifts, two tilts) left out, and each bending
    mode once (it appears in the x and in the y plane)."""
    from scipy.linalg import eigh

    w2 = np.sort(eigh(model.K, model.M, eigvals_only=True))[4:]
    return np.sqrt(w2[::2][:count])


def whirl_frequencies(model: ShaftModel, speed: float, count: int):
    """``(frequencies [rad/s], 'forward' or 'backward')`` of the lowest ``count`` modes of
    the spinning rotor (``M q'' + Omega G q' + K q = 0``), from the state-space eigenvalues;
    the whirl direction from the orbit of the node that moves most."""
    n = model.M.shape[0]
    Minv = np.linalg.inv(model.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ model.K, -speed * Minv @ model.G]])
    lam, vec = np.linalg.eig(A)
    keep = lam.imag > 1e-8 * np.abs(lam)  # one of each conjugate pair; real roots out
    lam, vec = lam[keep], vec[:n, keep]
    order = np.argsort(lam.imag)[:count]
    out = []
    for k in order:
        v = vec[:, k]
        xs, ys = v[X::DOF], v[Y::DOF]
        i = int(np.argmax(np.abs(xs) ** 2 + np.abs(ys) ** 2))
        # x = Re(xs e^{i w t}), y = Re(ys e^{i w t}): turning +x -> +y when Im(conj(x) y) < 0
        forward = (np.conj(xs[i]) * ys[i]).imag < 0
        out.append((float(lam[k].imag), "forward" if forward else "backward"))
    return out


def timoshenko_elements(lengths, outer, inner, E, nu, rho):
    """``(M, K, G)`` (each (ne, 8, 8)) of the elements of one section, one per length in
    ``lengths`` (no Python loop over elements, for long shafts). Per plane in ``(w1, w1', w2,
    w2')``: the Timoshenko stiffness, translational and rotary inertia (the rotary one per
    unit of ``rho I``, which the gyroscopic matrix reuses); the x plane's (w, w') are
    (x, theta_y), the y plane's (y, -theta_x). Gyroscopic: the x plane's equations get
    +rho I_p Omega times the y plane's rotation rates and the y plane's -rho I_p Omega times
    the x plane's (a disk's I_p Omega coupling; I_p = 2 I for a circular section)."""
    L = np.asarray(lengths, dtype=float)[:, None, None]
    area = math.pi / 4 * (outer**2 - inner**2)
    inertia = math.pi / 64 * (outer**4 - inner**4)
    kappa = hutchinson_shear_coefficient(nu, inner, outer)
    G_shear = E / (2 * (1 + nu))
    phi = 12 * E * inertia / (kappa * G_shear * area * L * L)
    d = 1 + phi
    one = np.ones_like(L)

    def mat(rows):
        return np.concatenate([np.concatenate([one * v for v in r], axis=2) for r in rows], axis=1)

    k = E * inertia / (d * L**3) * mat([
        [12, 6 * L, -12, 6 * L],
        [6 * L, (4 + phi) * L * L, -6 * L, (2 - phi) * L * L],
        [-12, -6 * L, 12, -6 * L],
        [6 * L, (2 - phi) * L * L, -6 * L, (4 + phi) * L * L],
    ])  # fmt: skip
    m1 = 13 / 35 + 7 * phi / 10 + phi * phi / 3
    m2 = (11 / 210 + 11 * phi / 120 + phi * phi / 24) * L
    m3 = 9 / 70 + 3 * phi / 10 + phi * phi / 6
    m4 = (13 / 420 + 3 * phi / 40 + phi * phi / 24) * L
    m5 = (1 / 105 + phi / 60 + phi * phi / 120) * L * L
    m6 = (1 / 140 + phi / 60 + phi * phi / 120) * L * L
    mt = rho * area * L / d**2 * mat([
        [m1, m2, m3, -m4],
        [m2, m5, m4, -m6],
        [m3, m4, m1, -m2],
        [-m4, -m6, -m2, m5],
    ])  # fmt: skip
    r1 = 6 / 5
    r2 = (1 / 10 - phi / 2) * L
    r3 = (2 / 15 + phi / 6 + phi * phi / 3) * L * L
    r4 = (-1 / 30 - phi / 6 + phi * phi / 6) * L * L
    mr_unit = 1 / (L * d**2) * mat([
        [r1, r2, -r1, r2],
        [r2, r3, -r2, r4],
        [-r1, -r2, r1, -r2],
        [r2, r4, -r2, r3],
    ])  # fmt: skip
    ne = L.shape[0]
    M, K, G = (np.zeros((ne, 2 * DOF, 2 * DOF)) for _ in range(3))
    mp = mt + rho * inertia * mr_unit
    gp = rho * 2 * inertia * mr_unit
    for dst, src, rows, cols in ((K, k, _X_PLANE, _X_PLANE), (K, k, _Y_PLANE, _Y_PLANE),
                                 (M, mp, _X_PLANE, _X_PLANE), (M, mp, _Y_PLANE, _Y_PLANE),
                                 (G, gp, _X_PLANE, _Y_PLANE), (G, -gp, _Y_PLANE, _X_PLANE)):  # fmt: skip
        for i, gi, si in rows:
            for j, gj, sj in cols:
                dst[:, gi, gj] += si * sj * src[:, i, j]
    return M, K, G
