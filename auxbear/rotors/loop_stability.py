"""Whether the levitated rotor's closed loop is stable, and by how much: its roots at a
speed, continuous or sampled, and the check that refuses a controller that destabilises it.

With continuous controllers the roots are the eigenvalues of the linearised levitated rotor
(``linearised.state_matrix``), each controller's states among them (padded states, which
feed nothing, left out). With digital controllers (``rotors.digital``) the loop is a
sampled-data system, and its roots are found exactly at the samples: over one sample period
``T`` the rotor with those loops open (and any amplifiers) is the linear flow ``w <- Phi w
+ Gam h`` under the held voltages ``h`` (``Phi = e^{A T}``, the hold's ``Gam``), and each controller's map
``X <- Ad X + Bd z`` takes the sensors' ``z = C_z w`` at the instant. The one-period map of
``(w, X)`` has eigenvalues ``mu``; the roots are ``s = log(mu) / T`` (their frequencies
folded into the Nyquist band; ``mu = 0``, the delay line's and the difference's own, has
none and is left out). The stability test is ``|mu| < 1``, the same as ``Re s < 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.rotors.linearised import amplifier_rows, loaded_slopes, modes, state_matrix
from auxbear.rotors.model import StationModel


@dataclass(frozen=True)
class Stability:
    """The levitated closed loop's roots at one speed, all of them (modes, the controllers'
    own roots, the rotor's): whether every one decays, the largest real part [1/s] (the
    slowest decay, the stability margin in time) and the least damping ratio of the
    oscillatory ones; and the controllers' non-oscillatory roots [1/s], which ``modes``
    leaves out (the PID integrals')."""

    speed: float
    stable: bool
    largest_real_part: float
    least_damping_ratio: float
    real_roots: tuple[float, ...]

    def as_dict(self) -> dict:
        return {**vars(self), "real_roots": list(self.real_roots)}


def _used_states(model: StationModel, digital_open: bool) -> np.ndarray:
    """Indices of ``state_matrix``'s states that exist: the rotor's, and each working
    continuous controller's own (not the padding, nor a digital one's with ``digital_open``)."""
    n, nc = model.size, model.design_order
    used = list(range(2 * n))
    for k, (r, d) in enumerate(zip(model.controllers, model.digital_controllers, strict=True)):
        if digital_open and d is not None:
            continue
        for j in range(2):
            o = 2 * n + (2 * k + j) * nc
            used += [o + i for i in r.fed_states()]
    for row in amplifier_rows(model).values():
        used += [row, row + 1]
    return np.array(used)


def closed_loop_roots(model: StationModel, speed: float) -> np.ndarray:
    """The linearised levitated rotor's roots [1/s] at ``speed``, every state's: sampled
    where any controller is digital (the module's docstring)."""
    if model.sample_period is not None:
        return sampled_roots(model, speed)
    keep = _used_states(model, False)
    return np.linalg.eigvals(state_matrix(model, speed)[np.ix_(keep, keep)])


def sample_map(model: StationModel, speed: float) -> np.ndarray:
    """The one-sample map of ``(w, X)``: the rotor and continuous controllers ``w``, then
    every working digital controller's states ``X`` per axis (the module's docstring)."""
    from scipy.linalg import block_diag

    from auxbear.rotors.digital import zoh

    T = model.sample_period
    keep = _used_states(model, True)
    A = state_matrix(model, speed, digital_open=True)[np.ix_(keep, keep)]
    n, N = model.size, len(keep)
    Minv = np.linalg.inv(model.M)
    slopes = model.once("loaded_slopes", loaded_slopes)
    inputs, sensors, Ads, Bds = [], [], [], []
    amps = amplifier_rows(model)
    where = {int(i): c for c, i in enumerate(keep)}  # state_matrix's index -> the kept one
    for k, (mb, d) in enumerate(zip(model.system.magnetic_bearings, model.digital_controllers,
                                    strict=True)):  # fmt: skip
        if d is None or not mb.enabled:
            continue
        k_i = slopes[k][0]
        for j in range(2):  # the held voltage V pulls the rotor by -S_a^T k_i V ...
            col = np.zeros(N)
            if k in amps:  # ... or drives its amplifier: a' = w_a (V - a)
                col[where[amps[k] + j]] = 2 * math.pi * mb.amplifier.bandwidth_hz
            else:
                col[n : 2 * n] = -Minv @ model.actuator_out[k, j] * k_i[j]
            inputs.append(col)
            row = np.zeros(N)
            row[:n] = model.sensor_out[k, j]
            sensors.append(row)
            fed = d.fed_states()  # the states the hold depends on (the hold last)
            Ads.append(d.Ad[np.ix_(fed, fed)])
            sign = mb.cross_axis.sign if mb.cross_axis is not None and j == 1 else 1.0
            Bds.append((d.Bd[fed], sign * d.Bc[fed]))  # its own sensor's column, the other axis's
    B, Cz = np.array(inputs).T, np.array(sensors)
    m = B.shape[1]
    Phi, Gam = zoh(A, B, T)
    Ad = block_diag(*Ads)
    Bd = np.zeros((Ad.shape[0], m))  # channel c's states take its sensor and its pair's
    hold = np.zeros((m, Ad.shape[0]))  # each channel's hold: the last of its states
    at = 0
    for c, (a, (own, other)) in enumerate(zip(Ads, Bds, strict=True)):
        Bd[at : at + len(own), c] = own
        Bd[at : at + len(own), c ^ 1] = other  # channels come in (x, y) pairs
        at += a.shape[0]
        hold[c, at - 1] = 1.0
    top = np.hstack([Phi + Gam @ hold @ Bd @ Cz, Gam @ hold @ Ad])
    return np.vstack([top, np.hstack([Bd @ Cz, Ad])])


def sampled_roots(model: StationModel, speed: float) -> np.ndarray:
    """The sampled loop's roots ``log(mu) / T`` [1/s] (``sample_map``), ``mu = 0`` left out."""
    mu = np.linalg.eigvals(sample_map(model, speed))
    mu = mu[np.abs(mu) > 1e-12 * max(1.0, np.abs(mu).max())]
    return np.log(mu.astype(complex)) / model.sample_period


def stability(model: StationModel, speed: float) -> Stability:
    """``Stability`` of the linearised levitated rotor at ``speed`` (``closed_loop_roots``)."""
    lam = closed_loop_roots(model, speed)
    scale = np.abs(lam).max() if lam.size else 1.0
    oscillatory = np.abs(lam.imag) > 1e-7 * scale
    zeta = -lam.real[oscillatory] / np.abs(lam[oscillatory])
    real = np.sort(lam.real[~oscillatory])[::-1]
    return Stability(float(speed), bool(np.all(lam.real < 0)), float(lam.real.max()),
                     float(zeta.min()) if zeta.size else math.nan,
                     tuple(float(r) for r in real))  # fmt: skip


def check_controllers(model: StationModel, source: str) -> None:
    """A one-line error where a magnetic bearing's controller other than the continuous PID
    (or an amplifier, or cross-axis terms) leaves the levitated rotor unstable, with the unstable poles and the bearings whose
    controllers are given, or where a digital one samples below twice the levitated rotor's
    highest mode. The roots once per model: a map's cells share them."""
    from auxbear.errors import StudyError

    mbs = model.system.magnetic_bearings
    given = [mb.name for mb in mbs
             if mb.digital is not None or mb.amplifier is not None or mb.cross_axis is not None
             or (mb.controller is not None and mb.controller.kind != "pid")]  # fmt: skip
    if not given:
        return
    _check_sample_rate(model, source)
    lam = model.once("levitated roots", lambda m: closed_loop_roots(m, m.speed))
    bad = sorted(lam[lam.real >= 0], key=lambda z: -z.real)
    if bad:
        poles = ", ".join(f"{z.real:.3g}{z.imag:+.3g}j" for z in bad[:4])
        raise StudyError(
            f"{source}: the controllers of magnetic bearing(s) {', '.join(given)} leave the "
            f"levitated rotor unstable: poles {poles} 1/s (real part >= 0); change their "
            "gains, poles, sample rate or delay (auxbear modes and auxbear sensitivity show "
            "the loop)"
        )


def _check_sample_rate(model: StationModel, source: str) -> None:
    """A digital controller must sample at least twice as fast as the levitated rotor's
    highest kept mode (``linearised.modes`` with the continuous designs), else that mode
    aliases below the Nyquist frequency and the controller cannot see it."""
    digital = [mb for mb in model.system.magnetic_bearings if mb.digital is not None]
    if not digital:
        return
    found = model.once("levitated modes", lambda m: modes(m, m.speed))
    highest = max((md.frequency_hz for md in found), default=0.0)
    for mb in digital:
        if mb.digital.sample_rate < 2.0 * highest:
            from auxbear.errors import StudyError

            raise StudyError(
                f"{source}: magnetic_bearings.{mb.name}.digital.sample_rate "
                f"({mb.digital.sample_rate:g} Hz) is below twice the levitated rotor's highest "
                f"kept mode ({highest:.4g} Hz); sample at {2.0 * highest:.4g} Hz or more, or "
                "keep fewer modes (rotor.reduction)"
            )
