"""Where trajectories leaving an unstable orbit go, computed once per orbit.

A trajectory that settles near an unstable rub orbit leaves it along the orbit's unstable
manifold. Near the orbit that manifold is linear: the deviation's component along the
leading Floquet vector v is c, and after k periods it is mu^k c. For a complex pair
(Figure 4's rub: 1.0125 +- 0.0068i) the deviation turns by arg(mu) per period, so where the
trajectory goes depends only on the phase arg(mu^k c) at the moment |mu^k c| = EPSILON.

So once per orbit, N_PHASES samples start at orbit + EPSILON (e^{i psi} v + conj), for
psi around the circle (for a real mu > 1: +v and -v), and are integrated on to where they
end (``asymptotic.follow``). A trajectory near the orbit then needs no integration: with
k = ln(EPSILON / |c|) / ln|mu| periods (negative when it is already further out), its
destination is that of the samples on either side of its phase, and its last contact
t0 + k T + the samples' time after their start, interpolated in phase. It is used only
where both neighbouring samples agree, neither is unresolved, |c| is below ESCAPE_RADIUS
and mu is not real and negative; otherwise the trajectory is integrated on by itself.

The manifold is that of the canonical orbit (``orbit_cache``: solved in the frame where
t0 is t = 0 from a rounded start, whichever trajectory met it first), and it is cached by
the system and that rounded start, so it does not depend on which trajectory, worker or
process met it. A map or a sample builds each once, in its parent, with the samples of
every new orbit integrated over the workers together (``build_all`` with the runner's
``follow_all``; ``execution.batches.run_batch``). ``tests/test_manifold.py`` checks
predictions against integrating each trajectory on.

The cache is bounded: it keeps the MAX_MANIFOLDS orbits used last (the least recently used
goes first; about 2 kB each). A map over a system parameter meets one orbit per system, so
an unbounded cache grew with the map. A manifold is a function of its key, so one evicted
and met again is built again to the same bits: the numbers do not depend on the cache's
size or history (``tests/test_bounded_caches.py``). A miss costs a build (its N_PHASES
samples followed to where they end: seconds), hence a bound that a map rarely reaches: a map's
cells run level by level, and each level meets each of its systems again.
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict

import numpy as np

from auxbear.attractors import orbit_cache
from auxbear.attractors.floquet import ESCAPE_RADIUS

# The samples: the fewest that give every rub end within 0.2 s of brute force on the 183
# transient rubs of the 72 x 10 map (``python -m benchmarks.manifold_samples``: 16 at 0.03
# give 0.17 s, 95 % within 0.09 s; 12 at 0.01, as before, 0.19 s and 0.11 s at the same cost)
EPSILON = 0.03  # [state scales]: where the samples start, inside the linear region (0.1)
N_PHASES = 16  # samples around a complex pair's phase circle
MAX_MANIFOLDS = 1024  # orbits a process keeps (LRU); about 2 kB each, so about 2 MB at most
# (system key, periods, rounded fed-back states) -> Manifold or None, least recently used first
_CACHE: OrderedDict = OrderedDict()


@dataclasses.dataclass(frozen=True)
class Manifold:
    state: np.ndarray  # the canonical orbit's state (at t = 0 of the shifted frame)
    scales: np.ndarray
    mu: complex  # leading multiplier
    period: float
    phases: np.ndarray  # (n,) sample phases [rad]; for a real mu: 0 (+v) and pi (-v)
    destinations: tuple  # (n,) where each sample ends
    times: np.ndarray  # (n,) its last contact after its start [s] (nan unless recovered)


@dataclasses.dataclass(frozen=True)
class _Plan:
    """A manifold to build: its canonical orbit and where its samples start."""

    canon: object  # the canonical PeriodicOrbit (frame: t0 = 0)
    frame: object  # the case seen from the orbit's t0 (``periodic.shifted``)
    phases: np.ndarray
    starts: list  # the samples' states at t = 0 of ``frame``


def _orbit_key(case, orbit) -> tuple:
    """The cache key of ``orbit``: the system, the map's periods and its canonical grid
    point (``orbit_cache.grid_point``)."""
    return orbit_cache.system_key(case), int(orbit.system.periods), orbit_cache.grid_point(orbit)


def _plan(case, orbit) -> _Plan | None:
    """The samples of ``orbit``'s manifold, or None where the manifold does not apply. The
    orbit is its own system's (``orbit.system.case``: a supervised rub's with the supervisors
    as they stood, not deciding); the samples go on as ``case`` (the supervisors live)."""
    from auxbear.attractors.periodic import shifted

    canon = orbit_cache.canonical(orbit.system.case, orbit)
    if not canon.converged or canon.floquet is None or canon.floquet.stable:
        return None
    fl = canon.floquet
    mu = fl.leading
    if abs(mu.imag) < 1e-12 and mu.real < 0:
        return None  # a flip: the deviation's sign alternates; integrate instead
    v = fl.right
    complex_pair = abs(mu.imag) > 1e-12
    if complex_pair:
        phases = np.linspace(0, 2 * np.pi, N_PHASES, endpoint=False)
        kicks = [2 * EPSILON * (np.exp(1j * psi) * v).real for psi in phases]
    else:
        phases = np.array([0, np.pi])
        kicks = [EPSILON * v.real, -EPSILON * v.real]
    scales = canon.system.scales
    starts = [canon.state + d * scales for d in kicks]
    return _Plan(canon, shifted(case, orbit.t0), phases, starts)


def _assemble(plan: _Plan, ends: list) -> Manifold:
    ps = plan.canon.system
    dests = tuple(dest for dest, _, _ in ends)
    times = np.array([after for _, after, _ in ends])
    return Manifold(
        plan.canon.state, ps.scales, plan.canon.floquet.leading, ps.period, plan.phases,
        dests, times,
    )  # fmt: skip


def _store(key, m: Manifold | None) -> None:
    _CACHE[key] = m
    while len(_CACHE) > max(MAX_MANIFOLDS, 1):
        _CACHE.popitem(last=False)  # the least recently used


def build_all(pairs, follow_all) -> None:
    """Build and cache the manifold of every ``(case, orbit)`` not cached yet, each orbit
    once. ``follow_all(items)`` takes a list of ``(case, y, t0)`` to a list of
    ``asymptotic.follow`` results in order: every new orbit's samples go in one call, so a
    pool integrates them side by side."""
    plans = {}
    for case, orbit in pairs:
        key = _orbit_key(case, orbit)
        if key not in _CACHE and key not in plans:
            plans[key] = _plan(case, orbit)
    items = [(p.frame, y, 0.0) for p in plans.values() if p is not None for y in p.starts]
    ends = iter(follow_all(items) if items else [])
    for key, p in plans.items():
        _store(key, None if p is None else _assemble(p, [next(ends) for _ in p.starts]))


def manifold_for(case, orbit, follow_all) -> Manifold | None:
    """The manifold of the orbit ``orbit`` of ``case``, built on first use and cached; None
    (cached too, so not tried again) where it does not apply. The cache keeps the
    MAX_MANIFOLDS orbits used last (module docstring)."""
    key = _orbit_key(case, orbit)
    if key not in _CACHE:
        build_all([(case, orbit)], follow_all)
    _CACHE.move_to_end(key)
    return _CACHE[key]


def leading_deviation(check) -> complex:
    """The trajectory's deviation from its orbit along the leading Floquet vector."""
    orbit = check.orbit
    return orbit.floquet.deviation(orbit.scaled_deviation(check.start))


