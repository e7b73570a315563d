"""The Campbell diagram: whirl frequencies of the levitated rotor against speed, forward and
backward apart, with the synchronous line (crossings are the critical speeds). Rows marked
``static_correction`` (a reduced shaft's static-correction roots, given only when asked for)
are no modes: they are drawn apart, in grey."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from auxbear.report.figures import _save  # noqa: E402


def campbell_figure(rows: list[dict], output, title: str = "", max_hz: float | None = None) -> Path:
    """``rows`` from ``rotors.campbell.mode_table`` (or ``root_table``)."""
    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    series = (("forward whirl", dict(color="tab:blue", marker="o"), "forward"),
              ("backward whirl", dict(color="tab:red", marker="s"), "backward"),
              ("static correction (not a mode)", dict(color="0.6", marker="x"), None))  # fmt: skip
    for label, style, whirl in series:
        pts = [(r["speed"], r["frequency_hz"]) for r in rows
               if (r.get("static_correction", False) and whirl is None)
               or (not r.get("static_correction", False) and r["whirl"] == whirl)]  # fmt: skip
        if pts:
            x, y = zip(*pts, strict=True)
            ax.scatter(x, y, s=10, label=label, **style)
    speeds = sorted({r["speed"] for r in rows})
    if speeds:
        # up to four times the top speed's 1x line: the modes a run-up can excite (a shaft's
        # static-correction roots, when drawn, lie in the kHz), unless every root is below it
        highest = max(r["frequency_hz"] for r in rows)
        top = max_hz or 1.05 * min(highest, max(4 * speeds[-1] / (2 * math.pi), 1e-9))
        ax.plot(speeds, [w / (2 * math.pi) for w in speeds], "k--", lw=1, label="1x (synchronous)")
        ax.set_ylim(0, top)
    ax.set_xlabel("rotor speed [rad/s]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title(title or "Campbell diagram of the levitated rotor")
    ax.legend(loc="upper left")
    ax.grid(alpha=0.3)
    return _save(fig, Path(output))
