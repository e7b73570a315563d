"""A radial ball bearing as the touchdown bearing (issue #28, ``bearing.kind: ball``,
``model.ball_bearing``): its Hertz contacts against Hertz's sphere, its ball set against
Stribeck's load share, the kernel's inner race on its balls, the outputs and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.model import ball_bearing as BB
from auxbear.model.system import BallSet
from auxbear.study import load_study_text
from tests.test_rotors import POINT, study

BALLS = {"count": 9, "ball_diameter": 7.938e-3, "pitch_diameter": 38.5e-3}  # a 6205's
FIG4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]


def test_a_ball_on_a_flat_is_hertzs_sphere():
    """Equal curvatures (``R_x = R_y = r``): the Hamrock-Brewe forms are Hertz's exact
    sphere on a flat, ``Q = (4/3) E* sqrt(r) delta^1.5`` and ``a = (3 Q r / (4 E*))^(1/3)``
    with ``E* = E' / 2``."""
    r, E_prime = 4e-3, 2.2e11
    c = BB.hertz_contact(r, r, E_prime)
    assert c.K == pytest.approx(4 / 3 * (E_prime / 2) * math.sqrt(r), rel=1e-12)
    Q = 500.0
    a = (3 * Q * r / (4 * E_prime / 2)) ** (1 / 3)
    assert float(c.stress(Q)) == pytest.approx(3 * Q / (2 * math.pi * a * a), rel=1e-12)


@pytest.mark.parametrize("count", [12, 16])
def test_the_most_loaded_ball_carries_stribecks_share(count):
    """Zero internal clearance, the load along a ball: its load is ``4.37 F_r / Z``
    (Stribeck's classical constant, Harris and Kotzalas ch. 7), within 2 %."""
    balls = BallSet(count=count, ball_diameter=6e-3, pitch_diameter=40e-3)
    delta = 5e-6
    Q = BB.ball_loads(delta, 0.0, balls)
    assert Q.max() * count / BB.radial_force(delta, balls) == pytest.approx(4.37, rel=0.02)


def test_the_static_rating_is_where_the_stress_reaches_iso_76():
    """``C_0 = Z Q / 5`` with the ball load ``Q`` at which the inner contact's stress is
    4200 MPa (ISO 76's definition and load distribution): for a 6205's geometry 7.6 kN, where
    catalogues give 7.8 kN."""
    balls = BallSet(**BALLS)
    c0 = BB.static_rating(balls)
    inner, _ = BB.contacts(balls)
    assert float(inner.stress(5 * c0 / balls.count)) == pytest.approx(BB.ISO76_STRESS, rel=1e-9)
    assert 7.3e3 < c0 < 8.1e3


def ball_case(t_end=0.05, **bearing):
    aux = {"name": "AB", "bearing": {"kind": "ball", "balls": {**BALLS, **bearing}}}
    doc = yaml.safe_load(study({**POINT, "auxiliary_bearings": [aux]}, FIG4, t_end=t_end))
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    return case


def test_the_inner_race_rides_on_its_balls():
    """Figure 4's knock onto a ball bearing: where the journal is apart, the ring's (inner
    race's) acceleration, by central differences of its saved velocity, is the ball set's
    force plus the mount's damping over its mass, to the differences' O(dt^2) (3e-3 of it);
    the mount's spring is not in it. The outputs: the largest ball load (the kernel's, at
    every step) and its stress, against ISO 76."""
    case = ball_case()
    r = simulate(case)
    model = case.stations.model
    s = model.bearing_systems[0]
    off = model.offsets()
    o = off[SL.O_B]
    x, v = r.state[:, o : o + 2], r.state[:, o + 2 : o + 4]
    dt = r.t[1] - r.t[0]
    apart = (r.contact_force[:-2] == 0) & (r.contact_force[1:-1] == 0) & (r.contact_force[2:] == 0)
    i = np.flatnonzero(apart & (np.abs(x[1:-1, 0]) > 1e-7)) + 1
    assert len(i) > 50
    accel = (v[i + 1] - v[i - 1]) / (2 * dt)
    balls = BallSet(**BALLS)
    Q = BB.ball_loads(x[i, 0], x[i, 1], balls)
    psi = 2 * math.pi * np.arange(9) / 9
    force = -np.stack([Q @ np.cos(psi), Q @ np.sin(psi)], axis=1) - s.mount.damping * v[i]
    want = force / s.bearing.mass
    # the ring rings on its balls near 24 krad/s: the differences' (w dt)^2 / 6 is 4e-4
    assert np.abs(accel - want).max() < 3e-3 * np.abs(want).max()
    spring = want - s.mount.stiffness * x[i] / s.bearing.mass
    assert np.abs(accel - spring).max() > 0.1 * np.abs(want).max()
    m = r.metrics
    assert m["AB.peak_ball_load"] > 0 and 1 <= m["AB.loaded_balls_at_peak"] <= 5
    # the kernel tracks it at every step: at least the saved history's largest
    saved = BB.ball_loads(x[:, 0], x[:, 1], balls).max()
    assert saved * (1 - 1e-12) <= m["AB.peak_ball_load"] < 1.05 * saved
    inner, _ = BB.contacts(balls)
    assert m["AB.peak_ball_stress"] == pytest.approx(float(inner.stress(m["AB.peak_ball_load"])))
    assert m["AB.ball_stress_over_iso76"] == pytest.approx(m["AB.peak_ball_stress"] / 4.2e9)
    assert 0 < m["AB.ball_load_share_at_peak"] <= 1


@pytest.mark.parametrize("balls, words", [
    ({"count": 2}, "count"),
    ({"pitch_diameter": 7e-3}, "must exceed ball_diameter"),
    ({"count": 16}, "do not fit on a pitch circle"),
    ({"inner_conformity": 0.5}, "inner_conformity"),
])  # fmt: skip
def test_a_ball_bearing_that_does_not_close_is_one_line(balls, words):
    with pytest.raises(StudyError) as e:
        ball_case(**balls)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_the_papers_kernel_and_actuation_refuse_it():
    doc = yaml.safe_load(study(None, FIG4))
    doc["parameters"] = {"bearing": {"kind": "ball", "balls": BALLS}}
    with pytest.raises(StudyError, match="for rotor descriptions"):
        load_study_text(yaml.safe_dump(doc)).cases()
    aux = {"name": "AB", "bearing": {"kind": "ball", "balls": BALLS}}
    doc = yaml.safe_load(study({**POINT, "auxiliary_bearings": [aux]}, [
        {**FIG4[0], "control": {"law": "relative", "gain": 0.3},
         "actuator": {"stroke": 1.5e-4, "force_limit": 1.0e4}}]))  # fmt: skip
    with pytest.raises(StudyError, match="cannot be actuated"):
        load_study_text(yaml.safe_dump(doc)).cases()
