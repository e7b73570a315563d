"""The sensitivity plot of ``auxbear sensitivity``: |S| in dB over frequency for every
magnetic bearing channel, with the ISO 14839-3 zone limits (``rotors.sensitivity``)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auxbear.report.figures import _save  # noqa: E402
from auxbear.rotors.sensitivity import GRID_POINTS, ZONES, sensitivities  # noqa: E402


def sensitivity_figure(lp, f_min: float, f_max: float, output, title: str = "") -> Path:
    """``lp``: a ``rotors.sensitivity.Loop``; one line per channel (bearing, axis)."""
    f = np.geomspace(f_min, f_max, GRID_POINTS)
    S = sensitivities(lp, f)
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    for c, (bearing, axis) in enumerate(lp.channels):
        ax.semilogx(f, 20 * np.log10(np.abs(S[:, c])), label=f"{bearing} {axis}")
    for limit, name in ZONES:
        db = 20 * math.log10(limit)
        ax.axhline(db, color="0.5", lw=0.8, ls="--")
        ax.text(f_min, db, f" zone {name} below {limit:g} ({db:.1f} dB)", va="bottom", fontsize=8)
    ax.set(xlabel="frequency [Hz]", ylabel="|S| [dB]", title=title or "sensitivity")
    ax.legend(fontsize=8, ncols=2)
    return _save(fig, Path(output))
