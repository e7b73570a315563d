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

A long shaft (``PhysicalRotor.sparse``, above ``assembly.DENSE_MAX_DOF``) is reduced the
same way without a dense matrix of its size (``_sparse_modes``, ``_sparse_basis``): the kept
free-free modes of one bending plane (the x-z and y-z planes are uncoupled at rest and
alike) by shift-invert Lanczos (``scipy.sparse.linalg.eigsh``) about a small negative shift
-s (``K + s M`` is positive definite although the free-free K is singular, and the
eigenvalues nearest -s are the lowest, the rigid-body modes first), on a banded Cholesky
factor (a shaft's DOF run along it: half bandwidth 7); the static shapes from the same
factorisation of the supported K, less the four combinations of them that the supports
make rigid motions exactly; the basis M-orthonormalised by Gram-Schmidt in the M inner
product, twice over. Its reduced model is the dense path's: on a 200-element shaft the kept
modes' frequencies agree to 1e-12, the static-correction Ritz modes' to 1.1e-9, about as
far as the dense path's own move (up to 2e-9) when M and K are perturbed by one rounding
(``tests/test_model_budget.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from auxbear.model import shaft as S
from auxbear.rotors.assembly import PhysicalRotor
from auxbear.rotors.model_size import MAX_REDUCED_STATES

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


MAX_KEPT_MODES = MAX_REDUCED_STATES - RIGID_MODES  # flexible mode shapes a max_frequency may keep
SHIFT = 1e-3  # the sparse eigensolver's shift, as a fraction of a guess of lambda_1
SHIFT_FLOOR = 1e4  # ... and at least this many roundings of the largest eigenvalue


def free_free_modes(rotor: PhysicalRotor, count: int | None = None, max_frequency=None):
    """``(w [rad/s], shapes)`` of the free-free rotor at rest, ascending, rigid modes first:
    all of them (dense), or on a sparse rotor the lowest ``count`` (or, with
    ``max_frequency`` [Hz], those up to it and the next one)."""
    if not rotor.sparse:
        w2, phi = eigh(rotor.K, rotor.M)
        return np.sqrt(np.clip(w2, 0.0, None)), phi
    return _sparse_modes(rotor, count, max_frequency)


def first_eigenvalue_guess(rotor: PhysicalRotor) -> float:
    """A guess of a free-free shaft's first flexible eigenvalue [rad^2/s^2]: a uniform
    free-free beam's ``(4.730 / L)^4 E I L / m`` with the median element's E I and the whole
    mass m, disks included. E I is read off K: an element of length h couples its nodes'
    x by ``-12 a / h^3`` and their theta_y by ``(2 - phi) a / h`` with ``a = E I / (1 + phi)``,
    so ``E I = 3 a - h K[theta_y, theta_y']``."""
    nodes = rotor.nodes
    length = float(nodes[-1] - nodes[0])
    mass, _ = rotor.mass_and_center()
    i = S.DOF * np.arange(len(nodes) - 1)
    h = np.diff(nodes)
    a = -np.asarray(rotor.K[i + S.X, i + S.DOF + S.X]).ravel() * h**3 / 12.0
    EI = 3 * a - h * np.asarray(rotor.K[i + S.TY, i + S.DOF + S.TY]).ravel()
    lam = (4.730 / length) ** 4 * float(np.median(EI)) * length / mass
    return lam if lam > 0 and math.isfinite(lam) else math.nan


def largest_eigenvalue_bound(rotor: PhysicalRotor) -> float:
    """``max K_ii / M_ii`` [rad^2/s^2]: a lower bound of the largest eigenvalue (a Rayleigh
    quotient), within a small factor of it for a shaft."""
    k, m = rotor.K.diagonal(), rotor.M.diagonal()
    return float(np.max(k / np.where(m > 0, m, np.inf)))


def _shift(rotor: PhysicalRotor) -> float:
    """The shift s of ``K + s M``: ``SHIFT`` times the guess of lambda_1, and at least
    ``SHIFT_FLOOR`` times the rounding of the largest eigenvalue, so that the factorisation
    sees a positive definite matrix. Any s in between serves: every eigenvalue lies above
    -s, so the nearest to it are the lowest, and s only has to lie well below lambda_1 for
    them to converge fast."""
    floor = SHIFT_FLOOR * np.finfo(float).eps * largest_eigenvalue_bound(rotor)
    guess = first_eigenvalue_guess(rotor)
    return max(SHIFT * guess if math.isfinite(guess) else floor, floor)


BANDED_MAX = 64  # half bandwidth up to which a banded Cholesky replaces the sparse LU


class _Factor:
    """A solver of ``A x = b`` for a sparse symmetric ``A``: banded Cholesky (LAPACK pbtrf,
    a shaft's DOF are ordered along it: half bandwidth 7) when ``A`` is banded and positive
    definite, else ``splu``. ``ok`` is False where ``A`` is singular."""

    def __init__(self, A):
        from scipy.linalg import LinAlgError, cholesky_banded
        from scipy.sparse.linalg import splu

        A = A.tocsr()
        coo = A.tocoo()
        u = int(np.max(np.abs(coo.row - coo.col))) if coo.nnz else 0
        self.ok, self.chol, self.lu = True, None, None
        if u <= BANDED_MAX:
            ab = np.zeros((u + 1, A.shape[0]))
            for k in range(u + 1):
                ab[u - k, k:] = A.diagonal(k)
            try:
                self.chol = cholesky_banded(ab, lower=False, check_finite=False)
                return
            except LinAlgError:
                pass
        try:
            self.lu = splu(A.tocsc())
        except RuntimeError:  # exactly singular
            self.ok = False

    def solve(self, b):
        from scipy.linalg import cho_solve_banded

        if self.chol is not None:
            return cho_solve_banded((self.chol, False), b, check_finite=False)
        return self.lu.solve(b)


def _sparse_modes(rotor: PhysicalRotor, count, max_frequency):
    """The lowest modes of a sparse rotor, ascending, each bending mode's two planes in
    turn. A shaft's x-z and y-z planes are uncoupled at rest and alike (its (x, theta_y) and
    (y, -theta_x) blocks of K and M are equal): one plane is solved, half the size with
    half the modes and none of them repeated, and its modes are both planes'. Otherwise
    (an imported rotor that differs) the whole."""
    import scipy.sparse as sp

    n = rotor.size
    s = _shift(rotor)
    limit = (2 * np.pi * max_frequency) ** 2 if max_frequency is not None else None
    nodes = n // S.DOF
    ix = (S.DOF * np.arange(nodes)[:, None] + np.array([S.X, S.TY])).ravel()
    iy = (S.DOF * np.arange(nodes)[:, None] + np.array([S.Y, S.TX])).ravel()
    sign = sp.diags_array(np.tile([1.0, -1.0], nodes))
    K, M = rotor.K.tocsr(), rotor.M.tocsr()
    Kx, Mx = K[ix][:, ix], M[ix][:, ix]

    def same(A, B):
        return abs(A - B).max() <= 1e-12 * abs(A).max() if A.nnz or B.nnz else True

    planar = (
        n == S.DOF * nodes
        and abs(K[ix][:, iy]).max() == 0
        and abs(M[ix][:, iy]).max() == 0
        and same(Kx, sign @ K[iy][:, iy] @ sign)
        and same(Mx, sign @ M[iy][:, iy] @ sign)
    )
    if not planar:
        return _lowest(K, M, s, count, limit, 1)
    half = None if count is None else (count + 1) // 2
    w, phi = _lowest(Kx, Mx, s, half, limit, 2)
    full = np.zeros((n, 2 * phi.shape[1]))
    full[ix, 0::2] = phi
    full[iy, 1::2] = np.tile([1.0, -1.0], nodes)[:, None] * phi
    return np.repeat(w, 2), full


def _lowest(K, M, s, count, limit, planes):
    """``(w [rad/s], shapes)`` of the lowest ``count`` eigenpairs of ``(K, M)`` (or of all up
    to ``limit`` [rad^2/s^2] and the next), ascending, M-orthonormal: shift-invert Lanczos
    about ``-s``, each vector refined by one more inverse iteration (which damps what is
    left of the high modes in it by the ratio of the eigenvalues: a trace of a high mode
    would stiffen the static-correction Ritz modes), then Rayleigh-Ritz in their span.
    ``planes``: shapes per mode (the caps count both planes)."""
    from scipy.sparse.linalg import LinearOperator, eigsh

    n = K.shape[0]
    rigid = RIGID_MODES // planes
    cap = rigid + MAX_KEPT_MODES // planes
    lu = _Factor(K + s * M)
    op = LinearOperator((n, n), matvec=lu.solve, dtype=float)
    v0 = np.random.default_rng(0).standard_normal(n)  # the same modes every run
    k = min(count if count is not None else rigid + 16 // planes, n - 1)
    while True:
        w2, phi = eigsh(K, k=k, M=M.tocsc(), sigma=-s, which="LM", OPinv=op, v0=v0)
        if limit is None or w2.max() > limit or k >= n - 1:
            break
        if k >= cap:
            from auxbear.errors import StudyError

            raise StudyError(
                f"system: rotor.reduction.max_frequency keeps more than {MAX_KEPT_MODES} "
                "flexible mode shapes (both planes); lower it or give reduction.modes"
            )
        k = min(2 * k, n - 1, cap + 1)
    phi = lu.solve(np.asarray(M @ phi))  # one inverse iteration
    Q = _m_orthonormal_block(phi, M)
    w2, v = eigh(Q.T @ np.asarray(K @ Q), Q.T @ np.asarray(M @ Q))
    return np.sqrt(np.clip(w2, 0.0, None)), Q @ v


def reduce(rotor: PhysicalRotor, method: str, modes, max_frequency, stations, support) -> Basis:
    """The basis for ``rotor``: ``stations`` is a list of (2, n) output matrices, ``support``
    a list of ``(output (2, n), stiffness [N/m])`` holding the shaft for the static shapes."""
    n = rotor.size
    if method == "none" or rotor.kind != "shaft":
        return Basis(np.eye(n), max(n - RIGID_MODES, 0), 0, "none")
    wanted = None if modes is None else RIGID_MODES + 2 * modes
    w, phi = free_free_modes(rotor, wanted, max_frequency)
    if modes is not None:
        keep = wanted
    else:
        keep = int(np.searchsorted(w, 2 * np.pi * max_frequency, side="right"))
        keep = max(keep, RIGID_MODES) + (keep - RIGID_MODES) % 2  # both planes of a mode
    keep = min(keep, n, phi.shape[1])
    if rotor.sparse:
        return _sparse_basis(rotor, phi[:, :keep], keep, stations, support)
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


RANK_TOL = 1e-9  # a shape whose M-norm falls below this once the others are removed adds nothing


def _sparse_basis(rotor: PhysicalRotor, modes, keep, stations, support) -> Basis:
    """``reduce``'s basis without dense n x n matrices: static shapes from a sparse
    factorisation of the supported K, then the kept modes and the shapes made M-orthonormal.

    The supports make four combinations of the static shapes rigid motions exactly (a rigid
    r has ``K r = 0``, so ``Ks r = S r``: the support forces of r, loads at the magnetic
    bearing stations): those combinations are left out before the rank is judged, where
    the dense path's SVD finds them as singular values at the rounding level. On a long
    shaft that rounding (which grows as the condition of K) would pass for a shape. Where
    the supports do not hold every direction, K + s M (``_shift``) gives the shapes: a
    rigid motion apart, which the basis holds."""
    import scipy.sparse as sp

    Ks = rotor.K.tocsr(copy=True)
    held = np.zeros((rotor.size, RIGID_MODES))
    rigid = np.column_stack([rotor.translation(0.0), rotor.translation(np.pi / 2),
                             rotor.rigid_tilt(0.0, 0.0), rotor.rigid_tilt(np.pi / 2, 0.0)])  # fmt: skip
    for out, k in support:
        o = sp.csr_array(out)
        Ks = Ks + k * (o.T @ o)
        held += k * (o.T @ (o @ rigid))  # S r: the support forces of each rigid mode
    loads = np.hstack([out.T for out in stations])  # (n, 2 * stations), unit columns
    lu = _Factor(Ks)
    static = lu.solve(loads) if lu.ok else None
    if static is not None and np.isfinite(static).all():
        coef = loads.T @ held  # S r = loads @ coef where every support is at a station
        if np.abs(loads @ coef - held).max() <= 1e-12 * max(np.abs(held).max(), 1e-300):
            U, sv, _ = np.linalg.svd(coef)
            r = int(np.sum(sv > 1e-9 * sv[0])) if sv.size and sv[0] > 0 else 0
            static = static @ U[:, r:]
    else:
        static = _Factor(Ks + _shift(rotor) * rotor.M).solve(loads)
    M = rotor.M
    B = _m_orthonormal(np.hstack([modes, static]), M, given=modes.shape[1])
    rank = B.shape[1]
    w2, v = eigh(B.T @ (rotor.K @ B), B.T @ (M @ B))
    return Basis(B @ v, keep - RIGID_MODES, rank - keep, "modal_static")


def _m_orthonormal(raw, M, given: int = 0):
    """Columns spanning ``raw``, M-orthonormal. The first ``given`` columns are
    M-orthonormal already; the others are made M-orthogonal to them as a block, twice, and
    then to each other by Gram-Schmidt in the M inner product (twice per column), dropping
    one that keeps less than ``RANK_TOL`` of its M-norm."""
    Q0 = raw[:, :given]
    MQ0 = np.asarray(M @ Q0)
    S = raw[:, given:].copy()
    S /= np.sqrt(np.einsum("ij,ij->j", S, np.asarray(M @ S)))
    for _ in range(2):
        S -= Q0 @ (MQ0.T @ S)
    kept = []
    for j in range(S.shape[1]):
        x = S[:, j]
        for _ in range(2):
            for q, mq in kept:
                x -= q * (mq @ x)
        Mx = np.asarray(M @ x)
        nrm = math.sqrt(max(float(x @ Mx), 0.0))
        if nrm > RANK_TOL:
            kept.append((x / nrm, Mx / nrm))
    if not kept:
        return Q0
    return np.hstack([Q0, np.column_stack([q for q, _ in kept])])


def _m_orthonormal_block(X, M):
    """M-orthonormal columns spanning the independent ``X`` (eigenvectors): Cholesky QR in
    the M inner product, twice."""
    for _ in range(2):
        G = X.T @ np.asarray(M @ X)
        L = np.linalg.cholesky(0.5 * (G + G.T))
        X = np.linalg.solve(L, X.T).T
    return X


def project(rotor: PhysicalRotor, basis: Basis, modal_damping: float):
    """Reduced ``(M, K, C, G)``; ``modal_damping`` adds ``2 zeta w`` on every flexible Ritz
    mode (diagonal K and M make it the modal damping ratio)."""
    T = basis.T
    if rotor.sparse:
        M, K = T.T @ (rotor.M @ T), T.T @ (rotor.K @ T)
        C, G = T.T @ (rotor.C @ T), T.T @ (rotor.G @ T)
    else:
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
