"""The sensitivity measured as at commissioning (ISO 14839-3): a multisine injected at one
magnetic bearing's controller output, in the nonlinear kernel, with every loop closed and the
rotor levitated on its unbalance orbit; ``S(f) = U(f) / D(f)``. Here ``d`` is the injected
voltage and ``u = V_c + d`` the controller output with it, each taken at the tones by a
discrete Fourier sum over a whole number of their periods.

The record starts once the transients of the start and of the tones have died out. The
tones lie on the record's frequency grid (``1 / RECORD`` Hz), away from the rotor's speed and
its harmonics, and carry Schroeder phases so that the sum stays small. Their amplitude keeps
the loop linear: the sum's peak is ``AMPLITUDE_SHARE`` of the bias voltage ``V0``.
``rotors.sensitivity`` gives the linear answer; the tests hold the two together.
"""

from __future__ import annotations

import math

import numpy as np

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.rotors import integration as I
from auxbear.rotors.linearised import levitated_state
from auxbear.rotors.model import kernel_arrays

SETTLE = 0.6  # [s] before the record: the loops' slowest modes decay by e^-5 or more
RECORD = 0.5  # [s]: the tones' frequency grid is 1 / RECORD = 2 Hz
DT = 2e-6  # [s] RK4 step
SAVE_EVERY = 5  # samples every 1e-5 s: 50 kHz Nyquist
AMPLITUDE_SHARE = 0.001  # the multisine's peak, as a share of V0
TONES_HZ = (4.0, 10.0, 20.0, 40.0, 60.0, 66.0, 70.0, 74.0, 80.0, 100.0, 200.0, 500.0, 1000.0)


def record_length(speed: float) -> float:
    """The record [s]: the whole number of revolutions nearest ``RECORD``, so that the
    unbalance's response and its harmonics fall on the record's own frequency bins."""
    if speed <= 0.0:
        return RECORD
    period = 2 * math.pi / speed
    return max(1, round(RECORD / period)) * period


def tone_grid(freqs_hz, speed: float) -> np.ndarray:
    """``freqs_hz`` moved onto the record's grid and off the rotor speed's harmonics (those
    bins hold the unbalance's response)."""
    step = 1.0 / record_length(speed)
    sync = speed / (2 * math.pi)
    out = []
    for f in freqs_hz:
        g = max(step, round(f / step) * step)
        while any(abs(g - h * sync) < step / 2 for h in range(1, 20)) or g in out:
            g += step
        out.append(g)
    return np.array(out)


def injection_rows(bearing: int, axis: int, freqs_hz, amplitude: float) -> np.ndarray:
    """``station_layout.INJECTION`` rows of a multisine of equal tones, Schroeder-phased,
    whose sum peaks near ``amplitude`` [V]."""
    m = len(freqs_hz)
    rows = np.zeros((m, SL.N_INJECTION))
    for i, f in enumerate(freqs_hz):
        rows[i, [SL.IN_BEARING, SL.IN_AXIS]] = bearing, axis
        rows[i, SL.IN_AMPLITUDE] = amplitude / math.sqrt(m)
        rows[i, SL.IN_FREQUENCY] = 2 * math.pi * f
        rows[i, SL.IN_PHASE] = -math.pi * i * (i + 1) / m
    return rows


def measure(stations, bearing: int, axis: int, freqs_hz=TONES_HZ) -> tuple[np.ndarray, np.ndarray]:
    """``(f, S)``: the sensitivity of magnetic bearing ``bearing``'s loop on ``axis`` (0: x,
    1: y) at the tones, measured in the kernel on the case ``stations`` as it starts."""
    from auxbear.kernel.rk4 import rk4_run

    model = stations.model
    arrays = model.once("kernel_arrays", kernel_arrays)
    off = arrays["off"]
    f = tone_grid(freqs_hz, model.speed)
    v0 = arrays["MAG"][bearing, SL.MG_V0]
    rows = injection_rows(bearing, axis, f, AMPLITUDE_SHARE * v0)
    record = record_length(model.speed)
    n_steps = round((SETTLE + record) / DT)
    n_save = n_steps // SAVE_EVERY + 1
    out_t, out_y = np.empty(n_save), np.empty((n_save, int(off[SL.O_SIZE])))
    na = int(off[SL.O_NA])
    bare = I.as_it_starts(stations)
    status, saved = rk4_run(
        I.station_system(arrays, bare, injection=rows), model.set_speeds(levitated_state(model)),
        bare.ctrl, I.bearing_parameters(arrays, model, math.inf), DT, n_steps, SAVE_EVERY, 0.0,
        0.0, out_t, out_y, np.empty((n_save, na)), np.empty((na, L.N_ACCUM)),
        np.empty(out_y.shape[1]), np.zeros(L.N_WATCH),
    )  # fmt: skip
    if status != L.STATUS_OK or saved != n_save:
        raise RuntimeError(f"the measurement's run ended early (status {status})")
    t_end = n_steps * DT
    keep = out_t >= t_end - record - 1e-12
    t, y = out_t[keep][:-1], out_y[keep][:-1]  # the last record, its end left out: whole periods
    n, oq, ov = int(off[SL.O_N]), int(off[SL.O_Q]), int(off[SL.O_V])
    row = arrays["SS"][bearing, axis]
    z, v = y[:, oq : oq + n] @ row, y[:, ov : ov + n] @ row
    nc = int(off[SL.O_NC])  # the output as the kernel forms it (a digital one's: its hold)
    d0, d1 = arrays["MAG"][bearing, SL.MG_KP], arrays["MAG"][bearing, SL.MG_KD]
    o = SL.controller_offset(off, bearing, axis)
    states = y[:, o : o + nc]
    d = sum(r[SL.IN_AMPLITUDE] * np.sin(r[SL.IN_FREQUENCY] * t + r[SL.IN_PHASE]) for r in rows)
    u = d0 * z + d1 * v + states @ arrays["CTL"][bearing, :, nc + 1] + d  # with the tones
    mag = arrays["MAG"][bearing]
    if mag[SL.MG_XKP] or mag[SL.MG_XKD]:  # continuous cross-axis terms, from the other axis
        other = arrays["SS"][bearing, 1 - axis]
        sign = mag[SL.MG_XSIGN] if axis == 1 else 1.0
        u += sign * (mag[SL.MG_XKP] * (y[:, oq : oq + n] @ other)
                     + mag[SL.MG_XKD] * (y[:, ov : ov + n] @ other))  # fmt: skip
    basis = np.exp(-2j * math.pi * np.outer(f, t))
    return f, (basis @ u) / (basis @ d)


def levitated_case(system):
    """The ``StationCase`` of a rotor description levitating as it starts (a one-case study
    of it, integrated as ``measure`` integrates)."""
    import yaml

    from auxbear.study import load_study_text

    doc = {"name": "sensitivity", "system": system.model_dump(mode="json"),
           "integration": {"method": "rk4", "dt": DT, "t_end": SETTLE + RECORD,
                           "horizon": "t_end"},
           "metrics": {"final_window": RECORD}, "cases": [{"name": "levitated"}]}  # fmt: skip
    (case,) = load_study_text(yaml.safe_dump(doc), "<sensitivity>").cases()
    return case.stations
