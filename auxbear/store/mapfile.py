"""HDF5 map files (``file_kind = "map"``).

Layout::

    /                         attrs: file_kind, study_yaml (the base study), base_case,
                                     axes (JSON [{path, values}]), refine_levels,
                                     simulated_count, grid_count, identity, provenance
    /map/<path>               (n_k,)   values of axis k (dimension scale named by its path)
    /map/class                (n_0[, n_1]) int8 class code; attrs flag_values, flag_meanings
    /map/whirl                int8: 0 none, 1 forward, 2 backward
    /map/simulated            uint8: 1 where simulated, 0 where filled by refinement
    /map/<metric>             float64 per-trajectory metrics (NaN where not simulated)
    /map/class_name           (n_classes,) labels (dimension scale)
    /map/class_fraction       (n_classes,) fraction of grid cells per class
    /map/class_fraction_stderr
    /map/trapped_fraction_along_<path>  (n_k,) fraction trapped (persistent_rub or
                                        intermittent) at each value of axis k, over the others
    /cases/<case>             only with --keep-histories: as in run files

``xarray.open_dataset(path, engine="h5netcdf", group="map")["class"]`` is the class grid as
a DataArray over the axes.
"""

from __future__ import annotations

import json

import h5py
import numpy as np

from auxbear.analysis.classify import CLASS_CODES, CLASSES, TRAPPED
from auxbear.execution.maps import Axis, class_fractions, flat_index
from auxbear.store.runfile import plain, record_dict, write_record

WHIRLS = ("", "forward", "backward")
GRID_METRICS = (
    "peak_contact_force",
    "final_mean_contact_force",
    "final_contact_fraction",
    "sync_amplitude",
    "sync_phase_lag_deg",
    "max_bearing_deflection_cr",
    "last_contact_time",
    "recovery_time",
    "contact_events",
    "harmonic_1x",
    "harmonic_4x",
    "contact_force_4x",
    "status_time",
    "rub_end_time",
    "escape_time_estimate",
    "orbit_growth_rate",
    "orbit_max_multiplier",
)


def write_map(h5: h5py.File, axes: list[Axis], cells: dict, records: dict, histories) -> None:
    """``cells``: grid index -> (outcome, whirl, destination); ``records``: grid index -> case attrs of
    simulated cells; ``histories``: ``CaseRecord``s whose trajectories go under /cases."""
    shape = tuple(len(a.values) for a in axes)
    g = h5.create_group("map")
    scales = []
    for a in axes:
        ds = g.create_dataset(a.path, data=np.array(a.values))
        ds.make_scale(a.path)
        scales.append(ds)
    cls = np.full(shape, CLASS_CODES["unresolved"], dtype=np.int8)
    dest = np.full(shape, -1, dtype=np.int8)
    whirl = np.zeros(shape, dtype=np.int8)
    simulated = np.zeros(shape, dtype=np.uint8)
    grids = {m: np.full(shape, np.nan) for m in GRID_METRICS}
    for idx, (outcome, w, destination) in cells.items():
        cls[idx] = CLASS_CODES[outcome]
        whirl[idx] = WHIRLS.index(w)
        dest[idx] = CLASS_CODES[destination] if destination else -1
    for idx, attrs in records.items():
        simulated[idx] = 1
        for m in GRID_METRICS:
            grids[m][idx] = attrs[m]

    def grid_dataset(name, data, **attrs):
        ds = g.create_dataset(name, data=data)
        for k, v in attrs.items():
            ds.attrs[k] = v
        for dim, scale in enumerate(scales):
            ds.dims[dim].attach_scale(scale)

    class_flags = {  # CF-style flags of a class-code grid
        "flag_values": np.arange(len(CLASSES), dtype=np.int8),
        "flag_meanings": " ".join(CLASSES),
        "classes": json.dumps(CLASSES),
    }
    grid_dataset("class", cls, **class_flags)
    grid_dataset(
        "whirl",
        whirl,
        flag_values=np.arange(3, dtype=np.int8),
        flag_meanings="none forward backward",
    )
    grid_dataset("simulated", simulated)
    if np.all(dest >= 0):  # asymptotic horizon: where each trajectory ends up
        grid_dataset("destination", dest, **class_flags)
    from auxbear.analysis.metrics import METRIC_UNITS

    for m, data in grids.items():
        grid_dataset(m, data, units=METRIC_UNITS[m])

    labels = [CLASSES[c] for c in cls.ravel()]
    frac, err = class_fractions(labels, CLASSES)
    names = g.create_dataset("class_name", data=np.array([c.encode() for c in CLASSES]))
    names.make_scale("class_name")
    fractions = [("class_fraction", frac), ("class_fraction_stderr", err)]
    if "destination" in g:
        dfrac, derr = class_fractions([CLASSES[c] for c in dest.ravel()], CLASSES)
        fractions += [("destination_fraction", dfrac), ("destination_fraction_stderr", derr)]
    for name, data in fractions:
        ds = g.create_dataset(name, data=data)
        ds.dims[0].attach_scale(names)
    trapped = np.isin(cls, [CLASS_CODES[c] for c in TRAPPED])
    for k, a in enumerate(axes):
        other = tuple(d for d in range(len(axes)) if d != k)
        ds = g.create_dataset(
            f"trapped_fraction_along_{a.path}",
            data=trapped.mean(axis=other) if other else trapped.astype(float),
        )
        ds.dims[0].attach_scale(scales[k])
    if histories:
        cases = h5.create_group("cases", track_order=True)
        for rec in histories:
            if rec.arrays:
                write_record(cases, rec)


def cell_name(base: str, axes: list[Axis], idx) -> str:
    from auxbear.study import label

    return f"{base}[{label([a.path for a in axes], tuple(a.values[i] for a, i in zip(axes, idx, strict=True)))}]"


def map_records(h5: h5py.File) -> list[dict]:
    """One dict per grid cell, as ``show --json`` prints it."""
    axes = [Axis(a["path"], tuple(a["values"])) for a in json.loads(h5.attrs["axes"])]
    g = h5["map"]
    shape = tuple(len(a.values) for a in axes)
    cls, whirl, sim = g["class"][()], g["whirl"][()], g["simulated"][()]
    grids = {m: g[m][()] for m in GRID_METRICS}
    out = []
    base = h5.attrs["base_case"]
    for idx in np.ndindex(*shape):
        attrs = {m: grids[m][idx] for m in GRID_METRICS}
        attrs["outcome"] = CLASSES[cls[idx]]
        attrs["whirl"] = WHIRLS[whirl[idx]]
        if "destination" in g:
            attrs["destination"] = CLASSES[g["destination"][idx]]
        rec = record_dict(cell_name(base, axes, idx), attrs, {"simulated": bool(sim[idx])})
        rec["parameters"] = {a.path: a.values[i] for a, i in zip(axes, idx, strict=True)}
        rec["index"] = flat_index(idx, shape)
        out.append({k: plain(v) for k, v in rec.items()})
    return out
