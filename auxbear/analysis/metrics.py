"""Per-trajectory metrics, features and class, from the kernel's accumulators.

All final statistics are over the final window: the last whole number of revolutions within
``metrics.final_window`` (default 0.05 s) of ``t_end``, sampled at every integration step.
``accumulate_history`` computes the same accumulators from sampled signals in numpy, so the
classifier can be tested on constructed signals and checked against the kernel.
"""

from __future__ import annotations

import math

import numpy as np

from auxbear.analysis.classify import classify
from auxbear.kernel import layout as L

# Metric name -> unit, in the order ``auxbear show`` prints them.
METRIC_UNITS = {
    "outcome": "",
    "whirl": "",
    "recovery_time": "s",
    "peak_contact_force": "N",
    "final_mean_contact_force": "N",
    "final_contact_fraction": "1",
    "sync_amplitude": "m",
    "sync_phase_lag_deg": "deg",
    "max_bearing_deflection_cr": "1 (fraction of c_r)",
    "last_contact_time": "s",
    "contact_events": "1",
    "final_contact_events": "1",
    "harmonic_1x": "m",
    "harmonic_1x_backward": "m",
    "harmonic_4x": "m",
    "contact_force_4x": "N",
    "rel_sync_forward": "m",
    "rel_sync_backward": "m",
    "contact_fraction_h1": "1",
    "contact_fraction_h2": "1",
    "mean_force_h1": "N",
    "mean_force_h2": "N",
    "window_revolutions": "1",
    "integration_steps": "1",
    "early_exit_time": "s",
    "early_exit_reason": "",
    "friction_energy": "J",
    "actuator_energy": "J",
    "actuator_net_energy": "J",
    "peak_stroke": "m",
    "saturation_fraction": "1",
    "supervisor_detect_time": "s",
    "supervisor_stop_time": "s",
    "supervisor_starts": "1",
    "supervisor_on_at_end": "",
    "time_to_recover": "s",
    "unbalance_phase_estimate_deg": "deg",
    "unbalance_phase_estimate_std_deg": "deg",
    "outcome_reason": "",
    "status": "",
    "status_reason": "",
    "status_time": "s",
    "first_contact_time": "s",
    "max_orbit": "m",
    "max_orbit_cr": "1 (fraction of c_r)",
    "whirl_onset_time": "s",
    "last_backward_whirl_time": "s",
    "whirl_episodes": "1",
    "whirl_episode_list": "",
    "peak_whirl_frequency": "rad/s",
    "whirl_frequency_ratio": "1 (of the dry-whirl limit Omega R_r / c_r)",
    "rundown_time": "s",
    "final_spin_speed": "rad/s",
    "min_spin_speed": "rad/s",
    "final_race_speed": "rad/s",
    "friction_work": "J",
    "damper_work": "J",
    "dissipated_energy": "J",
    "heat_rate": "W",
    # the class at the asymptotic horizon (auxbear.attractors.asymptotic)
    "outcome_at_t_end": "",
    "horizon": "",
    "destination": "",
    "rub_end_time": "s",
    "orbit_converged": "",
    "orbit_stable": "",
    "orbit_max_multiplier": "1",
    "orbit_growth_rate": "1/s",
    "orbit_mean_contact_force": "N",
    "orbit_distance": "1 (state scales)",
    "escape_time_estimate": "s",
    "destination_found": "",
}
# rotor descriptions (auxbear.rotors) add these; each bearing's own metrics are
# "<name>.<metric>", in the unit of <metric>
# each auxiliary bearing's thermal network and ball bearing metrics (``<name>.<metric>``;
# rotors.simulate.thermal_metrics and ball_metrics), where a bearing has them
_BODIES = ("journal", "inner_race", "elements", "outer_race", "housing")
BEARING_METRIC_UNITS = {
    **{f"peak_temperature_{b}": "K" for b in _BODIES},
    **{f"time_above_limit_{b}": "s" for b in _BODIES},
    **{f"{when}_temperature_{b}": "K" for when in ("start", "final") for b in _BODIES},
    "min_clearance": "m", "clearance_closed_time": "s", "peak_ball_load": "N",
    "peak_ball_stress": "Pa", "ball_stress_over_iso76": "1", "loaded_balls_at_peak": "1",
    "ball_load_share_at_peak": "1", "static_load_rating": "N", "peak_force_over_c0": "1",
}  # fmt: skip
STATION_METRIC_UNITS = {"governing_bearing": "", "state_size": "1", "rotor_coordinates": "1",
                        # touchdown bearings' thermal networks (rotors.thermal), over them all
                        "peak_temperature": "K", "min_clearance": "m",
                        "clearance_closed_time": "s",
                        # a sequence's cooling before the case (execution.sequence)
                        "cooling_before": "s"}  # fmt: skip


