"""``auxbear modes``: the modes of a system over a range of speeds, from a study or a system
file, and the paper's Table 1 as the one-station description it is."""

from __future__ import annotations

from pathlib import Path

from auxbear.errors import StudyError
from auxbear.model.system import System
from auxbear.rotors.description import RotorSystem


def paper_description(system: System) -> RotorSystem:
    """The paper's point-mass system (``model.system``) as a one-station rotor description."""
    r = system.rotor
    if r.spin != "constant" or system.environment.gravity > 0:
        raise StudyError("a rotor description holds constant speed and no gravity for now")
    mb = system.magnetic_bearing.model_dump()
    return RotorSystem.model_validate({
        "rotor": {"kind": "point", "mass": r.mass, "speed": r.speed,
                  "youngs_modulus": r.youngs_modulus, "poisson_ratio": r.poisson_ratio},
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


def mode_table(system: RotorSystem, speeds, free_free: bool = False) -> list[dict]:
    """One dict per mode and speed: ``speed`` [rad/s], ``frequency_hz``, ``damping_ratio``,
    ``whirl``, and ``mode`` (its rank by frequency at that speed, from 1)."""
    from auxbear.rotors.linearised import modes
    from auxbear.rotors.model import station_model

    model = station_model(system)
    out = []
    for w in speeds:
        for k, m in enumerate(modes(model, float(w), free_free)):
            out.append({"mode": k + 1, **m.as_dict()})
    return out
