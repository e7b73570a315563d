"""The linearised levitated rotor of a ``RotorSystem``: its modes (``auxbear modes``, the
Campbell diagram) and the RK4 step limit of the multi-station kernel.

Each magnetic bearing is linearised at the centre: ``f = k_s z_a - k_i (K_p z_s + K_d z_s'
+ K_i int z_s)`` (eq. 3's small-signal form, sensor s and actuator a). State
``[q, q', int z_s per bearing]``; for the step limit every auxiliary bearing is added with its
mount and, in contact, the Hertz law's tangent stiffness at a reference force
(``model.stability``).

A reduced shaft's coordinates are its kept free-free modes and the static correction's
residual-flexibility shapes (``rotors.reduction``). The latter add roots of their own, in the
kHz, that are no modes of the shaft: ``modes`` tells them apart by the share of each root's
shape in the kept modes (``Mode.kept_share``) and leaves them out unless asked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from auxbear.model.stability import (
    REFERENCE_CONTACT_FORCE,
    StepLimit,
    contact_stiffness,
    step_limit,
)
from auxbear.rotors.model import StationModel


def loaded_slopes(model: StationModel) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each magnetic bearing's ``(k_i, k_s)`` per axis (x, y): eq. 3's slopes, in the
    control voltage (``k_i``, the force falling as the voltage rises) and in the actuator's
    displacement (``k_s``), where the bearing works: at the centre without gravity, else at
    the loaded equilibrium (``loaded_equilibrium``), where the controllers' integrals hold
    every sensor at the centre and each bearing carries its share of the weight."""
    centre = [(np.full(2, model.system.magnetic_bearings[k].k_i), np.full(2, g.k_s))
              for k, g in enumerate(model.gains)]  # fmt: skip
    if model.system.environment.gravity == 0.0 or not _integrals_hold(model):
        return centre  # a bearing without integral action sags: linearised at the centre
    q, forces = loaded_equilibrium(model)
    out = []
    for k, (mb, g) in enumerate(zip(model.system.magnetic_bearings, model.gains, strict=True)):
        if not mb.enabled:
            out.append(centre[k])
            continue
        za = model.actuator_out[k] @ q
        slopes = [_force_slopes(za[j], forces[2 * k + j], mb, g) for j in range(2)]
        out.append((np.array([-s[0] for s in slopes]), np.array([s[1] for s in slopes])))
    return out


def loaded_equilibrium(model: StationModel) -> tuple[np.ndarray, np.ndarray]:
    """``(q, f)``: the rotor at rest under gravity with every magnetic bearing's sensor at
    the centre (what the PID integrals settle to), and the force (x, y) each bearing's
    actuator then carries [N]: ``K q = F_g + sum_k S_a,k^T f_k`` with ``S_s,k q = 0``. The
    auxiliary bearings are apart. A one-line error where a bearing has no integral action
    (its sag would be a nonlinear problem of its own) or the load is beyond a bearing."""
    from auxbear.errors import StudyError

    n, nm = model.size, len(model.gains)
    on = [k for k, mb in enumerate(model.system.magnetic_bearings) if mb.enabled]
    if not _integrals_hold(model):
        raise StudyError("modes under gravity: every working magnetic bearing needs integral "
                         "action (a PID's K_i > 0, or a controller pole at s = 0) to hold its "
                         "sensor at the centre")  # fmt: skip
    Sa = np.concatenate([model.actuator_out[k] for k in on]) if on else np.zeros((0, n))
    Ss = np.concatenate([model.sensor_out[k] for k in on]) if on else np.zeros((0, n))
    m = Sa.shape[0]
    A = np.block([[model.K, -Sa.T], [Ss, np.zeros((m, m))]])
    b = np.concatenate([model.M @ model.gravity_acceleration(), np.zeros(m)])
    x = np.linalg.lstsq(A, b, rcond=None)[0]
    forces = np.zeros(2 * nm)
    for i, k in enumerate(on):
        forces[2 * k : 2 * k + 2] = x[n + 2 * i : n + 2 * i + 2]
    return x[:n], forces


def _integrals_hold(model: StationModel) -> bool:
    """Whether every working magnetic bearing's controller has integral action (its sensor
    then rests at the centre under a static load): a PID with K_i > 0, or a pole at s = 0."""
    return all((r.C[0] > 0.0 if r.pid else r.integrates)
               for r, mb in zip(model.controllers, model.system.magnetic_bearings, strict=True)
               if mb.enabled)  # fmt: skip