def wrap_deg(angle: float) -> float:
    """Angle in degrees wrapped to (-180, 180]."""
    a = math.fmod(angle, 360.0)
    if a > 180.0:
        a -= 360.0
    elif a <= -180.0:
        a += 360.0
    return a


def _mean_c(acc, k, n):
    return complex(acc[k], acc[k + 1]) / n


def _ratio(a, b):
    return a / b if b > 0 else math.nan


def metrics_from_accumulators(acc: np.ndarray, status: int, case) -> dict:
    """Metrics and class of one trajectory of ``case`` (a ``ResolvedCase``).

    Synchronous vector: the mean of ``u + i v = z_r exp(-i Omega t)`` over the final window,
    phase lag ``phi - arg(mean)`` in (-180, 180] (MODEL.md). ``harmonic_4x`` is the 4 Omega
    content of the rotating-frame orbit (the stationary lines at 5 Omega and -3 Omega, root
    sum square); ``contact_force_4x`` the amplitude of the contact force's 4 Omega line.
    """
    c_r = case.system.bearing.clearance
    phi = math.radians(case.system.rotor.unbalance_phase_deg)
    n = acc[L.A_WIN_STEPS]
    n1 = acc[L.A_H1_STEPS]
    n2 = n - n1
    nan = math.nan
    usable = status == L.STATUS_OK and n > 0
    if usable:
        sync = _mean_c(acc, L.A_WIN_SYNC, n)
        lag = wrap_deg(math.degrees(phi - math.atan2(sync.imag, sync.real)))
        h4 = math.hypot(abs(_mean_c(acc, L.A_WIN_P5, n)), abs(_mean_c(acc, L.A_WIN_M3, n)))
        win = {
            "final_mean_contact_force": acc[L.A_WIN_FORCE_SUM] / n,
            "final_contact_fraction": acc[L.A_WIN_CONTACT_STEPS] / n,
            "sync_amplitude": abs(sync),
            "sync_phase_lag_deg": lag,
            "harmonic_1x": abs(sync),
            "harmonic_1x_backward": abs(_mean_c(acc, L.A_WIN_ANTI, n)),
            "harmonic_4x": h4,
            "contact_force_4x": 2 * abs(_mean_c(acc, L.A_WIN_FORCE_4X, n)),
            "rel_sync_forward": abs(_mean_c(acc, L.A_WIN_REL_FWD, n)),
            "rel_sync_backward": abs(_mean_c(acc, L.A_WIN_REL_BWD, n)),
            "contact_fraction_h1": _ratio(acc[L.A_H1_CONTACT_STEPS], n1),
            "contact_fraction_h2": _ratio(
                acc[L.A_WIN_CONTACT_STEPS] - acc[L.A_H1_CONTACT_STEPS], n2
            ),
            "mean_force_h1": _ratio(acc[L.A_H1_FORCE_SUM], n1),
            "mean_force_h2": _ratio(acc[L.A_WIN_FORCE_SUM] - acc[L.A_H1_FORCE_SUM], n2),
        }
    else:
        win = dict.fromkeys(
            (
                "final_mean_contact_force",
                "final_contact_fraction",
                "sync_amplitude",
                "sync_phase_lag_deg",
                "harmonic_1x",
                "harmonic_1x_backward",
                "harmonic_4x",
                "contact_force_4x",
                "rel_sync_forward",
                "rel_sync_backward",
                "contact_fraction_h1",
                "contact_fraction_h2",
                "mean_force_h1",
                "mean_force_h2",
            ),
            nan,
        )
    last = float(acc[L.A_LAST_CONTACT]) if acc[L.A_LAST_CONTACT] >= 0 else nan
    features = {
        **win,
        "status": L.STATUS_NAMES[status],
        "status_reason": L.STATUS_REASONS[status],
        "touched": acc[L.A_FIRST_CONTACT] >= 0,
        "window_revolutions": int(case.window_revolutions),
        "rel_angular_momentum": acc[L.A_WIN_REL_ANGMOM],
        "whirl_onset": float(acc[L.A_WHIRL_ONSET]),
        "window_contact_events": int(acc[L.A_WIN_EVENTS]),
        "quiet_tail_fraction": 1.0
        if math.isnan(last)
        else (acc[L.A_WIN_END] - max(last, acc[L.A_WIN_START]))
        / (acc[L.A_WIN_END] - acc[L.A_WIN_START]),
    }
    outcome, whirl, reason = classify(features)
    detect = float(acc[L.A_SUP_DETECT]) if acc[L.A_SUP_DETECT] >= 0 else nan
    control = {
        "friction_energy": float(acc[L.A_FRICTION_ENERGY]),
        "actuator_energy": float(acc[L.A_ACT_ENERGY]),
        "actuator_net_energy": float(acc[L.A_ACT_NET_ENERGY]),
        "peak_stroke": float(acc[L.A_STROKE_PEAK]),
        "saturation_fraction": float(acc[L.A_SAT_STEPS] / max(acc[L.A_STEPS] + 1, 1)),
        "supervisor_detect_time": detect,
        "supervisor_stop_time": float(acc[L.A_SUP_STOP]) if acc[L.A_SUP_STOP] >= 0 else nan,
        "supervisor_starts": int(acc[L.A_SUP_STARTS]),
        "supervisor_on_at_end": bool(acc[L.A_SUP_ON] != 0.0),
        # from the supervisor's start to the last contact, when that ended in recovery
        "time_to_recover": last - detect
        if outcome == "recovered" and not math.isnan(detect)
        else nan,
    }
    return {
        **control,
        **drop_metrics(acc, case),
        "outcome": outcome,
        "whirl": whirl,
        "outcome_reason": reason,
        "recovery_time": last if outcome == "recovered" else nan,
        "peak_contact_force": float(acc[L.A_PEAK_FORCE]),
        "max_bearing_deflection_cr": float(acc[L.A_MAX_BEARING] / c_r),
        "last_contact_time": last,
        "contact_events": int(acc[L.A_N_CONTACT_EVENTS]),
        "final_contact_events": int(acc[L.A_WIN_EVENTS]),
        "window_revolutions": int(case.window_revolutions),
        "integration_steps": int(acc[L.A_STEPS]),
        "early_exit_time": float(acc[L.A_EARLY_EXIT]) if acc[L.A_EARLY_EXIT] >= 0 else nan,
        "early_exit_reason": L.EARLY_NAMES[int(acc[L.A_EARLY_REASON])],
        "status": features["status"],
        "status_reason": features["status_reason"],
        "status_time": float(acc[L.A_STATUS_TIME]) if acc[L.A_STATUS_TIME] >= 0 else nan,
        **{k: float(v) for k, v in win.items()},
    }


