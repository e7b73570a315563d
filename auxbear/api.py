"""The Python interface: studies, runs and maps from a notebook or a script.

>>> import auxbear
>>> study = auxbear.load_study("studies/paper-fig4.yaml")
>>> results = auxbear.run(study)                   # in memory; output="fig4.h5" to keep a file
>>> results["beta+135"].metrics["outcome"]
'transient_rub'
>>> ds = results.to_xarray()                       # cases along "case", histories over time

Everything here goes through the same pipeline as the command line (``auxbear run``,
``auxbear map``): the same validation, the same results, the same HDF5 files. A run without
``output`` writes its file in a temporary folder, reads it back and deletes it, so an
in-memory result is exactly what the file would hold.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auxbear.errors import StudyError
from auxbear.execution.progress import SILENT, Progress
from auxbear.study import LoadedStudy

__all__ = [
    "CaseData",
    "MapResults",
    "Results",
    "SampleResults",
    "load_study",
    "open_results",
    "run",
    "run_map",
    "run_sample",
]


def load_study(source) -> LoadedStudy:
    """Load and validate a study.

    Parameters
    ----------
    source : str, pathlib.Path, mapping or LoadedStudy
        A path to a study YAML file; a mapping with the study's contents (as the YAML would
        parse); or the YAML text itself (any string with a line break or a ``:`` that is
        not an existing file).

    Returns
    -------
    LoadedStudy
        The validated study. ``.cases()`` expands it into the resolved cases that run.

    Raises
    ------
    auxbear.errors.StudyError
        The study is malformed, names an unknown key, or asks for something impossible; the
        message names the problem and how to fix it.
    """
    from auxbear.study import load_study as load_path
    from auxbear.study import load_study_text

    if isinstance(source, LoadedStudy):
        return source
    if isinstance(source, Mapping):
        import yaml

        try:
            text = yaml.safe_dump(json.loads(json.dumps(source)), sort_keys=False)
        except (TypeError, ValueError) as e:
            raise StudyError(
                f"study mapping: not plain data ({e}); use numbers, strings, lists"
            ) from None
        return load_study_text(text, "<mapping>")
    if isinstance(source, Path):
        return load_path(source)
    if isinstance(source, str):
        looks_like_text = "\n" in source or ":" in source
        if looks_like_text and not _is_file(source):
            return load_study_text(source, "<text>")
        return load_path(source)
    raise StudyError(
        f"load_study: give a path, a mapping or YAML text, not {type(source).__name__}"
    )


def _is_file(source: str) -> bool:
    try:
        return Path(source).exists()
    except OSError:  # a name too long for the filesystem: YAML text, not a path
        return False


def run(
    study,
    workers: int | None = None,
    output=None,
    force: bool = False,
    resume: bool = False,
    cluster: str | None = None,
    progress: Progress = SILENT,
) -> Results:
    """Run every case of a study.

    Parameters
    ----------
    study : path, mapping, YAML text or LoadedStudy
        Anything ``load_study`` accepts.
    workers : int, optional
        Worker processes; default: every core this process may use.
    output : str or pathlib.Path, optional
        HDF5 file to write (kept). Default: none; the results are returned in memory.
    force, resume : bool
        Overwrite an existing ``output``; finish an interrupted run of it.
    cluster : str, optional
        A Dask scheduler address (``tcp://host:8786``) or ``local:N``.
    progress : auxbear.execution.progress.Progress, optional
        Receives progress and notes (a compile of the kernel); silent by default.

    Returns
    -------
    Results
        Every case's metrics and history, in study order.
    """
    from auxbear.execution.checkpoint import AlreadyComplete
    from auxbear.execution.pipeline import run_study

    loaded = load_study(study)
    with _output(output, force) as (path, force):
        try:
            run_study(loaded, path, workers, force, progress, resume, cluster)
        except AlreadyComplete:  # resume of a finished file: its results
            pass
        return open_results(path, in_memory=output is None)


def run_map(
    axes: Mapping[str, Sequence[float]],
    base=None,
    case: str | None = None,
    output=None,
    workers: int | None = None,
    refine: int | None = None,
    keep_histories: bool = False,
    force: bool = False,
    resume: bool = False,
    cluster: str | None = None,
    progress: Progress = SILENT,
    **integration,
) -> MapResults:
    """A basin-of-attraction map over one or two study paths.

    Parameters
    ----------
    axes : mapping of str to sequence of float
        Study path to its values, e.g. ``{"initial.beta_deg": np.arange(-180, 180, 5),
        "initial.V": np.linspace(0.05, 0.5, 10)}``. Order sets the grid's dimensions.
    base : path, mapping, YAML text or LoadedStudy, optional
        The study whose case is varied. Default: Table 1 with eq. 15's disturbance, the
        validated fast path (``auto``, sampling every 2e-5 s, early exit), t_end 0.2 s.
    case : str, optional
        Which case of ``base``; default its first.
    output : str or pathlib.Path, optional
        HDF5 map file to write; default: none, returned in memory.
    workers : int, optional
        Worker processes; default every available core.
    refine : int, optional
        Boundary refinement levels: the coarse grid every ``2**refine`` points, refined
        where classes disagree; 0 simulates every point. Default: from the grid size (at
        least 2, and a coarse grid of at most about 2500 points).
    keep_histories : bool
        Store every simulated trajectory (under ``cases``).
    force, resume, cluster, progress
        As for ``run``.
    **integration
        Overrides of the base study's integration settings: ``method``, ``dt``, ``rtol``,
        ``t_end``, ``early_exit``, ``horizon``.

    Returns
    -------
    MapResults
        The class grid, destinations, metric grids and class fractions.
    """
    from auxbear.execution.mapping import run_map as pipeline_map
    from auxbear.execution.maps import Axis, check_axes

    allowed = {"method", "dt", "rtol", "t_end", "early_exit", "horizon"}
    unknown = set(integration) - allowed
    if unknown:
        raise StudyError(
            f"run_map: unknown integration override(s) {sorted(unknown)}; use {sorted(allowed)}"
        )
    grid = [Axis(path, tuple(float(v) for v in values)) for path, values in axes.items()]
    check_axes(grid)
    loaded = load_study(base) if base is not None else None
    from auxbear.execution.checkpoint import AlreadyComplete

    with _output(output, force) as (path, force):
        try:
            pipeline_map(
                grid, path, loaded, case, workers, refine, keep_histories, force, resume,
                progress, cluster, integration,
            )  # fmt: skip
        except AlreadyComplete:
            pass
        return open_results(path, in_memory=output is None)


def run_sample(
    distributions: Mapping[str, str],
    n: int,
    base=None,
    case: str | None = None,
    output=None,
    workers: int | None = None,
    precision: float | None = None,
    confidence: float = 0.95,
    seed: int = 1,
    over: tuple[str, Sequence[float]] | None = None,
    success: Sequence[str] = ("no_contact", "recovered"),
    force: bool = False,
    resume: bool = False,
    progress: Progress = SILENT,
    **integration,
) -> SampleResults:
    """Monte Carlo basin stability: class fractions over random samples, with intervals.

    Parameters
    ----------
    distributions : mapping of str to str
        Study path to its distribution, ``"uniform:low:high"`` or ``"normal:mean:std"``.
    n : int
        The most samples to run (per value of ``over``).
    base, case, output, workers, force, resume, progress, **integration
        As for ``run_map``.
    precision : float, optional
        Stop once every class's interval half-width is at most this (checked between
        fixed batches of 64 samples, so the result does not depend on ``workers``).
    confidence : float
        Level of the Clopper-Pearson intervals.
    seed : int
        Seed of the generator that draws every sample up front.
    over : (str, sequence of float), optional
        A study path and its values: the same samples run at each value.
    success : sequence of str
        Classes that count as success (``SampleResults.success``).

    Returns
    -------
    SampleResults
    """
    from auxbear.execution.maps import Axis
    from auxbear.execution.montecarlo import Draws, parse_distribution
    from auxbear.execution.montecarlo import run_sample as pipeline

    dists = [parse_distribution(f"{p}={spec}") for p, spec in distributions.items()]
    draws = Draws.from_distributions(dists, n, seed)
    axis = Axis(over[0], tuple(float(v) for v in over[1])) if over is not None else None
    loaded = load_study(base) if base is not None else None
    from auxbear.execution.checkpoint import AlreadyComplete

    with _output(output, force) as (path, force):
        try:
            pipeline(draws, path, loaded, case, workers, precision, confidence, axis,
                     tuple(success), force=force, resume=resume, progress=progress,
                     integration=integration)  # fmt: skip
        except AlreadyComplete:
            pass
        return open_results(path, in_memory=output is None)


class SampleResults:
    """Monte Carlo basin stability (a sample file).

    Attributes
    ----------
    path : pathlib.Path or None
    attrs : dict
        Provenance, ``sampling`` (JSON: distributions, seed, count, over, precision) and
        ``integration`` (JSON: as it ran).
    samples : dict
        ``step`` (index into ``over``), each sampled study path, ``class`` (str) and the
        per-sample metrics, as numpy arrays in sample order.
    over : tuple or None
        ``(path, values)`` of the parameter the fractions follow.
    fraction, ci_low, ci_high : dict
        Class to an array over the ``over`` values (length 1 without one).
    n : numpy.ndarray
        Samples run at each value.
    success : tuple of numpy.ndarray
        ``(fraction, ci_low, ci_high)`` of the success classes, at each value.
    """

    def __init__(self, path, attrs, samples, over, fraction, ci_low, ci_high, n, success):
        self.path, self.attrs, self.samples, self.over = path, attrs, samples, over
        self.fraction, self.ci_low, self.ci_high = fraction, ci_low, ci_high
        self.n, self.success = n, success

    def __repr__(self) -> str:
        return f"<auxbear SampleResults: {int(self.n.sum())} samples, {len(self.n)} value(s)>"

    def to_xarray(self):
        """``fraction``, ``ci_low`` and ``ci_high`` over (``over`` path, ``class_name``);
        ``success_*`` over the ``over`` path; the samples along ``sample``."""
        import xarray as xr

        dim = self.over[0] if self.over else "estimate"
        names = list(self.fraction)
        data = {k: xr.Variable((dim, "class_name"), np.column_stack([getattr(self, k)[c] for c in names]))
                for k in ("fraction", "ci_low", "ci_high")}  # fmt: skip
        for i, k in enumerate(("success_fraction", "success_ci_low", "success_ci_high")):
            data[k] = xr.Variable(dim, self.success[i])
        data["n"] = xr.Variable(dim, self.n)
        for k, v in self.samples.items():
            data[f"sample_{k}"] = xr.Variable("sample", v)
        coords = {"class_name": names}
        if self.over:
            coords[dim] = np.asarray(self.over[1])
        attrs = {k: v for k, v in self.attrs.items() if isinstance(v, (str, int, float))}
        return xr.Dataset(data, coords=coords, attrs=attrs)


def _read_samples(h5, where, attrs) -> SampleResults:
    from auxbear.analysis.classify import CLASSES
    from auxbear.store.mapfile import checked_codes

    s, b = h5["samples"], h5["basin_stability"]
    samples = {k: s[k][()] for k in s}
    samples["class"] = np.array(CLASSES)[checked_codes(samples["class"], "class")]
    if "destination" in samples:  # -1 (none) reads as "", the last entry
        codes = checked_codes(samples["destination"], "destination", missing=True)
        samples["destination"] = np.array((*CLASSES, ""))[codes]
    names = [x.decode() for x in b["class_name"][()]]
    over = json.loads(h5.attrs["sampling"]).get("over")
    arrays = {
        k: {c: b[k][()][:, j] for j, c in enumerate(names)}
        for k in ("fraction", "ci_low", "ci_high")
    }
    success = tuple(b[k][()] for k in ("success_fraction", "success_ci_low", "success_ci_high"))
    return SampleResults(where, attrs, samples, (over["path"], over["values"]) if over else None,
                         arrays["fraction"], arrays["ci_low"], arrays["ci_high"], b["n"][()], success)  # fmt: skip


class _output:
    """The file a run writes: the caller's, or one in a temporary folder removed after."""

    def __init__(self, output, force: bool):
        self.output, self.force, self.tmp = output, force, None

    def __enter__(self):
        if self.output is not None:
            return Path(self.output), self.force
        self.tmp = tempfile.TemporaryDirectory(prefix="auxbear-")
        return Path(self.tmp.name) / "results.h5", True

    def __exit__(self, *exc):
        if self.tmp is not None:
            self.tmp.cleanup()
        return False


