"""The classifier on constructed signals with known answers, and the numpy featurizer against
the kernel's in-loop accumulators."""

import numpy as np
import pytest

from auxbear.analysis.metrics import accumulate_history, metrics_from_accumulators
from auxbear.execution.simulate import simulate
from auxbear.kernel import layout as L
from tests.helpers import cases_from

OMEGA = 1000.0
C_R = 5e-4


def grid_case(t_end=0.1, final_window=0.05):
    (case,) = cases_from(
        "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n",
        t_end=t_end,
        final_window=final_window,
    )
    return case


def classify_signals(case, rotor, force, bearing=None):
    """Class of constructed signals on ``case``'s step grid (complex rotor/bearing orbits)."""
    t = np.arange(case.n_steps + 1) * case.dt
    bearing = np.zeros_like(rotor) if bearing is None else bearing
    state = np.zeros((t.size, L.N_STATE))
    state[:, L.XR], state[:, L.YR] = rotor.real, rotor.imag
    state[:, L.XB], state[:, L.YB] = bearing.real, bearing.imag
    vel = np.gradient(rotor, t)
    bvel = np.gradient(bearing, t)
    state[:, L.VXR], state[:, L.VYR] = vel.real, vel.imag
    state[:, L.VXB], state[:, L.VYB] = bvel.real, bvel.imag
    acc = accumulate_history(t, state, force, case.window_start, case.window_mid, OMEGA)
    return metrics_from_accumulators(acc, L.STATUS_OK, case), t


CASE = grid_case()
T = np.arange(CASE.n_steps + 1) * CASE.dt
RUB_ORBIT = 1.02 * C_R * np.exp(1j * OMEGA * T)


def test_steady_forward_rub():
    force = 1750 + 300 * np.cos(4 * OMEGA * T)
    m, _ = classify_signals(CASE, RUB_ORBIT, force)
    assert (m["outcome"], m["whirl"]) == ("persistent_rub", "forward")
    assert m["final_mean_contact_force"] == pytest.approx(1750, rel=1e-3)
    assert m["contact_force_4x"] == pytest.approx(300, rel=1e-3)  # a whole number of revs
    assert m["sync_amplitude"] == pytest.approx(1.02 * C_R, rel=1e-9)
    assert m["rel_sync_forward"] > 100 * m["rel_sync_backward"]


def test_backward_whirl_rub():
    """A sustained backward rub is a dry whirl: its onset is the start of the contact, one
    backward turn in; its whirl speed is the orbit's, Omega."""
    m, _ = classify_signals(CASE, np.conj(RUB_ORBIT), np.full(T.size, 900.0))
    assert (m["outcome"], m["whirl"]) == ("backward_whirl", "backward")
    assert m["rel_sync_backward"] > 100 * m["rel_sync_forward"]
    assert m["whirl_onset_time"] == 0.0
    assert m["peak_whirl_frequency"] == pytest.approx(OMEGA, rel=1e-3)
    assert m["whirl_frequency_ratio"] == pytest.approx(OMEGA / (OMEGA * 15e-3 / C_R), rel=1e-3)


def test_forward_rub_has_no_whirl_onset():
    m, _ = classify_signals(CASE, RUB_ORBIT, np.full(T.size, 900.0))
    assert m["outcome"] == "persistent_rub" and np.isnan(m["whirl_onset_time"])
    assert m["peak_whirl_frequency"] == 0.0


def test_bouncing():
    # 0.3 ms impacts every 2 ms, forever: separate impacts, in contact 15 % of the time
    force = np.where((T % 2e-3) < 3e-4, 3000.0, 0.0)
    m, _ = classify_signals(CASE, 0.9 * RUB_ORBIT, force)
    assert m["outcome"] == "bouncing"
    assert m["final_contact_events"] > 10


def test_partial_rub_is_intermittent():
    # in contact 80 % of the time, separating briefly every 2 ms: not bouncing
    force = np.where((T % 2e-3) < 1.6e-3, 3000.0, 0.0)
    m, _ = classify_signals(CASE, 0.9 * RUB_ORBIT, force)
    assert m["outcome"] == "intermittent"


def test_contact_free_window_is_recovered_with_recovery_time():
    force = np.where(T < 0.021, 1000.0, 0.0)
    m, _ = classify_signals(CASE, 0.3 * RUB_ORBIT, force)
    assert m["outcome"] == "recovered"
    assert m["recovery_time"] == pytest.approx(0.021, abs=2 * CASE.dt)


def test_never_touched_is_no_contact():
    m, _ = classify_signals(CASE, 0.3 * RUB_ORBIT, np.zeros(T.size))
    assert m["outcome"] == "no_contact"


@pytest.mark.parametrize(
    "label, force",
    [
        ("ends in window", np.where(T < 0.08, 1500.0, 0.0)),
        ("resumes in window", np.where(T > 0.09, 1500.0, 0.0) + np.where(T < 0.01, 1.0, 0.0)),
        ("drifting rub", 500.0 + 40000.0 * np.clip(T - 0.05, 0, None)),
    ],
)
def test_transient_window_is_unresolved(label, force):
    m, _ = classify_signals(CASE, RUB_ORBIT, force)
    assert m["outcome"] == "unresolved", label
    assert m["outcome_reason"]


def test_short_window_is_unresolved():
    case = grid_case(t_end=0.03, final_window=0.02)  # 3 revolutions
    t = np.arange(case.n_steps + 1) * case.dt
    m, _ = classify_signals(case, 1.02 * C_R * np.exp(1j * OMEGA * t), np.full(t.size, 1750.0))
    assert m["outcome"] == "unresolved" and "revolutions" in m["outcome_reason"]


def test_window_is_a_whole_number_of_revolutions():
    period = 2 * np.pi / OMEGA
    span = CASE.t_end - CASE.window_start
    assert CASE.window_revolutions == 7
    assert span == pytest.approx(7 * period, abs=CASE.dt)


def test_numpy_featurizer_matches_the_kernel():
    """Saved at every step, the history gives the kernel's accumulators again."""
    (case,) = cases_from(
        "cases:\n  - name: c\n    initial: {V: 0.3, beta_deg: 135}\n",
        t_end=0.06,
        final_window=0.03,
        save_every=1,
    )
    res = simulate(case)
    from auxbear.kernel.pack import pack_parameters
    from auxbear.kernel.rk4 import integrate_rk4

    acc = np.empty(L.N_ACCUM)
    n = res.t.size
    integrate_rk4(
        case.y0,
        pack_parameters(case.system),
        case.mount,
        case.actuation,
        case.ctrl,
        case.dt,
        case.n_steps,
        1,
        case.window_start,
        case.window_mid,
        np.empty(n),
        np.empty((n, L.N_STATE)),
        np.empty(n),
        acc,
    )
    again = accumulate_history(
        res.t, res.state, res.contact_force, case.window_start, case.window_mid, OMEGA
    )
    np.testing.assert_allclose(
        acc[L.A_WIN_STEPS : L.A_ACT_ENERGY],
        again[L.A_WIN_STEPS : L.A_ACT_ENERGY],
        rtol=1e-9,
        atol=1e-12,
    )
    assert acc[L.A_PEAK_FORCE] == again[L.A_PEAK_FORCE]
    assert acc[L.A_N_CONTACT_EVENTS] == again[L.A_N_CONTACT_EVENTS]
