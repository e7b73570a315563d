"""One trajectory of a multi-station rotor: the kernel (``kernel.rk4.rk4_run`` or the
adaptive driver, each for either model), each auxiliary bearing's metrics and class (the paper's classifier on its
station view), and the overall outcome.

Overall outcome: the most severe of the bearings' classes, in ``SEVERITY`` order (a rub at
either bearing is a rub). Its window metrics (mean force, contact fractions, synchronous
vector, ...) are those of the bearing that decided it (the *governing* bearing, recorded as
``governing_bearing``); whole-run metrics are over all bearings: the largest (peak force,
last contact, deflections; ``LATEST``), the earliest (first contact, whirl onset) or the sum
(contact events, energies). The work metrics (``friction_work``, ``damper_work``,
``dissipated_energy``, ``heat_rate``) are the whole rotor's. Every bearing's own metrics are
recorded as ``<name>.<metric>`` (``PER_BEARING``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from auxbear.analysis.metrics import metrics_from_accumulators
from auxbear.execution.result import CaseResult
from auxbear.execution.watch import run_watched
from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.kernel.pack import history_rows, pack_until
from auxbear.rotors.model import kernel_arrays

# backward whirl first: a stator contact after a whirl's onset at one bearing is that whirl,
# as the point classifier has it, even where another bearing only says "diverged"
SEVERITY = ("backward_whirl", "diverged", "persistent_rub", "intermittent", "bouncing",
            "unresolved", "recovered", "no_contact")  # fmt: skip
# whole-run metrics taken over all bearings rather than from the governing one
LATEST = ("last_contact_time", "recovery_time", "max_bearing_deflection_cr", "max_orbit",
          "max_orbit_cr", "peak_whirl_frequency", "whirl_frequency_ratio", "peak_stroke",
          "saturation_fraction", "last_backward_whirl_time")  # fmt: skip
EARLIEST = ("first_contact_time", "whirl_onset_time")
SUMMED = ("contact_events", "final_contact_events", "friction_energy", "actuator_energy",
          "actuator_net_energy", "supervisor_starts", "whirl_episodes")  # fmt: skip
PER_BEARING = (
    "outcome", "whirl", "peak_contact_force", "final_mean_contact_force",
    "final_contact_fraction", "first_contact_time", "last_contact_time", "contact_events",
    "friction_energy", "max_bearing_deflection_cr", "max_orbit_cr", "whirl_onset_time",
    "supervisor_starts", "supervisor_detect_time", "supervisor_on_at_end", "whirl_episodes",
    "whirl_episode_list", "last_backward_whirl_time", "peak_whirl_frequency",
)  # fmt: skip


@dataclass
class StationResult(CaseResult):
    """A ``CaseResult`` whose ``rotor``, ``bearing`` and ``contact_force`` are the first
    auxiliary bearing's; ``station_*`` hold every bearing's (N, na, ...)."""

    station_rotor: np.ndarray = field(default_factory=lambda: np.empty((0, 0, 2)))
    station_bearing: np.ndarray = field(default_factory=lambda: np.empty((0, 0, 2)))
    station_force: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    station_temperature: np.ndarray | None = None  # (N, na, 5) [K] with thermal networks

    @property
    def rotor(self) -> np.ndarray:
        return self.station_rotor[:, 0, :]

    @property
    def bearing(self) -> np.ndarray:
        return self.station_bearing[:, 0, :]


def _nan_reduce(values, fn):
    known = [v for v in values if not math.isnan(v)]
    return fn(known) if known else math.nan


def combine(per_bearing: list[dict], names: list[str]) -> dict:
    """The overall metrics from each bearing's (module docstring)."""
    rank = [SEVERITY.index(m["outcome"]) for m in per_bearing]
    worst = min(rank)
    candidates = [i for i, r in enumerate(rank) if r == worst]
    g = max(candidates, key=lambda i: per_bearing[i]["peak_contact_force"])
    out = dict(per_bearing[g])
    out["governing_bearing"] = names[g]
    out["peak_contact_force"] = max(m["peak_contact_force"] for m in per_bearing)
    for key in LATEST:
        out[key] = _nan_reduce([float(m[key]) for m in per_bearing], max)
    for key in EARLIEST:
        out[key] = _nan_reduce([float(m[key]) for m in per_bearing], min)
    for key in SUMMED:
        out[key] = type(per_bearing[0][key])(sum(m[key] for m in per_bearing))
    if out["outcome"] != "recovered":
        out["recovery_time"] = math.nan
    for name, m in zip(names, per_bearing, strict=True):
        for key in PER_BEARING:
            out[f"{name}.{key}"] = m[key]
    return out


