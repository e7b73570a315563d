"""Basin-of-attraction map figures from map files."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from auxbear.analysis.classify import CLASSES  # noqa: E402
from auxbear.errors import StudyError  # noqa: E402
from auxbear.store.runfile import open_results  # noqa: E402

COLOURS = {
    "no_contact": "#a6cee3",
    "recovered": "#1f78b4",
    "persistent_rub": "#e31a1c",
    "intermittent": "#ff7f00",
    "unresolved": "#bdbdbd",
    "diverged": "#000000",
    "transient_rub": "#fb9a99",
    "backward_whirl": "#6a3d9a",
    "bouncing": "#cab2d6",
}
AXIS_LABELS = {
    "initial.beta_deg": r"$\beta$ [deg]",
    "initial.V": "V [m/s]",
    "mount.damping": "$c_b$ [N s/m]",
    "mount.stiffness": "$k_b$ [N/m]",
    "actuation.phase_deg": r"actuation phase $\phi_b$ [deg]",
    "actuation.start": "actuation start [s]",
    "magnetic_bearing.w_I": "$w_I$ [rad/s]",
    "rotor.speed": r"speed $\Omega$ [rad/s]",
    "rotor.eccentricity": "unbalance eccentricity e [m]",
    "contact.friction": r"friction coefficient $\mu$",
    "actuation.amplitude": "bearing orbit amplitude $a_b$ [m]",
    "supervisor.phase_deg": r"supervisor orbit phase $\phi_b$ [deg]",
    "supervisor.amplitude": "supervisor orbit amplitude [m]",
    "supervisor.phase_error_deg": "error of the unbalance phase reference [deg]",
    "disturbance.direction_deg": "base shock direction [deg]",
    "disturbance.peak_g": "base shock peak acceleration [g]",
    "disturbance.duration": "base shock duration [s]",
    "rotor.unbalance_phase_deg": r"unbalance phase $\phi$ [deg]",
}
PAPER_POINTS = [(-135.0, 0.3, "Fig. 3"), (135.0, 0.3, "Fig. 4")]


def _edges(v: np.ndarray) -> np.ndarray:
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def basin_figure(path, output, title: str | None = None) -> Path:
    """The class map with its fractions; maps at the asymptotic horizon get a second row:
    where each trajectory ends up (``/map/destination``)."""
    with open_results(path) as h5:
        if h5.attrs["file_kind"] != "map":
            raise StudyError(f"{path}: not a map file (auxbear map writes them)")
        axes = json.loads(h5.attrs["axes"])
        g = h5["map"]
        rows = [(g["class"][()], g["class_fraction"][()], g["class_fraction_stderr"][()])]
        if "destination" in g:
            rows.append(
                (
                    g["destination"][()],
                    g["destination_fraction"][()],
                    g["destination_fraction_stderr"][()],
                )
            )
        whirl = g["whirl"][()]
        sim = g["simulated"][()].astype(bool)
        info = dict(h5.attrs)
        from auxbear.store.mapfile import class_layers

        drawn = class_layers(h5)["class"]["label"]  # the class at the map's horizon
    fig, grid = plt.subplots(
        len(rows),
        2,
        figsize=(12, 4.8 * len(rows)),
        layout="constrained",
        gridspec_kw={"width_ratios": [3, 1]},
        squeeze=False,
    )
    counts = f"{info.get('simulated_count')} of {info.get('grid_count')} simulated, dots"
    titles = [
        title or f"{info.get('study_name')}: {drawn} ({counts})",
        f"{info.get('study_name')}: where each trajectory ends up (asymptotic horizon)",
    ]
    if len(rows) == 2 and (rows[1][0] < 0).any():
        known = int((rows[1][0] >= 0).sum())
        titles[1] += f"; fractions over the {known} of {rows[1][0].size} cells with one"
    for (cls, frac, err), (ax, axf), name in zip(rows, grid, titles, strict=False):
        _class_panel(ax, axf, axes, cls, whirl, sim, frac, err)
        ax.set_title(name, fontsize=10)
    path_out = Path(output)
    fig.savefig(path_out, dpi=110)
    plt.close(fig)
    return path_out


def _class_panel(ax, axf, axes, cls, whirl, sim, frac, err) -> None:
    cmap = ListedColormap([COLOURS[c] for c in CLASSES])
    norm = BoundaryNorm(np.arange(len(CLASSES) + 1) - 0.5, len(CLASSES))
    x = np.array(axes[0]["values"])
    if len(axes) == 2:
        y = np.array(axes[1]["values"])
        # -1: a cell without a destination (a supervised or unresolved rub): left blank
        ax.pcolormesh(_edges(x), _edges(y), np.ma.masked_less(cls, 0).T, cmap=cmap, norm=norm)
        back = (whirl == 2) & (cls == CLASSES.index("persistent_rub"))
        if back.any():
            xi, yi = np.nonzero(back)
            ax.plot(x[xi], y[yi], "x", color="w", ms=4, label="backward whirl")
        xs, ys = np.nonzero(sim)
        ax.plot(x[xs], y[ys], ".", color="k", ms=1.5, alpha=0.5)
        ax.set_ylabel(AXIS_LABELS.get(axes[1]["path"], axes[1]["path"]))
        if [a["path"] for a in axes] == ["initial.beta_deg", "initial.V"]:
            for bx, vy, name in PAPER_POINTS:
                ax.plot(bx, vy, marker="*", ms=14, mfc="yellow", mec="k")
                ax.annotate(
                    name,
                    (bx, vy),
                    xytext=(6, 6),
                    textcoords="offset points",
                    fontsize=9,
                    color="k",
                    bbox={"boxstyle": "round,pad=0.2", "fc": "w", "alpha": 0.8},
                )
    else:
        ax.pcolormesh(_edges(x), [0, 1], np.ma.masked_less(cls, 0)[None, :], cmap=cmap, norm=norm)
        ax.set_yticks([])
    ax.set_xlabel(AXIS_LABELS.get(axes[0]["path"], axes[0]["path"]))
    handles = [Patch(color=COLOURS[c], label=c) for c in CLASSES]
    if (cls < 0).any():  # destination grids: cells without one are left blank
        handles.append(
            Patch(facecolor="w", edgecolor="k", label="no destination (supervised or unresolved)")
        )
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.13),
        ncol=7 if len(handles) == 7 else 4,
        fontsize=8,
        frameon=False,
    )
    axf.barh(range(len(CLASSES)), frac, xerr=err, color=[COLOURS[c] for c in CLASSES])
    axf.set_yticks(range(len(CLASSES)), CLASSES, fontsize=8)
    axf.invert_yaxis()
    axf.set_xlim(0, 1)
    axf.set_xlabel("fraction of the map (± std. error)")


METRIC_TITLES = {
    "rub_end_time": "end of the transient rub (last contact) [s]",
    "escape_time_estimate": "escape-time estimate from t_end [s]",
    "orbit_growth_rate": "rub orbit growth rate [1/s]",
}


def metric_figure(path, output, metric: str = "rub_end_time") -> Path:
    """One grid metric of a two-axis map as a colour map (NaN cells left blank), with the
    paper's points; the escape-time map is ``rub_end_time``."""
    with open_results(path) as h5:
        if h5.attrs["file_kind"] != "map" or metric not in h5["map"]:
            raise StudyError(f"{path}: no map grid '{metric}' (auxbear map writes them)")
        axes = json.loads(h5.attrs["axes"])
        data = h5["map"][metric][()]
        info = dict(h5.attrs)
    if len(axes) != 2:
        raise StudyError(f"{path}: a metric figure needs a two-axis map")
    x, y = (np.array(a["values"]) for a in axes)
    fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
    mesh = ax.pcolormesh(_edges(x), _edges(y), np.ma.masked_invalid(data).T, cmap="magma")
    fig.colorbar(mesh, ax=ax, label=METRIC_TITLES.get(metric, metric))
    ax.set_xlabel(AXIS_LABELS.get(axes[0]["path"], axes[0]["path"]))
    ax.set_ylabel(AXIS_LABELS.get(axes[1]["path"], axes[1]["path"]))
    if [a["path"] for a in axes] == ["initial.beta_deg", "initial.V"]:
        for bx, vy, _ in PAPER_POINTS:
            ax.plot(bx, vy, marker="*", ms=14, mfc="yellow", mec="k")
    shown = np.isfinite(data).sum()
    ax.set_title(
        f"{info.get('study_name')}: {METRIC_TITLES.get(metric, metric)} ({shown} simulated cells)",
        fontsize=10,
    )
    out = Path(output)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
