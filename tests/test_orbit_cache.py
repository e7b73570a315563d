"""One orbit per periodic system (``attractors.orbit_cache``) and one manifold per orbit,
built in the map's parent: the same classes, destinations and rub ends as solving every
cell's orbit on its own, for any worker count; and the verdict's coarser map against the
2 us one."""

import dataclasses
import math

import h5py
import numpy as np
import pytest

from auxbear.attractors import asymptotic, manifold, orbit_cache
from auxbear.attractors.periodic import DEFAULT_MAX_DT
from auxbear.attractors.shooting import find_orbit
from auxbear.execution.mapping import run_map
from auxbear.execution.maps import Axis
from auxbear.execution.simulate import integrate
from auxbear.study import load_study_text
from tests.helpers import forget_orbits

pytestmark = pytest.mark.slow

BETA_V = [
    Axis("initial.beta_deg", tuple(np.linspace(-180, 175, 72))),
    Axis("initial.V", tuple(np.linspace(0.05, 0.5, 10))),
]  # the default map of docs/guide/maps.md
DAMPING_BETA = [
    Axis("mount.damping", tuple(np.linspace(2500, 3100, 4))),
    Axis("initial.beta_deg", tuple(np.linspace(-180, 170, 36))),
]  # four systems, each with its own rub orbit (at V = 0.3 m/s)


@pytest.fixture(autouse=True)
def empty_caches():
    forget_orbits()
    yield
    forget_orbits()


def own_solves(monkeypatch):
    """Every rub shoots its own orbit from its own trajectory (no cache, no canonical
    orbit): the check as it was before orbits were shared."""
    solves = []

    def solve(case, ps, start, t0):
        solves.append(1)
        return find_orbit(ps, start, t0)

    monkeypatch.setattr(asymptotic, "orbit_near", solve)
    return solves


def read_map(path) -> dict:
    with h5py.File(path) as h5:
        return {k: v[()] for k, v in h5["map"].items() if isinstance(v, h5py.Dataset)}


def assert_same_map(a: dict, b: dict, close: dict):
    """Every map array equal, except those in ``close`` (name: absolute tolerance)."""
    assert a.keys() == b.keys()
    for name, x in a.items():
        if name in close:
            np.testing.assert_allclose(b[name], x, rtol=0, atol=close[name], err_msg=name)
        else:
            np.testing.assert_array_equal(b[name], x, err_msg=name)


def shared_and_own(tmp_path, monkeypatch, axes, **kw):
    shared = read_map(run_map(axes, tmp_path / "a.h5", workers=1, **kw))
    forget_orbits()
    solves = own_solves(monkeypatch)
    own = read_map(run_map(axes, tmp_path / "b.h5", workers=1, **kw))
    return shared, own, solves


ORBIT_METRICS = {  # an orbit solved to 1e-9 state scales from another start
    "orbit_max_multiplier": 1e-8,
    "orbit_growth_rate": 1e-6,  # [1/s]: ln|mu| / T, so 1e-8 / T
    "escape_time_estimate": 1e-4,  # [s]
}


def test_a_map_sharing_one_orbit_equals_solving_each_cells_own(tmp_path, monkeypatch):
    """The default beta x V map at the asymptotic horizon: one orbit solve per process
    against one per rubbing cell; classes and destinations identical, rub ends to 1 ms
    (the manifold predicts from the deviation from the orbit, here taken from two orbits
    1e-9 apart)."""
    shared, own, solves = shared_and_own(tmp_path, monkeypatch, BETA_V)
    n_rubs = int(np.sum(~np.isnan(shared["orbit_max_multiplier"])))
    assert n_rubs >= 50 and len(solves) >= n_rubs  # the map rubs, and each cell solved
    assert np.sum(shared["destination"] != shared["outcome_at_t_end"]) >= 50  # rubs followed
    assert_same_map(shared, own, {**ORBIT_METRICS, "rub_end_time": 1e-3})