def applies(check) -> bool:
    """Whether the trajectory is near enough its orbit for the manifold to say where it goes."""
    return 0.0 < abs(leading_deviation(check)) < ESCAPE_RADIUS


def predict(case, check, follow_all) -> tuple[str, float] | None:
    """``(destination, last contact after the check's t0 [s])`` of the trajectory in
    ``check`` from its orbit's manifold, or None where the prediction does not apply.
    ``follow_all`` (``build_all``) takes the samples to where they end: passed in, so that
    this module does not import the one that imports it, and so that a map's parent can
    spread them over its workers."""
    if not applies(check):
        return None
    m = manifold_for(case, check.orbit, follow_all)
    if m is None:
        return None
    c = leading_deviation(check)
    k = math.log(EPSILON / abs(c)) / math.log(abs(m.mu))  # periods until |c| = EPSILON
    n = len(m.phases)
    if n == 2:  # real mu: the side is the sign of c
        i = j = 0 if c.real > 0 else 1
        w = 0.0
    else:
        psi = (math.atan2(c.imag, c.real) + k * math.atan2(m.mu.imag, m.mu.real)) % (2 * np.pi)
        x = psi / (2 * np.pi) * n
        i, w = int(x) % n, x - int(x)
        j = (i + 1) % n
    if m.destinations[i] != m.destinations[j] or m.destinations[i] == "unresolved":
        return None
    after = (1 - w) * m.times[i] + w * m.times[j]
    return m.destinations[i], k * m.period + after