def _force_slopes(z: float, load: float, mb, g) -> tuple[float, float]:
    """``(d f / d V_c, d f / d z)`` of eq. 3 where the bearing's force is ``load`` at gap
    displacement ``z``: the control voltage found by bisection, the slopes by central
    differences (the force law is smooth there)."""
    from scipy.optimize import brentq

    from auxbear.errors import StudyError
    from auxbear.kernel.forces import magnetic_force_gap

    def f(z_, v):
        return magnetic_force_gap(z_, v, mb.clearance, mb.F_max, g.k_f, g.V0)

    if abs(load) >= 0.999 * mb.F_max:
        raise StudyError(f"modes under gravity: magnetic bearing {mb.name} would carry "
                         f"{abs(load):.4g} N, beyond its F_max = {mb.F_max:g} N")  # fmt: skip
    span = g.V0 * 0.999
    v = brentq(lambda v: f(z, v) - load, -span, span, xtol=1e-15)
    hv, hz = 1e-6 * g.V0, 1e-6 * mb.clearance
    return ((f(z, v + hv) - f(z, v - hv)) / (2 * hv), (f(z + hz, v) - f(z - hz, v)) / (2 * hz))


def amplifier_rows(model: StationModel) -> dict[int, int]:
    """Where each magnetic bearing with an amplifier has its outputs' two states in
    ``state_matrix``'s state (after the controllers'), by bearing."""
    first = 2 * model.size + 2 * model.design_order * len(model.gains)
    with_amp = [k for k, mb in enumerate(model.system.magnetic_bearings) if mb.amplifier]
    return {k: first + 2 * i for i, k in enumerate(with_amp)}


def state_matrix(model: StationModel, speed: float, contact: bool | None = None,
                 digital_open: bool = False) -> np.ndarray:  # fmt: skip
    """``A`` of ``x' = A x`` with the controllers' continuous designs; ``contact``: None leaves
    the auxiliary bearings out (the levitated rotor), False adds them free, True in contact.
    The state: ``q``, ``q'``, the controllers' states, the amplifiers' outputs (a first-order
    lag; the slew limit, a large-signal limit, left out), the auxiliary bearings.
    ``digital_open``: the digital controllers' loops left open, their states zero
    (``rotors.loop_stability`` closes them at the samples)."""
    n, nm, nc = model.size, len(model.gains), model.design_order
    amps = amplifier_rows(model)
    na = 0 if contact is None else len(model.aux_out)
    first_aux = 2 * n + 2 * nc * nm + 2 * len(amps)
    N = first_aux + 4 * na
    A = np.zeros((N, N))
    Minv = np.linalg.inv(model.M)
    A[:n, n : 2 * n] = np.eye(n)
    force = np.zeros((n, N))  # generalised force per state
    force[:, :n] = -model.K
    force[:, n : 2 * n] = -(model.C + speed * model.G)
    slopes = model.once("loaded_slopes", loaded_slopes)
    for k in range(nm):
        if not model.system.magnetic_bearings[k].enabled:
            continue
        k_i, k_s = slopes[k]
        r = model.controllers[k]
        Ss, Sa = model.sensor_out[k], model.actuator_out[k]
        force[:, :n] += Sa.T @ np.diag(k_s) @ Sa
        for j in range(2):  # axis j: V_j = d0 z_j + d1 z_j' + C x_j, x_j' = A x_j + B z_j
            o = 2 * n + (2 * k + j) * nc
            if k in amps:  # eq. 3 sees the amplifier's output a_j: a_j' = w_a (V_j - a_j)
                a = amps[k] + j
                w_a = 2 * math.pi * model.system.magnetic_bearings[k].amplifier.bandwidth_hz
                force[:, a] -= Sa[j] * k_i[j]
                A[a, a] = -w_a
            if digital_open and model.digital_controllers[k] is not None:
                continue  # the voltage is an input: no feedback here
            volts = np.zeros(N)
            volts[:n], volts[n : 2 * n] = r.d0 * Ss[j], r.d1 * Ss[j]
            volts[o : o + r.order] = r.C
            cross = model.system.magnetic_bearings[k].cross_axis
            if cross is not None:  # the other axis's sensor, with the sense's sign on y
                sign = cross.sign if j == 1 else 1.0
                volts[:n] += sign * cross.K_p * Ss[1 - j]
                volts[n : 2 * n] += sign * cross.K_d * Ss[1 - j]
            if k in amps:
                A[amps[k] + j] += w_a * volts
            else:
                force -= np.outer(Sa[j] * k_i[j], volts)
            A[o : o + r.order, :n] = np.outer(r.B, Ss[j])
            A[o : o + r.order, o : o + r.order] = r.A
    A[n : 2 * n] = Minv @ force
    for b in range(na):
        s = model.bearing_systems[b]
        kc = contact_stiffness(s, REFERENCE_CONTACT_FORCE) if contact else 0.0
        o = first_aux + 4 * b
        Sb = model.aux_out[b]
        m_b, k_b, c_b = s.bearing.mass, s.mount.stiffness, s.mount.damping
        if s.bearing.kind == "ball":  # its balls carry the ring: their stiffness there
            from auxbear.model.ball_bearing import tangent_stiffness

            k_b = tangent_stiffness(s.bearing.balls, REFERENCE_CONTACT_FORCE)
        A[n : 2 * n, :n] += -kc * Minv @ Sb.T @ Sb
        A[n : 2 * n, o : o + 2] += kc * Minv @ Sb.T
        A[o : o + 2, o + 2 : o + 4] = np.eye(2)
        A[o + 2 : o + 4, :n] = kc / m_b * Sb
        A[o + 2 : o + 4, o : o + 2] = -(k_b + kc) / m_b * np.eye(2)
        A[o + 2 : o + 4, o + 2 : o + 4] = -c_b / m_b * np.eye(2)
    return A


