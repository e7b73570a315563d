"""The drop-test summary (issue 28): per auxiliary bearing of every case that is a drop (a
rotor description's case with a run-down, a thermal network or a ball bearing), what a drop
test is judged by. One table for ``auxbear show``, ``auxbear report`` (a CSV beside the
figures) and the HTML page."""

from __future__ import annotations

import json
import math

# (key, title, format); the values are the file's metrics, per bearing where they are its own
# (the backward whirl's span, from its onset to its last backward turn, and its peak speed;
# the energy dissipated, friction and mount damping and race drag, over every bearing)
COLUMNS = (
    ("time_to_rest", "time to rest [s]", "{:.2f}"),
    ("peak_contact_force", "peak f_c [N]", "{:.0f}"),
    ("peak_force_over_c0", "f_c / C_0", "{:.2f}"),
    ("peak_ball_stress_mpa", "ball stress [MPa]", "{:.0f}"),
    ("ball_stress_over_iso76", "/ ISO 76", "{:.2f}"),
    ("max_orbit_cr", "max orbit/c_r", "{:.3f}"),
    ("whirl_episodes", "whirl episodes", "{:.0f}"),
    ("whirl_onset_time", "whirl onset [s]", "{:.4f}"),
    ("last_backward_whirl_time", "whirl until [s]", "{:.4f}"),
    ("peak_whirl_frequency", "peak whirl [rad/s]", "{:.0f}"),
    ("friction_energy", "friction heat [J]", "{:.1f}"),
    ("dissipated_energy", "dissipated [J]", "{:.1f}"),
    ("start_temperature", "start T [K]", "{:.1f}"),
    ("peak_temperature", "peak T [K]", "{:.1f}"),
)


def _number(value):
    if value is None:
        return None
    value = float(value)
    return None if math.isnan(value) else value


def drop_rows(records) -> list[dict]:
    """``{"case", "bearing", <column key>: value or None, "episodes": text}`` per bearing of
    every drop case among ``records`` (``store.runfile.case_records``), in their order; the
    text lists the backward whirl episodes (``analysis.metrics.episode_list``)."""
    rows = []
    for rec in records:
        names = rec.get("auxiliary_bearings") or []
        names = json.loads(names) if isinstance(names, str) else names
        for name in names:
            m = {k.split(".", 1)[1]: v for k, v in rec.items() if k.startswith(f"{name}.")}
            peaks = [v for k, v in m.items() if k.startswith("peak_temperature_")]
            starts = [v for k, v in m.items() if k.startswith("start_temperature_")]
            if not (peaks or "peak_ball_load" in m or rec.get("rundown_time") is not None):
                continue
            stress = _number(m.get("peak_ball_stress"))
            row = {"case": rec["case"], "bearing": name,
                   "time_to_rest": rec.get("rundown_time"),
                   "peak_ball_stress_mpa": None if stress is None else stress / 1e6,
                   "peak_whirl_frequency": m.get("peak_whirl_frequency",
                                                 rec.get("peak_whirl_frequency")),
                   "last_backward_whirl_time": m.get("last_backward_whirl_time",
                                                     rec.get("last_backward_whirl_time")),
                   "dissipated_energy": rec.get("dissipated_energy"),
                   "start_temperature": max(starts) if starts else None,
                   "peak_temperature": max(peaks) if peaks else None}  # fmt: skip
            for key in ("peak_contact_force", "peak_force_over_c0", "ball_stress_over_iso76",
                        "max_orbit_cr", "whirl_onset_time", "friction_energy"):  # fmt: skip
                row[key] = m.get(key)
            row["whirl_episodes"] = m.get("whirl_episodes", rec.get("whirl_episodes"))
            out = {k: v if k in ("case", "bearing") else _number(v) for k, v in row.items()}
            out["episodes"] = str(m.get("whirl_episode_list", rec.get("whirl_episode_list", "")))
            rows.append(out)
    return rows


def formatted(row: dict) -> list[str]:
    """A row's values as the tables show them ("-": none)."""
    return [row["case"], row["bearing"]] + [
        "-" if row[key] is None else fmt.format(row[key]) for key, _, fmt in COLUMNS
    ]
