"""The adaptive Dormand-Prince 5(4) method: order of convergence on a smooth case, meeting its
tolerance, never missing a grazing contact, and the paper's outcomes."""

import numpy as np
import pytest

from auxbear.execution.simulate import simulate, state_scales
from auxbear.kernel import layout as L
from auxbear.kernel.tableaux import DOPRI5_A, DOPRI5_B, DOPRI5_B_STAR, DOPRI5_C
from auxbear.study import load_study_text
from tests.test_convergence import BODY, T_END, reference_final_state

POS = [L.XR, L.YR, L.XB, L.YB]


def case_for(body, method="dopri5", rtol=1e-6, dt=2e-6, t_end=T_END, window=None, save_every=1):
    window = window or min(0.05, t_end / 2)
    text = (
        f"name: t\nintegration: {{method: {method}, rtol: {rtol}, dt: {dt}, t_end: {t_end}, "
        f"save_every: {save_every}, horizon: t_end}}\nmetrics: {{final_window: {window}}}\n" + body
    )
    (case,) = load_study_text(text, "t").cases()
    return case


def test_tableau_is_consistent():
    np.testing.assert_allclose(DOPRI5_A.sum(axis=1), DOPRI5_C, atol=1e-15)
    assert DOPRI5_B.sum() == pytest.approx(1) and DOPRI5_B_STAR.sum() == pytest.approx(1)
    # 5th-order conditions on b: sum b c^k = 1/(k+1) for k < 5
    for k in range(5):
        assert DOPRI5_B @ DOPRI5_C**k == pytest.approx(1 / (k + 1), abs=1e-14)


RTOLS = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9]


@pytest.fixture(scope="module")
def smooth_runs():
    ref = reference_final_state()
    runs = []
    for rtol in RTOLS:
        case = case_for(BODY, rtol=rtol)
        res = simulate(case)
        assert res.metrics["outcome"] == "no_contact"
        runs.append((rtol, res.metrics["integration_steps"], res.state[-1], case))
    return ref, runs


def test_order_of_convergence_is_five(smooth_runs, validation):
    """Global error against the number of steps the tolerance led to: slope -5."""
    ref, runs = smooth_runs
    steps = np.array([n for _, n, _, _ in runs], dtype=float)
    errors = np.array([np.max(np.abs(y[POS] - ref[POS])) for _, _, y, _ in runs])
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    validation(
        "Dormand-Prince 5(4): order of convergence (slope of log error against log steps)",
        abs(slope + 5),
        0.7,
        "-5; errors against the converged reference",
        value=slope,
    )
    assert slope == pytest.approx(-5.0, abs=0.7), (steps, errors)


def test_meets_its_tolerance_against_the_converged_reference(smooth_runs):
    """Scaled global error at t_end within a small multiple of rtol (local control)."""
    ref, runs = smooth_runs
    for rtol, _, y, case in runs:
        scaled = np.max(np.abs(y - ref) / (rtol * (state_scales(case.system) + np.abs(ref))))
        assert scaled < 10, (rtol, scaled)


GRAZE = """parameters: {{rotor: {{eccentricity: 0.0}}}}
cases:
  - name: graze
    initial: {{rotor_position: [-4.9e-4, 0.0], rotor_velocity: [-{V}, 0.0]}}
"""


@pytest.mark.parametrize(
    "V, rtol",
    [(0.0514, 1e-6), (0.0516, 1e-6), (0.052, 1e-6), (0.0513, 1e-8)],  # 1.6 to 255 nm deep
)
def test_never_misses_a_grazing_contact(V, rtol):
    rk4 = simulate(case_for(GRAZE.format(V=V), method="rk4", t_end=0.01, window=0.005))
    dp = simulate(case_for(GRAZE.format(V=V), rtol=rtol, t_end=0.01, window=0.005))
    depth = np.max(np.abs(rk4.rotor[:, 0])) - 5e-4
    assert 0 < depth < 3e-7  # a graze indeed
    assert rk4.metrics["contact_events"] == dp.metrics["contact_events"] == 1
    assert np.max(np.abs(dp.rotor[:, 0])) - 5e-4 == pytest.approx(depth, abs=1e-9)
    assert dp.metrics["integration_steps"] < rk4.metrics["integration_steps"] / 20


PAPER = "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: %d}\n%s"
# (beta, case additions, outcome): the paper's outcome table, plus actuation and control.
# At horizon t_end the paper's rubs are transient_rub: rubbing at 0.2 s, on an unstable orbit.
PAPER_CASES = [
    (-135, "", "recovered"),
    (135, "", "transient_rub"),
    (135, "    events:\n      - {t: 0.0, set: {mount.damping: 17500}}\n", "recovered"),
    (135, "    events:\n      - {t: 0.05, set: {mount.damping: 17500}}\n", "transient_rub"),
    (
        135,
        "    actuation: {kind: circular, amplitude: 1.05e-4, phase_deg: 180, start: 0.05}\n",
        "recovered",
    ),
    (
        135,
        "    control: {law: relative, gain: 0.3}\n    actuator: {stroke: 1.5e-4}\n",
        "recovered",
    ),
]


@pytest.mark.slow
@pytest.mark.parametrize("beta, extra, outcome", PAPER_CASES)
def test_paper_outcomes_with_the_adaptive_method(beta, extra, outcome):
    dp = simulate(case_for(PAPER % (beta, extra), dt=2e-5, t_end=0.2, save_every=10))
    rk4 = simulate(case_for(PAPER % (beta, extra), method="rk4", t_end=0.2, save_every=10))
    assert dp.metrics["outcome"] == rk4.metrics["outcome"] == outcome
    for key in ("final_mean_contact_force", "sync_amplitude"):
        assert dp.metrics[key] == pytest.approx(rk4.metrics[key], rel=0.02, abs=1.0)
