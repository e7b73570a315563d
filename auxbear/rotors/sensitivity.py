"""The closed-loop sensitivity of each magnetic bearing's control loop, as ISO 14839-3 (and
API 617's magnetic bearing annex) judge it: ``S = u / d``, where ``d`` is a signal injected at
a controller's output, ``u`` that output plus the signal, and every other loop is closed.

The loop is the linearised levitated rotor (``rotors.linearised``: every mode and every
bearing coupled; eq. 3 at the centre, or at the loaded equilibrium under gravity). Each
working bearing acts on the rotor along its actuator ``S_a`` with ``S_a^T (k_s S_a q - u)``.
Its control force ``u = k_i C(s) z_s``, per axis, is its controller (``rotors.controller``:
the paper's PID ``K_p + K_d s + K_i / s``, or any other) of the sensor displacement
``z_s = S_s q`` times the force's slope in the voltage, ``k_i``. So
``z_s = -P u`` with ``P(s) = S_s (M s^2 + (C + Omega G) s + K - sum S_a^T k_s S_a)^-1 S_a^T``
over every channel (bearing, axis), ``u = C(s) z_s + d`` and ``S(s) = (I + C(s) P(s))^-1``.
Each channel's sensitivity is the diagonal entry: the others' loops stay closed. The scale
between the voltage and the force is the same on both sides of the injection and cancels.

Zones (ISO 14839-3, the peak of |S| over frequency): A below 3 (9.5 dB), B below 4 (12 dB),
C below 5 (14 dB), D above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.rotors.linearised import loaded_slopes
from auxbear.rotors.model import StationModel

ZONES = ((3.0, "A"), (4.0, "B"), (5.0, "C"))  # peak |S| below the limit: that zone
AXES = ("x", "y")
F_MIN_HZ = 1.0  # the default frequency range [Hz]: from here ...
F_MAX_HZ = 10_000.0  # ... to here, well past every bearing's control bandwidth
GRID_POINTS = 2000  # log-spaced frequencies the peak is sought on, then refined


def zone(peak: float) -> str:
    """The ISO 14839-3 zone of a sensitivity peak."""
    for limit, name in ZONES:
        if peak < limit:
            return name
    return "D"


@dataclass(frozen=True)
class Loop:
    """The linearised rotor as the loops see it at one speed: the stiffness with every
    bearing's negative stiffness ``k_s`` in it, the damping with the gyroscopics, each
    channel's actuator and sensor rows, its force's slope in the voltage ``k_i`` and its
    controller (``rotors.controller.Realization``, [V/m])."""

    M: np.ndarray
    K: np.ndarray  # K - sum S_a^T k_s S_a
    C: np.ndarray  # C + Omega G
    Bu: np.ndarray  # (n, channels): S_a^T per channel
    Cy: np.ndarray  # (channels, n): S_s per channel
    k_i: np.ndarray  # (channels,) [N/V]
    controllers: list  # per channel
    channels: list[tuple[str, str]]  # (bearing, axis)
    amplifiers: np.ndarray = None  # (channels,): each one's amplifier bandwidth [rad/s], 0: none
    cross: list = None  # per channel: its bearing's cross-axis terms (``description.CrossAxis``)


def loop(model: StationModel, speed: float) -> Loop:
    """The loops of ``model``'s working magnetic bearings at ``speed`` [rad/s]."""
    slopes = model.once("loaded_slopes", loaded_slopes)
    K = model.K.astype(float).copy()
    bu, cy, ki, ctl, channels, amps, cross = [], [], [], [], [], [], []
    for k, mb in enumerate(model.system.magnetic_bearings):
        if not mb.enabled:
            continue  # a failed bearing has no loop
        k_i, k_s = slopes[k]
        Sa, Ss = model.actuator_out[k], model.sensor_out[k]
        K -= Sa.T @ np.diag(k_s) @ Sa
        for j, axis in enumerate(AXES):
            bu.append(Sa[j])
            cy.append(Ss[j])
            ki.append(k_i[j])
            digital = model.digital_controllers[k]  # its sampled form, hold and delay
            ctl.append(model.controllers[k] if digital is None else digital)
            channels.append((mb.name, axis))
            amps.append(0.0 if mb.amplifier is None else 2 * math.pi * mb.amplifier.bandwidth_hz)
            cross.append(mb.cross_axis)
    return Loop(model.M, K, model.C + speed * model.G, np.array(bu).T, np.array(cy),
                np.array(ki), ctl, channels, np.array(amps), cross)  # fmt: skip


