"""Unbalance phase from the levitated synchronous response ("estimated by on-line testing
under normal operating conditions", the paper says).

The rotor levitates contact-free on its steady unbalance orbit; position sensors add
Gaussian noise (``sensor_noise`` per axis). The synchronous vector of the record,
``S = mean(z exp(-i Omega t))`` over whole revolutions, is the model's response
``X exp(i phi)`` (``auxbear.model.linear``) plus noise, so ``phi_est = arg S - arg X``. Its
standard error is ``sensor_noise / (|S| sqrt(N))`` for N samples (each noise component of the
mean has variance ``sensor_noise^2 / N``). The estimate's own bias, noise-free, is 6.0e-4
rad (0.034 deg) for Table 1 over 0.1 s (measured: an earlier note here said ~1e-4 rad): the
start on the linear steady state and the linearisation; it is below the standard error
for sensor noise above about 2 um.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from auxbear.model.linear import steady_state, unbalance_response
from auxbear.model.system import System

SAMPLE_RATE = 10_000.0  # [Hz] sensor sampling
SEED = 12345  # the estimate is reproducible: same system, same noise draw


@dataclass(frozen=True)
class PhaseEstimate:
    phase: float  # [rad], wrapped to (-pi, pi]
    std: float  # [rad], standard error
    samples: int


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


@functools.lru_cache(maxsize=64)
def estimate_unbalance_phase(
    system: System, sensor_noise: float, duration: float, seed: int = SEED
) -> PhaseEstimate:
    from auxbear.kernel import layout as L
    from auxbear.kernel.pack import mount_schedule, pack_parameters
    from auxbear.kernel.rk4 import integrate_rk4
    from auxbear.model.control import control_array

    omega = system.rotor.speed
    dt, save_every, n_steps = record_grid(omega, duration)
    y0 = steady_state(system)
    n_save = n_steps // save_every + 1
    out_t, out_y, out_fc = np.empty(n_save), np.empty((n_save, L.N_STATE)), np.empty(n_save)
    acc = np.empty(L.N_ACCUM)
    integrate_rk4(
        y0,
        pack_parameters(system),
        mount_schedule(system),
        np.zeros((0, 5)),
        control_array(None, None, None),
        dt,
        n_steps,
        save_every,
        0.0,
        0.0,
        out_t,
        out_y,
        out_fc,
        acc,
    )
    t, z = out_t[:-1], out_y[:-1, L.XR] + 1j * out_y[:-1, L.YR]  # whole revolutions
    rng = np.random.default_rng(seed)
    return phase_from_record(t, z, omega, unbalance_response(system), sensor_noise, rng)


def record_grid(omega: float, duration: float) -> tuple[float, int, int]:
    """``(dt, save_every, n_steps)``: RK4 at 2 us over whole revolutions of at least
    ``duration`` [s] (at least one), sampled at SAMPLE_RATE."""
    period = 2 * math.pi / omega
    dt = 2e-6
    save_every = max(1, round(1.0 / SAMPLE_RATE / dt))
    n_steps = round(max(1, math.floor(duration / period)) * period / dt)
    return dt, save_every, n_steps - n_steps % save_every


def phase_from_record(t, z, omega, response, sensor_noise, rng, phase=0.0) -> PhaseEstimate:
    """The estimate from a record ``z(t)`` (complex, whole revolutions) with ``sensor_noise``
    drawn from ``rng``: ``phase + arg S - arg response``, S its synchronous vector, the linear
    model's ``response`` at the case's ``phase`` (0 for the paper's rotor, whose response
    is taken at phase 0)."""
    measured = z + sensor_noise * (rng.standard_normal(z.size) + 1j * rng.standard_normal(z.size))
    S = np.mean(measured * np.exp(-1j * omega * t))
    estimate = _wrap(phase + math.atan2(S.imag, S.real) - math.atan2(response.imag, response.real))
    return PhaseEstimate(estimate, sensor_noise / (abs(S) * math.sqrt(z.size)), int(z.size))