# --- results ----------------------------------------------------------------------------------
HISTORY_UNITS = {"t": "s", "rotor": "m", "bearing": "m", "contact_force": "N"}


@dataclass
class CaseData:
    """One case of a run: its metrics, how it was set up, and its saved history.

    Attributes
    ----------
    name : str
    metrics : dict
        Metric name to value (``units`` gives each unit; NaN where undefined).
    swept : dict
        Study path to value, for cases of a sweep.
    parameters : dict
        The fully resolved system, SI, with the derived constants under ``derived``.
    integration : dict
        The integration as it ran (method, dt, rtol, atol, early exit, horizon, ...).
    t, rotor, bearing, contact_force : numpy.ndarray
        Saved times [s] (N,), rotor and auxiliary bearing centres [m] (N, 2), contact
        force [N] (N,). Empty where histories were not kept.
    """

    name: str
    metrics: dict
    swept: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)
    integration: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    t: np.ndarray = field(default_factory=lambda: np.empty(0))
    rotor: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    bearing: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    contact_force: np.ndarray = field(default_factory=lambda: np.empty(0))


def _read_case(name: str, g) -> CaseData:
    from auxbear.analysis.metrics import METRIC_UNITS
    from auxbear.store.runfile import plain

    a = g.attrs
    metrics = {k: plain(a[k]) for k in METRIC_UNITS if k in a}
    metrics = {k: (np.nan if v is None else v) for k, v in metrics.items()}
    arrays = {k: g[k][()] for k in HISTORY_UNITS if k in g}
    rows = len(arrays.get("t", ()))
    for k, v in arrays.items():  # a damaged file: one line (open_h5), not to_xarray's error
        if v.shape != ((rows, 2) if k in ("rotor", "bearing") else (rows,)):
            raise ValueError(f"{g.name}/{k} has shape {v.shape}, beside {rows} times")
    return CaseData(
        name,
        metrics,
        json.loads(a.get("swept", "{}")),
        json.loads(a.get("parameters", "{}")),
        json.loads(a.get("integration", "{}")),
        json.loads(a.get("units", "{}")) or dict(METRIC_UNITS),
        **arrays,
    )


