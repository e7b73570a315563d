"""HDF5 sample files (``file_kind = "sample"``, ``auxbear map --sample``).

Layout::

    /                      attrs: file_kind, study_yaml, base_case, sampling (JSON: the
                                  distributions or file, seed, count, over, precision,
                                  confidence, batch), success_classes, integration, provenance
    /samples/index         (n,) sample number within its step
    /samples/step          (n,) index into the over values (0 without --over)
    /samples/<path>        (n,) the drawn value of each sampled study path
    /samples/class         (n,) int8 class code; attrs flag_values, flag_meanings
    /samples/destination   (n,) int8 class code of where each ends at the asymptotic
                                  horizon (a transient rub: where it went); -1 where none
    /samples/<metric>      (n,) per-trajectory metrics
    /basin_stability/class_name          (n_classes,)
    /basin_stability/<over path>         (n_steps,) the parameter values (with --over)
    /basin_stability/n                   (n_steps,) samples run at each value
    /basin_stability/count               (n_steps, n_classes)
    /basin_stability/fraction, ci_low, ci_high    (n_steps, n_classes)
    /basin_stability/success_fraction, success_ci_low, success_ci_high   (n_steps,)
    /basin_stability/stopped             (n_steps,) why sampling stopped at each value
"""

from __future__ import annotations

import json

import numpy as np

from auxbear.analysis.classify import CLASS_CODES, CLASSES
from auxbear.store.mapfile import GRID_METRICS
from auxbear.store.runfile import create_dataset


def write_samples(h5, draws, over, steps, records: dict, success) -> None:
    """``steps``: per over value ``(n run, Estimate, reason)``; ``records``: sample index
    (step * count + i) -> case attrs."""
    from auxbear.analysis.metrics import METRIC_UNITS

    g = h5.create_group("samples")
    rows = [(s, i) for s, (n, _, _) in enumerate(steps) for i in range(n)]
    flat = [s * draws.count + i for s, i in rows]
    create_dataset(g, "index", data=np.array([i for _, i in rows], dtype=np.int64))
    create_dataset(g, "step", data=np.array([s for s, _ in rows], dtype=np.int64))
    for path, values in draws.columns.items():
        create_dataset(g, path, data=np.array([values[i] for _, i in rows]))
    cls = create_dataset(
        g, "class", data=np.array([CLASS_CODES[records[f]["outcome"]] for f in flat], dtype=np.int8)
    )
    dest = create_dataset(g, "destination", data=np.array(
        [CLASS_CODES[records[f]["destination"]] if records[f].get("destination") else -1
         for f in flat], dtype=np.int8))  # fmt: skip
    for ds in (cls, dest):
        ds.attrs["flag_values"] = np.arange(len(CLASSES), dtype=np.int8)
        ds.attrs["flag_meanings"] = " ".join(CLASSES)
    dest.attrs["missing_value"] = np.int8(-1)
    for m in GRID_METRICS:
        ds = create_dataset(
            g, m, data=np.array([records[f].get(m, np.nan) for f in flat], dtype=float)
        )
        ds.attrs["units"] = METRIC_UNITS[m]
    b = h5.create_group("basin_stability")
    names = create_dataset(b, "class_name", data=np.array([c.encode() for c in CLASSES]))
    names.make_scale("class_name")
    if over is not None:
        create_dataset(b, over.path, data=np.array(over.values)).make_scale(over.path)
    codes = [CLASS_CODES[c] for c in success]
    data = {
        "n": [n for n, _, _ in steps],
        "count": [e.counts for _, e, _ in steps],
        "fraction": [e.fraction for _, e, _ in steps],
        "ci_low": [e.intervals()[:, 0] for _, e, _ in steps],
        "ci_high": [e.intervals()[:, 1] for _, e, _ in steps],
        "success_fraction": [e.group(codes)[0] for _, e, _ in steps],
        "success_ci_low": [e.group(codes)[1] for _, e, _ in steps],
        "success_ci_high": [e.group(codes)[2] for _, e, _ in steps],
    }
    for name, values in data.items():
        ds = create_dataset(b, name, data=np.array(values))
        if over is not None:
            ds.dims[0].attach_scale(b[over.path])
        if ds.ndim == 2:
            ds.dims[1].attach_scale(names)
    create_dataset(b, "stopped", data=np.array([r.encode() for _, _, r in steps]))
    b.attrs["confidence"] = steps[0][1].confidence if steps else 0.95
    b.attrs["success_classes"] = json.dumps(list(success))