def test_a_system_axis_map_equals_solving_each_cells_own(tmp_path, monkeypatch):
    """Mount damping x beta, every cell: each of four systems meets its own orbit."""
    integ = {"horizon": "t_end"}
    shared, own, _ = shared_and_own(
        tmp_path, monkeypatch, DAMPING_BETA, integration=integ, refine_levels=0
    )
    multipliers = shared["orbit_max_multiplier"]
    rubbing = ~np.isnan(multipliers)
    assert all(rubbing[k].sum() >= 5 for k in range(4))  # every system rubs
    per_system = [np.unique(np.round(multipliers[k][rubbing[k]], 6)) for k in range(4)]
    assert all(len(u) == 1 for u in per_system)  # one orbit per system ...
    assert len({float(u[0]) for u in per_system}) == 4  # ... and four systems' orbits
    assert_same_map(shared, own, ORBIT_METRICS)


@pytest.mark.parametrize("workers", [2, 4])
def test_the_map_does_not_depend_on_the_worker_count(tmp_path, workers):
    one = read_map(run_map(BETA_V, tmp_path / "1.h5", workers=1))
    forget_orbits()
    many = read_map(run_map(BETA_V, tmp_path / f"{workers}.h5", workers=workers))
    assert_same_map(one, many, {})


def rub(V=0.3, beta=135.0, parameters=None):
    text = (
        "name: m\nintegration: {method: auto, dt: 2.0e-5, t_end: 0.2, early_exit: false}\n"
        f"cases:\n  - name: c\n    initial: {{V: {V}, beta_deg: {beta}}}\n"
        + (f"    parameters: {parameters}\n" if parameters else "")
    )
    (case,) = load_study_text(text, "m").cases()
    return case, integrate(dataclasses.replace(case, save_every=case.n_steps))


@pytest.mark.parametrize(
    "parameters",
    [None, "{magnetic_bearing: {w_I: 11}}", "{mount: {damping: 3100}}", "{rotor: {speed: 900}}"],
)
def test_the_verdicts_map_gives_the_2_us_maps_verdict(parameters):
    """The map's orbit check solves on steps of at most VERDICT_MAX_DT, not 2 us: the same
    verdict, multipliers to 1e-6 (measured: 2e-8), the mean contact force to 1e-5."""
    case, result = rub(parameters=parameters)
    assert result.metrics["outcome"] == "persistent_rub"
    coarse = asymptotic.check_orbit(case, result)
    orbit_cache._CACHE.clear()
    fine = asymptotic.check_orbit(case, result, max_dt=DEFAULT_MAX_DT)
    assert coarse.found and fine.found
    assert coarse.orbit.system.n_steps < 0.5 * fine.orbit.system.n_steps
    assert coarse.orbit.floquet.stable == fine.orbit.floquet.stable
    assert coarse.attractor == fine.attractor
    a, b = coarse.orbit.floquet.multipliers, fine.orbit.floquet.multipliers
    np.testing.assert_allclose(np.abs(a), np.abs(b), atol=1e-6)
    assert coarse.orbit.mean_contact_force == pytest.approx(fine.orbit.mean_contact_force, rel=1e-5)
    assert coarse.distance == pytest.approx(fine.distance, abs=1e-5)


def test_a_rub_outside_every_cached_orbits_neighbourhood_solves_its_own(monkeypatch):
    """A cached orbit further than REUSE_RADIUS from the trajectory is not used: the cell
    solves, and lands on the same canonical orbit (grid point) when it is the same orbit."""
    case, result = rub()
    first = asymptotic.check_orbit(case, result)
    solves = []
    real = orbit_cache.find_orbit
    monkeypatch.setattr(
        orbit_cache, "find_orbit", lambda *a, **k: solves.append(1) or real(*a, **k)
    )
    monkeypatch.setattr(orbit_cache, "REUSE_RADIUS", 0.5 * first.distance)
    again = asymptotic.check_orbit(case, result)
    assert len(solves) == 1  # its own shot; the canonical orbit is cached already
    np.testing.assert_array_equal(again.orbit.state, first.orbit.state)
    assert math.isclose(again.distance, first.distance, rel_tol=0, abs_tol=0)