def drop_metrics(acc: np.ndarray, case) -> dict:
    """First contact, largest orbit, backward whirl, spin run-down and the work dissipated
    (from the kernel's work states, integrated at the method's order)."""
    nan = math.nan
    system = case.system
    c_r = system.bearing.clearance
    final = acc[L.A_FINAL_STATE : L.A_FINAL_STATE + L.N_STATE]

    def when(k):
        return float(acc[k]) if acc[k] >= 0 else nan

    first = when(L.A_FIRST_CONTACT)
    end = when(L.A_FINAL_T)  # the end, a stator contact or a non-finite state (whose work
    # sums are then NaN themselves); NaN where the contact law gave out
    known = not math.isnan(end)
    friction = float(final[L.W_FRIC]) if known else nan
    damper = float(final[L.W_DAMP]) if known else nan
    dry_whirl = system.rotor.speed * system.rotor.radius / c_r
    peak = float(acc[L.A_PEAK_WHIRL])
    spinning = system.rotor.spin != "constant"
    return {
        "first_contact_time": first,
        "max_orbit": math.sqrt(acc[L.A_MAX_ORBIT]),
        "max_orbit_cr": math.sqrt(acc[L.A_MAX_ORBIT]) / c_r,
        "whirl_onset_time": when(L.A_WHIRL_ONSET),
        "last_backward_whirl_time": when(L.A_LAST_BW),
        "whirl_episodes": int(acc[L.A_EPISODES]),
        "whirl_episode_list": episode_list(acc),
        "peak_whirl_frequency": peak,
        "whirl_frequency_ratio": peak / dry_whirl,
        "rundown_time": when(L.A_RUNDOWN),
        "final_spin_speed": (float(final[L.SPIN]) if known else nan)
        if spinning
        else system.rotor.speed,
        "min_spin_speed": float(acc[L.A_MIN_SPIN]) if spinning else system.rotor.speed,
        "final_race_speed": float(final[L.RACE]) if known else nan,
        "friction_work": friction,
        "damper_work": damper,
        "dissipated_energy": friction + damper,
        "heat_rate": friction / (end - first)
        if known and not math.isnan(first) and end > first
        else (0.0 if known else nan),
    }