def rk4_limit(model: StationModel) -> StepLimit:
    eigs = np.concatenate(
        [np.linalg.eigvals(state_matrix(model, model.speed, c)) for c in (False, True)]
    )
    return step_limit(eigs)


OVERDAMPED = 0.99  # damping ratio
# A root with less than this share of its shape (M-weighted) in the kept modes comes from the
# static correction. Measured on 16-element stepped shafts with 6 modes kept, up to 5000 rad/s
# and with bearings from the gain rule's w_n 440 to 6000 rad/s: the modes hold 0.96 or more,
# the static-correction roots 0.093 or less. Only where a kept forward whirl, stiffened by the
# spin, veers through a static-correction root (far above the running speed) do the two hold
# 0.5 to 0.8 each (``_static_correction``).
KEPT_SHARE = 0.5


@dataclass(frozen=True)
class Mode:
    speed: float  # [rad/s]
    frequency_hz: float
    damping_ratio: float
    whirl: str  # "forward" or "backward"
    kept_share: float = 1.0  # share of the root's shape in the kept modes (M-weighted)
    static_correction: bool = False  # a root of the reduction's static correction, no mode

    def as_dict(self) -> dict:
        return {"speed": self.speed, "frequency_hz": self.frequency_hz,
                "damping_ratio": self.damping_ratio, "whirl": self.whirl,
                "kept_share": self.kept_share,
                "static_correction": self.static_correction}  # fmt: skip


def kept_projection(model: StationModel) -> np.ndarray | None:
    """``P`` (kept, n) with ``|P q|^2 / q^H M q`` the share of ``q`` in the kept modes (rigid
    and bending), or None when every coordinate is kept (no static correction). The kept
    modes are the lowest ``size - static_shapes`` Ritz modes of the reduced (K, M): the basis
    holds them exactly and the rest of it is M-orthogonal to them, with Ritz frequencies above
    theirs (Rayleigh-Ritz), whatever coordinates the basis is written in."""
    extra = model.basis.static_shapes
    if extra <= 0:
        return None

    def compute(m: StationModel) -> np.ndarray:
        _, v = eigh(m.K, m.M)  # M-orthonormal, ascending
        kept = v[:, : m.size - extra]
        return kept.T @ m.M

    return model.once("kept_projection", compute)


def kept_share(model: StationModel, q: np.ndarray) -> float:
    P = kept_projection(model)
    if P is None:
        return 1.0
    total = float(np.vdot(q, model.M @ q).real)
    a = P @ q
    return float(np.vdot(a, a).real / total) if total > 0 else 1.0


