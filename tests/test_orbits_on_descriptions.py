"""Periodic orbits, Floquet multipliers and the asymptotic horizon on rotor descriptions
(issue #25), checked against reductions whose answer is known without the description's
code: the ``kind: point`` description is the paper's rotor, a symmetric rigid rotor in
translation is two paper rotors, and a flexible rotor's multipliers are what a perturbation
integrated for many periods does."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from auxbear.attractors.orbit_file import case_orbit
from auxbear.cli import app
from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.study import load_study_text
from tests.test_rotors import FLEXIBLE, POINT, rigid, study

FIG4 = [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}]


def orbit_of(system, cases=FIG4, **extra):
    loaded = load_study_text(study(system, cases, **extra))
    return case_orbit(loaded, None)


@pytest.fixture(scope="module")
def paper_orbit():
    return orbit_of(None)


def nontrivial(check):
    fl = check.orbit.floquet
    return fl.multipliers[~fl.trivial]


def test_point_description_rub_orbit_is_the_paper_orbit(paper_orbit):
    paper_summary, paper = paper_orbit
    summary, check = orbit_of(POINT)
    assert check.found and paper.found
    # the same fixed point: the description's q and ring are the paper's x_r, y_r and x_b, y_b
    off = check.orbit.system.case.stations.model.offsets()
    o, ob = check.orbit.state, int(off[SL.O_B])
    p = paper.orbit.state
    c_r = paper.orbit.system.case.system.bearing.clearance
    assert np.abs(o[off[SL.O_Q] : off[SL.O_Q] + 2] - p[[L.XR, L.YR]]).max() < 1e-9 * c_r
    assert np.abs(o[ob : ob + 2] - p[[L.XB, L.YB]]).max() < 1e-9 * c_r
    assert summary["mean_contact_force"] == pytest.approx(
        paper_summary["mean_contact_force"], rel=1e-12
    )
    # the same multipliers, to the finite differences' rounding (measured: 6e-8)
    a, b = nontrivial(paper), nontrivial(check)
    assert len(a) == len(b) == 10  # rotor, ring, integral: 4 + 4 + 2
    for mu in a:
        assert np.min(np.abs(b - mu)) < 1e-6
    assert summary["governing_bearing"] == "AB"
    assert summary["AB.mean_contact_force"] == summary["mean_contact_force"]


def test_point_description_at_the_asymptotic_horizon_is_the_papers_figure_4():
    """Figure 4's rub is transient, and the rotor recovers on its own at 2.153 s (docs/guide/attractors.md):
    the description finds both, the rub end to the bit (both run the same step grid)."""
    results = []
    for system in (None, POINT):
        doc = yaml.safe_load(study(system, FIG4))
        doc["integration"].update(horizon="asymptotic", save_every=1000)
        ((case,),) = [load_study_text(yaml.safe_dump(doc)).cases()]
        results.append(simulate(case).metrics)
    paper, point = results
    assert point["outcome"] == paper["outcome"] == "transient_rub"
    assert point["destination"] == "recovered"
    assert point["rub_end_time"] == paper["rub_end_time"]
    assert point["rub_end_time"] == pytest.approx(2.153, abs=5e-4)
    assert point["orbit_max_multiplier"] == pytest.approx(paper["orbit_max_multiplier"], rel=1e-8)


def test_symmetric_rigid_rotor_rub_orbit_holds_the_paper_orbit(paper_orbit):
    """Translation is an invariant subspace of the symmetric rigid rotor: its monodromy
    there is the paper's, so every paper multiplier is one of the rigid rotor's; tilt adds
    ten of its own, all inside the unit circle here."""
    paper_summary, paper = paper_orbit
    summary, check = orbit_of(rigid())
    got = nontrivial(check)
    assert len(got) == 20
    for mu in nontrivial(paper):
        assert np.min(np.abs(got - mu)) < 1e-6
    assert summary["max_multiplier"] == pytest.approx(paper_summary["max_multiplier"], rel=1e-7)
    for name in ("A", "B"):
        assert summary[f"{name}.mean_contact_force"] == pytest.approx(
            paper_summary["mean_contact_force"], rel=1e-10
        )


@pytest.fixture(scope="module")
def flexible_orbit():
    """The flexible rotor's levitated orbit, after its recovery from a conical knock."""
    cases = [{"name": "conical", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}]
    return orbit_of(FLEXIBLE, cases, t_end=0.3)