def episode_list(acc: np.ndarray) -> str:
    """The backward whirl episodes as text: "start-end s (peak rad/s)" for each of the first
    ``layout.MAX_EPISODES`` (end: its last backward turn in contact), "; " between them."""
    n = int(acc[L.A_EPISODES])
    shown = []
    for k in range(min(n, L.MAX_EPISODES)):
        a, b, p = acc[L.A_EPISODE + 3 * k : L.A_EPISODE + 3 * k + 3]
        shown.append(f"{a:.4g}-{b:.4g} s ({p:.0f} rad/s)")
    more = f"; and {n - L.MAX_EPISODES} more" if n > L.MAX_EPISODES else ""
    return "; ".join(shown) + more


def accumulate_history(t, state, force, window_start, window_mid, omega) -> np.ndarray:
    """The kernel's accumulators computed in numpy from sampled signals.

    ``t`` (N,) [s], ``state`` (N, N_STATE) in the kernel layout, ``force`` (N,) [N]. With every
    step sampled this equals the kernel's accumulators up to summation order.
    """
    acc = np.zeros(L.N_ACCUM)
    contact = force > 0
    starts = contact & ~np.concatenate([[False], contact[:-1]])
    acc[L.A_PEAK_FORCE] = force.max(initial=0.0)
    acc[L.A_PEAK_TIME] = t[np.argmax(force)] if contact.any() else 0.0
    acc[L.A_FIRST_CONTACT] = t[contact][0] if contact.any() else -1.0
    acc[L.A_LAST_CONTACT] = t[contact][-1] if contact.any() else -1.0
    acc[L.A_MAX_BEARING] = np.hypot(state[:, L.XB], state[:, L.YB]).max()
    acc[L.A_N_CONTACT_EVENTS] = starts.sum()
    acc[L.A_STATUS_TIME] = -1.0
    acc[L.A_STEPS] = t.size - 1
    acc[L.A_WIN_START] = window_start
    acc[L.A_WIN_END] = t[-1]
    acc[L.A_EARLY_EXIT] = -1.0
    for k in (L.A_SUP_DETECT, L.A_SUP_STOP):
        acc[k] = -1.0
    _history_whirl(acc, t, state, contact, starts, 2 * np.pi / omega)
    w = t >= window_start
    h1 = w & (t < window_mid)
    acc[L.A_WIN_STEPS] = w.sum()
    acc[L.A_WIN_CONTACT_STEPS] = (w & contact).sum()
    acc[L.A_WIN_FORCE_SUM] = force[w & contact].sum()
    acc[L.A_WIN_EVENTS] = (w & starts).sum()
    acc[L.A_H1_STEPS] = h1.sum()
    acc[L.A_H1_CONTACT_STEPS] = (h1 & contact).sum()
    acc[L.A_H1_FORCE_SUM] = force[h1 & contact].sum()
    tw, sw = t[w], state[w]
    zr = sw[:, L.XR] + 1j * sw[:, L.YR]
    rel = zr - (sw[:, L.XB] + 1j * sw[:, L.YB])
    rel_dot = (sw[:, L.VXR] - sw[:, L.VXB]) + 1j * (sw[:, L.VYR] - sw[:, L.VYB])
    acc[L.A_WIN_REL_ANGMOM] = (np.conj(rel) * rel_dot).imag.sum()
    e1 = np.exp(-1j * omega * tw)
    for k, z in (
        (L.A_WIN_SYNC, zr * e1),
        (L.A_WIN_ANTI, zr / e1),
        (L.A_WIN_P5, zr * e1**5),
        (L.A_WIN_M3, zr / e1**3),
        (L.A_WIN_REL_FWD, rel * e1),
        (L.A_WIN_REL_BWD, rel / e1),
        (L.A_WIN_FORCE_4X, force[w] * e1**4),
    ):
        acc[k], acc[k + 1] = z.sum().real, z.sum().imag
    return acc


