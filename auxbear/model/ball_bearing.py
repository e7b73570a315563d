"""A radial ball bearing as the touchdown bearing (``bearing.kind: ball``): the journal
touches its inner race (the paper's ring, with its mass, bore and clearance), and its balls
carry the inner race in the outer race, which sits in the housing.

Hertz point contacts at the inner and outer race (Harris and Kotzalas, *Rolling Bearing
Analysis*, ch. 6-7), in the simplified closed forms of Hamrock and Brewe (1983), within
about 3 % of the exact elliptic integrals (``tests/test_ball_bearing.py`` checks them): for
a contact of curvature sums ``R_x`` (rolling direction) and ``R_y`` (across the groove),
``k = (R_y / R_x)^(2 / pi)``, ``E = 1 + (pi / 2 - 1) R_x / R_y``, ``F = pi / 2 + (pi / 2 - 1)
ln(R_y / R_x)``, and ``Q = K delta^1.5`` with ``K = pi k E' sqrt(2 E R / (9 F^3))``; the
largest stress ``p_max = 3 Q / (2 pi a b)``. The inner and outer contacts are in series: ``K_n
= (K_i^(-2/3) + K_o^(-2/3))^(-3/2)``.

The ball set: ball ``j`` at ``psi_j = 2 pi j / Z`` carries ``Q_j = K_n (d_x cos psi_j + d_y
sin psi_j - P_d / 2)^1.5`` where positive, ``(d_x, d_y)`` the inner race's displacement in
the outer race and ``P_d`` the diametral internal clearance; the inner race feels ``-sum Q_j
(cos psi_j, sin psi_j)`` in place of the mount's spring (the mount's damping stays, as the
bearing's damping). Simplified, and why: the cage and the balls do not move (their angles
are fixed; the varying compliance as balls pass, a ripple at the ball-pass frequency, is left
out), ball inertia and centrifugal ball loads are left out (a touchdown bearing's balls turn
slowly against the contact loads of an impact), and the contact angle is 0 (a deep-groove
bearing under radial load).

ISO 76's static load rating ``C_0`` is the radial load at which the most loaded contact
reaches 4200 MPa, with ISO 76's own load distribution ``Q_max = 5 C_0 / Z`` (Stribeck's
factor with an allowance for clearance, where the exact distribution at zero clearance
gives 4.37); here the contact stress is the same Hertz contact's (``static_rating``), so the
metrics compare the run's peak against it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

ISO76_STRESS = (
    4.2e9  # [Pa]: ISO 76's static limit for radial ball bearings (4000 for self-aligning)
)


@dataclass(frozen=True)
class Contact:
    """One ball-race Hertz contact: ``Q = K delta^1.5`` [N], and what ``p_max`` needs."""

    K: float  # [N/m^1.5]
    k: float  # ellipticity a / b
    E: float  # the elliptic integral of the second kind, approximated
    R: float  # effective radius [m]
    E_prime: float  # [Pa]

    def stress(self, Q):
        """The largest contact pressure [Pa] under ball load ``Q`` [N]."""
        Q = np.asarray(Q, dtype=float)
        a = (6 * self.k**2 * self.E * Q * self.R / (math.pi * self.E_prime)) ** (1 / 3)
        b = (6 * self.E * Q * self.R / (math.pi * self.k * self.E_prime)) ** (1 / 3)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(Q > 0, 3 * Q / (2 * math.pi * np.maximum(a * b, 1e-300)), 0.0)


def hertz_contact(R_x: float, R_y: float, E_prime: float) -> Contact:
    """The Hamrock-Brewe contact of curvature radii ``R_x`` (rolling) and ``R_y`` (across)."""
    ratio = R_y / R_x
    k = ratio ** (2 / math.pi)
    E = 1 + (math.pi / 2 - 1) / ratio
    F = math.pi / 2 + (math.pi / 2 - 1) * math.log(ratio)
    R = 1 / (1 / R_x + 1 / R_y)
    K = math.pi * k * E_prime * math.sqrt(2 * E * R / (9 * F**3))
    return Contact(K, k, E, R, E_prime)


def contacts(balls) -> tuple[Contact, Contact]:
    """The inner and outer contacts of ``balls`` (``system.BallSet``)."""
    D, dm = balls.ball_diameter, balls.pitch_diameter
    g = D / dm
    E_prime = balls.youngs_modulus / (1 - balls.poisson_ratio**2)
    fi, fo = balls.inner_conformity, balls.outer_conformity
    inner = hertz_contact(D * (1 - g) / 2, fi * D / (2 * fi - 1), E_prime)
    outer = hertz_contact(D * (1 + g) / 2, fo * D / (2 * fo - 1), E_prime)
    return inner, outer


def series_constant(balls) -> float:
    """``K_n`` [N/m^1.5] of one ball between both races."""
    inner, outer = contacts(balls)
    return (inner.K ** (-2 / 3) + outer.K ** (-2 / 3)) ** (-3 / 2)


def ball_loads(dx, dy, balls) -> np.ndarray:
    """Each ball's load [N] for inner-race displacements ``(dx, dy)`` [m] (arrays of any
    shape; the balls along a new last axis)."""
    Z = balls.count
    psi = 2 * math.pi * np.arange(Z) / Z
    d = (np.asarray(dx)[..., None] * np.cos(psi) + np.asarray(dy)[..., None] * np.sin(psi)
         - balls.internal_clearance / 2)  # fmt: skip
    return series_constant(balls) * np.maximum(d, 0.0) ** 1.5


def radial_force(delta: float, balls) -> float:
    """The ball set's force [N] at a radial displacement ``delta`` along ``psi = 0``."""
    Z = balls.count
    psi = 2 * math.pi * np.arange(Z) / Z
    return float((ball_loads(delta, 0.0, balls) * np.cos(psi)).sum())


ISO76_DISTRIBUTION = 5.0  # ISO 76's Q_max Z / F_r for radial ball bearings


def static_rating(balls) -> float:
    """ISO 76's ``C_0`` [N] as it defines it: ``Z Q_limit / 5``, ``Q_limit`` the ball load at
    which the inner contact (the more conformal one's pressure is higher) reaches 4200 MPa."""
    inner, _ = contacts(balls)
    Q_limit = brentq(lambda Q: float(inner.stress(Q)) - ISO76_STRESS, 1e-6, 1e9, xtol=1e-9)
    return balls.count * Q_limit / ISO76_DISTRIBUTION


def tangent_stiffness(balls, load: float) -> float:
    """The ball set's radial stiffness [N/m] at the radial ``load`` [N] (the RK4 step limit's
    stand-in for a mount's spring)."""
    top = 1e-3
    delta = brentq(lambda d: radial_force(d, balls) - load, balls.internal_clearance / 2, top,
                   xtol=1e-15)  # fmt: skip
    h = 1e-6 * delta
    return (radial_force(delta + h, balls) - radial_force(delta - h, balls)) / (2 * h)
