"""The notch studies (docs/guide/notch.md): what the commands say about a loop that a notch
leaves unstable, and about an orbit Newton did not converge on."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from auxbear.cli import app
from auxbear.cli.show import print_orbit

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("study", "stable", "zone"),
    [
        # a notch at the flexible rotor's first bending mode, which the bearings damp
        ("studies/flexible-notch.yaml", False, "unstable"),
        # the paper rotor's PD with a notch at the rub's 3 Omega line: stable, zone D
        ("studies/controller-pd-notch.yaml", True, "D"),
    ],
)
def test_sensitivity_grades_only_a_stable_loop(study, stable, zone):
    """An unstable loop has no steady response to an injection, so |S| on the j w axis is
    no sensitivity that commissioning would measure: the command says the loop is unstable
    instead of giving it an ISO 14839-3 zone."""
    r = CliRunner().invoke(app, ["sensitivity", str(ROOT / study), "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["stable"] is stable
    assert (data["largest_real_part"] < 0) is stable
    assert {c["zone"] for c in data["channels"]} == {zone}
    text = CliRunner().invoke(app, ["sensitivity", str(ROOT / study)]).output
    assert ("the closed loop is UNSTABLE" in text) is not stable


def test_an_unconverged_orbit_is_not_called_unstable(capsys):
    """``auxbear orbit`` on an orbit Newton did not converge on gives no verdict, as
    ``--all``'s table does: its multipliers are the last iterate's."""
    summary = {"case": "c", "periods": 1, "period": 0.00628, "converged": False,
               "iterations": 12, "newton_step": 2.8e-9, "residual": 7.9e-10,
               "mean_contact_force": 2081.6, "peak_contact_force": 2486.0,
               "contact_fraction": 1.0, "whirl": "forward", "sync_amplitude": 5.4e-4,
               "sync_phase_lag_deg": 29.1, "floquet_multipliers": [[0.5, 0.1]],
               "trivial_multipliers": [False], "stable": False, "max_multiplier": 0.51,
               "growth_rate": -107.0}  # fmt: skip
    print_orbit(summary)
    out = capsys.readouterr().out
    assert "not converged" in out and "UNSTABLE" not in out
    print_orbit(summary | {"converged": True})
    assert "UNSTABLE: max |mu|" in capsys.readouterr().out


def test_a_notchs_poles_are_not_taken_for_the_static_correction():
    """``auxbear modes --static-correction`` on the notched flexible rotor: the notch adds an
    oscillatory pole pair per axis, so the kept roots are the shaft's coordinates and those;
    only the static correction's six roots (its six shapes) are marked, as under the PID."""
    r = CliRunner().invoke(app, ["modes", "studies/flexible-notch.yaml", "--static-correction",
                                 "--json"])  # fmt: skip
    text = r.output  # the JSON list, whatever notes stderr adds around it
    rows = json.loads(text[text.index("[") : text.rindex("]") + 1])
    marked = [m for m in rows if m.get("static_correction")]
    assert len(marked) == 6 and min(m["frequency_hz"] for m in marked) > 2000


@pytest.mark.parametrize("horizon, outcome", [("asymptotic", "persistent_rub"),
                                              ("t_end", "unresolved")])  # fmt: skip
def test_a_rub_still_approaching_its_stable_orbit_is_followed_to_it(horizon, outcome):
    """``controller-pd-notch``'s knock at V 0.2 m/s, beta 30 deg is 0.2 state scales from its
    stable rub orbit (max |mu| 0.656) at t_end = 0.2 s. At the asymptotic horizon it is
    integrated on (the early exit ends it once steady) and reaches the orbit by 0.4 s: a
    persistent rub; at the t_end horizon it stays unresolved, as before."""
    import yaml

    from auxbear.execution.simulate import simulate
    from auxbear.study import load_study_text

    doc = yaml.safe_load(Path("studies/controller-pd-notch.yaml").read_text())
    doc["cases"] = [{"name": "knock", "initial": {"V": 0.2, "beta_deg": 30}}]
    doc["integration"]["horizon"] = horizon
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    m = simulate(case).metrics
    assert m["outcome_at_t_end"] == "persistent_rub" and m["outcome"] == outcome
    assert m["orbit_distance"] > 0.1  # not yet in the orbit's neighbourhood at t_end
    if horizon == "asymptotic":
        assert m["destination"] == "persistent_rub" and "reaching its stable" in m["outcome_reason"]
