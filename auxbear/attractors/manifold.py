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

Workers compute the manifold of each orbit they meet once (a per-process cache). For the
same numbers with any worker count, the cached orbit does not depend on which trajectory met
it first: it is solved again in the frame where t0 is t = 0, from its state rounded to
ROUNDING state scales (``canonical_start``), and the cache is keyed by the system and that
rounded start (the states fed back). Two trajectories' orbits agree to about 1e-12 state
scales, so they round to the same start unless within that of a rounding boundary; there
each gets the manifold of its own rounded start. ``tests/test_manifold.py`` checks
predictions against integrating each trajectory on.

The cache is bounded: it keeps the MAX_MANIFOLDS orbits used last (the least recently used
goes first; about 2 kB each). A map over a system parameter meets one orbit per system, so
an unbounded cache grew with the map. A manifold is a function of its key, so one evicted
and met again is built again to the same bits: the numbers do not depend on the cache's
size or history (``tests/test_bounded_caches.py``). (Only the states that feed back nowhere
and are not zeroed, such as the PID integral at w_I = 0, come from the trajectory that
builds it, as they always did.) A miss costs a build (its 12 samples
followed to where they end: seconds), hence a bound that a map rarely reaches: a map's
cells run level by level, and each level meets each of its systems again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections import OrderedDict

import numpy as np

from auxbear.attractors.floquet import ESCAPE_RADIUS
from auxbear.kernel import layout as L

EPSILON = 0.01  # [state scales]: where the samples start, well inside the linear region
N_PHASES = 12  # samples around a complex pair's phase circle
ROUNDING = 1e-6  # [state scales]: the canonical orbit's start grid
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


def _key(case) -> str:
    h = hashlib.sha256()
    for a in (case.system.model_dump_json().encode(), case.mount, case.actuation, case.ctrl):
        h.update(a if isinstance(a, bytes) else np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def canonical_start(orbit) -> np.ndarray:
    """Where the canonical orbit is solved from: ``orbit``'s state on the ROUNDING grid (in
    its state scales), the angle and the work sums (fed back nowhere) at zero."""
    scales = orbit.system.scales
    start = np.round(orbit.state / scales / ROUNDING) * ROUNDING * scales
    start[[L.TH, L.W_FRIC, L.W_DAMP]] = 0.0
    return start


def _orbit_key(case, orbit) -> tuple:
    """The cache key of ``orbit``: the system, the map's periods and the grid point of
    ``canonical_start`` in the states fed back (integers, so -0.0 is 0)."""
    act, scales = orbit.system.active, orbit.system.scales
    grid = np.round(orbit.state[act] / scales[act] / ROUNDING).astype(np.int64)
    return _key(case), int(orbit.system.periods), grid.tobytes()


def _build(case, orbit, follow) -> Manifold | None:
    from auxbear.attractors.periodic import periodic_system, shifted
    from auxbear.attractors.shooting import find_orbit

    frame = shifted(case, orbit.t0)
    ps = periodic_system(frame, periods=orbit.system.periods, t_from=0.0)
    canon = find_orbit(ps, canonical_start(orbit), 0.0)
    if not canon.converged or canon.floquet is None or canon.floquet.stable:
        return None
    fl = canon.floquet
    mu = fl.leading
    if abs(mu.imag) < 1e-12 and mu.real < 0:
        return None  # a flip: the deviation's sign alternates; integrate instead
    v = fl.right
    complex_pair = abs(mu.imag) > 1e-12
    phases = (
        np.linspace(0, 2 * np.pi, N_PHASES, endpoint=False)
        if complex_pair
        else np.array([0, np.pi])
    )
    dests, times = [], []
    for psi in phases:
        d = (
            2 * EPSILON * (np.exp(1j * psi) * v).real
            if complex_pair
            else EPSILON * np.cos(psi) * v.real
        )
        dest, after, _ = follow(frame, canon.state + d * ps.scales, 0.0)
        dests.append(dest)
        times.append(after)
    return Manifold(canon.state, ps.scales, mu, ps.period, phases, tuple(dests), np.array(times))


def manifold_for(case, orbit, follow) -> Manifold | None:
    """The manifold of the orbit ``orbit`` of ``case``, built on first use and cached; None
    (cached too, so not tried again) where it does not apply. The cache keeps the
    MAX_MANIFOLDS orbits used last (module docstring)."""
    key = _orbit_key(case, orbit)
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    m = _build(case, orbit, follow)
    _CACHE[key] = m
    while len(_CACHE) > max(MAX_MANIFOLDS, 1):
        _CACHE.popitem(last=False)  # the least recently used
    return m


def predict(case, check, follow) -> tuple[str, float] | None:
    """``(destination, last contact after the check's t0 [s])`` of the trajectory in
    ``check`` from its orbit's manifold, or None where the prediction does not apply.
    ``follow(case, y, t0)`` (``asymptotic.follow``) takes a sample to where it ends: passed
    in, so that this module does not import the one that imports it."""
    orbit = check.orbit
    fl = orbit.floquet
    c = fl.deviation(orbit.scaled_deviation(check.start))
    if not 0.0 < abs(c) < ESCAPE_RADIUS:
        return None
    m = manifold_for(case, orbit, follow)
    if m is None:
        return None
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