def test_flexible_rotor_multipliers_against_a_perturbation_integrated(flexible_orbit):
    """A deviation along the leading Floquet vector, integrated n periods, is mu^n times
    itself: a check of the finite-difference monodromy by plain integration."""
    summary, check = flexible_orbit
    orbit = check.orbit
    ps = orbit.system
    assert check.found and summary["contact_fraction"] == 0.0
    fl = orbit.floquet
    # trivial: the two work sums and both rings' actuator states (no law): 2 + 2 x 2; the
    # rest (q, q', two rings, two integrals) feed back
    n = int(ps.case.stations.model.offsets()[SL.O_N])
    assert int(fl.trivial.sum()) == 6 and ps.model.size == 2 * n + 2 * 4 + 2 * 2 + 2 * 2 + 2
    v = fl.right
    d = 2e-3 * v.real if np.abs(v.imag).max() > 0 else 1e-3 * v.real
    n = 10
    Y, _, status = ps.flow(
        np.array([orbit.state + d * ps.scales, orbit.state]), orbit.t0, n_steps=ps.n_steps * n
    )
    assert status == L.STATUS_OK
    ratio = fl.deviation((Y[0] - Y[1]) / ps.scales) / fl.deviation(d)
    assert ratio == pytest.approx(fl.leading**n, rel=1e-3)
    assert abs(ratio) < 0.9  # and it decays: the levitated flexible rotor is stable


def test_orbit_command_on_a_description_writes_every_bearing(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(study(rigid(), FIG4))
    out = tmp_path / "orbit.h5"
    res = CliRunner().invoke(app, ["orbit", str(path), "--json", "--output", str(out)])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.output[res.output.index("{") :])
    assert summary["governing_bearing"] in ("A", "B") and summary["converged"]
    assert summary["stable"] is False
    with h5py.File(out) as h5:
        g = h5["orbit"]
        assert list(g.attrs["bearings"]) == ["A", "B"]
        n = len(g["t"])
        assert g["rotor"].shape == g["bearing"].shape == (n, 2, 2)
        assert g["contact_force"].shape == (n, 2)
        # the orbit's mean contact force is the file's force averaged over the period
        fc = g["contact_force"][:-1].mean(axis=0)
        assert fc == pytest.approx([summary["A.mean_contact_force"],
                                    summary["B.mean_contact_force"]], rel=1e-9)  # fmt: skip


def test_a_supervised_description_is_solved_as_its_supervisors_stood():
    """The rigid rotor under the supervisor at both bearings (tests/test_supervised_orbits.py
    checks the orbit itself against the open-loop actuation): solved with each supervisor as
    it stood at the end, not deciding; the follow-on's case has them live."""
    cases = [{**FIG4[0], "supervisor": {"amplitude": 1.05e-4, "phase_deg": 180,
                                        "unbalance_phase": "true"}}]  # fmt: skip
    summary, check = orbit_of(rigid(), cases)
    assert summary["converged"] and check.orbit.system.case.supervisor is None
    live = check.going_on(None)
    assert live.supervisor is not None and live.stations.ctrl[:, L.C_SUP].all()


def test_orbit_of_a_description_is_not_the_one_of_the_paper_system_cached():
    """The orbit cache keys a description by its model too: the point description and the
    paper's rotor are two systems, though their bearing's point system is one."""
    from auxbear.attractors.orbit_cache import system_key

    (paper,) = load_study_text(study(None, FIG4)).cases()
    (point,) = load_study_text(study(POINT, FIG4)).cases()
    (stiffer,) = load_study_text(
        study({**POINT, "auxiliary_bearings": [{"name": "AB", "mount": {"damping": 900.0}}]}, FIG4)
    ).cases()
    keys = {system_key(c) for c in (paper, point, stiffer)}
    assert len(keys) == 3