def supervisor_rows(case) -> tuple[np.ndarray, dict]:
    """The control rows as the run uses them, and what the supervisor was phased from: with
    ``unbalance_phase: estimated`` each bearing's orbit is phased from that bearing's
    estimate (``rotors.phase_estimate``), recorded as ``unbalance_phase_estimate_deg`` (the
    first bearing's) and ``<name>.unbalance_phase_estimate_deg``; else the case's rows."""
    sup, st = case.supervisor, case.stations
    if sup is None or sup.unbalance_phase != "estimated":
        return st.ctrl, {}
    from auxbear.rotors.phase_estimate import estimate_phases

    ests = estimate_phases(st, sup.sensor_noise, sup.estimation_time)
    ctrl = st.ctrl.copy()
    offset = math.radians(sup.phase_error_deg + sup.phase_deg)
    info = {"unbalance_phase_estimate_deg": math.degrees(ests[0].phase),
            "unbalance_phase_estimate_std_deg": math.degrees(ests[0].std)}  # fmt: skip
    for b, (a, est) in enumerate(zip(st.model.system.auxiliary_bearings, ests, strict=True)):
        ctrl[b, L.C_SUP_PHASE] = est.phase + offset
        info[f"{a.name}.unbalance_phase_estimate_deg"] = math.degrees(est.phase)
    return ctrl, info


def integrate_stations(case) -> StationResult:
    """The trajectory of ``case`` (a ``ResolvedCase`` with ``stations``) to t_end, or to its
    early exit, with the case's method."""
    from auxbear.rotors import integration as I

    st = case.stations
    arrays = st.model.once("kernel_arrays", kernel_arrays)
    off = arrays["off"]
    na = int(off[SL.O_NA])
    n_save = history_rows(case.n_steps, case.save_every, case.history_rows)
    out_t = np.empty(n_save)
    out_y = np.empty((n_save, int(off[SL.O_SIZE])))
    out_fc = np.empty((n_save, na))
    acc = np.empty((na, L.N_ACCUM))
    final = np.full(int(off[SL.O_SIZE]), np.nan)
    system = I.station_system(arrays, st, case.shock)
    # as the point rotor's (execution.trajectory.run): rub candidates in the first half only
    early_rub = 0.5 * case.t_end if case.early_exit_rub else -math.inf
    Pst = I.bearing_parameters(arrays, st.model, I.early_exit_after(case), early_rub)
    pack_until(Pst, case.until_spin)
    ctrl, estimated = supervisor_rows(case)
    window = (case.n_steps, case.save_every, case.window_start, case.window_mid)
    if case.method == "rk4":
        from auxbear.kernel.rk4 import rk4_run

        status, n_saved = run_watched(lambda watch: rk4_run(
            system, case.y0, ctrl, Pst, case.dt, *window, out_t, out_y, out_fc, acc, final, watch
        ), case.t_end)  # fmt: skip
    else:
        from auxbear.kernel.adaptive import MODES, adaptive_run
        from auxbear.kernel.dopri5 import N_STATS
        from auxbear.kernel.tableaux import ADAMS_MAX_ORDER

        scales = st.model.once("state_scales", I.state_scales)
        atol = (case.atol if case.atol is not None else case.rtol) * scales
        status, n_saved = run_watched(lambda watch: adaptive_run(
            system, case.y0, ctrl, Pst, case.dt, *window, case.rtol, atol,
            I.breakpoints(st, case.t_end, case.shock), out_t, out_y, out_fc, acc, np.empty(N_STATS), final,
            MODES[case.method], ADAMS_MAX_ORDER, watch,
        ), case.t_end)  # fmt: skip
    names = [b.name for b in st.model.system.auxiliary_bearings]
    per = [
        metrics_from_accumulators(acc[b], status, SimpleNamespace(
            system=st.model.bearing_systems[b], window_revolutions=case.window_revolutions))
        for b in range(na)
    ]  # fmt: skip
    metrics = combine(per, names)
    metrics.update(estimated)
    metrics["state_size"] = int(off[SL.O_SIZE])
    metrics["rotor_coordinates"] = int(off[SL.O_N])
    y = out_y[:n_saved]
    n, ob = int(off[SL.O_N]), int(off[SL.O_B])
    q = y[:, off[SL.O_Q] : off[SL.O_Q] + n]
    # one matrix product for every station (an einsum and a stack took a fifth of a short
    # adaptive run of the one-station rotor), and the rings as a view of the history
    rotor = (q @ st.model.aux_out.reshape(2 * na, n).T).reshape(len(y), na, 2)
    rings = y[:, ob : ob + SL.BEARING_STATE * na].reshape(len(y), na, SL.BEARING_STATE)
    bearing = rings[:, :, :2]
    ok = status == L.STATUS_OK
    temperatures = None
    if off[SL.O_TEMP] >= 0:
        temperatures = y[:, off[SL.O_TEMP] : off[SL.O_TEMP] + 5 * na].reshape(len(y), na, 5)
        metrics.update(thermal_metrics(st.model, acc, case.y0, final))
    metrics.update(ball_metrics(st.model, acc, metrics))
    return StationResult(
        case.name, out_t[:n_saved], y, out_fc[:n_saved, 0], metrics,
        float(acc[0, L.A_FINAL_T]) if ok else -1.0, final,
        station_rotor=rotor, station_bearing=bearing, station_force=out_fc[:n_saved],
        station_temperature=temperatures,
    )  # fmt: skip