@pytest.mark.parametrize(
    "path, values, fewer_steps",
    [("mount.damping", (2500, 2700, 2900, 3100), True),
     ("magnetic_bearing.w_I", (4, 6, 8, 10), False)],
)  # fmt: skip
def test_a_neighbours_orbit_starts_the_solve_and_gives_the_cold_starts_orbits(
    monkeypatch, path, values, fewer_steps
):
    """Along a system axis each new system's solve borrows the neighbour's monodromy
    (continuation); its orbits are those of cold starts, bit for bit (the canonical solve
    is cold). Along mount damping it takes fewer RK4 steps; along w_I about as many."""
    section, key = path.split(".")
    runs = [rub(parameters=f"{{{section}: {{{key}: {v}}}}}") for v in values]
    borrowed = []
    real = orbit_cache.find_orbit

    def solve(ps, x, t0, jacobian=None, multipliers=True):
        borrowed.append(jacobian is not None)
        return real(ps, x, t0, jacobian=jacobian, multipliers=multipliers)

    monkeypatch.setattr(orbit_cache, "find_orbit", solve)
    cold = []
    for case, result in runs:
        orbit_cache._CACHE.clear()
        cold.append(asymptotic.check_orbit(case, result).orbit)
    assert not any(borrowed)
    orbit_cache._CACHE.clear()
    continued = [asymptotic.check_orbit(case, result).orbit for case, result in runs]
    assert sum(borrowed) == len(values) - 1  # every system after the first borrowed
    for a, b in zip(cold, continued, strict=True):
        assert b.converged
        np.testing.assert_array_equal(a.state, b.state)
        np.testing.assert_array_equal(a.floquet.multipliers, b.floquet.multipliers)
    steps = [(a.rk4_steps, b.rk4_steps) for a, b in zip(cold[1:], continued[1:], strict=True)]
    if fewer_steps:
        assert all(b < 0.9 * a for a, b in steps), steps
    else:
        assert all(b < 1.25 * a for a, b in steps), steps


@pytest.mark.parametrize(
    "draws, n, base",
    [
        ({"initial.beta_deg": "uniform:-180:180", "initial.V": "uniform:0.05:0.5"}, 120, None),
        # base shocks from levitation: the system after the pulse is one for every sample
        ({"disturbance.direction_deg": "uniform:-180:180",
          "disturbance.peak_g": "uniform:5:40"}, 100, "studies/shock.yaml"),
    ],
    ids=["eq15-knocks", "base-shocks"],
)  # fmt: skip
def test_a_monte_carlo_sample_takes_its_rubs_ends_from_one_manifold(
    tmp_path, monkeypatch, draws, n, base
):
    """Disturbances of one system at the asymptotic horizon: the transient rubs' ends from
    the manifold the parent builds once, against following each rub on by itself."""
    import auxbear
    from auxbear.execution import montecarlo

    def sample(name):
        auxbear.run_sample(draws, n, base=base, output=tmp_path / name, workers=2, seed=7)
        with h5py.File(tmp_path / name) as h5:
            destinations.append(h5["samples/destination"][()])
            return h5["samples/class"][()], h5["samples/rub_end_time"][()]

    destinations = []

    built = []
    real = manifold._assemble
    monkeypatch.setattr(manifold, "_assemble", lambda *a: built.append(1) or real(*a))
    classes, ends = sample("shared.h5")
    assert len(built) == 1  # one manifold, in the parent
    manifold._CACHE.clear()
    monkeypatch.setattr(montecarlo, "MANIFOLD_MIN_POINTS", 10**9)  # each rub followed on
    own_classes, own_ends = sample("own.h5")
    assert len(built) == 1
    np.testing.assert_array_equal(classes, own_classes)
    np.testing.assert_array_equal(*destinations)  # where each went, as the file records it
    assert (destinations[0] >= 0).all()  # every sample has one at this horizon
    rubs = ~np.isnan(own_ends)
    assert rubs.sum() >= 10  # the sample has transient rubs that end
    np.testing.assert_array_equal(np.isnan(ends), np.isnan(own_ends))
    assert np.max(np.abs(ends[rubs] - own_ends[rubs])) < 0.2  # the stated tolerance


