"""Destinations of transient rubs from their orbit's unstable manifold, against integrating
each trajectory on (brute force), and the canonical orbit that makes them worker-independent."""

import numpy as np
import pytest

from auxbear.attractors import manifold, orbit_cache
from auxbear.attractors.asymptotic import check_orbit, follow, follow_each
from auxbear.execution.simulate import integrate
from auxbear.study import load_study_text

pytestmark = pytest.mark.slow

RUBS = [(0.3, 135.0), (0.5, 60.0), (0.4, 150.0)]  # (V, beta): disturbances that rub at 0.2 s


def rub_check(V, beta):
    text = (
        "name: m\nintegration: {method: auto, dt: 2.0e-5, t_end: 0.2, save_every: 10000}\n"
        f"cases:\n  - name: c\n    initial: {{V: {V}, beta_deg: {beta}}}\n"
    )
    (case,) = load_study_text(text, "m").cases()
    orbit_cache._CACHE.clear()  # each rub shoots its own orbit
    check = check_orbit(case, integrate(case))
    assert check.found and not check.orbit.floquet.stable
    return case, check


@pytest.fixture(scope="module")
def checks():
    manifold._CACHE.clear()
    return [rub_check(V, b) for V, b in RUBS]


@pytest.mark.parametrize("k", range(len(RUBS)))
def test_prediction_agrees_with_integrating_on(checks, k):
    case, check = checks[k]
    predicted = manifold.predict(case, check, follow_each)
    assert predicted is not None
    destination, after = predicted
    brute_destination, brute_after, _ = follow(case, check.start, check.orbit.t0)
    assert destination == brute_destination == "recovered"
    # the samples' ends vary by 0.5 s around the phase circle; 12 samples interpolate it
    assert after == pytest.approx(brute_after, abs=0.1)


def test_the_canonical_orbit_does_not_depend_on_the_trajectory(checks):
    (case_a, a), (case_b, b) = checks[0], checks[1]
    assert not np.array_equal(a.start[:8], b.start[:8])  # each shot from its own trajectory
    act = a.orbit.system.active
    np.testing.assert_array_equal(a.orbit.state[act], b.orbit.state[act])  # one canonical orbit
    manifold._CACHE.clear()
    ma = manifold.manifold_for(case_a, a.orbit, follow_each)
    manifold._CACHE.clear()
    orbit_cache._CACHE.clear()
    mb = manifold.manifold_for(case_b, b.orbit, follow_each)
    np.testing.assert_array_equal(ma.state, mb.state)
    np.testing.assert_array_equal(ma.times, mb.times)
    assert ma.destinations == mb.destinations
