"""Early exit must not change any class: on a grid of disturbances (and damping changes),
stopping once the detector says the class is settled gives the classes of running to t_end."""

import numpy as np
import pytest

from auxbear.simulate import simulate
from auxbear.study import load_study_text

pytestmark = pytest.mark.slow

GRID = """
name: early
integration: {{method: {method}, dt: {dt}, t_end: 0.2, save_every: 100, early_exit: {ee}, horizon: t_end}}
cases:
  - name: plain
    initial: {{V: 0.3, beta_deg: 135}}
  - name: damped-late
    initial: {{V: 0.3, beta_deg: 135}}
    events:
      - {{t: 0.05, set: {{mount.damping: 17500}}}}
sweep:
  initial.beta_deg: {{start: -180, stop: 160, num: 18}}
  initial.V: [0.15, 0.3, 0.5]
"""


@pytest.mark.parametrize(
    "method, dt", [("rk4", 2e-6), ("dopri5", 2e-5), ("adams", 2e-5), ("auto", 2e-5)]
)
def test_early_exit_gives_the_same_classes(method, dt):
    full = load_study_text(GRID.format(method=method, dt=dt, ee="false"), "g").cases()
    early = load_study_text(GRID.format(method=method, dt=dt, ee="true"), "g").cases()
    exits = 0
    for a, b in zip(full, early, strict=True):
        ra, rb = simulate(a), simulate(b)
        assert (ra.metrics["outcome"], ra.metrics["whirl"]) == (
            rb.metrics["outcome"],
            rb.metrics["whirl"],
        ), a.name
        if not np.isnan(rb.metrics["early_exit_time"]):
            exits += 1
            assert rb.t[-1] < 0.2 and rb.metrics["early_exit_reason"]
            if rb.metrics["outcome"] in ("persistent_rub", "transient_rub"):
                assert rb.metrics["final_mean_contact_force"] == pytest.approx(
                    ra.metrics["final_mean_contact_force"], rel=0.02
                )
    assert exits > len(full) // 2  # the detector does act on most of the grid


def test_early_exit_waits_for_the_last_mount_change():
    text = GRID.format(method="rk4", dt=2e-6, ee="true").split("sweep:")[0]
    case = load_study_text(text, "g").cases()[1]
    res = simulate(case)
    assert res.metrics["early_exit_time"] > 0.05 or np.isnan(res.metrics["early_exit_time"])
