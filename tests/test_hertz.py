"""The Hertz line-contact law (eqs. 5-7) and its exact inverse.

Independent references: eq. 7 evaluated forward in numpy, and scipy's Lambert W.
"""

import math

import numpy as np
import pytest
from scipy.special import lambertw

from auxbear.kernel import layout as L
from auxbear.kernel.forces import hertz_force, lambertw_m1
from auxbear.kernel.pack import pack_parameters
from auxbear.kernel.rhs import contact_force
from auxbear.model.system import System
from tests.helpers import run_one

SYS = System()
H = SYS.hertz()


def eq7_delta(f):
    """Penetration for force f [N], eq. 7 with a from eq. 5, written as printed."""
    b, r = SYS.bearing, SYS.rotor
    a2 = 4 * H.R_star * f / (math.pi * H.E_star * b.length)
    return f / (math.pi * H.E_star * b.length) * (2 / 3 + math.log(4 * r.radius * b.radius / a2))


def test_derived_constants_match_model_md():
    # MODEL.md: R* = 0.4589 m as printed; f* = 1.31e6 N; delta* = 0.36 mm.
    assert H.R_star == pytest.approx(0.0154 * 0.0149 / 0.0005)
    assert H.R_star == pytest.approx(0.4589, abs=1e-4)
    assert H.f_star == pytest.approx(1.31e6, rel=0.01)
    assert H.delta_star == pytest.approx(0.36e-3, rel=0.02)
    assert eq7_delta(H.f_star) == pytest.approx(H.delta_star, rel=1e-12)


# Penetrations from 1 nm to just below delta*, log-spaced, plus the near-branch region.
DELTAS = np.concatenate(
    [
        np.logspace(-9, math.log10(H.delta_star), 60)[:-1],
        H.delta_star * (1 - np.logspace(-2, -9, 8)),
    ]
)


@pytest.mark.parametrize("delta", DELTAS)
def test_inverse_reproduces_eq7(delta, validation):
    f = hertz_force(delta, H.K, H.C)
    assert 0 < f < H.f_star
    validation(
        "Hertz contact law: the exact inverse against eq. 7, 1 nm to delta*",
        abs(eq7_delta(f) / delta - 1),
        1e-10,
        "eq. 7 evaluated forward",
        unit="relative",
    )
    assert eq7_delta(f) == pytest.approx(delta, rel=1e-10)


@pytest.mark.parametrize("x", -np.concatenate([np.logspace(-300, -1, 40), [0.3, 0.36, 0.3678]]))
def test_lambertw_lower_branch_matches_scipy(x, validation):
    validation(
        "Lambert W_-1 by Halley iteration",
        abs(lambertw_m1(x) / lambertw(x, -1).real - 1),
        1e-13,
        "scipy.special.lambertw(x, -1)",
        unit="relative",
    )
    assert lambertw_m1(x) == pytest.approx(lambertw(x, -1).real, rel=1e-13)


def test_force_is_monotonic_up_to_delta_star():
    f = np.array([hertz_force(d, H.K, H.C) for d in DELTAS])
    assert np.all(np.diff(f) > 0)


def test_one_micron_is_about_400_newtons():
    # MODEL.md: "at 1 um penetration the force is about 400 N, an effective stiffness near 4e8"
    f = hertz_force(1e-6, H.K, H.C)
    assert f == pytest.approx(400, rel=0.1)


def _state_with_penetration(delta):
    y = np.zeros(L.N_STATE)
    y[L.XR] = -(SYS.bearing.clearance + delta)
    return y


def test_beyond_delta_star_is_flagged_not_clamped():
    P = pack_parameters(SYS)
    assert contact_force(_state_with_penetration(0.999 * H.delta_star), P) > 0
    assert contact_force(_state_with_penetration(1.001 * H.delta_star), P) == -1.0
    assert contact_force(_state_with_penetration(-1e-6), P) == 0.0


def test_trajectory_past_delta_star_is_reported_as_such():
    # A 100 m/s impact drives the penetration past delta* within a step or two.
    _, res = run_one(
        """
        cases:
          - name: crash
            initial: {V: 100.0, beta_deg: 180}
        """,
        t_end=0.001,
    )
    assert res.metrics["outcome"] == "diverged"
    assert res.metrics["status"] == "contact_law_limit"
    assert "delta*" in res.metrics["status_reason"]
    assert 0 <= res.metrics["status_time"] < 0.001
    assert np.all(np.isfinite(res.state))
