"""Per-trajectory metrics and the coarse outcome, from the kernel's accumulators.

All statistics are over the final window (``metrics.final_window``, default the last 0.05 s)
and are taken at every integration step, not only at saved rows.
"""

from __future__ import annotations

import math

import numpy as np

from auxbear.kernel import layout as L

OUTCOMES = ("no_contact", "recovered", "persistent", "diverged")

# Metric name -> unit, in the order ``auxbear show`` prints them.
METRIC_UNITS = {
    "outcome": "",
    "peak_contact_force": "N",
    "final_mean_contact_force": "N",
    "final_contact_fraction": "1",
    "sync_amplitude": "m",
    "sync_phase_lag_deg": "deg",
    "max_bearing_deflection_cr": "1 (fraction of c_r)",
    "last_contact_time": "s",
    "contact_events": "1",
    "status": "",
    "status_reason": "",
    "status_time": "s",
}


def wrap_deg(angle: float) -> float:
    """Angle in degrees wrapped to (-180, 180]."""
    a = math.fmod(angle, 360.0)
    if a > 180.0:
        a -= 360.0
    elif a <= -180.0:
        a += 360.0
    return a


def metrics_from_accumulators(acc: np.ndarray, status: int, c_r: float, phi: float) -> dict:
    """Metrics of one trajectory. ``phi`` is the unbalance phase [rad], ``c_r`` [m].

    The synchronous vector is the mean of ``u + i v = z_r exp(-i Omega t)`` over the final
    window; its phase lag is ``phi - arg(mean)`` (MODEL.md).
    """
    n_win = acc[L.A_WIN_STEPS]
    ok = status == L.STATUS_OK and n_win > 0
    if ok:
        sync = complex(acc[L.A_WIN_SYNC_RE], acc[L.A_WIN_SYNC_IM]) / n_win
        frac = acc[L.A_WIN_CONTACT_STEPS] / n_win
        mean_force = acc[L.A_WIN_FORCE_SUM] / n_win
        sync_amp = abs(sync)
        lag = wrap_deg(math.degrees(phi - math.atan2(sync.imag, sync.real)))
    else:
        frac = mean_force = sync_amp = lag = math.nan
    if status != L.STATUS_OK:
        outcome = "diverged"
    elif acc[L.A_FIRST_CONTACT] < 0:
        outcome = "no_contact"
    elif acc[L.A_WIN_CONTACT_STEPS] > 0:
        outcome = "persistent"
    else:
        outcome = "recovered"
    return {
        "outcome": outcome,
        "peak_contact_force": float(acc[L.A_PEAK_FORCE]),
        "final_mean_contact_force": float(mean_force),
        "final_contact_fraction": float(frac),
        "sync_amplitude": float(sync_amp),
        "sync_phase_lag_deg": float(lag),
        "max_bearing_deflection_cr": float(acc[L.A_MAX_BEARING] / c_r),
        "last_contact_time": float(acc[L.A_LAST_CONTACT])
        if acc[L.A_LAST_CONTACT] >= 0
        else math.nan,
        "contact_events": int(acc[L.A_N_CONTACT_EVENTS]),
        "status": L.STATUS_NAMES[status],
        "status_reason": L.STATUS_REASONS[status],
        "status_time": float(acc[L.A_STATUS_TIME]) if acc[L.A_STATUS_TIME] >= 0 else math.nan,
    }
