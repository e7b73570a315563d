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
    /map/outcome_at_t_end     int8 class code of the final window at t_end, before the orbit
                              check, in simulated cells (-1, its missing_value, elsewhere)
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
from auxbear.store.runfile import create_dataset, plain, record_dict, write_record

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


def pack_label(attrs: dict) -> int:
    """A simulated point's class, whirl and destination as one integer label."""
    dest = attrs.get("destination") or ""
    return (
        100 * CLASS_CODES[attrs["outcome"]]
        + 10 * WHIRLS.index(attrs.get("whirl", ""))
        + (CLASS_CODES[dest] + 1 if dest else 0)
    )


def unpack_labels(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Class, whirl and destination code grids (int8; destination -1 where none)."""
    return (
        (labels // 100).astype(np.int8),
        ((labels // 10) % 10).astype(np.int8),
        (labels % 10 - 1).astype(np.int8),
    )


CHUNK_CELLS = 2**20  # cells per slab when a grid is written: bounded memory for any map


def _slabs(shape: tuple[int, ...]):
    """Slices along the first axis covering about CHUNK_CELLS cells each."""
    rows = max(1, CHUNK_CELLS // max(1, int(np.prod(shape[1:]))))
    for start in range(0, shape[0], rows):
        yield slice(start, min(start + rows, shape[0]))


STATION_GRID_METRICS = ("peak_contact_force", "final_mean_contact_force", "final_contact_fraction")


def station_metrics(records: dict) -> tuple[str, ...]:
    """Each auxiliary bearing's grids of a rotor description's map, ``<name>.<metric>``
    (simulated cells only: refinement fills in the case's class, not each bearing's)."""
    if not records:
        return ()
    first = next(iter(records.values()))
    if "auxiliary_bearings" not in first:
        return ()
    names = json.loads(first["auxiliary_bearings"])
    from auxbear.analysis.metrics import BEARING_METRIC_UNITS

    kept = STATION_GRID_METRICS + tuple(
        m for m in BEARING_METRIC_UNITS if f"{names[0]}.{m}" in first
    )
    return tuple(f"{n}.{m}" for n in names for m in kept if f"{n}.{m}" in first)


def optional_metrics(records: dict) -> tuple[str, ...]:
    """The case metrics a map keeps a grid of where some cell has them: the run-down time
    of a spinning-down rotor (``integration.until``, ``rotor.rundown_speed``)."""
    return tuple(m for m in ("rundown_time",)
                 if any(np.isfinite(float(r.get(m, np.nan))) for r in records.values()))  # fmt: skip


def write_map(h5: h5py.File, axes: list[Axis], labels: np.ndarray, simulated: np.ndarray,
              records: dict, histories) -> None:  # fmt: skip
    """``labels``: the planner's label grid (``mapping.pack_label`` codes); ``simulated``: its
    bool grid; ``records``: flat index -> case attrs of the simulated cells; ``histories``:
    ``CaseRecord`` objects whose trajectories go under /cases. Metric grids are written slab by slab
    with NaN as HDF5's fill value, so unsimulated cells cost no memory."""
    shape = labels.shape
    g = h5.create_group("map")
    scales = []
    for a in axes:
        ds = create_dataset(g, a.path, data=np.array(a.values))
        ds.make_scale(a.path)
        scales.append(ds)
    cls, whirl, dest = unpack_labels(labels)

    def grid_dataset(name, data=None, dtype=None, **attrs):
        big = int(np.prod(shape)) > 2**16  # chunked and compressed: mostly NaN compresses away
        opts = {"chunks": True, "compression": "gzip", "shuffle": True} if big else {}
        if data is None:
            ds = create_dataset(g, name, shape=shape, dtype=dtype, fillvalue=np.nan, **opts)
        else:
            ds = create_dataset(g, name, data=data, **opts)
        for k, v in attrs.items():
            ds.attrs[k] = v
        for dim, scale in enumerate(scales):
            ds.dims[dim].attach_scale(scale)
        return ds

    class_flags = {  # CF-style flags of a class-code grid
        "flag_values": np.arange(len(CLASSES), dtype=np.int8),
        "flag_meanings": " ".join(CLASSES),
        "classes": json.dumps(CLASSES),
    }
    grid_dataset("class", cls, **class_flags)
    grid_dataset("whirl", whirl, flag_values=np.arange(3, dtype=np.int8),
                 flag_meanings="none forward backward")  # fmt: skip
    grid_dataset("simulated", simulated.astype(np.uint8))
    if np.any(dest >= 0):  # asymptotic horizon: where each trajectory ends up; -1 where
        # a cell has none (a supervised rub, a rub that stays unresolved)
        grid_dataset("destination", dest, missing_value=np.int8(-1), **class_flags)
    flat = np.array(sorted(records), dtype=np.int64)
    at_t_end = [records[f].get("outcome_at_t_end") or "" for f in flat]
    if any(at_t_end):  # the class before the orbit check, which refinement does not fill
        grid = np.full(shape, -1, dtype=np.int8)
        grid.reshape(-1)[flat] = [CLASS_CODES[c] if c else -1 for c in at_t_end]
        grid_dataset("outcome_at_t_end", grid, missing_value=np.int8(-1), **class_flags)
    from auxbear.analysis.metrics import BEARING_METRIC_UNITS, METRIC_UNITS

    metrics = GRID_METRICS + optional_metrics(records) + station_metrics(records)
    units = {**METRIC_UNITS, **BEARING_METRIC_UNITS}
    values = {m: np.array([records[f][m] for f in flat], dtype=float) for m in metrics}
    first_axis = np.unravel_index(flat, shape)[0] if len(flat) else flat
    for m in metrics:
        unit = units[m.split(".", 1)[-1]]
        ds = grid_dataset(m, dtype=np.float64, units=unit)
        for rows in _slabs(shape):
            inside = (first_axis >= rows.start) & (first_axis < rows.stop)
            if not inside.any():
                continue
            slab = np.full((rows.stop - rows.start, *shape[1:]), np.nan)
            local = np.unravel_index(flat[inside], shape)
            slab[(local[0] - rows.start, *local[1:])] = values[m][inside]
            ds[rows] = slab

    frac, err = class_fractions(cls, len(CLASSES))
    names = create_dataset(g, "class_name", data=np.array([c.encode() for c in CLASSES]))
    names.make_scale("class_name")
    fractions = [("class_fraction", frac), ("class_fraction_stderr", err)]
    if "destination" in g:
        dfrac, derr = class_fractions(dest[dest >= 0], len(CLASSES))  # over known cells
        fractions += [("destination_fraction", dfrac), ("destination_fraction_stderr", derr)]
    if "outcome_at_t_end" in g:
        codes = g["outcome_at_t_end"][()]
        tfrac, terr = class_fractions(codes[codes >= 0], len(CLASSES))  # over simulated cells
        fractions += [("outcome_at_t_end_fraction", tfrac),
                      ("outcome_at_t_end_fraction_stderr", terr)]  # fmt: skip
    for name, data in fractions:
        ds = create_dataset(g, name, data=data)
        ds.dims[0].attach_scale(names)
    trapped = np.isin(cls, [CLASS_CODES[c] for c in TRAPPED])
    for k, a in enumerate(axes):
        other = tuple(d for d in range(len(axes)) if d != k)
        ds = create_dataset(
            g,
            f"trapped_fraction_along_{a.path}",
            data=trapped.mean(axis=other) if other else trapped.astype(float),
        )
        ds.dims[0].attach_scale(scales[k])
    if histories:
        cases = h5.create_group("cases", track_order=True)
        for rec in histories:
            if rec.arrays:
                write_record(cases, rec)


def class_layers(h5: h5py.File) -> dict[str, dict]:
    """What each class grid of the map file ``h5`` shows, in words: ``{grid: {"label",
    "about", "over"}}`` for ``class`` (the class at the horizon the map's integration attribute
    records), and ``outcome_at_t_end`` and ``destination`` where the file holds them. ``over``
    names the cells the grid's fractions are over."""
    integration = json.loads(h5.attrs.get("integration", "{}"))
    horizon, t_end = integration.get("horizon"), integration.get("t_end")
    at = f"t_end = {t_end:g} s" if isinstance(t_end, (int, float)) else "t_end"
    g = h5["map"]
    cells = int(np.prod(g["class"].shape))
    if horizon == "asymptotic":
        about = ("after the orbit check: a rub at t_end stays persistent_rub only if its "
                 "periodic orbit is stable and the trajectory near it; a rub whose orbit is "
                 "unstable is transient_rub, followed to its destination")  # fmt: skip
        label = "class at the asymptotic horizon"
    elif horizon == "t_end":
        about = ("after the orbit check, where the model has one: a rub at t_end whose periodic "
                 "orbit is unstable is transient_rub, not followed on")  # fmt: skip
        label = f"class at the t_end horizon ({at})"
    else:  # a file from before the horizon was recorded
        about, label = "the class the map recorded", "class at the map's horizon"
    layers = {"class": {"label": label, "about": about, "over": f"the {cells} grid cells"}}
    if "outcome_at_t_end" in g:
        n = int(np.sum(g["outcome_at_t_end"][()] >= 0))
        fair = "" if n == cells else " (not a fair sample: refinement simulates boundary cells)"
        layers["outcome_at_t_end"] = {
            "label": f"class at {at}, before the orbit check",
            "about": "the final window's class alone (what the paper's 0.2 s figures show), "
                     "in simulated cells only: refinement fills in the class at the horizon, "
                     "not this one",
            "over": f"the {n} simulated cells{fair}",
        }  # fmt: skip
    if "destination" in g:
        known = int(np.sum(g["destination"][()] >= 0))
        layers["destination"] = {
            "label": "destination at the asymptotic horizon",
            "about": "where each trajectory ends up: a transient rub followed to its end "
                     "(blank where a cell has none: a supervised rub, a rub that stays "
                     "unresolved)",
            "over": f"the {known} cells with one" if known < cells else f"the {cells} grid cells",
        }  # fmt: skip
    return layers


def cell_name(base: str, axes: list[Axis], idx) -> str:
    from auxbear.study import label

    return f"{base}[{label([a.path for a in axes], tuple(a.values[i] for a, i in zip(axes, idx, strict=True)))}]"


def checked_codes(codes, name: str, missing: bool = False, count: int = len(CLASSES)):
    """``codes`` (a class-code grid as read: ``class``, ``destination``, ``outcome_at_t_end``;
    ``whirl`` with ``count`` 3) as an integer array, checked: each indexes the class list,
    or is -1 where the grid may have no class (``missing``). Any other is damage, a
    ``ValueError`` (in an ``open_results`` block, one line naming the file); unchecked, a
    negative code would silently read as a class counted from the end of the list."""
    codes = np.asarray(codes)
    low = -1 if missing else 0
    if codes.dtype.kind not in "iu" or (
        codes.size and (int(codes.min()) < low or int(codes.max()) >= count)
    ):
        raise ValueError(f"{name}: class codes outside {low} to {count - 1}")
    return codes


def map_records(h5: h5py.File):
    """One dict per grid cell, as ``show --cells --json`` prints it: a generator, read slab
    by slab, so any map streams in bounded memory."""
    axes = [Axis(a["path"], tuple(a["values"])) for a in json.loads(h5.attrs["axes"])]
    g = h5["map"]
    shape = tuple(len(a.values) for a in axes)
    base = h5.attrs["base_case"]
    has_dest = "destination" in g
    has_t_end = "outcome_at_t_end" in g
    for rows in _slabs(shape):
        cls = checked_codes(g["class"][rows], "class")
        whirl = checked_codes(g["whirl"][rows], "whirl", count=len(WHIRLS))
        sim = g["simulated"][rows]
        dest = checked_codes(g["destination"][rows], "destination", True) if has_dest else None
        t_end = (
            checked_codes(g["outcome_at_t_end"][rows], "outcome_at_t_end", True)
            if has_t_end
            else None
        )
        grids = {m: g[m][rows] for m in GRID_METRICS}
        for local in np.ndindex(*cls.shape):
            idx = (local[0] + rows.start, *local[1:])
            attrs = {m: grids[m][local] for m in GRID_METRICS}
            attrs["outcome"] = CLASSES[cls[local]]
            attrs["whirl"] = WHIRLS[whirl[local]]
            if has_dest:
                attrs["destination"] = CLASSES[dest[local]] if dest[local] >= 0 else ""
            if has_t_end:
                attrs["outcome_at_t_end"] = CLASSES[t_end[local]] if t_end[local] >= 0 else ""
            rec = record_dict(cell_name(base, axes, idx), attrs, {"simulated": bool(sim[local])})
            rec["parameters"] = {a.path: a.values[i] for a, i in zip(axes, idx, strict=True)}
            rec["index"] = flat_index(idx, shape)
            yield {k: plain(v) for k, v in rec.items()}