def _static_correction(model: StationModel, shares: list[float]) -> list[bool]:
    """Which roots (their ``kept_share``) are the static correction's: those with less than
    ``KEPT_SHARE`` in the kept modes, and, where more roots than the kept coordinates (and
    the controllers' oscillatory poles, on both axes) pass (a kept forward whirl, stiffened
    by the spin, veering through a static-correction root: the two mix), the ones with the
    smaller shares beyond that count."""
    if model.basis.static_shapes <= 0:
        return [False] * len(shares)
    kept = model.size - model.basis.static_shapes
    for r, mb in zip(model.controllers, model.system.magnetic_bearings, strict=True):
        if mb.enabled and r.order:  # a controller's oscillatory poles (a notch's) pass too
            kept += 2 * int(np.sum(np.linalg.eigvals(r.A).imag > 0))
    order = sorted(range(len(shares)), key=lambda i: -shares[i])
    chosen = {i for i in order[:kept] if shares[i] >= KEPT_SHARE}
    return [i not in chosen for i in range(len(shares))]


def _station_xy(model: StationModel, q: np.ndarray) -> np.ndarray:
    """(stations, 2) complex x, y amplitudes of the state vector part ``q`` at the nodes
    (shafts) or the stations."""
    u = model.basis.T @ q
    phys = model.physical
    positions = phys.nodes if phys.kind == "shaft" else sorted(set(model.system.positions()))
    return np.array([phys.station(p) @ u for p in positions])


def _whirl(xy: np.ndarray) -> str:
    """With x = Re(a e^{iwt}) and y = Re(b e^{iwt}) at the station that moves most, the orbit
    turns from +x towards +y (forward, with the spin) when Im(conj(a) b) < 0 (b = -i a for a
    forward circle)."""
    i = int(np.argmax(np.abs(xy[:, 0]) ** 2 + np.abs(xy[:, 1]) ** 2))
    return "forward" if (np.conj(xy[i, 0]) * xy[i, 1]).imag < 0 else "backward"


def _split_pair(model, v1, v2):
    """A repeated eigenvalue (an isotropic rotor without gyroscopic coupling: the x and y
    motions have one frequency) spans a forward and a backward circular mode: the two
    combinations of ``v1``, ``v2`` with b = -i a and b = +i a at the station that moves most."""
    x1, x2 = _station_xy(model, v1), _station_xy(model, v2)
    i = int(np.argmax(np.abs(x1).sum(axis=1) + np.abs(x2).sum(axis=1)))
    (a1, b1), (a2, b2) = x1[i], x2[i]
    fwd = (b2 + 1j * a2) * v1 - (b1 + 1j * a1) * v2
    bwd = (b2 - 1j * a2) * v1 - (b1 - 1j * a1) * v2
    return fwd, bwd


def modes(
    model: StationModel,
    speed: float,
    free_free: bool = False,
    count: int | None = None,
    static_correction: bool = False,
):
    """Oscillatory modes at ``speed`` [rad/s], ascending in frequency: of the levitated system,
    or with ``free_free`` of the bare rotor (no bearings; the rigid-body modes left out).
    Non-oscillatory roots are not modes and are left out: real ones, and those damped at or
    above ``OVERDAMPED`` (the PID integrals' slow roots, which the gyroscopic coupling turns
    slightly complex). So are the roots of a reduced shaft's static correction (less than
    ``KEPT_SHARE`` of the shape in the kept modes), unless ``static_correction``: then they
    are listed too, each ``Mode.static_correction``."""
    n = model.size
    if model.system.environment.gravity > 0 and not free_free and not _integrals_hold(model):
        from auxbear.errors import StudyError

        raise StudyError("modes under gravity: every working magnetic bearing needs integral "
                         "action (a PID's K_i > 0, or a controller pole at s = 0), so that its "
                         "sensor rests at the centre; without it "
                         "the bearing sags to a load-dependent point this linearisation does "
                         "not find")  # fmt: skip
    if free_free:
        Minv = np.linalg.inv(model.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-Minv @ model.K, -Minv @ (model.C + speed * model.G)]])  # fmt: skip
    else:
        A = state_matrix(model, speed)
    lam, vec = np.linalg.eig(A)
    scale = np.abs(lam).max() if lam.size else 1.0
    keep = (lam.imag > 1e-7 * scale) & (-lam.real < OVERDAMPED * np.abs(lam))
    idx = np.flatnonzero(keep)[np.argsort(lam.imag[keep])]
    vectors = {k: vec[:n, k] for k in idx}
    for a, b in zip(idx[:-1], idx[1:], strict=True):  # repeated roots: forward and backward
        if abs(lam[a] - lam[b]) <= 1e-9 * abs(lam[a]):
            vectors[a], vectors[b] = _split_pair(model, vectors[a], vectors[b])
    shares = [kept_share(model, vectors[k]) for k in idx]
    out = []
    for k, share, sc in zip(idx, shares, _static_correction(model, shares), strict=True):
        if sc and not static_correction:
            continue
        lk = lam[k]
        out.append(Mode(float(speed), float(lk.imag / (2 * math.pi)), float(-lk.real / abs(lk)),
                        _whirl(_station_xy(model, vectors[k])), share, sc))  # fmt: skip
    return out[:count] if count is not None else out