class Results:
    """A run's cases, in study order: ``results["name"]``, ``len``, iteration.

    Attributes
    ----------
    path : pathlib.Path or None
        The file read (None for an in-memory run, whose file is gone).
    attrs : dict
        How the file was produced: study name and YAML, auxbear version, git commit,
        ``format_version``, library versions, time written.
    cases : list of CaseData
    """

    def __init__(self, path, attrs: dict, cases: list[CaseData]):
        self.path, self.attrs, self.cases = path, attrs, cases
        self._by_name = {c.name: c for c in cases}

    def __len__(self) -> int:
        return len(self.cases)

    def __iter__(self):
        return iter(self.cases)

    def __getitem__(self, name: str) -> CaseData:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"no case {name!r}; cases: {list(self._by_name)}") from None

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.cases]

    def __repr__(self) -> str:
        return f"<auxbear Results: study {self.attrs.get('study_name')!r}, {len(self)} cases>"

    def to_xarray(self):
        """The run as one ``xarray.Dataset``.

        Returns
        -------
        xarray.Dataset
            Dimension ``case`` (coordinate: names, plus each swept study path), every metric
            a variable along ``case`` with its ``units``; the histories ``rotor`` and
            ``bearing`` over (``case``, ``time``, ``xy``) and ``contact_force`` over
            (``case``, ``time``), NaN after a case's last saved row. Where cases were saved
            on different time grids, the history dimension is ``sample`` and ``t`` a
            (``case``, ``sample``) variable instead. File provenance goes in ``attrs``.
        """
        import xarray as xr

        names = self.names
        coords = {"case": names, "xy": ["x", "y"]}
        for path in {p for c in self.cases for p in c.swept}:
            coords[path] = ("case", [c.swept.get(path, np.nan) for c in self.cases])
        data = {}
        units = self.cases[0].units if self.cases else {}
        for key in dict.fromkeys(k for c in self.cases for k in c.metrics):
            values = [c.metrics.get(key, np.nan) for c in self.cases]
            numeric = all(isinstance(v, (int, float, bool, np.number)) for v in values)
            arr = np.array(values, dtype=float if numeric else str)
            data[key] = xr.Variable("case", arr, {"units": units.get(key, "")})
        n = max((len(c.t) for c in self.cases), default=0)
        longest = max(self.cases, key=lambda c: len(c.t)).t if self.cases else np.empty(0)
        shared = all(np.array_equal(c.t, longest[: len(c.t)]) for c in self.cases)
        dim = "time" if shared else "sample"
        if shared:
            coords["time"] = xr.Variable("time", longest, {"units": "s"})
        else:
            data["t"] = xr.Variable(("case", "sample"), _padded(self.cases, "t", n), {"units": "s"})
        for key, long_name in (
            ("rotor", "rotor centre"),
            ("bearing", "auxiliary bearing centre"),
            ("contact_force", "normal contact force"),
        ):
            dims = ("case", dim, "xy") if key != "contact_force" else ("case", dim)
            data[key] = xr.Variable(
                dims,
                _padded(self.cases, key, n),
                {"units": HISTORY_UNITS[key], "long_name": long_name},
            )
        attrs = {k: v for k, v in self.attrs.items() if isinstance(v, (str, int, float))}
        return xr.Dataset(data, coords=coords, attrs=attrs)


