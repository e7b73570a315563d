"""One solved orbit per periodic system and process: the rubs that share a system are
checked against it, not each solved again.

Every rubbing cell of a beta x V map and every Monte Carlo sample over the disturbance
meets the same system and, mostly, the same rub orbit.
So ``orbit_near`` first looks for a cached orbit of the trajectory's system within
REUSE_RADIUS of the trajectory's state (its linear neighbourhood, ESCAPE_RADIUS, in the
states that feed back): found, that orbit is the check's orbit and nothing is solved. Else
the orbit is shot from the trajectory, and then solved once more, from its state rounded to
ROUNDING state scales in the frame where t0 is t = 0 (``canonical_start``): the canonical
orbit. That is what is cached and what every check reports, whichever cell met it first
and in whichever worker, so the numbers do not depend on the worker count. (Two trajectories'
orbits agree to about 1e-12 state scales, so they round to the same start unless within
that of a rounding boundary.) A check sees the canonical orbit from its own period boundary
t0, with its own values of the states that feed back nowhere (the angle, the work sums, an
unused integral), as a solve of its own would have returned them.

A system met for the first time borrows, for its first solve, the monodromy of the nearest
cached orbit (within REUSE_RADIUS) of the NEIGHBOURS systems used last: on a map over a
system parameter, a neighbouring cell's solved orbit (natural-parameter continuation).
Newton starts from the trajectory's own state, which is as near its orbit as the
neighbour's orbit is (measured on mount damping, w_I and speed axes), and updates the
borrowed Jacobian by Broyden's rule for as long as the steps halve (``shooting.find_orbit``); the
canonical solve is cold, so the orbit is the same bits either way
(``tests/test_orbit_cache.py``). Measured per new system: 21 % fewer RK4 steps along mount
damping, about as many along w_I, where the integral's rows of the monodromy change most.

The cache keeps the MAX_SYSTEMS systems used last, and at most MAX_ORBITS_PER_SYSTEM orbits
of each (least recently used first out). An orbit is a function of its key (the system and
the rounded start), so one evicted and met again is solved again to the same bits.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections import OrderedDict

import numpy as np

from auxbear.attractors.floquet import ESCAPE_RADIUS
from auxbear.attractors.periodic import periodic_system, shifted
from auxbear.attractors.shooting import PeriodicOrbit, find_orbit

REUSE_RADIUS = ESCAPE_RADIUS  # [state scales]: a cached orbit this near is the trajectory's
ROUNDING = 1e-6  # [state scales]: the canonical orbit's start grid
MAX_SYSTEMS = 256  # systems a process keeps orbits of (LRU); an orbit is about 5 kB
MAX_ORBITS_PER_SYSTEM = 4
NEIGHBOURS = 8  # systems used last whose orbits may lend a new system's solve its Jacobian
# system key -> OrderedDict(grid bytes -> canonical PeriodicOrbit), least recently used first
_CACHE: OrderedDict = OrderedDict()


def system_key(case) -> str:
    """What makes two cases one periodic system: the system, mount, actuation and control
    (a rotor description's, and each station's schedules, where it is one)."""
    h = hashlib.sha256()
    parts = [case.system.model_dump_json().encode(), case.mount, case.actuation, case.ctrl]
    st = case.stations
    if st is not None:
        parts += [st.model.system.model_dump_json().encode(), st.mounts, st.magnetic,
                  st.actuation, st.ctrl]  # fmt: skip
    for a in parts:
        h.update(a if isinstance(a, bytes) else np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def canonical_start(orbit: PeriodicOrbit) -> np.ndarray:
    """Where the canonical orbit is solved from: ``orbit``'s state on the ROUNDING grid (in
    its state scales), the angle and the work sums (fed back nowhere) at zero."""
    scales = orbit.system.scales
    start = np.round(orbit.state / scales / ROUNDING) * ROUNDING * scales
    start[orbit.system.model.unfed] = 0.0
    return start


def grid_point(orbit: PeriodicOrbit) -> bytes:
    """``canonical_start``'s grid point in the states fed back (integers, so -0.0 is 0)."""
    act, scales = orbit.system.active, orbit.system.scales
    return np.round(orbit.state[act] / scales[act] / ROUNDING).astype(np.int64).tobytes()


