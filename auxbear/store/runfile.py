"""HDF5 results files: layout, writing and reading.

Layout of a run file (``file_kind = "run"``)::

    /                       attrs: file_kind, format_version, study_name, study_yaml,
                                   identity, auxbear_version, git_commit, created_utc, ...
    /cases/<case>/t             (N,)   [s]   time of each saved row (dimension scale "t")
    /cases/<case>/xy            (2,)         coordinate labels "x", "y" (dimension scale)
    /cases/<case>/rotor         (N, 2) [m]   rotor centre x_r, y_r
    /cases/<case>/bearing       (N, 2) [m]   auxiliary bearing centre x_b, y_b
    /cases/<case>/contact_force (N,)   [N]   normal contact force f_c
    /cases/<case>/spin_speed    (N,) [rad/s] rotor spin speed (rotor.spin free or driven only)
    /cases/<case>/race_speed    (N,) [rad/s] race speed (bearing.race_inertia > 0 only)
    rotor descriptions (``auxbear.rotors``): rotor, bearing and contact_force are the first
    auxiliary bearing's, and every bearing's are kept too:
    /cases/<case>/station       (S,)         auxiliary bearing names (dimension scale)
    /cases/<case>/station_rotor (N, S, 2) [m] rotor at each auxiliary bearing
    /cases/<case>/station_bearing (N, S, 2) [m] each auxiliary bearing centre
    /cases/<case>/station_contact_force (N, S) [N] contact force at each
                            attrs: the metrics (``auxbear.analysis.metrics.METRIC_UNITS``), ``units``
                                   (JSON: metric -> unit), ``parameters`` (JSON: the fully
                                   resolved system, SI, with derived constants), ``swept``
                                   (JSON: study path -> value), ``definition`` (JSON: the case),
                                   ``integration`` (JSON), ``index`` (position in the study)

Every dataset carries a ``units`` attribute. Each case group opens as an xarray Dataset with
``xarray.open_dataset(path, engine="h5netcdf", group="cases/<case>")``. Map files
(``file_kind = "map"``) are described in ``auxbear.store.mapfile``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
import yaml

from auxbear.analysis.metrics import BEARING_METRIC_UNITS, METRIC_UNITS, STATION_METRIC_UNITS
from auxbear.errors import StudyError
from auxbear.kernel import layout as L

HISTORY = {  # dataset -> (units, long name)
    "t": ("s", "time"),
    "rotor": ("m", "rotor centre"),
    "bearing": ("m", "auxiliary bearing centre"),
    "contact_force": ("N", "normal contact force"),
}
OPTIONAL_HISTORY = {  # written where the case has them
    "spin_speed": ("rad/s", "rotor spin speed (rotor.spin free or driven)"),
    "race_speed": ("rad/s", "touchdown bearing race speed (bearing.race_inertia > 0)"),
    # rotor descriptions (auxbear.rotors): every auxiliary bearing ("station" scale: names)
    "station_rotor": ("m", "rotor at each auxiliary bearing (t, bearing, xy)"),
    "station_bearing": ("m", "each auxiliary bearing centre (t, bearing, xy)"),
    "station_contact_force": ("N", "contact force at each auxiliary bearing (t, bearing)"),
    # its thermal networks (rotors.thermal; "body" scale: journal to housing)
    "station_temperature": (
        "K",
        "each auxiliary bearing's bodies' temperatures (t, bearing, body)",
    ),
    "station_race_speed": ("rad/s", "each auxiliary bearing's race speed (t, bearing)"),
}


def to_json(obj) -> str:
    return json.dumps(obj, sort_keys=True, allow_nan=True)


def resolved_parameters(system, stations=None) -> dict:
    """The system as nested SI values plus the derived constants (for the record); for a
    rotor description, the description with each magnetic bearing's derived gains and the
    reduction as it ran."""
    if stations is not None:
        model = stations.model
        out = model.system.model_dump(mode="json")
        out["derived"] = {
            "magnetic_bearings": [
                {"mass_share": s, **dataclasses.asdict(g)}
                for s, g in zip(model.mass_shares, model.gains, strict=True)
            ],
            "auxiliary_bearings_hertz": [
                dataclasses.asdict(b.hertz()) for b in model.bearing_systems
            ],
            "reduction": {
                "method": model.basis.method,
                "coordinates": model.size,
                "physical_dof": model.physical.size,
                "flexible_modes_kept": model.basis.kept_modes,
                "static_shapes": model.basis.static_shapes,
            },
        }
        # rotor, bearing and contact_force hold the first auxiliary bearing's station: its
        # ring under the one-station name too, for readers of the paper's layout
        out["bearing"] = model.system.auxiliary_bearings[0].bearing.model_dump(mode="json")
        return out
    out = system.model_dump(mode="json")
    out["derived"] = {
        "magnetic_bearing": dataclasses.asdict(system.gains()),
        "hertz": dataclasses.asdict(system.hertz()),
        "unbalance_force": system.unbalance_force,
    }
    return out


def integration_record(case, result=None) -> dict:
    """How a case is integrated, as it runs: the method, its step (rk4) or sampling
    interval (adaptive), the tolerances the adaptive methods use (``atol`` as the fraction
    of each state's scale, defaulting to ``rtol``), the early exit and the horizon; with
    digital controllers, the sample period and rate they ran at (a whole number of samples
    a revolution at a constant speed: ``rotors.digital.sample_period``); where the run ends
    (``until``), the history's bound and, given the ``result`` of a run whose history filled
    its bound, the coarser interval it kept."""
    adaptive = case.method != "rk4"
    record = {
        "method": case.method,
        "dt": case.dt,
        "dt_meaning": "sampling interval" if adaptive else "step",
        "rtol": case.rtol if adaptive else None,
        "atol": (case.atol if case.atol is not None else case.rtol) if adaptive else None,
        "early_exit": case.early_exit,
        "horizon": case.horizon,
        "asymptotic_limit": case.asymptotic_limit,
        "t_end": case.t_end,
        "save_every": case.save_every,
        "final_window_start": case.window_start,
    }
    record["until_spin_speed"] = case.until_spin
    record["history_rows"] = case.history_rows
    if result is not None and len(result.t) > 1:  # as it ran, where the history filled
        interval = float(result.t[1] - result.t[0])
        if interval > 1.5 * case.dt * case.save_every:
            record["history_interval"] = interval
    period = case.stations.model.sample_period if case.stations is not None else None
    if period is not None:  # the digital controllers' clock as it ran (rotors.digital)
        record["controller_sample_period"] = period
        record["controller_sample_rate"] = 1.0 / period
    return record


@dataclass
class CaseRecord:
    """One case as stored: attributes (metrics and description) and optional history."""

    name: str
    attrs: dict
    arrays: dict = field(default_factory=dict)

    @property
    def index(self) -> int:
        return int(self.attrs["index"])

    @classmethod
    def from_result(cls, case, result, history: bool = True, describe: bool = True):
        attrs = dict(result.metrics)
        attrs["index"] = case.index
        attrs["swept"] = to_json(case.swept)
        if case.stations is not None:  # the order of the station_* histories' second axis
            attrs["auxiliary_bearings"] = to_json(
                [a.name for a in case.stations.model.system.auxiliary_bearings]
            )
        if describe:
            units = (
                METRIC_UNITS
                if case.stations is None
                else {**METRIC_UNITS, **STATION_METRIC_UNITS, **BEARING_METRIC_UNITS}
            )
            attrs["units"] = to_json(units)
            attrs["parameters"] = to_json(resolved_parameters(case.system, case.stations))
            attrs["definition"] = to_json(case.definition)
            attrs["integration"] = to_json(integration_record(case, result))
        arrays = {}
        if history:
            arrays = {
                "t": result.t,
                "rotor": result.rotor,
                "bearing": result.bearing,
                "contact_force": result.contact_force,
            }
            if case.stations is None and case.system.rotor.spin != "constant":
                arrays["spin_speed"] = result.state[:, L.SPIN]
            if case.stations is not None:
                arrays["station_rotor"] = result.station_rotor
                arrays["station_bearing"] = result.station_bearing
                arrays["station_contact_force"] = result.station_force
                if getattr(result, "station_temperature", None) is not None:
                    arrays["station_temperature"] = result.station_temperature
                arrays.update(_speeds(case.stations.model.offsets(), result.state))
            elif case.system.bearing.race_inertia > 0:
                arrays["race_speed"] = result.state[:, L.RACE]
        return cls(result.name, attrs, arrays)


# Results files are written in HDF5 1.10's format (read by HDF5 1.10, of 2016, and later;
# h5py, h5netcdf and xarray read it): its superblock, object headers (which hold the
# attributes) and chunk indexes carry checksums, so damaged metadata fails to read instead
# of being misread, and a dataset of one chunk needs no B-tree. (Variable-length strings,
# the JSON and text attributes among them, live in the global heap, which has no checksum
# in any format version: a flip there can still read as other valid text.)
LIBVER = ("v110", "v110")

# Every dataset of a results file carries a Fletcher-32 checksum of each chunk (a dataset
# without chunks becomes one): raw data damaged after it was written then fails to read,
# one line naming the file, instead of reading as other numbers. HDF5 checks it on every
# read, at the cost of a sum over the bytes read (measured: see docs/guide/results-files.md).
CHECKSUMS = True


def create_dataset(parent: h5py.Group, name: str, data=None, **kw) -> h5py.Dataset:
    """``parent.create_dataset`` with the checksum (``CHECKSUMS``) where HDF5 allows one: a
    dataset with at least one element and no empty dimension."""
    shape = kw.get("shape", np.shape(data) if data is not None else ())
    if CHECKSUMS and len(shape) and all(shape):
        kw.setdefault("chunks", True)
        kw["fletcher32"] = True
    return parent.create_dataset(name, data=data, **kw)


def write_record(parent: h5py.Group, rec: CaseRecord) -> None:
    g = parent.create_group(rec.name)
    for key, value in rec.attrs.items():
        g.attrs[key] = value
    if not rec.arrays:
        return
    t = create_dataset(g, "t", data=rec.arrays["t"])
    t.make_scale("t")
    xy = create_dataset(g, "xy", data=np.array([b"x", b"y"]))
    xy.make_scale("xy")
    if "station_rotor" in rec.arrays:
        names = json.loads(rec.attrs["auxiliary_bearings"])
        stations = create_dataset(g, "station", data=np.array([n.encode() for n in names]))
        stations.make_scale("station")
    present = {**HISTORY, **{k: v for k, v in OPTIONAL_HISTORY.items() if k in rec.arrays}}
    for name, (units, long_name) in present.items():
        ds = (
            t
            if name == "t"
            else create_dataset(
                g,
                name,
                data=np.ascontiguousarray(rec.arrays[name]),
                compression="gzip",
                compression_opts=4,
                shuffle=True,
            )
        )
        ds.attrs["units"] = units
        ds.attrs["long_name"] = long_name
        if name != "t":
            ds.dims[0].attach_scale(t)
            if name.startswith("station_"):  # (t, station[, xy or body])
                ds.dims[1].attach_scale(stations)
                if name == "station_temperature":
                    ds.dims[2].attach_scale(_bodies(g))
                elif ds.ndim == 3:
                    ds.dims[2].attach_scale(xy)
            elif ds.ndim == 2:
                ds.dims[1].attach_scale(xy)


def _speeds(off, state: np.ndarray) -> dict:
    """A rotor description's spin speed and each bearing's race speed, where they are
    states (``station_layout.O_TH``, ``O_RACE``)."""
    from auxbear.kernel import station_layout as SL

    out = {}
    if off[SL.O_TH] >= 0:
        out["spin_speed"] = state[:, off[SL.O_TH] + 1]
    if off[SL.O_RACE] >= 0:
        out["station_race_speed"] = state[:, off[SL.O_RACE] : off[SL.O_RACE] + off[SL.O_NA]]
    return out


def _bodies(g: h5py.Group) -> h5py.Dataset:
    """The "body" scale of a thermal network's temperatures (``rotors.thermal.NODES``)."""
    from auxbear.rotors.thermal import NODES

    body = create_dataset(g, "body", data=np.array([n.encode() for n in NODES]))
    body.make_scale("body")
    return body


def copy_cases(h5: h5py.File, records: list[CaseRecord]) -> None:
    """Write ``records`` (in order) under ``/cases``."""
    cases = h5.create_group("cases", track_order=True)
    for rec in records:
        write_record(cases, rec)


# --- reading -------------------------------------------------------------------------------
# What a read of a damaged file raises: h5py's errors (OSError, RuntimeError, KeyError, and
# AttributeError where a link no longer resolves and reads as None), and what damaged
# contents raise in the code that reads them: JSON or UTF-8 that does not decode
# (ValueError), a class code past the end of the class list (IndexError), a value of the
# wrong type (TypeError), a dimension that asks for too much memory (MemoryError), a study
# (study_yaml) that no longer parses (yaml.YAMLError), ...
DAMAGED = (OSError, RuntimeError, KeyError, AttributeError, ValueError, TypeError, IndexError,
           MemoryError, OverflowError, ZeroDivisionError, yaml.YAMLError)  # fmt: skip


def damaged_error(path, exc: BaseException) -> StudyError:
    """The one-line error for a results file that is damaged: ``exc`` says how."""
    text = str(exc).strip(" '\"")
    why = text.splitlines()[0] if text else type(exc).__name__
    if not isinstance(exc, (OSError, RuntimeError, KeyError)):  # not the HDF5 library's words
        why = f"{type(exc).__name__}: {why}"
    if len(why) > 200:
        why = why[:200] + "..."
    return StudyError(
        f"{path}: damaged or incomplete results file ({why}); rerun the command that wrote it"
    )


class ResultsFile(h5py.File):
    """An auxbear results file opened for reading. A read that fails inside its ``with``
    block (a file truncated or damaged after it was written, or one without the layout
    auxbear writes) becomes one ``StudyError`` naming the file, not a traceback."""

    def __exit__(self, exc_type, exc, tb):
        super().__exit__(exc_type, exc, tb)
        if exc_type is not None and issubclass(exc_type, BrokenPipeError):
            return False  # the reader went away (show ... | head): not the file's fault
        if exc_type is not None and issubclass(exc_type, DAMAGED):
            raise damaged_error(self.path, exc) from None
        return False


def open_results(path: str | Path) -> ResultsFile:
    """Open an auxbear results file for reading, after checking in a child process that
    its structure reads (``guarded.check_readable``: damage that would hang or crash the
    HDF5 library ends there). Raises ``StudyError`` in one line for a missing, damaged or
    foreign file."""
    from auxbear.store.guarded import ReadError, check_readable

    path = Path(path)
    if not path.exists():
        raise StudyError(f"{path}: no such file; check the path")
    if path.is_dir():
        raise StudyError(f"{path}: a folder, not a results file; check the path")
    not_hdf5 = f"{path}: not a readable HDF5 file (truncated, damaged, or not an auxbear result)"
    try:
        check_readable(path)
    except ReadError as e:
        if not e.opens:
            raise StudyError(not_hdf5) from None
        raise damaged_error(path, OSError(e.reason)) from None
    except OSError as e:  # the file itself could not be read (permissions, I/O)
        raise StudyError(f"{path}: cannot be read ({e.strerror or e})") from None
    try:
        h5 = ResultsFile(path, "r")
    except OSError:
        raise StudyError(not_hdf5) from None
    h5.path = path
    try:
        kind = h5.attrs.get("file_kind")
    except DAMAGED as e:
        h5.close()
        raise damaged_error(path, e) from None
    if kind is None:
        h5.close()
        raise StudyError(f"{path}: HDF5 file without auxbear metadata; not an auxbear result")
    return h5


def plain(value):
    """An HDF5 attribute value as plain JSON-able Python (NaN and infinities -> None: JSON
    has neither)."""
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value


def record_dict(name: str, attrs, extra: dict | None = None) -> dict:
    """One case as ``show --json`` prints it."""
    rec = {"case": name}
    for key in METRIC_UNITS:
        if key in attrs:
            rec[key] = plain(attrs[key])
    if "auxiliary_bearings" in attrs:  # a rotor description: each bearing's metrics too
        names = json.loads(attrs["auxiliary_bearings"])
        rec["auxiliary_bearings"] = names
        rec.update({k: plain(attrs[k]) for k in STATION_METRIC_UNITS if k in attrs})
        for key in attrs:
            if key.split(".", 1)[0] in names and "." in key:
                rec[key] = plain(attrs[key])
    rec["parameters"] = json.loads(attrs.get("swept", "{}"))
    rec.update(extra or {})
    return rec


def case_records(h5: h5py.File) -> list[dict]:
    """One dict per case of a run file, in study order."""
    groups = sorted(h5["cases"].items(), key=lambda item: int(item[1].attrs.get("index", 0)))
    return [record_dict(name, g.attrs) for name, g in groups]


def file_info(h5: h5py.File) -> dict:
    return {k: plain(v) for k, v in h5.attrs.items() if k != "study_yaml"}
