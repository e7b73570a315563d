"""Bifurcation diagrams from branch files (``auxbear continue -o``)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auxbear.report.basin import AXIS_LABELS  # noqa: E402
from auxbear.report.figures import _save  # noqa: E402
from auxbear.store.runfile import open_results  # noqa: E402

MARKERS = {"fold": ("o", "fold"), "period_doubling": ("s", "period doubling"),
           "neimark_sacker": ("D", "Neimark-Sacker")}  # fmt: skip


def _runs(stable: np.ndarray):
    """Index ranges of equal stability, each sharing its end point with the next."""
    start = 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            yield start, min(i + 1, len(stable)), bool(stable[start])
            start = i


def bifurcation_figure(branch_file, output) -> Path:
    """Mean contact force and largest rotor radius against the parameter; stable parts solid,
    unstable dashed; bifurcations marked."""
    with open_results(branch_file) as h5:
        param = h5.attrs["param"]
        g = h5["branch"]
        p = g[param][()]
        force, radius = g["mean_contact_force"][()], g["max_rotor_radius"][()]
        mu, stable = g["max_multiplier"][()], g["stable"][()].astype(bool)
        bifs = json.loads(h5.attrs["bifurcations"])
        stop = h5.attrs["stop"]
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True, layout="constrained")
    for ax, y, label in zip(
        axes,
        (force, radius * 1e3, mu),
        ("mean contact force [N]", "largest rotor radius [mm]", "max |Floquet multiplier|"),
        strict=True,
    ):
        for a, b, st in _runs(stable):
            ax.plot(p[a:b], y[a:b], "-" if st else "--", color="C0" if st else "C3")
        for bif in bifs:
            m, name = MARKERS[bif["kind"]]
            ax.plot(bif["p"], np.interp(bif["p"], np.sort(p), y[np.argsort(p)]), m,
                    color="k", label=name)  # fmt: skip
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[2].axhline(1.0, color="0.5", lw=0.8)
    axes[0].plot([], [], "-", color="C0", label="stable")
    axes[0].plot([], [], "--", color="C3", label="unstable")
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel(AXIS_LABELS.get(param, param))
    title = textwrap.fill(f"periodic orbit branch over {param} (stopped: {stop})", 90)
    fig.suptitle(title, fontsize=10)
    return _save(fig, output)
