"""Monte Carlo basin stability (``auxbear map --sample N``): random disturbances and
parameters drawn from distributions of study paths, run until a precision is reached, into
an HDF5 sample file (``store.samplefile``).

Every sample is drawn up front from one seeded generator and resolved (validated) before
anything runs, so a bad draw (a normal distribution reaching a negative stiffness) fails in
the first seconds, and the same seed gives the same samples on any number of workers. With
``over`` (a parameter and its values) the same samples run at each value (common random
numbers), so a fraction's change along the parameter is not sampling noise between values.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auxbear.analysis.basin_stability import DEFAULT_BATCH, sequential
from auxbear.analysis.classify import CLASS_CODES, CLASSES
from auxbear.errors import StudyError
from auxbear.execution.batches import (
    MANIFOLD_MIN_POINTS,
    keeps_the_system,
    run_batch,
    sharing_manifolds,
    storing,
)
from auxbear.execution.checkpoint import ResultSink
from auxbear.execution.maps import Axis
from auxbear.execution.pipeline import default_workers, identity, stopped_error
from auxbear.execution.plan import Plan
from auxbear.execution.progress import SILENT, Progress
from auxbear.paths import output_file, read_text
from auxbear.store.provenance import file_root
from auxbear.store.runfile import integration_record

SAMPLES_MAX_BYTES = 256 * 2**20  # about 10^7 samples of a few paths
MAX_SAMPLES = 10**7  # drawn up front: 80 MB a path

KINDS = {"uniform": ("low", "high"), "normal": ("mean", "std")}
MAX_SAMPLES = 10**6
DEFAULT_SUCCESS = ("no_contact", "recovered")


@dataclass(frozen=True)
class Distribution:
    """``path=uniform:low:high`` or ``path=normal:mean:std``."""

    path: str
    kind: str
    a: float
    b: float

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.kind == "uniform":
            return rng.uniform(self.a, self.b, n)
        return rng.normal(self.a, self.b, n)

    def as_dict(self) -> dict:
        names = KINDS[self.kind]
        return {"path": self.path, "kind": self.kind, names[0]: self.a, names[1]: self.b}


def parse_distribution(text: str) -> Distribution:
    path, eq, spec = text.partition("=")
    parts = spec.split(":")
    usage = "give PATH=uniform:low:high or PATH=normal:mean:std"
    if not eq or not path or len(parts) != 3 or parts[0] not in KINDS:
        raise StudyError(f"--dist '{text}': {usage}")
    try:
        a, b = float(parts[1]), float(parts[2])
    except ValueError:
        raise StudyError(
            f"--dist '{text}': '{parts[1]}' and '{parts[2]}' must be numbers"
        ) from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise StudyError(f"--dist '{text}': give finite numbers")
    if parts[0] == "uniform" and not a < b:
        raise StudyError(f"--dist '{text}': uniform needs low < high")
    if parts[0] == "normal" and not b > 0:
        raise StudyError(f"--dist '{text}': normal needs std > 0")
    return Distribution(path, parts[0], a, b)


@dataclass
class Draws:
    """The samples: one column of values per study path, and where they came from."""

    columns: dict[str, np.ndarray]
    source: list[dict]  # the distributions, or [{"file": ...}]
    seed: int | None

    @property
    def count(self) -> int:
        return len(next(iter(self.columns.values())))

    @classmethod
    def from_distributions(cls, dists: list[Distribution], n: int, seed: int) -> Draws:
        if not dists:
            raise StudyError("--sample needs at least one --dist PATH=... (or --samples-file)")
        if n > MAX_SAMPLES:
            raise StudyError(f"--sample {n:,}: at most {MAX_SAMPLES:,} samples (a 1 % interval "
                             "needs about 10^4); lower it, or set --precision")  # fmt: skip
        paths = [d.path for d in dists]
        if len(set(paths)) != len(paths):
            raise StudyError(f"--dist repeats a path: {paths}")
        rng = np.random.default_rng(seed)
        return cls({d.path: d.draw(rng, n) for d in dists}, [d.as_dict() for d in dists], seed)

    @classmethod
    def from_file(cls, path: Path, n: int | None) -> Draws:
        """A CSV file: a header of study paths, then one sample per row."""
        text = read_text(path, "--samples-file", max_bytes=SAMPLES_MAX_BYTES)
        try:
            rows = list(csv.reader(io.StringIO(text, newline="")))
        except csv.Error as e:
            raise StudyError(f"--samples-file {path}: not a CSV file ({e})") from None
        if len(rows) < 2:
            raise StudyError(
                f"--samples-file {path}: give a header of study paths and a row per sample"
            )
        header, body = [h.strip() for h in rows[0]], [r for r in rows[1:] if r]
        try:
            values = np.array([[float(v) for v in r] for r in body])
        except ValueError:
            raise StudyError(
                f"--samples-file {path}: every value after the header must be a number"
            ) from None
        if values.ndim != 2 or values.shape[1] != len(header):
            raise StudyError(f"--samples-file {path}: every row needs {len(header)} values")
        if not np.all(np.isfinite(values)):
            raise StudyError(f"--samples-file {path}: values must be finite")
        if n is not None:
            values = values[:n]
        return cls({h: values[:, k] for k, h in enumerate(header)}, [{"file": str(path)}], None)


class SampleSet:
    """The base case at each sample (and each value of ``over``), resolved on demand."""

    def __init__(self, loaded, case_name, draws: Draws, over: Axis | None):
        names = [c["name"] for c in loaded.raw["cases"]]
        if case_name is not None and case_name not in names:
            raise StudyError(f"--case {case_name}: no such case in the base study; cases: {names}")
        self.k = 0 if case_name is None else names.index(case_name)
        self.loaded, self.draws, self.over = loaded, draws, over
        self.base_raw = loaded.raw["cases"][self.k]
        self.steps = len(over.values) if over is not None else 1
        # samples over the disturbance alone share one system (at each value of ``over``)
        self.share_manifolds = draws.count >= MANIFOLD_MIN_POINTS and all(
            keeps_the_system(p) for p in draws.columns
        )

    def case_at(self, step: int, i: int):
        from auxbear.study import resolve_case, set_path

        raw = json.loads(json.dumps(self.base_raw))
        swept = {}
        if self.over is not None:
            swept[self.over.path] = self.over.values[step]
        swept.update({p: float(v[i]) for p, v in self.draws.columns.items()})
        for p, v in swept.items():
            set_path(raw, p, v)
        raw["name"] = f"{self.base_raw['name']}#{step}.{i}"
        case = resolve_case(self.loaded.study, raw, self.loaded.source, f"sample {i}", swept)
        case = dataclasses.replace(case, index=step * self.draws.count + i)
        case = sharing_manifolds(case, self.share_manifolds)
        return dataclasses.replace(case, save_every=case.n_steps)  # no history kept

    def validate(self):
        """Resolve every sample (at each end of ``over``): a bad draw fails before any run."""
        ends = sorted({0, self.steps - 1})
        for step in ends:
            for i in range(self.draws.count):
                self.case_at(step, i)
        return self.case_at(0, 0)


def plan_sample(draws: Draws, output, base=None, case_name=None, workers: int | None = None,
                precision: float | None = None, confidence: float = 0.95,
                over: Axis | None = None, success=DEFAULT_SUCCESS, batch: int = DEFAULT_BATCH,
                integration: dict | None = None) -> Plan:  # fmt: skip
    """What ``run_sample`` will do, decided and checked before anything is written: the
    options, the samples (every value resolved with the others), the output's path and the
    budget (refused where it cannot fit). ``Plan.grid`` is the ``SampleSet``."""
    from auxbear.execution import budget
    from auxbear.execution.mapping import base_study

    if not 0.5 <= confidence < 1:
        raise StudyError(f"--confidence {confidence:g}: give a level in [0.5, 1), e.g. 0.95")
    if precision is not None and not 0 < precision < 0.5:
        raise StudyError(f"--precision {precision:g}: give a half-width in (0, 0.5), e.g. 0.02")
    if not 1 <= draws.count <= MAX_SAMPLES:
        raise StudyError(f"--sample {draws.count}: give 1 to {MAX_SAMPLES:,} samples")
    unknown = [c for c in success if c not in CLASS_CODES]
    if unknown:
        raise StudyError(
            f"--success {','.join(unknown)}: not a class; classes: {', '.join(CLASSES)}"
        )
    workers = workers or default_workers()
    loaded = base_study(base, integration)
    samples = SampleSet(loaded, case_name, draws, over)
    first = samples.validate()
    out = output_file(output, "output")
    source = {"draws": draws.source, "seed": draws.seed, "count": draws.count,
              "over": None if over is None else {"path": over.path, "values": list(over.values)},
              "case": samples.base_raw["name"], "precision": precision,
              "confidence": confidence, "batch": batch}  # fmt: skip
    if draws.seed is None:  # values from a file: they define the study themselves
        source["values"] = {p: v.tolist() for p, v in draws.columns.items()}
    ident = identity("sample", loaded.raw, source)
    count = draws.count * samples.steps
    need = budget.estimate_map(first, count, min(batch, draws.count), workers, False)
    budget.check(need, workers, out)
    root = file_root("sample", loaded, base_case=samples.base_raw["name"],
                     sampling=json.dumps(source), success_classes=json.dumps(list(success)),
                     integration=json.dumps(integration_record(first)))  # fmt: skip
    return Plan("sample", loaded, [first], out, ident, root, need, workers, count,
                min(batch, draws.count) * samples.steps, grid=samples)  # fmt: skip


def run_sample(draws: Draws, output, base=None, case_name=None, workers: int | None = None,
               precision: float | None = None, confidence: float = 0.95, over: Axis | None = None,
               success=DEFAULT_SUCCESS, batch: int = DEFAULT_BATCH, force=False, resume=False,
               progress: Progress = SILENT, cluster: str | None = None,
               integration: dict | None = None) -> Path:  # fmt: skip
    """Class fractions of ``base``'s case over ``draws`` (basin stability), each with its
    Clopper-Pearson interval, at every value of ``over``; into the sample file ``output``."""
    from auxbear.execution.cluster import ClusterLost, make_runner
    from auxbear.execution.compile import ensure_compiled
    from auxbear.store.samplefile import write_samples

    plan = plan_sample(draws, output, base, case_name, workers, precision, confidence, over,
                       success, batch, integration)  # fmt: skip
    loaded, samples, first, workers = plan.loaded, plan.grid, plan.cases[0], plan.workers
    sink = ResultSink(plan.out, plan.identity, resume=resume, force=force)
    for line in sink.notes:
        progress.note(line)
    ensure_compiled(first, progress)
    progress.start(loaded.study.name, 0)
    runner = make_runner(workers, cluster, warm_case=first, parent_fds=(sink.lock_file.fileno(),))
    with sink, runner:
        records = {int(a["index"]): a for a in sink.done().values()}
        planned = 0
        steps = []
        try:
            for step in range(samples.steps):
                base_index = step * draws.count

                def classify(idx, step=step, base_index=base_index):
                    nonlocal planned
                    planned += len(idx)
                    progress.set_total(planned)
                    todo = [samples.case_at(step, int(i)) for i in idx
                            if base_index + int(i) not in records]  # fmt: skip
                    for _ in range(len(idx) - len(todo)):  # resumed: already done
                        progress.advance()
                    run_batch(runner, todo, storing(sink, records, progress))
                    return [CLASS_CODES[records[base_index + int(i)]["outcome"]] for i in idx]

                codes, est, reason = sequential(classify, draws.count, len(CLASSES),
                                                confidence, precision, batch)  # fmt: skip
                steps.append((len(codes), est, reason))
        except (KeyboardInterrupt, ClusterLost, MemoryError) as e:
            raise stopped_error(sink, len(records), planned, "planned samples", e) from None
        finally:
            progress.close()

        def assemble(h5, _entries):
            write_samples(h5, draws, over, steps, records, success)

        return sink.finish(assemble, plan.root)
