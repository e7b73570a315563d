"""The paper's figure layouts, drawn from HDF5 run files.

Orbits are in millimetres with the clearance circle ``|z| = c_r`` dashed, as in the paper;
the rotating-frame view uses ``u + i v = z_r exp(-i Omega t)`` (eq. 8).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auxbear.errors import StudyError  # noqa: E402
from auxbear.store.runfile import open_results  # noqa: E402

MM = 1e3


@dataclass
class Trace:
    name: str
    t: np.ndarray
    rotor: np.ndarray  # complex [m]
    bearing: np.ndarray  # complex [m]
    force: np.ndarray  # [N]
    c_r: float
    omega: float
    outcome: str
    stations: dict | None = None  # a rotor description: each auxiliary bearing's force [N]

    @property
    def rotating(self) -> np.ndarray:
        return self.rotor * np.exp(-1j * self.omega * self.t)


def load_traces(path) -> list[Trace]:
    with open_results(path) as h5:
        if "cases" not in h5 or not len(h5["cases"]):
            raise StudyError(f"{path}: holds no trajectories (a map run without --keep-histories)")
        groups = sorted(h5["cases"].items(), key=lambda kv: int(kv[1].attrs.get("index", 0)))
        out = []
        for name, g in groups:
            params = json.loads(g.attrs["parameters"])
            r, b = g["rotor"][()], g["bearing"][()]
            stations = None
            if "station_contact_force" in g:
                forces = g["station_contact_force"][()]
                names = json.loads(g.attrs["auxiliary_bearings"])
                stations = {n: forces[:, i] for i, n in enumerate(names)}
            out.append(
                Trace(
                    name,
                    g["t"][()],
                    r[:, 0] + 1j * r[:, 1],
                    b[:, 0] + 1j * b[:, 1],
                    g["contact_force"][()],
                    params["bearing"]["clearance"],
                    params["rotor"]["speed"],
                    str(g.attrs["outcome"]),
                    stations,
                )
            )
    if not out:
        raise StudyError(f"{path}: holds no cases")
    return out


def _pick(traces: list[Trace], case: str | None) -> Trace:
    if case is None:
        return traces[0]
    for tr in traces:
        if tr.name == case:
            return tr
    raise StudyError(f"no case '{case}'; cases are: {', '.join(t.name for t in traces)}")


def _orbit(ax, z, c_r, title, xlabel, ylabel):
    ax.plot(z.real * MM, z.imag * MM, lw=0.4, color="k")
    theta = np.linspace(0, 2 * np.pi, 400)
    ax.plot(c_r * MM * np.cos(theta), c_r * MM * np.sin(theta), "--", lw=0.8, color="0.4")
    lim = 1.3 * c_r * MM
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)


def orbit_panels(axes, tr: Trace) -> None:
    _orbit(axes[0], tr.rotor, tr.c_r, "(a) stationary frame", "$x_r$ [mm]", "$y_r$ [mm]")
    _orbit(
        axes[1], tr.rotating, tr.c_r, "(b) synchronously rotating frame", "$u_r$ [mm]", "$v_r$ [mm]"
    )
    axes[1].annotate(
        "",
        xy=(0.9 * tr.c_r * MM, 0),
        xytext=(0, 0),
        arrowprops={"arrowstyle": "->", "color": "tab:red"},
    )
    axes[1].text(0.5 * tr.c_r * MM, 0.05 * tr.c_r * MM, "unbalance", color="tab:red", fontsize=8)


def bearing_panel(ax, tr: Trace, title="(a) auxiliary bearing deflection") -> None:
    ax.plot(tr.bearing.real * MM, tr.bearing.imag * MM, lw=0.4, color="k")
    lim = max(0.3 * tr.c_r, 1.1 * np.max(np.abs(tr.bearing))) * MM
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("$x_b$ [mm]")
    ax.set_ylabel("$y_b$ [mm]")
    ax.set_title(title, fontsize=10)


def force_panel(ax, tr: Trace, title="(b) contact force") -> None:
    if tr.stations:  # every auxiliary bearing of a rotor description
        for name, force in tr.stations.items():
            ax.plot(tr.t, force, lw=0.4, label=f"bearing {name}")
        ax.legend(fontsize=7, loc="upper right")
    else:
        ax.plot(tr.t, tr.force, lw=0.4, color="k")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$f_c$ [N]")
    ax.set_xlim(tr.t[0], tr.t[-1])
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
    ax.set_ylim(bottom=0)
    ax.set_title(title, fontsize=10)


def _save(fig, path: Path) -> Path:
    path = Path(path)
    if not path.parent.exists():
        raise StudyError(f"{path.parent}: output directory does not exist; create it")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def paper_figure(number: int, results, output, case: str | None = None) -> Path:
    """Figure ``number`` (3-8) of the paper in its layout, from a run of its study."""
    traces = load_traces(results)
    if number in (3, 4):
        tr = _pick(traces, case)
        fig, axes = plt.subplots(1, 2, figsize=(9, 4.4), layout="constrained")
        orbit_panels(axes, tr)
        fig.suptitle(f"Figure {number}: rotor response, {tr.name} ({tr.outcome})", fontsize=11)
    elif number == 5:
        tr = _pick(traces, case)
        fig, axes = plt.subplots(
            1, 2, figsize=(10, 4.2), layout="constrained", gridspec_kw={"width_ratios": [1, 1.6]}
        )
        bearing_panel(axes[0], tr)
        force_panel(axes[1], tr)
        fig.suptitle(f"Figure 5: bearing deflection and contact force, {tr.name}", fontsize=11)
    elif number == 6:
        if len(traces) < 2:
            raise StudyError(
                f"{results}: Figure 6 needs two cases (damping changed at 0 and later)"
            )
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
        top = 1.05 * max(float(np.max(tr.force)) for tr in traces[:2])
        for ax, tr, tag in zip(axes, traces[:2], "ab", strict=True):
            force_panel(ax, tr, f"({tag}) {tr.name}: {tr.outcome}")
            ax.set_ylim(0, top)
        fig.suptitle("Figure 6: contact force, mount damping raised to 17500 N s/m", fontsize=11)
    elif number in (7, 8):
        if len(traces) < 3:
            raise StudyError(f"{results}: Figure {number} needs three cases (three start delays)")
        fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
        top = 1.05 * max(float(np.max(tr.force)) for tr in traces[:3])
        for ax, tr, tag in zip(axes, traces[:3], "abc", strict=True):
            if number == 7:
                bearing_panel(ax, tr, f"({tag}) {tr.name}")
            else:
                force_panel(ax, tr, f"({tag}) {tr.name}: {tr.outcome}")
                ax.set_ylim(0, top)
        what = "bearing deflection" if number == 7 else "contact force"
        fig.suptitle(
            f"Figure {number}: {what} with actuated forward synchronous bearing motion", fontsize=11
        )
    else:
        raise StudyError(f"no layout for figure {number}; use 3 to 8")
    return _save(fig, output)


def forces_figure(results, output, columns: int = 4) -> Path:
    """Contact force against time for every case of a run file, in a grid (e.g. a set of
    control laws side by side)."""
    traces = load_traces(results)
    rows = -(-len(traces) // columns)
    fig, axes = plt.subplots(
        rows, columns, figsize=(3.4 * columns, 2.6 * rows), layout="constrained", squeeze=False
    )
    top = 1.05 * max(float(np.max(tr.force)) for tr in traces)
    for ax, tr in zip(axes.flat, traces, strict=False):
        force_panel(ax, tr, f"{tr.name}: {tr.outcome}")
        ax.set_ylim(0, top)
        ax.title.set_fontsize(8)
    for ax in list(axes.flat)[len(traces) :]:
        ax.axis("off")
    return _save(fig, output)
