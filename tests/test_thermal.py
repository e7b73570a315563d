"""Heat in the touchdown bearings (issue #28, ``auxiliary_bearings[*].thermal``): the lumped
network against its closed form and an independent integration, the heat it takes in
against the friction work, and the clearance its thermal growth sets."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.kernel.forces import hertz_force
from auxbear.rotors.thermal import LINKS, NODES, SIGMA
from auxbear.study import load_study_text
from tests.test_rotors import POINT, study

CAPACITY = [0.5, 1.0, 2.0, 4.0, 8.0]  # [J/K], journal to housing
LINK = [0.8, 1.5, 2.5, 3.0]  # [W/K]
AMBIENT = 293.15


def network(convection=(0.1, 0.2, 0.3, 0.4, 0.5), emissivity=0.0, area=0.0, **extra) -> dict:
    bodies = {n: {"capacity": c, "convection": h, "emissivity": emissivity, "area": area}
              for n, c, h in zip(NODES, CAPACITY, convection, strict=True)}  # fmt: skip
    return {**bodies, "links": dict(zip(LINKS, LINK, strict=True)), "ambient": AMBIENT, **extra}


def case_with(thermal, cases, t_end=0.2, contact=None, **integration):
    aux = {"name": "AB", "thermal": thermal}
    if contact is not None:
        aux["contact"] = contact
    doc = yaml.safe_load(study({**POINT, "auxiliary_bearings": [aux]}, cases, t_end=t_end))
    doc["integration"].update(integration)
    (case,) = load_study_text(yaml.safe_dump(doc)).cases()
    return case


def temperatures(case, r) -> np.ndarray:
    o = case.stations.model.offsets()[SL.O_TEMP]
    return r.state[:, o : o + 5]


LEVITATED = [{"name": "levitated", "initial": {"levitated": True}}]


def test_a_network_cooling_apart_is_its_closed_form():
    """The levitated rotor (no contact: the journal's link open) with every body at 400 K:
    the kernel's temperatures are ``T_amb + expm(M t)(T0 - T_amb)``, ``M = -C^-1 (G +
    H)`` of the chain's conductances and the convection, to 1e-9."""
    case = case_with(network(initial=400.0), LEVITATED, save_every=100)
    r = simulate(case)
    assert not r.contact_force.any()
    G = np.zeros((5, 5))
    for i, g in enumerate(LINK[1:], start=1):  # journal-inner race conducts only in contact
        G[i, i] += g
        G[i + 1, i + 1] += g
        G[i, i + 1] -= g
        G[i + 1, i] -= g
    M = -np.diag(1 / np.array(CAPACITY)) @ (G + np.diag([0.1, 0.2, 0.3, 0.4, 0.5]))
    T = temperatures(case, r)
    want = np.array([AMBIENT + expm(M * t) @ np.full(5, 400.0 - AMBIENT) for t in r.t])
    assert np.abs(T - want).max() < 1e-9 * 400.0
    assert T[-1, 0] < 400.0 - 2.0  # it did cool


def test_radiation_against_an_independent_integration():
    """Every body radiating (emissivity 0.8 over 0.01 m^2) from 700 K beside convection:
    the kernel against scipy's DOP853 at rtol 1e-12 on the same network written here, to
    1e-8."""
    case = case_with(network(emissivity=0.8, area=0.01, initial=700.0), LEVITATED, save_every=100)
    r = simulate(case)
    C, h = np.array(CAPACITY), np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    rad = 0.8 * 0.01 * SIGMA

    def rates(_, T):
        flow = np.array([0.0, *[g * (T[i] - T[i + 1]) for i, g in enumerate(LINK) if i > 0]])
        into = np.concatenate([[0.0], flow])  # heat arriving from the body before
        out = np.concatenate([flow, [0.0]])  # heat leaving to the body after
        loss = h * (T - AMBIENT) + rad * (T**4 - AMBIENT**4)
        return (into[:5] - out[:5] - loss) / C

    sol = solve_ivp(rates, (0, r.t[-1]), np.full(5, 700.0), method="DOP853", rtol=1e-12,
                    atol=1e-10, t_eval=r.t)  # fmt: skip
    assert np.abs(temperatures(case, r) - sol.y.T).max() < 1e-8 * 700.0


def test_the_heat_taken_in_is_the_friction_work():
    """Figure 4's knock into a rub, regularised friction, the network insulated (no
    convection or radiation): the heat stored, ``sum C_k (T_k - T0)``, is the friction work
    state at every saved row, to 1e-9 of it."""
    contact = {"friction_law": "regularized", "slip_velocity": 0.01}
    fig4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]
    case = case_with(network(convection=(0, 0, 0, 0, 0)), fig4, contact=contact)
    r = simulate(case)
    stored = (temperatures(case, r) - AMBIENT) @ np.array(CAPACITY)
    work = r.state[:, case.stations.model.offsets()[SL.O_WF]]
    assert work[-1] > 1.0  # joules of friction heat
    assert np.abs(stored - work).max() < 1e-9 * work[-1]


