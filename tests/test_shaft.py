"""Timoshenko shaft elements (groundwork for the rotor-systems issue) against closed forms:
Euler-Bernoulli free-free frequencies of a slender shaft, the Timoshenko simply supported
frequencies of a thick one, fourth-order convergence in the element count, and the
gyroscopic splitting of a rigid rotor on isotropic supports."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh

from auxbear.model.shaft import (
    Disk,
    Section,
    assemble,
    free_free_frequencies,
    hutchinson_shear_coefficient,
    whirl_frequencies,
)

E, NU, RHO = 2.1e11, 0.3, 7850.0
BETA_L = (4.7300407448627, 7.8532046240958, 10.9956078380017)  # free-free beam roots


def euler_bernoulli(D, L):
    A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    return np.array([b**2 * math.sqrt(E * I / (RHO * A)) / L**2 for b in BETA_L])


def test_slender_free_free_shaft_is_euler_bernoulli(validation):
    """At L/D = 200 shear and rotary inertia lower the frequencies by under 4e-4."""
    f = free_free_frequencies(assemble([Section(1.0, 0.005, 0.0, 128)], E, NU, RHO), 3)
    rel = f / euler_bernoulli(0.005, 1.0) - 1
    validation(
        "Timoshenko shaft, slender (L/D = 200): first three free-free frequencies",
        np.max(np.abs(rel)),
        4e-4,
        "Euler-Bernoulli's closed form",
        unit="relative",
    )
    assert np.all(rel < 0) and np.all(rel > -4e-4)


def test_thick_shaft_is_below_euler_bernoulli():
    """At L/D = 10 shear and rotary inertia matter, more for the higher modes."""
    ratio = free_free_frequencies(assemble([Section(1.0, 0.1, 0.0, 64)], E, NU, RHO), 3) / (
        euler_bernoulli(0.1, 1.0)
    )
    assert ratio[0] < 0.98 and ratio[2] < 0.9 and np.all(np.diff(ratio) < 0)


def test_fourth_order_convergence_in_the_element_count():
    """Slender (L/D = 200): the frequency error falls as h^4, by 16 per halving (measured
    13 to 15 against a 128-element solution)."""

    def freqs(n):
        return free_free_frequencies(assemble([Section(1.0, 0.005, 0.0, n)], E, NU, RHO), 3)

    fine = freqs(128)
    errors = [np.abs(freqs(n) / fine - 1) for n in (8, 16, 32)]
    for coarse, finer in zip(errors, errors[1:], strict=False):
        assert np.all(coarse / finer > 12)


def test_simply_supported_thick_shaft_against_timoshenko():
    """L/D = 5: the Timoshenko frequency equation of hinged ends, k = n pi / L,
    rho I rho/(kappa G) w^4 - (rho A + rho I k^2 (1 + E/(kappa G))) w^2 + E I k^4 = 0."""
    D, L, n_el = 0.1, 0.5, 40
    A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    G, kappa = E / (2 * (1 + NU)), hutchinson_shear_coefficient(NU, 0.0, D)
    exact = []
    for n in (1, 2, 3):
        k = n * math.pi / L
        a, b, c = (
            RHO * I * RHO / (kappa * G),
            -(RHO * A + RHO * I * k * k * (1 + E / (kappa * G))),
            E * I * k**4,
        )
        exact.append(math.sqrt((-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)))
    m = assemble([Section(L, D, 0.0, n_el)], E, NU, RHO, supports=[(0, 1e16), (n_el, 1e16)])
    w = np.sqrt(np.sort(eigh(m.K, m.M, eigvals_only=True)))[::2][:3]
    assert w == pytest.approx(exact, rel=1e-3)
    assert w[0] == pytest.approx(exact[0], rel=1e-4)
    eb = [(n * math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A)) for n in (1, 2, 3)]
    assert exact[2] < 0.8 * eb[2]  # the shear and rotary inertia the element must carry


def test_hutchinson_shear_coefficient_of_a_solid_circle():
    assert hutchinson_shear_coefficient(0.3, 0.0, 1.0) == pytest.approx(
        6 * 1.3**2 / (7 + 3.6 + 0.36)
    )
    assert hutchinson_shear_coefficient(0.3, 0.9, 1.0) < hutchinson_shear_coefficient(0.3, 0.0, 1.0)


@pytest.mark.parametrize("speed", [0.0, 500.0, 2000.0])
def test_gyroscopic_splitting_of_a_rigid_rotor_on_isotropic_supports(speed):
    """A disk (m, I_p, I_d) at the middle of a rigid, massless shaft on two springs k at
    +-a: the cylindrical mode sqrt(2 k / m) does not move; the conical modes solve
    I_d w^2 -+ I_p Omega w - 2 k a^2 = 0, forward stiffened, backward softened."""
    m, Ip, Id, k, L = 10.0, 0.05, 0.04, 1e6, 0.4
    a = L / 2
    model = assemble([Section(L, 0.05, 0.0, 4)], 1e16, NU, 1e-3, disks=[Disk(2, m, Ip, Id)],
                     supports=[(0, k), (4, k)])  # fmt: skip
    modes = whirl_frequencies(model, speed, 4)
    s = math.sqrt(Ip**2 * speed**2 + 8 * Id * k * a * a)
    forward, backward = (Ip * speed + s) / (2 * Id), (-Ip * speed + s) / (2 * Id)
    cylindrical = math.sqrt(2 * k / m)
    freqs = sorted(w for w, _ in modes)
    assert freqs[:2] == pytest.approx([cylindrical] * 2, rel=1e-3)
    assert sorted(freqs[2:]) == pytest.approx(sorted([backward, forward]), rel=1e-4)
    if speed > 0:
        label = dict((round(w), d) for w, d in modes)
        assert label[round(max(freqs[2:]))] == "forward"
        assert label[round(min(freqs[2:]))] == "backward"