def test_continuation_over_a_station_path_is_the_paper_branch():
    """``auxbear continue`` over ``auxiliary_bearings.AB.mount.damping`` of the point
    description traces the paper's branch over ``mount.damping``, point for point."""
    from auxbear.attractors.branch import continue_case

    branches = []
    for system, path in ((None, "mount.damping"), (POINT, "auxiliary_bearings.AB.mount.damping")):
        loaded = load_study_text(study(system, FIG4))
        branches.append(continue_case(loaded, None, path, 3000.0, 3400.0, step=0.3,
                                      max_step=0.5)[1])  # fmt: skip
    paper, point = branches
    assert point.stop == paper.stop == "reached 3400"
    assert np.allclose(point.p, paper.p, rtol=1e-9)
    for a, b in zip(paper.info, point.info, strict=True):
        assert b["mean_contact_force"] == pytest.approx(a["mean_contact_force"], rel=1e-9)
    for a, b in zip(paper.multipliers, point.multipliers, strict=True):
        assert np.max(np.abs(b)) == pytest.approx(np.max(np.abs(a)), abs=1e-6)


def test_continuation_over_a_station_that_does_not_exist_is_one_line():
    from auxbear.attractors.branch import continue_case

    loaded = load_study_text(study(POINT, FIG4))
    with pytest.raises(StudyError, match="XX"):
        continue_case(loaded, None, "auxiliary_bearings.XX.mount.damping", 3000.0, 3400.0)


@pytest.mark.parametrize("phase", [0.0, 70.0])
def test_estimated_unbalance_phase_on_a_description(phase):
    """A description's supervisor phased from its estimated unbalance phase: each bearing's
    estimate lies within 4 standard errors of the true phase (1 um of sensor noise) plus the
    linear model's own bias (6.0e-4 rad noise-free, on this rotor as on the paper's), the
    point description's is the paper rotor's estimator's (the same record and noise draw),
    and the case runs with the estimate recorded."""
    import math

    from auxbear.model.estimate import estimate_unbalance_phase
    from auxbear.rotors.phase_estimate import estimate_phases

    sup = {"amplitude": 1.05e-4, "phase_deg": 180, "unbalance_phase": "estimated",
           "sensor_noise": 1e-6, "estimation_time": 0.1}  # fmt: skip
    cases = [{**FIG4[0], "supervisor": sup}]
    described = copy_with_phase(rigid(), phase)
    (case,) = load_study_text(study(described, cases, t_end=0.1)).cases()
    for est in estimate_phases(case.stations, 1e-6, 0.1):
        error = math.remainder(est.phase - math.radians(phase), 2 * math.pi)
        assert abs(error) < 4 * est.std + 1e-3 and 0 < est.std < 0.01
    (point,) = load_study_text(study(copy_with_phase(POINT, phase), cases, t_end=0.1)).cases()
    (paper,) = load_study_text(study(None, cases, t_end=0.1, parameters={
        "rotor": {"unbalance_phase_deg": phase}})).cases()  # fmt: skip
    ours = estimate_phases(point.stations, 1e-6, 0.1)[0]
    theirs = estimate_unbalance_phase(paper.system, 1e-6, 0.1)
    assert ours.phase == pytest.approx(theirs.phase, abs=1e-9)
    assert ours.std == pytest.approx(theirs.std, rel=1e-9)
    m = simulate(case).metrics
    assert m["unbalance_phase_estimate_deg"] == pytest.approx(phase, abs=1.0)
    assert "A.unbalance_phase_estimate_deg" in m and "B.unbalance_phase_estimate_deg" in m


def copy_with_phase(system: dict, phase: float) -> dict:
    out = {**system, "unbalances": [{**u, "phase_deg": phase} for u in system["unbalances"]]}
    return out
