"""Per-process caches have a size bound, and results do not depend on it: an entry evicted
and asked for again is computed again to the same bits (docs/guide/maps.md, Maps at scale)."""

import copy
import dataclasses
import functools
import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import auxbear
from auxbear.attractors import manifold, orbit_cache
from auxbear.attractors.asymptotic import check_orbit, settle
from auxbear.execution import levitated
from auxbear.execution.simulate import integrate
from auxbear.model import estimate
from auxbear.rotors import model as rotor_model
from auxbear.study import load_study_text, resolve
from tests.helpers import forget_orbits

SOURCE = Path(auxbear.__file__).parent


def cell(V, beta, params=None, limit=None):
    """A map cell of the built-in base (a transient rub at these V, beta), resolved."""
    text = (
        "name: m\nintegration: {method: auto, dt: 2.0e-5, t_end: 0.2, save_every: 10000}\n"
        f"cases:\n  - name: c\n    initial: {{V: {V}, beta_deg: {beta}}}\n"
        + (f"    parameters: {params}\n" if params else "")
    )
    (case,) = load_study_text(text, "m").cases()
    # the manifold's samples followed only 5 ms: the same code, a fraction of the cost
    return dataclasses.replace(case, manifold_reuse=True, asymptotic_limit=limit or 0.005)


@pytest.fixture(autouse=True)
def empty_manifold_cache():
    forget_orbits()
    yield
    forget_orbits()


def test_every_lru_cache_in_the_package_states_its_size():
    found = []
    for path in SOURCE.rglob("*.py"):
        text = path.read_text()
        assert not re.search(r"functools\.cache\b|^@cache\b", text, re.M), path
        for m in re.finditer(r"lru_cache\(([^)]*)\)", text):
            found.append(path.name)
            assert re.fullmatch(r"maxsize=\d+", m.group(1).strip()), (path, m.group(0))
    assert len(found) >= 4
    for fn in (levitated._phase_zero_orbit, estimate.estimate_unbalance_phase,
               resolve.cached_step_limit, rotor_model._cached):  # fmt: skip
        assert isinstance(fn.cache_parameters()["maxsize"], int)
    assert 1 <= manifold.MAX_MANIFOLDS < math.inf
    assert 1 <= orbit_cache.MAX_SYSTEMS < math.inf and 1 <= orbit_cache.MAX_ORBITS_PER_SYSTEM < 99


def fake_orbit(x: float, periods: int = 1):
    system = SimpleNamespace(active=np.arange(8), scales=np.ones(17), periods=periods)
    return SimpleNamespace(system=system, state=np.full(17, x))


def test_manifold_cache_keeps_its_bound_least_recently_used_first(monkeypatch):
    case = cell(0.3, 135.0)
    built = []

    def plan(case, orbit):
        built.append(orbit.state[0])
        return SimpleNamespace(starts=[], x=float(orbit.state[0]))

    monkeypatch.setattr(manifold, "_plan", plan)
    monkeypatch.setattr(manifold, "_assemble", lambda plan, ends: ("manifold of", plan.x))
    monkeypatch.setattr(manifold, "MAX_MANIFOLDS", 3)
    first = [manifold.manifold_for(case, fake_orbit(x), None) for x in (0.1, 0.2, 0.3)]
    assert manifold.manifold_for(case, fake_orbit(0.1), None) == first[0]  # a hit, now the newest
    assert manifold.manifold_for(case, fake_orbit(0.1 + 1e-8), None) == first[0]  # same grid point
    assert len(built) == 3
    for x in (0.4, 0.5, 0.6, 0.7):  # more than the bound
        manifold.manifold_for(case, fake_orbit(x), None)
        assert len(manifold._CACHE) == 3
    assert built == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    # 0.2 and 0.3 went first, then 0.1 (used last before them), then 0.4: asked for again,
    # each is built again, to the same value
    assert manifold.manifold_for(case, fake_orbit(0.2), None) == first[1]
    assert built[-1] == 0.2 and len(manifold._CACHE) == 3
    assert manifold.manifold_for(case, fake_orbit(0.7), None) is not None and built[-1] == 0.2
    # another period count is another orbit
    manifold.manifold_for(case, fake_orbit(0.7, periods=2), None)
    assert built[-1] == 0.7


def settled(case, trajectory):
    return settle(case, copy.deepcopy(trajectory)).metrics


def same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(
        (isinstance(v, float) and math.isnan(v) and math.isnan(b[k])) or v == b[k]
        for k, v in a.items()
    )


