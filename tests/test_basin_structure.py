"""Basin entropy and the uncertainty exponent on systems with known answers: smooth
boundaries (alpha = 1, S_bb below ln 2), a Weierstrass-graph boundary of known box dimension
(alpha = -ln a / ln b), and Newton's method for z^3 = 1 (a Wada boundary: S_bb above ln 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auxbear.analysis.basin_structure import (
    basin_entropy,
    recovered_within,
    uncertain_fraction,
    uncertainty_exponent,
)

N = 1024


def grid(lo=-1.0, hi=1.0, n=N):
    x = np.linspace(lo, hi, n)
    return np.meshgrid(x, x, indexing="ij")


def disk():
    x, y = grid()
    return (x**2 + y**2 < 0.5).astype(int)


def sectors():
    x, y = grid()
    return (np.floor((np.arctan2(y, x) + np.pi) / (2 * np.pi / 3)) % 3).astype(int)


def weierstrass(a=0.5, b=4.0, terms=7):
    """y > W(x), W = sum a^n cos(2 pi b^n x): the graph's box dimension is 2 + ln a / ln b
    (1.5 here), so alpha = 2 - D = -ln a / ln b = 0.5."""
    x, y = np.meshgrid(np.linspace(0, 1, N), np.linspace(-2.2, 2.2, N), indexing="ij")
    w = sum(a**n * np.cos(2 * np.pi * b**n * x) for n in range(terms))
    return (y > w).astype(int)


def newton_z3(n=600, iterations=40):
    x, y = grid(-2.0, 2.0, n)
    z = x + 1j * y + 1e-12
    for _ in range(iterations):
        z = z - (z**3 - 1) / (3 * z**2)
    roots = np.exp(2j * np.pi * np.arange(3) / 3)
    return np.argmin(np.abs(z[..., None] - roots), axis=-1)


def test_uncertainty_exponent_of_smooth_boundaries_is_one():
    for classes in (disk(), sectors()):
        u = uncertainty_exponent(classes)
        assert u.alpha == pytest.approx(1.0, abs=0.05)
        assert u.boundary_dimension == pytest.approx(1.0, abs=0.05)


def test_uncertainty_exponent_of_a_weierstrass_boundary(validation):
    u = uncertainty_exponent(weierstrass(), eps=[1, 2, 4, 8, 16, 32])
    validation(
        "Uncertainty exponent of a Weierstrass-graph boundary",
        abs(u.alpha + math.log(0.5) / math.log(4.0)),
        0.08,
        "-ln a / ln b = 0.5, the graph's box dimension",
        value=u.alpha,
    )
    assert u.alpha == pytest.approx(-math.log(0.5) / math.log(4.0), abs=0.08)
    other = uncertainty_exponent(weierstrass(a=0.7, b=2.0, terms=11), eps=[1, 2, 4, 8, 16, 32])
    assert other.alpha == pytest.approx(-math.log(0.7) / math.log(2.0), abs=0.08)  # 0.515


def test_basin_entropy_ln2_criterion():
    smooth = basin_entropy(disk(), box=5)
    assert 0 < smooth.S_bb < math.log(2) and not smooth.fractal
    assert smooth.S_b < 0.05  # few boxes touch a smooth boundary
    three = basin_entropy(sectors(), box=5)
    assert three.S_bb < math.log(2) and not three.fractal
    newton = basin_entropy(newton_z3(), box=5)
    assert newton.S_bb > math.log(2) and newton.fractal
    assert newton.S_b > smooth.S_b


def test_uniform_grid_has_no_boundary():
    e = basin_entropy(np.zeros((50, 50), dtype=int))
    assert e.S_b == e.S_bb == 0.0 and e.boundary_boxes == 0
    assert uncertain_fraction(np.zeros((20, 20), dtype=int), 2) == 0.0


def test_half_plane_uncertain_fraction_is_the_strip():
    """A straight boundary: exactly the 2 eps cells on either side of it are uncertain."""
    c = np.zeros((200, 100), dtype=int)
    c[100:] = 1
    for eps in (1, 3, 10):
        assert uncertain_fraction(c, eps) == pytest.approx(2 * eps / 200)


def test_recovered_within():
    times = np.array([0.0, 0.01, 0.5, np.inf, np.nan])
    frac, err, n = recovered_within(times, [0.0, 0.1, 1.0])
    assert n == 4
    assert frac.tolist() == [0.25, 0.5, 0.75]
    assert err[1] == pytest.approx(math.sqrt(0.25 / 4))