def test_a_dask_cluster_builds_the_manifold_as_the_pool_does(tmp_path):
    """The parent's follow-ons over Dask (``DaskRunner.map``): the pool's map, bit for bit."""
    pytest.importorskip("distributed")
    axes = [Axis("initial.beta_deg", tuple(np.linspace(-180, 170, 36))),
            Axis("initial.V", (0.2, 0.3, 0.4))]  # fmt: skip
    pool = read_map(run_map(axes, tmp_path / "pool.h5", workers=2))
    assert np.sum(pool["destination"] != pool["outcome_at_t_end"]) >= 5  # rubs followed on
    forget_orbits()
    dask = read_map(run_map(axes, tmp_path / "dask.h5", cluster="local:2"))
    assert_same_map(pool, dask, {})


def test_where_the_rub_is_an_attractor_sharing_and_the_5_us_map_keep_every_verdict(
    tmp_path, monkeypatch
):
    """At 1450 rad/s, above the Neimark-Sacker point, the rub orbit is stable: a beta x V
    map with persistent rubs gives the classes of every cell solving its own orbit, and of
    every cell solving it at 2 us, multipliers within 1e-8."""
    axes = [Axis("initial.beta_deg", tuple(np.linspace(-180, 165, 24))),
            Axis("initial.V", tuple(np.linspace(0.5, 3.0, 6)))]  # fmt: skip
    base = "studies/speed-1450-map-base.yaml"
    shared, own, _ = shared_and_own(tmp_path, monkeypatch, axes, base=base)
    assert np.sum(shared["class"] == 2) >= 5  # persistent_rub: attractors
    assert_same_map(shared, own, ORBIT_METRICS)
    check = asymptotic.check_orbit
    monkeypatch.setattr(
        asymptotic,
        "check_orbit",
        lambda c, r, periods=1, max_dt=None: check(c, r, periods, DEFAULT_MAX_DT),
    )
    monkeypatch.setattr(asymptotic, "orbit_near", orbit_cache.orbit_near)
    forget_orbits()
    fine = read_map(run_map(axes, tmp_path / "fine.h5", workers=1, base=base))
    assert_same_map(shared, fine, {**ORBIT_METRICS, "orbit_max_multiplier": 1e-8})
    mu = "orbit_max_multiplier"
    assert np.nanmax(np.abs(fine[mu] - shared[mu])) > 0  # the 2 us map did run


def test_a_neighbour_in_another_state_space_lends_nothing():
    """An orbit under a closed-loop law has the actuator's states too (12 active against
    10): a cached orbit of the plain system lies within REUSE_RADIUS of its rub in the
    plain states, and still lends it no Jacobian (its monodromy has the wrong shape)."""
    case, result = rub()
    asymptotic.check_orbit(case, result)
    (cached,) = next(iter(orbit_cache._CACHE.values())).values()
    text = (
        "name: m\nintegration: {method: auto, dt: 2.0e-5, t_end: 0.2, early_exit: false}\n"
        "cases:\n  - name: law\n    initial: {V: 0.3, beta_deg: 135}\n"
        "    control: {law: bearing, delta_damping: 15000, start: 0.05}\n"
        "    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}\n"
    )
    (law,) = load_study_text(text, "m").cases()
    r = integrate(dataclasses.replace(law, save_every=law.n_steps))
    ps, _, start = asymptotic.orbit_start(law, r)
    assert len(ps.active) == len(cached.system.active) + 2
    assert orbit_cache._distance(cached, start) < orbit_cache.REUSE_RADIUS
    assert orbit_cache._neighbour(ps, start) is None
    assert asymptotic.check_orbit(law, r).found
