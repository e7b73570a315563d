"""The paper's outcome table (MODEL.md), from the studies in ``studies/``.

Outcomes (rub or recovery) are exact; magnitudes are read by eye from the paper's figures, so
they are checked as "about": the tolerance bands below are the tens of percent and tens of
degrees MODEL.md allows, stated once here.
"""

import numpy as np
import pytest

from tests.helpers import complex_xy

pytestmark = pytest.mark.slow

FORCE_BAND = (0.7, 1.4)  # factor on a force read off a figure
PHASE_BAND_DEG = 25.0  # on a phase read off a figure


def final_window(case, res):
    return res.t >= case.window_start


def harmonic(signal, t, w):
    """Amplitude of the exp(i w t) component of ``signal`` over a whole number of periods."""
    period = 2 * np.pi / abs(w)
    n = int((t[-1] - t[0]) / period)
    keep = t >= t[-1] - n * period
    return abs(np.mean(signal[keep] * np.exp(-1j * w * t[keep])))


def test_figure3_single_bounce_then_contact_free(paper_runs):
    case, res = paper_runs["beta-135"]
    m = res.metrics
    assert m["outcome"] == "recovered"
    assert m["contact_events"] == 1  # "a single bounce-like contact"
    assert abs(m["sync_phase_lag_deg"]) > 180 - PHASE_BAND_DEG  # "lags by nearly 180 deg"
    # nearly circular final orbit: the synchronous component dominates the final window
    z = complex_xy(res.rotor)[final_window(case, res)]
    t = res.t[final_window(case, res)]
    assert harmonic(z, t, -1000.0) < 0.02 * harmonic(z, t, 1000.0)


def test_figure4_persistent_forward_synchronous_rub(paper_runs):
    case, res = paper_runs["beta+135"]
    m = res.metrics
    assert m["outcome_at_t_end"] == "persistent_rub"  # the paper's 0.2 s picture
    assert m["contact_events"] > 1  # "a number of bounce-like contacts"
    assert m["final_contact_fraction"] == 1.0  # a rub, not bouncing
    assert abs(m["sync_phase_lag_deg"] - 30.0) < PHASE_BAND_DEG  # "around 30 deg"
    window = final_window(case, res)
    rel = (complex_xy(res.rotor) - complex_xy(res.bearing))[window]
    t = res.t[window]
    forward, backward = harmonic(rel, t, 1000.0), harmonic(rel, t, -1000.0)
    assert forward > 20 * backward  # forward synchronous whirl
    # "the rotor centre of mass orbiting with a radius slightly larger than c_r"
    assert 1.0 < m["sync_amplitude"] / case.system.bearing.clearance < 1.2
    # a significant 4 Omega harmonic, seen in the contact force
    assert harmonic(res.contact_force[window], t, 4000.0) > 0.05 * m["final_mean_contact_force"]


def test_figure5_bearing_deflection_and_contact_force(paper_runs):
    case, res = paper_runs["beta+135"]
    m = res.metrics
    lo, hi = FORCE_BAND
    assert lo * 6000 < m["peak_contact_force"] < hi * 6000  # "reach 6000 N"
    assert lo * 1750 < m["final_mean_contact_force"] < hi * 1750  # "mean ... around 1750 N"
    assert 0.15 < m["max_bearing_deflection_cr"] < 0.35  # "up to 25 % of the radial clearance"
    assert case.system.unbalance_force == pytest.approx(425, rel=1e-3)


def test_figure6a_early_damping_prevents_persistent_contact(paper_runs):
    _, res = paper_runs["damped-at-0"]
    assert res.metrics["outcome"] == "recovered"


def test_figure6b_late_damping_leaves_the_rub_with_4_omega_attenuated(paper_runs):
    case, res = paper_runs["damped-at-50ms"]
    base_case, base = paper_runs["beta+135"]
    assert res.metrics["outcome_at_t_end"] == "persistent_rub"
    w = final_window(case, res)
    wb = final_window(base_case, base)
    f4 = harmonic(res.contact_force[w], res.t[w], 4000.0)
    f4_base = harmonic(base.contact_force[wb], base.t[wb], 4000.0)
    assert f4 < 0.5 * f4_base


def test_figure4_rub_is_transient_and_ends_where_brute_force_ends_it(paper_runs, validation):
    """Beyond the paper: the Figure 4 rub's orbit is unstable (attractors.asymptotic), and
    the rotor leaves it and recovers on its own. The asymptotic class, its destination and
    the rub's end must be those of simply integrating on (here to 2.4 s, past that end)."""
    import dataclasses

    from auxbear.execution.simulate import simulate

    case, res = paper_runs["beta+135"]
    m = res.metrics
    assert m["outcome"] == "transient_rub"
    assert m["orbit_stable"] is False and m["orbit_growth_rate"] > 0
    assert m["destination"] == "recovered"
    t_end = 2.4
    n = round(t_end / case.dt)
    long = dataclasses.replace(
        case,
        n_steps=n,
        t_end=n * case.dt,
        save_every=n,
        window_start=n * case.dt - (case.t_end - case.window_start),
        window_mid=n * case.dt - (case.t_end - case.window_mid),
        horizon="t_end",
    )
    brute = simulate(long).metrics
    assert brute["outcome"] == "recovered"
    validation(
        "Figure 4: where the transient rub ends, predicted at the asymptotic horizon",
        abs(m["rub_end_time"] - brute["last_contact_time"]),
        5e-3,
        "the last contact of integrating straight on to 2.4 s (RK4 at 2 us)",
        value=m["rub_end_time"],
        unit="s",
    )
    assert m["rub_end_time"] == pytest.approx(brute["last_contact_time"], abs=5e-3)
    assert m["rub_end_time"] > m["escape_time_estimate"] + case.t_end  # leaves, then ends
