"""Drop figures: per case, the orbit in the stationary frame, the contact force, the rotor's
spin and the race's speed, and a thermal network's temperatures, from a run file of a drop
study (``studies/drop.yaml``, ``studies/drop-to-rest.yaml``; the first auxiliary bearing of
a rotor description)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auxbear.errors import StudyError  # noqa: E402
from auxbear.report.figures import MM, _orbit, _save  # noqa: E402
from auxbear.store.runfile import open_results  # noqa: E402


def drop_figure(results, output) -> Path:
    with open_results(results) as h5:
        if "cases" not in h5 or not len(h5["cases"]):
            raise StudyError(f"{results}: holds no trajectories")
        cases = []
        for name, g in sorted(h5["cases"].items(), key=lambda kv: int(kv[1].attrs["index"])):
            r = g["rotor"][()]
            cases.append({
                "name": name, "t": g["t"][()], "z": r[:, 0] + 1j * r[:, 1],
                "f": g["contact_force"][()],
                "spin": g["spin_speed"][()] if "spin_speed" in g else None,
                "race": (g["race_speed"][()] if "race_speed" in g else
                         g["station_race_speed"][:, 0] if "station_race_speed" in g else None),
                "temperature": g["station_temperature"][:, 0, :] if "station_temperature" in g
                else None,
                "outcome": str(g.attrs["outcome"]), "onset": float(g.attrs.get("whirl_onset_time", np.nan)),
                "c_r": float(__import__("json").loads(g.attrs["parameters"])["bearing"]["clearance"]),
            })  # fmt: skip
    heat = any(c["temperature"] is not None for c in cases)
    columns = 4 if heat else 3
    fig, axes = plt.subplots(len(cases), columns, figsize=(4.7 * columns, 4 * len(cases)),
                             layout="constrained", squeeze=False,
                             gridspec_kw={"width_ratios": [1] + [1.6] * (columns - 1)})  # fmt: skip
    for row, c in zip(axes, cases, strict=True):
        _orbit(row[0], c["z"], c["c_r"], f"{c['name']}: {c['outcome']}", "$x_r$ [mm]", "$y_r$ [mm]")
        lim = max(1.3 * c["c_r"], 1.05 * np.abs(c["z"]).max()) * MM
        row[0].set_xlim(-lim, lim)
        row[0].set_ylim(-lim, lim)
        row[1].plot(c["t"], c["f"], lw=0.4, color="k")
        row[1].set_xlabel("t [s]")
        row[1].set_ylabel("$f_c$ [N]")
        row[1].set_title("contact force", fontsize=10)
        if np.isfinite(c["onset"]):
            for ax in row[1:]:
                ax.axvline(
                    c["onset"], color="tab:purple", ls="--", lw=1, label="backward whirl onset"
                )
            row[1].legend(fontsize=8)
        if c["spin"] is not None:
            row[2].plot(c["t"], c["spin"], color="k", label=r"rotor spin $\Omega$")
        if c["race"] is not None:
            row[2].plot(c["t"], c["race"], color="tab:blue", label=r"race $\omega_b$")
        row[2].set_xlabel("t [s]")
        row[2].set_ylabel("speed [rad/s]")
        row[2].set_title("spin and race speeds", fontsize=10)
        if c["spin"] is not None or c["race"] is not None:
            row[2].legend(fontsize=8)
        if heat:
            _temperatures(row[3], c["t"], c["temperature"])
    return _save(fig, output)


def _temperatures(ax, t, temperature) -> None:
    """A thermal network's bodies' temperatures [K] against time (``rotors.thermal``)."""
    from auxbear.rotors.thermal import NODES

    if temperature is not None:
        for i, name in enumerate(NODES):
            ax.plot(t, temperature[:, i], lw=1, label=name.replace("_", " "))
        ax.legend(fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("T [K]")
    ax.set_title("touchdown bearing temperatures", fontsize=10)