def ball_metrics(model, acc: np.ndarray, metrics: dict) -> dict:
    """Each ball bearing's loads, its largest ball load tracked by the kernel at every step
    (``acc``: (na, N_ACCUM); ``layout.A_PEAK_BALL`` and the inner race's displacement then):
    that load [N] and its inner-race Hertz stress [Pa], against ISO 76's 4200 MPa; how many
    balls carried load then and the most loaded one's share of their loads; the static load
    rating C_0 [N] and the peak contact force over it."""
    from auxbear.model import ball_bearing as BB

    out = {}
    for b, a in enumerate(model.system.auxiliary_bearings):
        if a.bearing.kind != "ball":
            continue
        balls = a.bearing.balls
        Q = BB.ball_loads(acc[b, L.A_PEAK_BALL_X], acc[b, L.A_PEAK_BALL_Y], balls)
        inner, _ = BB.contacts(balls)
        peak = float(acc[b, L.A_PEAK_BALL])
        c0 = BB.static_rating(balls)
        out[f"{a.name}.peak_ball_load"] = peak
        out[f"{a.name}.peak_ball_stress"] = float(inner.stress(peak))
        out[f"{a.name}.ball_stress_over_iso76"] = float(inner.stress(peak)) / BB.ISO76_STRESS
        out[f"{a.name}.loaded_balls_at_peak"] = int((Q > 0).sum())
        out[f"{a.name}.ball_load_share_at_peak"] = peak / float(Q.sum()) if peak > 0 else 0.0
        out[f"{a.name}.static_load_rating"] = c0
        force = float(metrics.get(f"{a.name}.peak_contact_force", math.nan))
        out[f"{a.name}.peak_force_over_c0"] = force / c0
    return out


def thermal_metrics(model, acc: np.ndarray, y0: np.ndarray, final: np.ndarray) -> dict:
    """Each thermal network's metrics, tracked by the kernel at every step (``acc``: (na,
    N_ACCUM); ``accumulate.heat``): every body's peak temperature [K] and time above the
    network's ``temperature_limit`` [s], the least clearance [m] and when it first closed
    (nan: never); each body's temperature at the start (``y0``) and where the run ended
    (``final``; nan if it failed), which a sequence carries to its next case; and over every
    bearing the peak, the least clearance and the first closing."""
    from auxbear.rotors.thermal import NODES

    out, closed, peaks, least = {}, [], [], []
    ot = int(model.offsets()[SL.O_TEMP])
    for b, a in enumerate(model.system.auxiliary_bearings):
        th = a.thermal
        if th is None:
            continue
        o = ot + 5 * b
        for i, node in enumerate(NODES):
            out[f"{a.name}.peak_temperature_{node}"] = float(acc[b, L.A_PEAK_TEMP + i])
            out[f"{a.name}.start_temperature_{node}"] = float(y0[o + i])
            out[f"{a.name}.final_temperature_{node}"] = float(final[o + i])
            if th.temperature_limit is not None:
                out[f"{a.name}.time_above_limit_{node}"] = float(acc[b, L.A_HOT_TIME + i])
        shut = float(acc[b, L.A_CLOSED_TIME])
        out[f"{a.name}.min_clearance"] = float(acc[b, L.A_MIN_CLEARANCE])
        out[f"{a.name}.clearance_closed_time"] = shut if shut >= 0 else math.nan
        peaks.append(float(acc[b, L.A_PEAK_TEMP : L.A_PEAK_TEMP + 5].max()))
        least.append(out[f"{a.name}.min_clearance"])
        closed.append(out[f"{a.name}.clearance_closed_time"])
    out["peak_temperature"] = max(peaks)
    out["min_clearance"] = min(least)
    out["clearance_closed_time"] = _nan_reduce(closed, min)
    return out
