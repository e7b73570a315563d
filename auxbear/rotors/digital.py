"""A magnetic bearing's controller run digitally (``magnetic_bearings[*].digital``): its
sensor sampled every ``T``, its output held between samples (a zero-order hold), and
applied ``d`` samples after the sample it was computed from (the computation delay).

The continuous design ``V = d0 z + d1 z' + C x``, ``x' = A x + B z`` (``rotors.controller``)
becomes, per axis, a difference equation at the samples ``z_k = z(k T)``:

- the states by the step-invariant (zero-order-hold) map ``x_{k+1} = e^{AT} x_k + (int_0^T
  e^{As} ds) B z_k``: the state keeps its meaning (a PID's is the integral, summed as ``T
  z_k``), so the continuous start carries over, and a stable design stays stable;
- the derivative ``d1 z'`` by the backward difference ``d1 (z_k - z_{k-1}) / T``: a
  digital controller sees no velocity;
- the output ``u_k = C x_k + d0 z_k + d1 (z_k - z_{k-1}) / T`` goes through a line of ``d``
  samples and is held until the next sample.

All of it is one linear map of an augmented state ``X = [x, z_{k-1}, line, h]`` (``h``: the
voltage held now): ``X <- Ad X + Bd z_k`` at every sample. The kernel keeps ``X`` among its
states with zero rates between samples and applies the map at each sample instant
(``kernel.digital``); the continuous-time right-hand side reads the voltage as ``h``.

Between samples the hold lags the continuous design by half a sample on average, so a
sampled controller converges to its continuous design at first order in ``T``
(``tests/test_digital.py`` measures it). At a constant speed the controller samples a whole
number of times per revolution, the nearest rate to the stated one (``sample_period``): the
sampled rotor is then periodic with the unbalance, so its rubs are periodic orbits with
Floquet multipliers; the rate used is recorded in the result file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auxbear.rotors.controller import feeding


@dataclass(frozen=True)
class Sampled:
    """A continuous design (``rotors.controller.Realization``) run every ``period`` [s] with
    ``delay`` samples of computation delay, as the augmented map ``X <- Ad X + Bd z``."""

    design: object  # the Realization it runs
    period: float  # [s], as the kernel samples
    delay: int
    Ad: np.ndarray  # (m, m)
    Bd: np.ndarray  # (m,)
    Bc: np.ndarray = None  # (m,): the other axis's sensor's column (cross-axis terms)
    cross: tuple = (0.0, 0.0)  # the cross-axis K_p, K_d (``description.CrossAxis``)

    @property
    def order(self) -> int:
        """``m``: states per axis (the design's, the previous sample, the delay line, the hold)."""
        return len(self.Bd)

    @property
    def has_previous(self) -> bool:
        return self.design.d1 != 0.0

    def transfer(self, s: complex) -> complex:
        """``V(s) / z(s)`` [V/m] as the loop sees it at ``s = j w`` below the Nyquist
        frequency: the difference equation at ``exp(s T)``, the delay, and the hold's
        ``(1 - exp(-s T)) / (s T)`` (the sampler's images above Nyquist left out)."""
        T, r = self.period, self.design
        zinv = np.exp(-s * T)
        m = r.order
        if m:  # the design's zero-order-hold map is Ad's and Bd's first block
            Phi, Gam = self.Ad[:m, :m], self.Bd[:m]
            x = np.linalg.solve(np.eye(m) / zinv - Phi, Gam)  # (z I - Phi)^-1 Gam
            core = complex(np.dot(r.C, x))
        else:
            core = 0.0
        return self._hold_and_delay(s, core + r.d0 + r.d1 * (1.0 - zinv) / T)

    def transfer_cross(self, s: complex) -> complex:
        """``V_x(s) / z_y(s)`` [V/m] of the cross-axis terms, sampled as ``transfer``'s
        (``V_y / z_x`` is the sense's sign times it)."""
        kp, kd = self.cross
        return self._hold_and_delay(s, kp + kd * (1.0 - np.exp(-s * self.period)) / self.period)

    def _hold_and_delay(self, s: complex, digital: complex) -> complex:
        zinv = np.exp(-s * self.period)
        hold = (1.0 - zinv) / (s * self.period) if s != 0 else 1.0
        return digital * zinv**self.delay * hold

    def initial(self, x: np.ndarray, z: float, z_rate: float, other: float = 0.0,
                other_rate: float = 0.0) -> np.ndarray:  # fmt: skip
        """``X`` on a continuous steady state: the design's states ``x``, the sensor's
        displacement ``z`` and velocity ``z_rate`` (``other``, ``other_rate``: the other
        axis's, times the sense's sign on y): the state just after a sample at this instant
        (the kernels' convention: ``kernel.digital``), of a controller that had been
        sampling the same motion, its previous samples a period back and its delay line and
        hold at the design's output."""
        r, (kp, kd) = self.design, self.cross
        u = r.d0 * z + r.d1 * z_rate + (float(np.dot(r.C, x)) if r.order else 0.0)
        u += kp * other + kd * other_rate
        X = np.full(self.order, u)
        X[: r.order] = x
        at = r.order
        if self.has_previous:
            X[at] = z - self.period * z_rate
            at += 1
        if kd != 0.0:
            X[at] = other - self.period * other_rate
        return self.Ad @ X + self.Bd * z + self.Bc * other  # this instant's sample taken

    def fed_states(self) -> list[int]:
        """The states the held voltage depends on, through any chain of the map (a PID's
        integral at K_i = 0 feeds nothing: its root is no root of the loop)."""
        return feeding(self.Ad, self.order - 1)

    def scales(self, c: float, w: float) -> np.ndarray:
        """The augmented states' typical sizes for a sensor displacement ``c`` at ``w``: the
        design's (``Realization.scales``), ``c`` for the previous sample and the design's
        gain times ``c`` for the voltages."""
        r = self.design
        volts = abs(r.transfer(1j * max(w, 1.0))) * c or 1.0
        out = np.full(self.order, volts)
        if r.order:
            out[: r.order] = r.scales(c, w)
        if self.has_previous:
            out[r.order] = c
        return out

    def padded(self, nc: int) -> tuple[np.ndarray, np.ndarray]:
        """``(CTL row, DCTL row)`` padded to ``nc`` states: the continuous form ``[A | B |
        C] = [0 | 0 | e_h]`` (the voltage is the hold) and the sample map ``[Ad | Bd | Bc]``."""
        m = self.order
        ctl = np.zeros((nc, nc + 2))
        ctl[m - 1, nc + 1] = 1.0
        dctl = np.zeros((nc, nc + 2))
        dctl[:m, :m] = self.Ad
        dctl[:m, nc] = self.Bd
        dctl[:m, nc + 1] = self.Bc
        return ctl, dctl


def zoh(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``(e^{AT}, int_0^T e^{As} ds B)`` of a zero-order-held input (``B``: one column or
    several): one matrix exponential of ``[[A, B], [0, 0]] T``."""
    from scipy.linalg import expm

    n, columns = A.shape[0], np.reshape(B, (A.shape[0], -1))
    m = columns.shape[1]
    E = np.zeros((n + m, n + m))
    E[:n, :n], E[:n, n:] = A * T, columns * T
    F = expm(E)
    return F[:n, :n], F[:n, n:].reshape(np.shape(B))


def sample(design, period: float, delay: int, cross: tuple = (0.0, 0.0)) -> Sampled:
    """The augmented sample map of ``design`` run every ``period`` [s] with ``delay``
    samples of delay and the cross-axis terms ``cross = (K_p, K_d)`` (the module's
    docstring): ``X = [x, z_{k-1}, o_{k-1}, line, h]``, ``o`` the other axis's sensor (times
    the sense's sign on y), each previous sample only where a derivative needs it."""
    kp_c, kd_c = cross
    nx = design.order
    prev, prev_o = int(design.d1 != 0.0), int(kd_c != 0.0)
    line = nx + prev + prev_o
    m = line + delay + 1
    Ad, Bd, Bc = np.zeros((m, m)), np.zeros(m), np.zeros(m)
    out_row = np.zeros(m)  # u_k = out_row X + out_b z_k + out_c o_k
    out_b, out_c = design.d0 + design.d1 / period, kp_c + kd_c / period
    if nx:
        Phi, Gam = zoh(design.A, design.B, period)
        Ad[:nx, :nx], Bd[:nx] = Phi, Gam
        out_row[:nx] = design.C
    if prev:
        Bd[nx] = 1.0  # the previous sample <- this one
        out_row[nx] = -design.d1 / period
    if prev_o:
        Bc[nx + prev] = 1.0  # the other axis's previous sample <- its sample
        out_row[nx + prev] = -kd_c / period
    first = line if delay else m - 1  # the line's first slot, or the hold, <- u_k
    Ad[first], Bd[first], Bc[first] = out_row, out_b, out_c
    for j in range(1, delay):
        Ad[line + j, line + j - 1] = 1.0
    if delay:
        Ad[m - 1, line + delay - 1] = 1.0  # the hold <- the line's last
    return Sampled(design, period, delay, Ad, Bd, Bc, (kp_c, kd_c))


def sample_period(rate_hz: float, speed: float, constant_speed: bool) -> float:
    """The period [s] the kernel samples at: ``1 / rate``, or at a constant speed the nearest
    to it that fits a whole number of samples in a revolution."""
    period = 1.0 / rate_hz
    if not constant_speed or speed <= 0.0:
        return period
    revolution = 2.0 * math.pi / speed
    return revolution / max(1, round(revolution / period))
