"""Modal reduction of a shaft: kept free-free modes plus static correction at every station.

Method (Rayleigh-Ritz with residual flexibility, also called modal truncation augmentation):
the basis is the four rigid-body modes and the lowest bending modes of the free-free shaft
(``Reduction.modes`` of them, or all up to ``max_frequency``), augmented by the static
deflection under a unit force in x and in y at every station (auxiliary bearings, magnetic
bearing actuators and sensors, unbalances), computed on the shaft held by its linearised
magnetic bearings (a free-free shaft has no static deflection). The truncated modes' static
response at the stations is so kept exactly: a contact load is represented to first order
in the discarded modes' frequencies. The augmented basis is M-orthonormalised and the small
eigenproblem solved again, so the reduced coordinates are Ritz modes with diagonal M and K.

``RotorSystem.rotor.reduction.method: none`` keeps every DOF (used to validate the reduction).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from auxbear.rotors.assembly import PhysicalRotor

RIGID_MODES = 4


@dataclass(frozen=True)
class Basis:
    """``u = T q``: the physical DOF from the reduced coordinates."""

    T: np.ndarray  # (n_full, n_reduced)
    kept_modes: int  # flexible free-free modes kept (each plane counted)
    static_shapes: int  # static correction vectors added (after removing dependent ones)
    method: str

    @property
    def size(self) -> int:
        return self.T.shape[1]


def free_free_modes(rotor: PhysicalRotor):
    """``(w [rad/s], shapes)`` of the free-free rotor at rest, ascending, rigid modes first."""
    w2, phi = eigh(rotor.K, rotor.M)
    return np.sqrt(np.clip(w2, 0.0, None)), phi


def reduce(rotor: PhysicalRotor, method: str, modes, max_frequency, stations, support) -> Basis:
    """The basis for ``rotor``: ``stations`` is a list of (2, n) output matrices, ``support``
    a list of ``(output (2, n), stiffness [N/m])`` holding the shaft for the static shapes."""
    n = rotor.size
    if method == "none" or rotor.kind != "shaft":
        return Basis(np.eye(n), max(n - RIGID_MODES, 0), 0, "none")
    w, phi = free_free_modes(rotor)
    if modes is not None:
        keep = RIGID_MODES + 2 * modes
    else:
        keep = int(np.searchsorted(w, 2 * np.pi * max_frequency, side="right"))
        keep = max(keep, RIGID_MODES) + (keep - RIGID_MODES) % 2  # both planes of a mode
    keep = min(keep, n)
    Ks = rotor.K.copy()
    for out, k in support:
        Ks += k * out.T @ out
    loads = np.hstack([out.T for out in stations])  # (n, 2 * stations)
    static = np.linalg.solve(Ks, loads)
    raw = np.hstack([phi[:, :keep], static])
    # M-orthonormalise, dropping what the kept modes (or other stations) already span
    L = np.linalg.cholesky(rotor.M)
    X = L.T @ raw
    X /= np.linalg.norm(X, axis=0)
    U, sv, _ = np.linalg.svd(X, full_matrices=False)
    rank = int(np.sum(sv > 1e-9 * sv[0]))
    B = np.linalg.solve(L.T, U[:, :rank])
    w2, v = eigh(B.T @ rotor.K @ B, B.T @ rotor.M @ B)
    T = B @ v
    return Basis(T, keep - RIGID_MODES, rank - keep, "modal_static")


def project(rotor: PhysicalRotor, basis: Basis, modal_damping: float):
    """Reduced ``(M, K, C, G)``; ``modal_damping`` adds ``2 zeta w`` on every flexible Ritz
    mode (diagonal K and M make it the modal damping ratio)."""
    T = basis.T
    M, K = T.T @ rotor.M @ T, T.T @ rotor.K @ T
    C, G = T.T @ rotor.C @ T, T.T @ rotor.G @ T
    if modal_damping > 0:
        C = C + _modal_damping(M, K, modal_damping)
    return M, K, C, G


def _modal_damping(M, K, zeta):
    w2, v = eigh(K, M)  # v is M-orthonormal: v.T M v = I
    w = np.sqrt(np.clip(w2, 0.0, None))
    w[w < 1e-6 * max(w.max(), 1.0)] = 0.0  # rigid modes get none
    Minv_vT = M @ v  # C = M v diag(2 zeta w) v.T M
    return Minv_vT @ np.diag(2 * zeta * w) @ Minv_vT.T
