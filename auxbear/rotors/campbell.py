"""``auxbear modes``: the modes of a system over a range of speeds, from a study or a system
file, and the paper's Table 1 as the one-station description it is."""

from __future__ import annotations

from pathlib import Path

from auxbear.model.system import System
from auxbear.rotors.description import RotorSystem


def paper_description(system: System) -> RotorSystem:
    """The paper's point-mass system (``model.system``) as a one-station rotor description."""
    r = system.rotor
    mb = system.magnetic_bearing.model_dump()
    spin = {"spin": r.spin, "spin_inertia": r.polar_inertia, "drive_torque": r.drive_torque,
            "rundown_speed": r.rundown_speed} if r.spin != "constant" else {}  # fmt: skip
    return RotorSystem.model_validate({
        "rotor": {"kind": "point", "mass": r.mass, "speed": r.speed,
                  "youngs_modulus": r.youngs_modulus, "poisson_ratio": r.poisson_ratio, **spin},
        "environment": system.environment.model_dump(),
        "unbalances": [{"magnitude": r.mass * r.eccentricity, "phase_deg": r.unbalance_phase_deg}],
        "magnetic_bearings": [{"name": "MB", **mb}],
        "auxiliary_bearings": [{"name": "AB", "journal_radius": r.radius,
                                "bearing": system.bearing.model_dump(),
                                "mount": system.mount.model_dump(),
                                "contact": system.contact.model_dump()}],
    })  # fmt: skip


def load_description(path: str | Path) -> RotorSystem:
    """The rotor description of a study (its ``system`` with its ``parameters``) or of a
    system file (a mapping with ``rotor``)."""
    from auxbear.study import build_system, load_study
    from auxbear.study.yamlio import parse_yaml, read_yaml

    text, _ = read_yaml(path)
    raw = parse_yaml(text, str(path))
    if isinstance(raw, dict) and "rotor" in raw and "cases" not in raw:
        from auxbear.study.load import system_file

        return system_file(str(Path(path).resolve()), str(path))
    loaded = load_study(path)
    study = loaded.study
    if isinstance(study.system, str):
        return paper_description(build_system(study.parameters, str(path)))
    from auxbear.rotors.resolve import build_rotor_system

    return build_rotor_system(study.system.model_dump(mode="json"), study.parameters, str(path), "")


def root_table(system: RotorSystem, speeds, free_free: bool = False) -> list[dict]:
    """One dict per oscillatory root and speed: ``speed`` [rad/s], ``frequency_hz``,
    ``damping_ratio``, ``whirl``, ``kept_share`` (the share of its shape in the kept modes),
    ``static_correction`` (a root of a reduced shaft's static correction: no mode of the
    shaft) and ``mode`` (the rank by frequency at that speed among the modes, from 1; None
    for a static-correction root)."""
    from auxbear.rotors.linearised import modes
    from auxbear.rotors.model import station_model

    model = station_model(system)
    out = []
    for w in speeds:
        rank = 0
        for m in modes(model, float(w), free_free, static_correction=True):
            rank += not m.static_correction
            out.append({"mode": None if m.static_correction else rank, **m.as_dict()})
    return out


def mode_table(system: RotorSystem, speeds, free_free: bool = False,
               static_correction: bool = False) -> list[dict]:  # fmt: skip
    """``root_table``'s modes, with ``static_correction`` its static-correction roots too."""
    rows = root_table(system, speeds, free_free)
    return rows if static_correction else [r for r in rows if not r["static_correction"]]


def static_correction_note(rows: list[dict], shapes: int, listed: bool) -> str | None:
    """The line that says how many of ``rows`` (``root_table``'s) came from the static
    correction's ``shapes`` vectors, and that they are no modes; None where none did."""
    per = {}
    for r in rows:
        per[r["speed"]] = per.get(r["speed"], 0) + bool(r["static_correction"])
    counts = sorted(set(per.values()))
    if not counts or counts[-1] == 0:
        return None
    n = str(counts[0]) if len(counts) == 1 else f"{counts[0]} to {counts[-1]}"
    n += " roots" + (" at each speed" if len(per) > 1 else "")
    what = "marked 'static correction'" if listed else "left out (--static-correction lists them)"
    return (
        f"note: {n} come from the reduction's static correction (its {shapes} "
        f"residual-flexibility shapes at the stations): they are not modes of the shaft, "
        f"and are {what}; keep more rotor.reduction modes to see higher ones"
    )
