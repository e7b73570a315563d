"""Monte Carlo basin stability: class fractions of random disturbances with exact
(Clopper-Pearson) confidence intervals, sampled until a requested precision is reached.

Sampling is in fixed batches and the stopping rule is checked only between batches, so the
samples run, and hence the result, do not depend on how many workers ran them. Checking a
stopping rule after every batch (optional stopping) lowers an interval's coverage below its
nominal level; Clopper-Pearson intervals are conservative, which absorbs that here:
``tests/test_basin_stability.py`` measures the coverage of the whole sequential procedure.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.stats import beta

DEFAULT_BATCH = 64


def clopper_pearson_many(k, n: int, confidence: float) -> np.ndarray:
    """Exact (Clopper-Pearson) binomial intervals, (len(k), 2), for each of the counts
    ``k`` out of ``n``: the beta quantiles that ``scipy.stats.binomtest``'s ``"exact"``
    interval is, vectorised (the sequential rule evaluates them after every batch)."""
    k = np.asarray(k, dtype=float)
    if n == 0:
        return np.column_stack([np.zeros_like(k), np.ones_like(k)])
    a = (1 - confidence) / 2
    with np.errstate(invalid="ignore"):
        low = np.where(k > 0, beta.ppf(a, k, n - k + 1), 0.0)
        high = np.where(k < n, beta.ppf(1 - a, k + 1, n - k), 1.0)
    return np.column_stack([low, high])


def clopper_pearson(k: int, n: int, confidence: float) -> tuple[float, float]:
    """Exact binomial interval for k successes in n trials."""
    low, high = clopper_pearson_many([k], n, confidence)[0]
    return float(low), float(high)


@dataclass
class Estimate:
    """Counts per class after ``n`` samples, with their fractions and intervals."""

    counts: np.ndarray  # (n_classes,)
    n: int
    confidence: float

    @property
    def fraction(self) -> np.ndarray:
        return self.counts / max(self.n, 1)

    def intervals(self) -> np.ndarray:
        """(n_classes, 2): each class's interval [low, high]."""
        return clopper_pearson_many(self.counts, self.n, self.confidence)

    def half_width(self) -> float:
        """The widest half-interval over the classes (the precision reached)."""
        iv = self.intervals()
        return float(np.max(np.maximum(self.fraction - iv[:, 0], iv[:, 1] - self.fraction)))

    def group(self, codes) -> tuple[float, float, float]:
        """Fraction and interval of the union of classes ``codes`` (e.g. success)."""
        k = int(self.counts[list(codes)].sum())
        low, high = clopper_pearson(k, self.n, self.confidence)
        return k / max(self.n, 1), low, high


def sequential(classify: Callable[[np.ndarray], np.ndarray], n_max: int, n_classes: int,
               confidence: float = 0.95, precision: float | None = None,
               batch: int = DEFAULT_BATCH, done: np.ndarray | None = None):  # fmt: skip
    """Classify samples ``range(n_max)`` in batches of ``batch`` (``classify(indices) ->
    class codes``) until every class's half-interval is at most ``precision`` (None: run
    them all). ``done``: codes already known from a resumed run, reused in order. Returns
    ``(codes of the samples run, Estimate, reason)``."""
    codes = np.empty(0, dtype=np.int64)
    known = np.asarray(done if done is not None else [], dtype=np.int64)
    reason = "all samples"
    while len(codes) < n_max:
        idx = np.arange(len(codes), min(len(codes) + batch, n_max))
        have = idx[idx < len(known)]
        new = idx[idx >= len(known)]
        got = [known[have]] if len(have) else []
        if len(new):
            got.append(np.asarray(classify(new), dtype=np.int64))
        codes = np.concatenate([codes, *got])
        est = Estimate(np.bincount(codes, minlength=n_classes), len(codes), confidence)
        if precision is not None and est.half_width() <= precision:
            reason = f"precision {precision:g} reached"
            break
    est = Estimate(np.bincount(codes, minlength=n_classes), len(codes), confidence)
    return codes, est, reason