def _padded(cases: list[CaseData], key: str, n: int) -> np.ndarray:
    first = getattr(cases[0], key) if cases else np.empty(0)
    out = np.full((len(cases), n, *first.shape[1:]), np.nan)
    for i, c in enumerate(cases):
        values = getattr(c, key)
        out[i, : len(values)] = values
    return out


class MapResults:
    """A basin map: the class grid over its axes, and what every simulated point measured.

    Attributes
    ----------
    path : pathlib.Path or None
    attrs : dict
        Provenance, as for ``Results``, plus ``integration`` (JSON: as it ran),
        ``refine_levels``, ``grid_count`` and ``simulated_count``.
    axes : dict
        Study path to its values (numpy arrays), in grid order.
    classes : numpy.ndarray of str
        The class of every grid point (filled by refinement where not simulated).
    destination : numpy.ndarray of str or None
        Where each trajectory ends up (asymptotic horizon; "" for a cell without one, such
        as a rub whose supervisor would switch), or None.
    simulated : numpy.ndarray of bool
    grids : dict
        Metric name to its float grid (NaN where not simulated).
    fractions : dict
        Class to ``(fraction, standard error)`` over the grid.
    destination_fractions : dict or None
        The same for where trajectories end up (asymptotic horizon).
    cases : Results or None
        The simulated trajectories, where the map kept histories.
    """

    def __init__(self, path, attrs, axes, classes, destination, simulated, grids, units,
                 fractions, destination_fractions, cases):  # fmt: skip
        self.path, self.attrs, self.axes = path, attrs, axes
        self.classes, self.destination, self.simulated = classes, destination, simulated
        self.grids, self.units, self.fractions, self.cases = grids, units, fractions, cases
        self.destination_fractions = destination_fractions

    @property
    def integration(self) -> dict:
        return json.loads(self.attrs.get("integration", "{}"))

    def __repr__(self) -> str:
        shape = "x".join(str(len(v)) for v in self.axes.values())
        return (
            f"<auxbear MapResults: {shape} grid over {', '.join(self.axes)}, "
            f"{self.attrs.get('simulated_count')} simulated>"
        )

    def to_xarray(self):
        """The map as one ``xarray.Dataset``: dimensions named by the axes' study paths
        with their values as coordinates; ``class`` (and ``destination``) as string grids,
        ``simulated`` as booleans, each metric grid with its ``units``; class fractions and
        their standard errors over a ``class_name`` dimension; provenance in ``attrs``."""
        import xarray as xr

        dims = tuple(self.axes)
        data = {
            "class": xr.Variable(dims, self.classes),
            "simulated": xr.Variable(dims, self.simulated),
        }
        if self.destination is not None:
            data["destination"] = xr.Variable(dims, self.destination)
        for key, grid in self.grids.items():
            data[key] = xr.Variable(dims, grid, {"units": self.units.get(key, "")})
        names = list(self.fractions)
        data["class_fraction"] = xr.Variable("class_name", [self.fractions[n][0] for n in names])
        data["class_fraction_stderr"] = xr.Variable(
            "class_name", [self.fractions[n][1] for n in names]
        )
        if self.destination_fractions is not None:
            for i, suffix in ((0, ""), (1, "_stderr")):
                data[f"destination_fraction{suffix}"] = xr.Variable(
                    "class_name", [self.destination_fractions[n][i] for n in names]
                )
        coords = {path: values for path, values in self.axes.items()}
        coords["class_name"] = names
        attrs = {k: v for k, v in self.attrs.items() if isinstance(v, (str, int, float))}
        return xr.Dataset(data, coords=coords, attrs=attrs)


