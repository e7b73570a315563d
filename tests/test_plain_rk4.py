"""The plain fixed-step RK4 baseline of ``benchmarks.map_cost`` (``benchmarks.plain_rk4``),
checked against what is independent of it:

(a) its trajectory (at dt 2e-5 s here, 2 us in the benchmark) against the kernel's fixed-step RK4 driver (``integration:
    {method: rk4, dt: 2.0e-5}`` through ``execution.simulate.integrate``), for a recovering
    and a rubbing disturbance. Both are classical RK4 on the same right-hand side with the
    same stage times (t + c_i dt, t = i dt), and the stages and the update are summed in
    the same order, so the final states should agree to rounding; measured: bit for bit.
    The tolerance allows a few ulps grown over the 0.2 s in case a compiler contracts one
    of the two loops differently (fastmath is off for both);
(b) RK4's order: halving dt over a short contact-free span divides the error by about 16;
(c) its classes against the kernel's ``outcome_at_t_end`` (the map base at horizon t_end)
    on twelve map points, most of them on either side of a basin boundary.
"""

import numpy as np
import pytest

from auxbear.execution.simulate import integrate, simulate, state_scales
from auxbear.study import load_study_text
from benchmarks import plain_rk4 as pr

STUDY = """
name: plain
integration: {{method: rk4, dt: 2.0e-5, t_end: 0.2, early_exit: false, horizon: t_end}}
cases:
  - name: c
    initial: {{V: 0.3, beta_deg: {beta}}}
"""
# the kernel's classes at t_end as the plain rule names them (it has no no_contact: a
# contact-free final window is "recovered" whether or not the rotor ever touched)
AS_PLAIN = {
    "no_contact": "recovered",
    "recovered": "recovered",
    "persistent_rub": "persistent_rub",
    "intermittent": "intermittent",
    "bouncing": "intermittent",
    "diverged": "diverged",
}
# (beta [deg], V [m/s]) of the default 72 x 10 map, with the kernel's class there at t_end
# (measured on the whole map: the plain classes agree in all 720 cells)
POINTS = (
    (-135.0, 0.3),  # Figure 3: recovers
    (-80.0, 0.3),  # never touches
    (25.0, 0.3),  # recovers | rubs
    (30.0, 0.3),
    (145.0, 0.3),  # rubs | recovers
    (150.0, 0.3),
    (55.0, 0.2),  # recovers | rubs
    (60.0, 0.2),
    (115.0, 0.2),  # rubs | recovers
    (120.0, 0.2),
    (-10.0, 0.5),  # recovers | rubs
    (-5.0, 0.5),
)


def _case(beta):
    (case,) = load_study_text(STUDY.format(beta=beta), "plain").cases()
    return case


@pytest.mark.parametrize("beta, expected", [(-135, "recovered"), (135, "persistent_rub")])
def test_trajectory_is_the_kernels_fixed_step_rk4(beta, expected):
    case = _case(beta)
    kernel = integrate(case)
    cls, y, window_steps, contact_steps = pr.trajectory(pr.packed(case), dt=2.0e-5)
    assert kernel.final_t == pytest.approx(0.2)
    scale = state_scales(case.system)
    err = np.max(np.abs(y - kernel.final_state) / scale)
    assert err <= 1e-10, f"final states differ by {err:.2e} state scales"
    assert cls == kernel.metrics["outcome"] == expected
    assert window_steps == round(pr.WINDOW / 2.0e-5) + 1
    fraction = contact_steps / window_steps
    assert fraction == kernel.metrics["final_contact_fraction"]  # 0 or 1 in both windows


def test_rk4_is_fourth_order_on_a_contact_free_span():
    case = _case(-135)
    y0, P, mount, act, ctrl = pr.packed(case)
    # Figure 3's contact-free motion from 0.15 s (its final window is contact-free)
    cls, y15, _, contact = pr.trajectory((y0, P, mount, act, ctrl), t_end=0.15)
    assert cls == "recovered" and contact == 0
    span, t0 = 0.004, 0.15
    scale = state_scales(case.system)

    def run(n):
        cl, y, _, touched = pr.trajectory((y15, P, mount, act, ctrl), t_end=span,
                                          dt=span / n, window=span, t0=t0)  # fmt: skip
        assert touched == 0
        return y

    reference = run(6400)
    errors = [np.max(np.abs(run(n) - reference) / scale) for n in (50, 100, 200)]
    ratios = [errors[k] / errors[k + 1] for k in range(len(errors) - 1)]
    assert errors[-1] > 1e-13  # above rounding: the ratios measure truncation
    for r in ratios:
        assert 14.0 < r < 18.0, f"error ratios {ratios}"


def test_classes_agree_with_the_kernels_outcome_at_t_end():
    cases = [pr.point_case(b, v, {"horizon": "t_end"}) for b, v in POINTS]
    kernel = [simulate(c).metrics["outcome_at_t_end"] for c in cases]
    assert {"no_contact", "recovered", "persistent_rub"} <= set(kernel)
    plain = pr.classify_points(cases, workers=1)  # at the baseline's 2 us
    assert plain == [AS_PLAIN[k] for k in kernel]
    pooled = pr.classify_points(cases[:4], workers=2, dt=2.0e-5)  # the pool: same classes
    assert pooled == pr.classify_points(cases[:4], workers=1, dt=2.0e-5)
