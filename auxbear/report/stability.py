"""Monte Carlo basin stability figures from sample files (``auxbear map --sample``)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auxbear.report.basin import AXIS_LABELS, COLOURS  # noqa: E402
from auxbear.store.runfile import open_results  # noqa: E402


def stability_figure(path, output, title: str | None = None) -> Path:
    """Each class's basin stability with its confidence interval: bars for one estimate,
    curves with bands along the ``--over`` parameter."""
    with open_results(path) as h5:
        b = h5["basin_stability"]
        names = [n.decode() for n in b["class_name"][()]]
        frac, lo, hi = b["fraction"][()], b["ci_low"][()], b["ci_high"][()]
        s, slo, shi = b["success_fraction"][()], b["success_ci_low"][()], b["success_ci_high"][()]
        n = b["n"][()]
        sampling = json.loads(h5.attrs["sampling"])
        success = "+".join(json.loads(h5.attrs["success_classes"]))
        level = f"{100 * float(b.attrs['confidence']):g} %"
        study = h5.attrs["study_name"]
    over = sampling.get("over")
    seen = [j for j in range(len(names)) if frac[:, j].max() > 0]
    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    if over is None:
        labels = [names[j] for j in seen] + [f"success ({success})"]
        f = np.append(frac[0, seen], s[0])
        err = np.array([f - np.append(lo[0, seen], slo[0]), np.append(hi[0, seen], shi[0]) - f])
        colours = [COLOURS[names[j]] for j in seen] + ["#33a02c"]
        ax.barh(range(len(labels)), f, xerr=err, color=colours, capsize=4)
        ax.set_yticks(range(len(labels)), labels)
        ax.invert_yaxis()
        ax.set_xlim(0, 1)
        ax.set_xlabel(f"basin stability ({level} Clopper-Pearson interval), {n[0]} samples")
    else:
        x = np.array(over["values"])
        for j in seen:
            ax.plot(x, frac[:, j], "o-", color=COLOURS[names[j]], label=names[j])
            ax.fill_between(x, lo[:, j], hi[:, j], color=COLOURS[names[j]], alpha=0.25)
        ax.plot(x, s, "s--", color="#33a02c", label=f"success ({success})")
        ax.fill_between(x, slo, shi, color="#33a02c", alpha=0.15)
        ax.set_xlabel(AXIS_LABELS.get(over["path"], over["path"]))
        ax.set_ylabel(f"basin stability ({level} interval)")
        ax.set_ylim(0, 1)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    draws = ", ".join(d.get("path", d.get("file", "")) for d in sampling["draws"])
    ax.set_title(title or f"{study}: basin stability over random {draws}", fontsize=10)
    out = Path(output)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