@pytest.mark.slow  # three 0.2 s trajectories and five manifolds (their samples kept short)
def test_a_cache_of_one_gives_the_results_of_the_default_cache(monkeypatch):
    """Two systems' rubs, in turn: with room for one manifold and one system's orbits, each
    system's is evicted by the other's and built again, to the same bits, and every cell
    settles the same."""
    cells = [cell(0.3, 135.0), cell(0.3, 135.0, "{magnetic_bearing: {w_I: 11}}"),
             cell(0.4, 150.0)]  # fmt: skip
    runs = [integrate(c) for c in cells]
    built = []
    real = manifold._assemble

    def assemble(plan, ends):
        built.append(real(plan, ends))
        return built[-1]

    monkeypatch.setattr(manifold, "_assemble", assemble)
    default = [settled(c, r) for c, r in zip(cells, runs, strict=True)]
    assert len(built) == 2  # cells 0 and 2 meet one orbit: one manifold
    assert all(m["outcome"] == "transient_rub" for m in default)
    monkeypatch.setattr(manifold, "MAX_MANIFOLDS", 1)
    monkeypatch.setattr(orbit_cache, "MAX_SYSTEMS", 1)
    forget_orbits()
    small = [settled(c, r) for c, r in zip(cells, runs, strict=True)]
    assert len(manifold._CACHE) == 1 and len(orbit_cache._CACHE) == 1
    assert len(built) == 5  # each cell built its own: the other system's evicted it
    for d, s in zip(default, small, strict=True):
        assert same(d, s)
    a, b = built[0], built[2]  # the first system's manifold, built twice
    assert a is not b
    for field in dataclasses.fields(a):
        np.testing.assert_array_equal(getattr(a, field.name), getattr(b, field.name))
    assert built[1].mu != a.mu  # the other system's orbit is another


@pytest.mark.slow  # two 0.2 s trajectories
def test_an_orbit_met_twice_hits_the_cache(monkeypatch):
    (ca, cb) = cell(0.3, 135.0), cell(0.5, 60.0)
    ra, rb = integrate(ca), integrate(cb)
    solves = []
    real = orbit_cache.find_orbit
    monkeypatch.setattr(
        orbit_cache, "find_orbit", lambda *a, **k: solves.append(1) or real(*a, **k)
    )
    a = check_orbit(ca, ra)
    assert len(solves) == 2  # shot from the trajectory, then from its rounded state
    b = check_orbit(cb, rb)
    assert len(solves) == 2  # the second rub is within the first's orbit's neighbourhood
    assert not np.array_equal(a.start[:8], b.start[:8])  # two trajectories ...
    act = a.orbit.system.active
    np.testing.assert_array_equal(a.orbit.state[act], b.orbit.state[act])  # ... one orbit
    assert manifold._orbit_key(ca, a.orbit) == manifold._orbit_key(cb, b.orbit)


def test_the_levitated_orbit_cache_recomputes_the_same_bits():
    text = (
        "name: l\nintegration: {method: auto, dt: 2.0e-5, t_end: 0.2}\ncases:\n"
        "  - name: a\n    initial: {levitated: true}\n"
        "  - name: b\n    initial: {levitated: true}\n"
        "    parameters: {magnetic_bearing: {w_I: 11}}\n"
    )
    systems = [c.system for c in load_study_text(text, "l").cases()]
    one = functools.lru_cache(maxsize=1)(levitated._phase_zero_orbit.__wrapped__)
    first = [one(s)[1] for s in systems]  # the second evicts the first
    again = one(systems[0])[1]
    assert one.cache_info().currsize == 1 and one.cache_info().misses == 3
    np.testing.assert_array_equal(first[0], again)
    levitated._phase_zero_orbit.cache_clear()
    np.testing.assert_array_equal(levitated._phase_zero_orbit(systems[0])[1], again)
    assert not np.array_equal(first[0], first[1])


def test_the_rk4_step_checks_of_rotor_descriptions_are_bounded(tmp_path):
    """A sweep over a system parameter makes a check key a value: 300 of them keep 256."""
    from pathlib import Path

    from auxbear.study import load_study
    from auxbear.study import resolve as R

    (tmp_path / "rigid.yaml").write_text(Path("studies/systems/rigid-two-bearing.yaml").read_text())
    study = tmp_path / "s.yaml"
    study.write_text(
        "name: s\nsystem: rigid.yaml\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.01}\n"
        "metrics: {final_window: 0.005}\ncases: [{name: c, initial: {V: 0.3, beta_deg: 135}}]\n"
        "sweep: {auxiliary_bearings.A.mount.damping: {start: 2000, stop: 5000, num: 300}}\n"
    )
    R._STEP_CHECKED.clear()
    assert len(load_study(study).cases()) == 300
    assert len(R._STEP_CHECKED) == R.STEP_CHECKS_KEPT
