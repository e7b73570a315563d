"""The unbalance phase a rotor description's supervisor is phased from, estimated from the
levitated synchronous response (``supervisor.unbalance_phase: estimated``), as
``model.estimate`` does for the paper's rotor.

The rotor levitates contact-free on its unbalance orbit for the estimation time (the
system as it starts: each schedule's first row, no actuation, law or supervisor), from its
linearised orbit; each auxiliary bearing's station is measured at SAMPLE_RATE with Gaussian
noise (``sensor_noise`` per axis, one seeded draw per bearing). The synchronous vector of
the record over whole revolutions, ``S_b = mean(z_b exp(-i Omega t))``, is the linear
model's forward orbit ``X_b`` at that station (``rotors.linearised.forward_orbits``) turned
by the error in the (first) unbalance's phase: ``phi_est = phi + arg S_b - arg X_b``, its
standard error ``sensor_noise / (|S_b| sqrt(N))``.
"""

from __future__ import annotations

import math

import numpy as np

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.model.estimate import SEED, PhaseEstimate, phase_from_record, record_grid
from auxbear.rotors import integration as I
from auxbear.rotors.linearised import forward_orbits, levitated_state
from auxbear.rotors.model import kernel_arrays


def estimate_phases(stations, sensor_noise: float, duration: float, seed: int = SEED):
    """Each auxiliary bearing's ``PhaseEstimate`` [rad] of the case's ``StationCase``;
    once per model, noise, duration and seed (``StationModel.once``)."""
    key = f"phase estimates {sensor_noise!r} {duration!r} {seed}"
    return stations.model.once(key, lambda m: _estimate(m, stations, sensor_noise, duration, seed))


def _estimate(model, stations, sensor_noise, duration, seed) -> list[PhaseEstimate]:
    from auxbear.kernel.rk4 import rk4_run

    arrays = model.once("kernel_arrays", kernel_arrays)
    off = arrays["off"]
    n, na = int(off[SL.O_N]), int(off[SL.O_NA])
    dt, save_every, n_steps = record_grid(model.speed, duration)
    n_save = n_steps // save_every + 1
    out_t, out_y = np.empty(n_save), np.empty((n_save, int(off[SL.O_SIZE])))
    bare = I.as_it_starts(stations)
    rk4_run(I.station_system(arrays, bare), model.set_speeds(levitated_state(model)), bare.ctrl,
            I.bearing_parameters(arrays, model, math.inf), dt, n_steps, save_every, 0.0, 0.0,
            out_t, out_y, np.empty((n_save, na)), np.empty((na, L.N_ACCUM)),
            np.empty(out_y.shape[1]), np.zeros(L.N_WATCH))  # fmt: skip
    t, q = out_t[:-1], out_y[:-1, int(off[SL.O_Q]) : int(off[SL.O_Q]) + n]  # whole revolutions
    rng = np.random.default_rng(seed)  # one draw per bearing, in order
    return [
        phase_from_record(t, q @ S[0] + 1j * (q @ S[1]), model.speed, X, sensor_noise, rng,
                          math.radians(model.bearing_systems[b].rotor.unbalance_phase_deg))
        for b, (S, X) in enumerate(zip(model.aux_out, forward_orbits(model), strict=True))
    ]  # fmt: skip