def _history_whirl(acc, t, state, contact, starts, gap) -> None:
    """``accumulate.track_whirl`` sample by sample (rectangle sums over the samples, as the
    kernel sums over its steps)."""
    acc[L.A_MAX_ORBIT] = (state[:, L.XR] ** 2 + state[:, L.YR] ** 2).max()
    acc[L.A_MIN_SPIN] = state[:, L.SPIN].min()
    acc[L.A_RUNDOWN] = -1.0  # the run-down speed is a parameter: the kernel's alone
    rel = (state[:, L.XR] - state[:, L.XB]) + 1j * (state[:, L.YR] - state[:, L.YB])
    rel_dot = (state[:, L.VXR] - state[:, L.VXB]) + 1j * (state[:, L.VYR] - state[:, L.VYB])
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(contact, (np.conj(rel) * rel_dot).imag / np.abs(rel) ** 2, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        w_all = (np.conj(rel) * rel_dot).imag / np.abs(rel) ** 2
    dt = np.diff(t, append=t[-1])
    angle, start, onset, last_bw, last_contact, peak = 0.0, -1.0, -1.0, -1.0, -1.0, 0.0
    episodes, run_peak, current = [], 0.0, None  # [start, last backward turn, peak]
    for k in range(t.size):
        if starts[k] and (last_contact < 0 or t[k] - last_contact > gap):
            angle, start, run_peak, current = 0.0, t[k], 0.0, None
        if start >= 0 and (contact[k] or t[k] - last_contact <= gap):
            angle -= w_all[k] * dt[k]
            if angle < 0:
                angle, start, run_peak, current = 0.0, t[k], 0.0, None
            backward = contact[k] and w[k] < 0
            if backward:
                last_bw, peak, run_peak = t[k], max(peak, -w[k]), max(run_peak, -w[k])
            if angle >= 2 * np.pi * L.BW_TURNS:
                onset = start if onset < 0 else onset
                if current is None:
                    current = [start, last_bw if last_bw >= start else t[k], 0.0]
                    episodes.append(current)
            if current is not None:
                current[1] = t[k] if backward else current[1]
                current[2] = run_peak
        if contact[k]:
            last_contact = t[k]
    acc[L.A_WHIRL_ONSET], acc[L.A_LAST_BW], acc[L.A_PEAK_WHIRL] = onset, last_bw, peak
    acc[L.A_BW_ANGLE], acc[L.A_BW_START] = angle, start
    acc[L.A_EPISODES] = len(episodes)
    acc[L.A_EPISODE : L.A_EPISODE + 3 * L.MAX_EPISODES : 3] = -1.0
    acc[L.A_EPISODE + 1 : L.A_EPISODE + 3 * L.MAX_EPISODES : 3] = -1.0
    for k, (a, b, p) in enumerate(episodes[: L.MAX_EPISODES]):
        acc[L.A_EPISODE + 3 * k : L.A_EPISODE + 3 * k + 3] = a, b, p