def plant(lp: Loop, s: complex) -> np.ndarray:
    """``P(s)``: each channel's sensor displacement per unit control force of each channel
    (with the sign that makes ``z_s = -P u``)."""
    H = lp.M * s * s + lp.C * s + lp.K
    return lp.Cy @ np.linalg.solve(H, lp.Bu)


def controller(lp: Loop, s: complex) -> np.ndarray:
    """The controllers times ``k_i`` at ``s`` over every channel: the control force per
    sensor displacement [N/m], each channel's own controller on the diagonal and its
    cross-axis terms against its bearing's other axis (channels come in (x, y) pairs)."""
    m = len(lp.channels)
    K = np.diag(np.array([c.transfer(s) for c in lp.controllers], dtype=complex))
    for c in range(m):
        cross = lp.cross[c] if lp.cross is not None else None
        if cross is None:
            continue
        ctl = lp.controllers[c]
        term = (
            ctl.transfer_cross(s) if hasattr(ctl, "transfer_cross") else cross.K_p + cross.K_d * s
        )
        K[c, c ^ 1] = term * (cross.sign if lp.channels[c][1] == "y" else 1.0)
    return lp.k_i[:, None] * K


def amplifier(lp: Loop, s: complex) -> np.ndarray:
    """Each channel's amplifier ``w_a / (s + w_a)`` at ``s`` (1 without one)."""
    w = lp.amplifiers if lp.amplifiers is not None else np.zeros(len(lp.channels))
    return np.where(w > 0, w / (s + np.where(w > 0, w, 1.0)), 1.0)


def sensitivity_matrix(lp: Loop, s: complex) -> np.ndarray:
    """``S(s) = (I + C(s) P(s) A(s))^-1`` over every channel, ``A`` the amplifiers between
    the injection at the controllers' outputs and the force."""
    m = len(lp.channels)
    loop_gain = controller(lp, s) @ (plant(lp, s) * amplifier(lp, s)[None, :])
    return np.linalg.inv(np.eye(m) + loop_gain)


def sensitivities(lp: Loop, freqs_hz: np.ndarray) -> np.ndarray:
    """Each channel's ``S(j 2 pi f)`` (the diagonal of the matrix), shape (freqs, channels)."""
    return np.array([np.diag(sensitivity_matrix(lp, 2j * math.pi * f)) for f in freqs_hz])


@dataclass(frozen=True)
class Peak:
    bearing: str
    axis: str
    peak: float  # max |S|
    peak_db: float
    frequency_hz: float
    zone: str

    def as_dict(self) -> dict:
        return dict(vars(self))


def peaks(lp: Loop, f_min: float = F_MIN_HZ, f_max: float = F_MAX_HZ) -> list[Peak]:
    """Each channel's peak |S| over ``[f_min, f_max]`` [Hz]: the largest on a log grid of
    ``GRID_POINTS``, then refined between its neighbours (bounded search in log f)."""
    from scipy.optimize import minimize_scalar

    grid = np.geomspace(f_min, f_max, GRID_POINTS)
    mags = np.abs(sensitivities(lp, grid))
    out = []
    for c, (bearing, axis) in enumerate(lp.channels):
        i = int(np.argmax(mags[:, c]))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]

        def minus(logf, c=c):
            f = math.exp(logf)
            return -abs(sensitivity_matrix(lp, 2j * math.pi * f)[c, c])

        best = minimize_scalar(minus, bounds=(math.log(lo), math.log(hi)), method="bounded",
                               options={"xatol": 1e-9})  # fmt: skip
        peak, f = (-best.fun, math.exp(best.x)) if -best.fun > mags[i, c] else (mags[i, c], grid[i])
        out.append(Peak(bearing, axis, float(peak), 20 * math.log10(peak), float(f), zone(peak)))
    return out