def _orbits_of(case, ps) -> OrderedDict:
    key = (system_key(case), ps.periods, ps.n_steps)
    orbits = _CACHE.setdefault(key, OrderedDict())
    _CACHE.move_to_end(key)
    while len(_CACHE) > max(MAX_SYSTEMS, 1):
        _CACHE.popitem(last=False)
    return orbits


def canonical(case, orbit: PeriodicOrbit) -> PeriodicOrbit:
    """The canonical orbit of ``orbit`` (a converged orbit of ``case``), from the cache or
    solved once and cached; in the frame where it is met at t = 0."""
    orbits = _orbits_of(case, orbit.system)
    grid = grid_point(orbit)
    if grid in orbits:
        orbits.move_to_end(grid)
        return orbits[grid]
    frame = shifted(case, orbit.t0)
    ps = periodic_system(frame, periods=orbit.system.periods, max_dt=orbit.system.max_dt)
    canon = find_orbit(ps, canonical_start(orbit), 0.0)
    if canon.converged:
        orbits[grid] = canon
        while len(orbits) > max(MAX_ORBITS_PER_SYSTEM, 1):
            orbits.popitem(last=False)
    return canon


def seen_from(canon: PeriodicOrbit, ps, start: np.ndarray, t0: float) -> PeriodicOrbit:
    """The canonical orbit as a solve from ``start`` at period boundary ``t0`` returns it:
    the states fed back from the orbit, the rest the trajectory's own."""
    state = np.array(start, dtype=np.float64)
    state[ps.active] = canon.state[ps.active]
    return dataclasses.replace(canon, system=ps, t0=t0, state=state)


def _distance(orbit: PeriodicOrbit, start: np.ndarray) -> float:
    act = orbit.system.active
    return float(np.max(np.abs((start[act] - orbit.state[act]) / orbit.system.scales[act])))


def _neighbour(ps, start: np.ndarray) -> PeriodicOrbit | None:
    """The nearest orbit to ``start`` within REUSE_RADIUS among those of the NEIGHBOURS
    systems used last (with the same periods, steps and active states): on a map over a
    system parameter, a neighbouring cell's."""
    best, best_d = None, REUSE_RADIUS
    for (_, periods, n_steps), orbits in list(reversed(_CACHE.items()))[:NEIGHBOURS]:
        if (periods, n_steps) != (ps.periods, ps.n_steps):
            continue
        for canon in orbits.values():
            if not np.array_equal(canon.system.active, ps.active):
                continue  # another state space (a law's actuator, a failed bearing)
            d = _distance(canon, start)
            if d < best_d:
                best, best_d = canon, d
    return best


def orbit_near(case, ps, start: np.ndarray, t0: float) -> PeriodicOrbit:
    """The periodic orbit of the trajectory at ``start`` (period boundary ``t0`` of ``ps``,
    the periodic system of ``case``): a cached canonical orbit within REUSE_RADIUS, or one
    shot from ``start`` and made canonical (module docstring). One that does not converge
    is returned as shot, and not cached."""
    orbits = _orbits_of(case, ps)
    for grid, canon in reversed(orbits.items()):  # the most recently used first
        if _distance(canon, start) < REUSE_RADIUS:
            orbits.move_to_end(grid)
            return seen_from(canon, ps, start, t0)
    near = _neighbour(ps, start)
    jacobian = None if near is None else near.monodromy
    own = find_orbit(ps, start, t0, jacobian=jacobian, multipliers=False)
    if not own.converged and jacobian is not None:
        own = find_orbit(ps, start, t0, multipliers=False)  # without the neighbour's help
    if not own.converged:
        return own
    canon = canonical(case, own)
    if not canon.converged:
        return own
    solved = seen_from(canon, ps, start, t0)
    return dataclasses.replace(solved, rk4_steps=own.rk4_steps + canon.rk4_steps)