def open_results(path, in_memory: bool = False) -> Results | MapResults | SampleResults:
    """Read a run, map or sample file written by auxbear.

    Parameters
    ----------
    path : str or pathlib.Path
    in_memory : bool
        Forget the path (the file is about to be removed).

    Returns
    -------
    Results, MapResults or SampleResults
        By the file's ``file_kind``. Orbit and branch files open with h5py.

    Raises
    ------
    auxbear.errors.StudyError
        The file is missing, not HDF5, or not an auxbear results file.
    """
    from auxbear.analysis.classify import CLASSES
    from auxbear.analysis.metrics import METRIC_UNITS
    from auxbear.store.mapfile import GRID_METRICS, checked_codes
    from auxbear.store.runfile import file_info
    from auxbear.store.runfile import open_results as open_h5

    with open_h5(path) as h5:
        attrs = file_info(h5)
        attrs["study_yaml"] = h5.attrs.get("study_yaml", "")
        kind = attrs.get("file_kind")
        where = None if in_memory else Path(path)
        cases = None
        if "cases" in h5:
            groups = sorted(h5["cases"].items(), key=lambda kv: int(kv[1].attrs.get("index", 0)))
            cases = Results(where, attrs, [_read_case(name, g) for name, g in groups])
        if kind == "run":
            return cases if cases is not None else Results(where, attrs, [])
        if kind == "sample":
            return _read_samples(h5, where, attrs)
        if kind != "map":
            raise StudyError(
                f"{path}: a {kind!r} file; open_results reads run, map and sample files "
                "(orbit and branch files open with h5py)"
            )
        g = h5["map"]
        axes = {a["path"]: np.array(a["values"]) for a in json.loads(h5.attrs["axes"])}
        labels = np.array(CLASSES)
        classes = labels[checked_codes(g["class"][()], "class")]
        destination = None
        if "destination" in g:  # -1: no destination (a supervised or unresolved rub)
            codes = checked_codes(g["destination"][()], "destination", missing=True)
            destination = np.where(codes >= 0, labels[np.maximum(codes, 0)], "")
        names = [n.decode() for n in g["class_name"][()]]
        fractions = {
            n: (float(f), float(e))
            for n, f, e in zip(names, g["class_fraction"][()], g["class_fraction_stderr"][()],
                               strict=True)
        }  # fmt: skip
        if "destination_fraction" in g:
            fractions_at_end = {
                n: (float(f), float(e))
                for n, f, e in zip(names, g["destination_fraction"][()],
                                   g["destination_fraction_stderr"][()], strict=True)
            }  # fmt: skip
        else:
            fractions_at_end = None
        grids = {m: g[m][()] for m in GRID_METRICS if m in g}
        units = {m: METRIC_UNITS.get(m, "") for m in grids}
        shape = tuple(len(v) for v in axes.values())
        for name, grid in {"class": classes, "simulated": g["simulated"], **grids}.items():
            if grid.shape != shape:  # a damaged file: one line (open_h5), not to_xarray's error
                raise ValueError(f"map/{name} has shape {grid.shape}, its axes {shape}")
        return MapResults(
            where, attrs, axes, classes, destination, g["simulated"][()].astype(bool), grids,
            units, fractions, fractions_at_end, cases,
        )  # fmt: skip