def unbalance_response(model: StationModel) -> np.ndarray:
    """The complex amplitudes X (n,) of the rotor coordinates on the steady contact-free
    unbalance orbit ``q = Re(X exp(i Omega t))``, from the linearised levitated rotor: the
    q'' forcing ``U[0] cos + U[1] sin`` is ``Re((U[0] - i U[1]) exp(i Omega t))``."""
    w = model.speed
    A = state_matrix(model, w)
    n = model.size
    b = np.zeros(A.shape[0], dtype=complex)
    U = model.unbalance_acceleration()
    b[n : 2 * n] = U[0] - 1j * U[1]
    return np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, b)[:n]


def unbalance_orbits(model: StationModel) -> np.ndarray:
    """Largest radius [m] of the steady contact-free unbalance orbit at each auxiliary
    bearing (``unbalance_response``). An orbit wider than the clearance cannot levitate
    contact-free."""
    X = unbalance_response(model)
    out = []
    for S in model.aux_out:
        x, y = S @ X
        out.append(0.5 * (abs(x + 1j * y) + abs(x - 1j * y)))
    return np.array(out)


def forward_orbits(model: StationModel) -> np.ndarray:
    """The forward (synchronous) amplitude of that orbit at each auxiliary bearing, ``z = X
    exp(i Omega t)`` (complex, (na,)): the steady-state detector's reference. On an
    isotropic rotor the orbit is forward and circular; any backward part is left in the
    detector's transient term (a conservative bound)."""
    X = unbalance_response(model)
    return np.array([0.5 * ((S[0] @ X) + 1j * (S[1] @ X)) for S in model.aux_out])


def levitated_state(model: StationModel) -> np.ndarray:
    """The multi-station kernel's state at t = 0 on the linearised levitated orbit: the
    static equilibrium under gravity (the integrals carrying the weight) plus the steady
    unbalance response ``Re(X exp(i Omega t))`` at t = 0; the rings centred at rest: the
    guess that ``execution.levitated`` refines on the nonlinear model by Newton shooting."""
    from auxbear.kernel import station_layout as SL

    w = model.speed
    A = state_matrix(model, w)
    n = model.size
    U = model.unbalance_acceleration()
    b_u = np.zeros(A.shape[0], dtype=complex)
    b_u[n : 2 * n] = U[0] - 1j * U[1]
    b_g = np.zeros(A.shape[0])
    b_g[n : 2 * n] = model.gravity_acceleration()
    try:
        sag = np.linalg.solve(A, b_g)
    except np.linalg.LinAlgError:  # a state that feeds nothing (a PID's integral at K_i = 0)
        sag = np.linalg.lstsq(A, b_g, rcond=None)[0]
    x = np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, b_u).real - sag
    off = model.offsets()
    y = np.zeros(off[SL.O_SIZE])
    y[off[SL.O_Q] : off[SL.O_Q] + n] = x[:n]
    y[off[SL.O_V] : off[SL.O_V] + n] = x[n : 2 * n]
    nc = model.design_order
    for k, (r, d) in enumerate(zip(model.controllers, model.digital_controllers, strict=True)):
        for j in range(2):
            o = 2 * n + (2 * k + j) * nc
            xs = x[o : o + r.order]
            if d is not None:  # its samples, its delay line and its hold on the same motion
                S, cross = model.sensor_out[k], model.system.magnetic_bearings[k].cross_axis
                sign = cross.sign if cross is not None and j == 1 else 1.0
                z, z_rate = S[j] @ x[:n], S[j] @ x[n : 2 * n]
                o_, o_rate = sign * (S[1 - j] @ x[:n]), sign * (S[1 - j] @ x[n : 2 * n])
                xs = d.initial(xs, z, z_rate, o_, o_rate)
            at = SL.controller_offset(off, k, j)
            y[at : at + len(xs)] = xs
    for k, row in amplifier_rows(model).items():  # the amplifiers' outputs, on the same orbit
        y[off[SL.O_AMP] + 2 * k : off[SL.O_AMP] + 2 * k + 2] = x[row : row + 2]
    return y