def test_thermal_growth_sets_the_clearance_the_contact_sees():
    """With the journal's expansion ten times steel's, Figure 4's rub heats the journal and
    closes the clearance by micrometres: the saved contact force is the Hertz law at the
    clearance of the saved temperatures, not at the cold one, and the metrics give the
    least clearance and the peaks."""
    fig4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]
    th = network(convection=(0, 0, 0, 0, 0), journal_expansion=1.15e-4, journal_share=1.0)
    case = case_with(th, fig4)
    r = simulate(case)
    model = case.stations.model
    s = model.bearing_systems[0]
    T = temperatures(case, r)
    c = (s.bearing.clearance - 1.15e-4 * s.rotor.radius * (T[:, 0] - AMBIENT)
         + 11.5e-6 * s.bearing.radius * (T[:, 1] - AMBIENT))  # fmt: skip
    assert s.bearing.clearance - c.min() > 1e-6  # micrometres closed
    off = model.offsets()
    dr = np.hypot(*(r.rotor - r.bearing).T)
    touching = r.contact_force > 0
    h = s.hertz()
    want = [hertz_force(d, h.K, h.C) for d in dr[touching] - c[touching]]
    assert np.allclose(r.contact_force[touching], want, rtol=1e-9)
    cold = [hertz_force(d, h.K, h.C) if d > 0 else 0.0 for d in dr[touching] - s.bearing.clearance]
    assert np.abs(np.array(cold) - want).max() > 0.05 * max(want)
    assert r.metrics["AB.min_clearance"] == pytest.approx(c.min())
    assert r.metrics["AB.peak_temperature_journal"] == pytest.approx(T[:, 0].max())
    assert math.isnan(r.metrics["clearance_closed_time"])
    assert case.horizon == "t_end"  # a heating bearing has no periodic orbit
    assert off[SL.O_TEMP] >= 0


@pytest.mark.parametrize("change, words", [
    ({"journal": {"capacity": 0.0}}, "capacity"),
    ({"links": {"inner_race_elements": -1.0}}, "inner_race_elements"),
    ({"housing": {"capacity": 1.0, "emissivity": 1.5}}, "emissivity"),
    ({"ambient": 0.0}, "ambient"),
])  # fmt: skip
def test_bad_networks_are_one_line(change, words):
    th = network()
    for key, value in change.items():
        th[key] = {**th[key], **value} if isinstance(value, dict) and key in th else value
    with pytest.raises(StudyError) as e:
        case_with(th, LEVITATED)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_the_file_holds_the_temperatures_with_their_bodies(tmp_path):
    """The run file's ``station_temperature`` (t, station, body) [K], its scales named."""
    import h5py

    from auxbear.store.runfile import CaseRecord, write_record

    case = case_with(network(initial=400.0), LEVITATED, t_end=0.01)
    r = simulate(case)
    with h5py.File(tmp_path / "run.h5", "w") as h5:
        write_record(h5, CaseRecord.from_result(case, r))
    with h5py.File(tmp_path / "run.h5") as h5:
        d = h5["levitated/station_temperature"]
        assert d.shape == (len(r.t), 1, 5) and d.attrs["units"] == "K"
        assert [b.decode() for b in h5["levitated/body"][()]] == list(NODES)
        assert np.array_equal(d[:, 0, :], temperatures(case, r))


def test_the_drop_figure_draws_a_descriptions_speeds_and_temperatures(tmp_path):
    """``auxbear figure drop`` on a rotor description's run file with a spin, a turning race
    and a thermal network: the file holds ``spin_speed`` and ``station_race_speed``, and the
    figure draws them and the temperatures (a fourth panel); ``auxbear show`` adds the
    drop-test table."""
    import h5py

    from auxbear.execution.pipeline import run_study
    from auxbear.report.drop import drop_figure

    aux = {"name": "AB", "thermal": network(),
           "bearing": {"race_inertia": 1.2e-5, "race_drag": 1e-5},
           "contact": {"friction_law": "regularized"}}  # fmt: skip
    system = {**POINT, "rotor": {"kind": "point", "spin": "free", "spin_inertia": 5e-3},
              "auxiliary_bearings": [aux]}  # fmt: skip
    fig4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]
    study_path = tmp_path / "drop.yaml"
    study_path.write_text(study(system, fig4, t_end=0.02))
    path = tmp_path / "run.h5"
    run_study(study_path, path, workers=1)
    with h5py.File(path) as h5:
        g = h5["cases/fig4"]
        rows = len(g["t"])
        assert g["spin_speed"][0] == 1000.0 and g["station_race_speed"].shape == (rows, 1)
        assert g["station_race_speed"][-1, 0] > 0  # the friction spun it up
    out = drop_figure(path, tmp_path / "drop.png")
    assert out.exists() and out.stat().st_size > 10_000
    from typer.testing import CliRunner

    from auxbear.cli import app

    shown = CliRunner().invoke(app, ["show", str(path)], terminal_width=320)
    assert shown.exit_code == 0 and "drop test" in shown.output and "peak T" in shown.output
    # too wide for the console as a row per bearing, the drop table turns: a row per quantity,
    # each heading whole on its line, its unit kept (rich markup would eat "[s]")
    assert "time to rest [s]" in shown.output and "peak whirl [rad/s]" in shown.output


def test_the_thermal_metrics_do_not_depend_on_the_history_kept():
    """The peaks, the least clearance and the time above a limit are tracked by the kernel at
    every step: a run that keeps every 5000th step (as a map keeps none) gives the same as
    one that keeps them all."""
    fig4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]
    th = network(convection=(0, 0, 0, 0, 0), journal_share=1.0, temperature_limit=AMBIENT + 1.0)
    every = simulate(case_with(th, fig4, save_every=1))
    sparse = simulate(case_with(th, fig4, save_every=5000))
    assert len(sparse.t) < len(every.t) / 1000
    keys = [k for k in every.metrics if "temperature" in k or "clearance" in k or "above" in k]
    assert len(keys) >= 12 and every.metrics["AB.time_above_limit_journal"] > 0
    for k in keys:
        assert sparse.metrics[k] == every.metrics[k] or (
            np.isnan(sparse.metrics[k]) and np.isnan(every.metrics[k])
        ), k
