"""HDF5 results files: layout, writing (atomically) and reading.

Layout of a run file (``file_kind = "run"``)::

    /                       attrs: file_kind, format_version, study_name, study_yaml,
                                   auxbear_version, git_commit, created_utc, ...
    /cases/<case>/t             (N,)   [s]   time of each saved row (dimension scale "t")
    /cases/<case>/xy            (2,)         coordinate labels "x", "y" (dimension scale)
    /cases/<case>/rotor         (N, 2) [m]   rotor centre x_r, y_r
    /cases/<case>/bearing       (N, 2) [m]   auxiliary bearing centre x_b, y_b
    /cases/<case>/contact_force (N,)   [N]   normal contact force f_c
                            attrs: the metrics (``auxbear.metrics.METRIC_UNITS``), ``units``
                                   (JSON: metric -> unit), ``parameters`` (JSON: the fully
                                   resolved system, SI, with derived constants), ``swept``
                                   (JSON: study path -> value), ``definition`` (JSON: the case)

Every dataset carries a ``units`` attribute. Each case group opens as an xarray Dataset with
``xarray.open_dataset(path, engine="h5netcdf", group="cases/<case>")``.

A file is written to ``<out>.partial`` and renamed into place only when complete, so a
results file that exists is never half-written.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import h5py
import numpy as np

from auxbear.errors import StudyError
from auxbear.metrics import METRIC_UNITS

FORMAT_VERSION = 1


def _json(obj) -> str:
    return json.dumps(obj, sort_keys=True, allow_nan=True)


def resolved_parameters(system) -> dict:
    """The system as nested SI values plus the derived constants (for the record)."""
    out = system.model_dump(mode="json")
    out["derived"] = {
        "magnetic_bearing": dataclasses.asdict(system.gains()),
        "hertz": dataclasses.asdict(system.hertz()),
        "unbalance_force": system.unbalance_force,
    }
    return out


class RunWriter:
    """Writes one run file. Use as a context manager; ``commit()`` renames it into place."""

    def __init__(self, path: str | Path, root_attrs: dict, overwrite: bool = False):
        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise StudyError(f"{self.path}: output exists; choose another -o or pass --force")
        if not self.path.parent.exists():
            raise StudyError(f"{self.path.parent}: output directory does not exist; create it")
        self.partial = self.path.with_name(self.path.name + ".partial")
        try:
            self.h5 = h5py.File(self.partial, "w")
        except OSError as e:
            raise StudyError(f"{self.partial}: cannot write ({e})") from None
        for key, value in root_attrs.items():
            self.h5.attrs[key] = value
        self.h5.attrs["format_version"] = FORMAT_VERSION
        self.cases = self.h5.create_group("cases")
        self.committed = False

    def add(self, case, result) -> None:
        g = self.cases.create_group(result.name)
        t = g.create_dataset("t", data=result.t)
        t.attrs["units"] = "s"
        t.attrs["long_name"] = "time"
        t.make_scale("t")
        xy = g.create_dataset("xy", data=np.array([b"x", b"y"]))
        xy.make_scale("xy")
        for name, data, units, long_name in (
            ("rotor", result.rotor, "m", "rotor centre"),
            ("bearing", result.bearing, "m", "auxiliary bearing centre"),
            ("contact_force", result.contact_force, "N", "normal contact force"),
        ):
            ds = g.create_dataset(
                name,
                data=np.ascontiguousarray(data),
                compression="gzip",
                compression_opts=4,
                shuffle=True,
            )
            ds.attrs["units"] = units
            ds.attrs["long_name"] = long_name
            ds.dims[0].attach_scale(t)
            if data.ndim == 2:
                ds.dims[1].attach_scale(xy)
        for key, value in result.metrics.items():
            g.attrs[key] = value
        g.attrs["index"] = case.index
        g.attrs["units"] = _json(METRIC_UNITS)
        g.attrs["parameters"] = _json(resolved_parameters(case.system))
        g.attrs["swept"] = _json(case.swept)
        g.attrs["definition"] = _json(case.definition)
        g.attrs["integration"] = _json(
            {
                "method": "rk4",
                "dt": case.dt,
                "t_end": case.t_end,
                "save_every": case.save_every,
                "final_window_start": case.window_start,
            }
        )

    def commit(self) -> None:
        self.h5.close()
        os.replace(self.partial, self.path)
        self.committed = True

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if not self.committed:
            self.h5.close()
            self.partial.unlink(missing_ok=True)
        return False


# --- reading -------------------------------------------------------------------------------
def open_results(path: str | Path) -> h5py.File:
    path = Path(path)
    if not path.exists():
        raise StudyError(f"{path}: no such file; check the path")
    try:
        h5 = h5py.File(path, "r")
    except OSError:
        raise StudyError(f"{path}: not a readable HDF5 file (is it an auxbear result?)") from None
    if "file_kind" not in h5.attrs:
        h5.close()
        raise StudyError(f"{path}: HDF5 file without auxbear metadata; not an auxbear result")
    return h5


def _plain(value):
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return None if math.isnan(v) else v
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, bytes):
        return value.decode()
    return value


def case_records(h5: h5py.File) -> list[dict]:
    """One dict per case: ``case``, the metrics, and ``parameters`` (swept path -> value)."""
    records = []
    groups = sorted(h5["cases"].items(), key=lambda item: int(item[1].attrs.get("index", 0)))
    for name, g in groups:
        rec = {"case": name}
        for key in METRIC_UNITS:
            if key in g.attrs:
                rec[key] = _plain(g.attrs[key])
        rec["parameters"] = json.loads(g.attrs.get("swept", "{}"))
        records.append(rec)
    return records


def file_info(h5: h5py.File) -> dict:
    return {k: _plain(v) for k, v in h5.attrs.items() if k != "study_yaml"}
