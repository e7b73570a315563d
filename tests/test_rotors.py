"""Rotor descriptions (``auxbear.rotors``): the paper as the one-station special case, rigid
rotors with tilt, flexible shafts reduced modally, checked against the point-rotor kernel,
closed forms, the full (unreduced) model and energy conservation."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from auxbear.attractors.asymptotic import ASYMPTOTIC_METRICS
from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.model.shaft import Section, assemble, free_free_frequencies
from auxbear.model.system import System
from auxbear.rotors.campbell import paper_description
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.linearised import modes
from auxbear.rotors.model import station_model
from auxbear.study import load_study_text
from tests.helpers import complex_xy

ROOT = Path(__file__).resolve().parents[1]
FLEXIBLE = yaml.safe_load((ROOT / "studies/systems/flexible-shaft.yaml").read_text())
POINT = {
    "rotor": {"kind": "point"},
    "unbalances": [{"magnitude": 4.25e-4}],
    "magnetic_bearings": [{"name": "MB"}],
    "auxiliary_bearings": [{"name": "AB"}],
}
A_ARM = 0.15  # magnetic bearings at +-A_ARM from the rigid rotor's centre of mass [m]


def rigid(**rotor) -> dict:
    """Twice the paper's rotor as a rigid body, symmetric: each magnetic bearing carries m_r."""
    return {
        "rotor": {"kind": "rigid", "mass": 8.5, "polar_inertia": 0.01,
                  "transverse_inertia": 0.12, "center_of_mass": 0.2, **rotor},
        "unbalances": [{"position": 0.2, "magnitude": 8.5e-4}],
        "magnetic_bearings": [{"name": "A", "position": 0.2 - A_ARM},
                              {"name": "B", "position": 0.2 + A_ARM}],
        "auxiliary_bearings": [{"name": "A", "position": 0.02}, {"name": "B", "position": 0.38}],
    }  # fmt: skip


def study(system, cases, t_end=0.2, dt=2e-6, **extra) -> str:
    doc = {"name": "s", "integration": {"method": "rk4", "dt": dt, "t_end": t_end,
                                        "horizon": "t_end", "save_every": 1}, "cases": cases,
           "metrics": {"final_window": min(0.05, t_end / 2)}}  # fmt: skip
    if system is not None:
        doc["system"] = system
    doc.update(extra)
    return yaml.safe_dump(doc)


def run(text):
    return [(c, simulate(c)) for c in load_study_text(text).cases()]


def close(a: dict, b: dict, rel: float):
    """The trajectory's metrics agree (a rub's orbit check, which the multi-station model
    does not have, is left out)."""
    keys = [
        k for k, v in a.items() if isinstance(v, float) and k in b and k not in ASYMPTOTIC_METRICS
    ]
    for k in keys:
        if isinstance(a[k], float) and math.isfinite(a[k]):
            assert b[k] == pytest.approx(a[k], rel=rel, abs=1e-12), k


# --- the paper as the one-station special case ---------------------------------------------
@pytest.mark.parametrize("beta", [-135, 135, 45, -45, 90])
def test_point_description_reproduces_the_paper_kernel(beta):
    """Same outcome and metrics as the paper's own kernel: the arithmetic differs only in
    order (1/m as a matrix), which moves the metrics in their 11th digit at most (measured
    7e-12 over these cases)."""
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": beta}}]
    ((_, paper),) = run(study(None, cases))
    ((_, point),) = run(study(POINT, cases))
    assert point.metrics["outcome_at_t_end"] == paper.metrics["outcome_at_t_end"]
    assert point.metrics["contact_events"] == paper.metrics["contact_events"]
    close(paper.metrics, point.metrics, 1e-8)
    assert np.abs(point.rotor - paper.rotor).max() < 1e-12


CONTROLLED = {
    "law-bearing": {"control": {"law": "bearing", "delta_damping": 15000, "start": 0.05},
                    "actuator": {"stroke": 1.5e-4, "force_limit": 1.0e4}},
    "law-relative": {"control": {"law": "relative", "gain": 0.3, "start": 0.0},
                     "actuator": {"stroke": 1.5e-4, "force_limit": 1.0e4}},
    "law-anticipation": {"control": {"law": "anticipation", "gain": 1.0, "lookahead": 2.0e-4,
                                     "trigger_radius": 4.0e-4, "start": 0.0},
                         "actuator": {"stroke": 1.5e-4, "force_limit": 1.0e4}},
    "law-force": {"control": {"law": "force", "gain": 1.0, "start": 0.05},
                  "actuator": {"stroke": 1.5e-4, "force_limit": 1.0e4}},
    "supervisor": {"supervisor": {"amplitude": 1.05e-4, "phase_deg": 180, "detect_revolutions": 5,
                                  "detect_fraction": 0.9, "stop_revolutions": 10,
                                  "unbalance_phase": "true"},
                   "actuator": {"stroke": 1.5e-4, "force_limit": 1.0e4}},
    "orbit": {"actuation": {"kind": "circular", "amplitude": 1.05e-4, "phase_deg": 180,
                            "start": 0.01}},
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(CONTROLLED))
def test_point_description_runs_actuators_laws_and_supervisor_as_the_paper_kernel(name):
    """Each auxiliary bearing's actuator is the paper kernel's (``rhs.actuator``): on the
    one-station description, the Figure 4 rub under each closed-loop law (i)-(iv), the
    supervisor and an open-loop orbit gives the paper kernel's results."""
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}, **CONTROLLED[name]}]
    ((_, paper),) = run(study(None, cases, t_end=0.25))
    ((_, point),) = run(study(POINT, cases, t_end=0.25))
    assert point.metrics["outcome_at_t_end"] == paper.metrics["outcome_at_t_end"]
    close(paper.metrics, point.metrics, 1e-7)
    assert np.abs(point.rotor - paper.rotor).max() < 1e-11


EVENTS = {
    # Figure 6: the mount's damping raised at 50 ms
    "damping-event": ({}, [{"t": 0.05, "set": {"mount.damping": 17500.0}}]),
    # a drop: gravity, the magnetic bearing fails at 10 ms
    "drop": ({"environment": {"gravity": 9.81}},
             [{"t": 0.01, "set": {"magnetic_bearing.enabled": False}}]),
    # a loss of force capacity
    "capacity": ({}, [{"t": 0.02, "set": {"magnetic_bearing.F_max": 800.0}}]),
}  # fmt: skip
STATION_KEYS = {"mount.damping": "auxiliary_bearings.AB.mount.damping",
                "magnetic_bearing.enabled": "magnetic_bearings.MB.enabled",
                "magnetic_bearing.F_max": "magnetic_bearings.MB.F_max"}  # fmt: skip


@pytest.mark.parametrize("name", sorted(EVENTS))
def test_point_description_takes_events_and_gravity_as_the_paper_kernel(name):
    """Events by station (``auxiliary_bearings.AB.mount.damping``) and gravity on the
    one-station description against the paper kernel's own schedule and gravity."""
    parameters, events = EVENTS[name]
    paper_case = {"name": "c", "initial": {"V": 0.3, "beta_deg": 135}, "events": events}
    ((_, paper),) = run(study(None, [paper_case], parameters=parameters))
    station_events = [{"t": e["t"], "set": {STATION_KEYS[k]: v for k, v in e["set"].items()}}
                      for e in events]  # fmt: skip
    point_case = {**paper_case, "events": station_events}
    ((_, point),) = run(study({**POINT, **parameters}, [point_case]))
    assert point.metrics["outcome_at_t_end"] == paper.metrics["outcome_at_t_end"]
    close(paper.metrics, point.metrics, 1e-7)
    assert np.abs(point.rotor - paper.rotor).max() < 1e-11


def test_paper_description_is_table1():
    """``paper_description`` (what ``auxbear modes`` uses for paper-table1) is POINT."""
    expected = {**POINT, "auxiliary_bearings": [{"name": "AB", "journal_radius": 15e-3}],
                "unbalances": [{"magnitude": 4.25 * 1.0e-4}]}  # m_r e  # fmt: skip
    assert paper_description(System()) == RotorSystem.model_validate(expected)


def test_symmetric_rigid_rotor_in_translation_is_two_paper_rotors():
    """A rigid rotor of twice the mass, symmetric about its centre of mass, started in pure
    translation never tilts: each bearing sees Figure 4's rub exactly."""
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}}]
    ((_, paper),) = run(study(None, cases))
    ((case, res),) = run(study(rigid(), cases))
    for name in ("A", "B"):
        assert res.metrics[f"{name}.outcome"] == "persistent_rub"
        assert res.metrics[f"{name}.final_mean_contact_force"] == pytest.approx(
            paper.metrics["final_mean_contact_force"], rel=1e-9
        )
    off = case.stations.model.offsets()
    tilt = res.state[:, off[SL.O_Q] + 2 : off[SL.O_Q] + 4]
    assert np.abs(tilt).max() < 1e-12  # [rad]: rounding (the arms differ in the last bit)


def test_conical_start_tilts_and_touches_both_bearings():
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}]
    ((case, res),) = run(study(rigid(), cases, t_end=0.05))
    za, zb = res.station_rotor[0, 0], res.station_rotor[0, 1]
    c_r = 0.5e-3
    assert za == pytest.approx([-c_r, 0], abs=1e-15) and zb == pytest.approx([c_r, 0], abs=1e-15)
    assert res.metrics["A.peak_contact_force"] > 0 and res.metrics["B.peak_contact_force"] > 0


# --- modes against closed forms ------------------------------------------------------------
@pytest.mark.parametrize("gravity", [9.81, 200.0])
def test_modes_under_gravity_are_the_paper_kernels_linearised_at_its_load(gravity):
    """``auxbear modes`` under gravity linearises each magnetic bearing at the loaded
    equilibrium (the integral holding the sensor at the centre): the one-station
    description's modes against the eigenvalues of a finite-difference Jacobian of the
    paper kernel's own right-hand side at its levitated rest state (``static_offset``)."""
    from auxbear.execution.levitated import static_offset
    from auxbear.kernel import layout as L
    from auxbear.kernel.pack import mount_schedule, pack_parameters
    from auxbear.kernel.rhs import rhs
    from auxbear.model.control import control_array
    from auxbear.study import build_system

    system = build_system({"environment": {"gravity": gravity}, "rotor": {"eccentricity": 0.0}},
                          "t")  # fmt: skip
    y0 = static_offset(system)
    P, mount = pack_parameters(system), mount_schedule(system)
    act, ctrl = np.zeros((0, 5)), control_array(None, None, None)
    states = [L.XR, L.YR, L.VXR, L.VYR, L.IX, L.IY]  # the levitated rotor (rings apart)

    def f(y):
        dydt, diag = np.zeros(L.N_STATE), np.zeros(L.N_DIAG)
        rhs(0.0, y, P, mount, act, ctrl, dydt, diag)
        return dydt[states]

    J = np.empty((6, 6))
    for j, k in enumerate(states):
        h = 1e-6 * (2.5e-4 if k in (L.XR, L.YR) else 2.5e-4 * (1000 if k in (L.VXR, L.VYR)
                                                                  else 1e-3))  # fmt: skip
        yp, ym = y0.copy(), y0.copy()
        yp[k] += h
        ym[k] -= h
        J[:, j] = (f(yp) - f(ym)) / (2 * h)
    lam = np.linalg.eigvals(J)
    expected = sorted(lam.imag[lam.imag > 1.0] / (2 * np.pi))
    got = sorted(m.frequency_hz for m in modes(station_model(paper_description(system)),
                                               system.rotor.speed))  # fmt: skip
    assert got == pytest.approx(expected, rel=1e-7)
    # the load splits the two axes' modes; the bearing linearised at the centre would not
    centre = modes(station_model(paper_description(build_system({}, "t"))), system.rotor.speed)
    assert abs(got[0] - centre[0].frequency_hz) > 1e3 * 1e-7 * got[0]  # 6.7e-4 at 1 g


def test_modes_under_gravity_without_integral_action_is_one_line():
    d = rigid()
    d["environment"] = {"gravity": 9.81}
    for mb in d["magnetic_bearings"]:
        mb["w_I"] = 0.0
    from auxbear.rotors.linearised import rk4_limit

    model = station_model(RotorSystem.model_validate(d))
    with pytest.raises(StudyError, match="integral action"):
        modes(model, 1000.0)
    assert rk4_limit(model).dt_max > 0  # a run's step limit: the centre's linearisation


def test_rigid_rotor_gyroscopic_splitting_against_closed_form():
    """Without damping and integral, each bearing is a spring k = m_share w_n^2 (the gain
    rule), so the cylindrical mode is at w_n and the conical ones solve
    I_t w^2 -+ I_p Omega w - 2 k a^2 = 0."""
    d = rigid()
    for mb in d["magnetic_bearings"]:
        mb.update(zeta=0.0, w_I=0.0)
    model = station_model(RotorSystem.model_validate(d))
    m, I_p, I_t, w_n = 8.5, 0.01, 0.12, 440.0
    k = m / 2 * w_n**2
    for speed in (0.0, 1000.0, 3000.0):
        found = modes(model, speed)
        fwd = [2 * math.pi * x.frequency_hz for x in found if x.whirl == "forward"]
        bwd = [2 * math.pi * x.frequency_hz for x in found if x.whirl == "backward"]
        disc = math.sqrt((I_p * speed) ** 2 + 8 * I_t * k * A_ARM**2)
        assert sorted(fwd) == pytest.approx(
            sorted([w_n, (I_p * speed + disc) / (2 * I_t)]), rel=1e-9
        )
        assert sorted(bwd) == pytest.approx(
            sorted([w_n, (-I_p * speed + disc) / (2 * I_t)]), rel=1e-9
        )
        assert all(abs(x.damping_ratio) < 1e-9 for x in found)


def test_free_free_shaft_through_the_description_is_euler_bernoulli_and_assemble():
    """A slender uniform shaft described in a study: its free-free modes are the hand
    assembly's, and within 4e-4 of the Euler-Bernoulli beam's (test_shaft)."""
    D, L = 0.005, 1.0
    d = {
        "rotor": {"kind": "shaft", "sections": [{"length": L, "outer_diameter": D, "elements": 64}],
                  "reduction": {"method": "none"}},
        "magnetic_bearings": [{"name": "A", "position": 0.0}],
        "auxiliary_bearings": [{"name": "A", "position": L}],
    }  # fmt: skip
    model = station_model(RotorSystem.model_validate(d))
    found = [x.frequency_hz * 2 * math.pi for x in modes(model, 0.0, free_free=True)][::2][:3]
    E, RHO = 2.1e11, 7850.0
    A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    eb = [
        b**2 * math.sqrt(E * I / (RHO * A)) / L**2
        for b in (4.7300407448627, 7.8532046240958, 10.9956078380017)
    ]
    assert found == pytest.approx(eb, rel=4e-4)
    hand = free_free_frequencies(assemble([Section(L, D, 0.0, 64)], E, 0.3, RHO), 3)
    assert found == pytest.approx(list(hand), rel=1e-7)  # state-space against symmetric eig


def test_reduction_keeps_the_kept_modes_exactly():
    """The Ritz basis holds the kept free-free modes, so they are reproduced to rounding."""
    full = copy.deepcopy(FLEXIBLE)
    full["rotor"]["reduction"] = {"method": "none"}
    red = copy.deepcopy(FLEXIBLE)
    red["rotor"]["reduction"] = {"modes": 4}
    f_full = [
        x.frequency_hz for x in modes(station_model(RotorSystem.model_validate(full)), 0.0, True)
    ]
    f_red = [
        x.frequency_hz for x in modes(station_model(RotorSystem.model_validate(red)), 0.0, True)
    ]
    assert f_red[:8] == pytest.approx(f_full[:8], rel=1e-8)
    assert all(a >= b * (1 - 1e-9) for a, b in zip(f_red, f_full, strict=False))  # Ritz: above


# --- reduced against full on a contact trajectory -----------------------------------------
CONTACT_CASE = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}]


def flexible_run(reduction: dict):
    d = copy.deepcopy(FLEXIBLE)
    d["rotor"]["reduction"] = {**reduction, "modal_damping": 0.005}
    ((case, res),) = run(study(d, CONTACT_CASE, t_end=0.1, dt=1e-6))
    return case, res


@pytest.fixture(scope="module")
def full_flexible_run():
    return flexible_run({"method": "none"})


@pytest.mark.slow
@pytest.mark.parametrize("kept, orbit_tol, force_tol", [(4, 0.015, 0.05), (12, 0.001, 0.005)])
def test_reduced_shaft_follows_the_full_model_through_contact(
    full_flexible_run, kept, orbit_tol, force_tol
):
    """The flexible rotor knocked into both auxiliary bearings (conical, V = 0.3 m/s), 0.1 s,
    reduced against all 68 DOF. The orbits converge with the modes kept (measured, of c_r:
    2.7 %, 1.1 %, 0.15 %, 0.023 % for 2, 4, 8, 12 modes); an impact's peak force needs the
    modes near the contact's own frequency and converges late (+4.5 %, +3.7 %, +5.0 %,
    -0.15 %)."""
    full_case, full = full_flexible_run
    case, red = flexible_run({"modes": kept})
    assert full_case.stations.model.size == 68 and case.stations.model.size < 68
    c_r = 0.5e-3
    assert np.abs(red.station_rotor - full.station_rotor).max() < orbit_tol * c_r
    for name in ("A", "B"):
        assert red.metrics[f"{name}.peak_contact_force"] == pytest.approx(
            full.metrics[f"{name}.peak_contact_force"], rel=force_tol
        )
        assert red.metrics[f"{name}.outcome"] == full.metrics[f"{name}.outcome"]
        assert red.metrics[f"{name}.contact_events"] == full.metrics[f"{name}.contact_events"]


# --- energy --------------------------------------------------------------------------------
def hertz_potential(f, delta, K):
    """Potential of the Hertz line contact at force f and penetration delta: the integral of
    f d(delta) with delta = (f/K)(2/3 + ln(C/f)) is f delta / 2 - f^2 / (4 K) (by parts)."""
    return np.where(f > 0, f * delta / 2 - f**2 / (4 * K), 0.0)


def energy_drift(kind: str, dt: float) -> tuple[float, int]:
    """Largest relative change of the total energy over 20 ms, and the contacts made."""
    d = copy.deepcopy(rigid() if kind == "rigid" else FLEXIBLE)
    d["unbalances"] = []
    for mb in d["magnetic_bearings"]:
        mb["enabled"] = False
    for ab in d["auxiliary_bearings"]:
        ab["contact"] = {"friction": 0.0}
        ab["mount"] = {"damping": 0.0}
    if kind == "shaft":
        d["rotor"]["reduction"] = {"modes": 4}
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}]
    ((case, res),) = run(study(d, cases, t_end=0.02, dt=dt))
    model = case.stations.model
    off = model.offsets()
    n = model.size
    q = res.state[:, off[SL.O_Q] : off[SL.O_Q] + n]
    v = res.state[:, off[SL.O_V] : off[SL.O_V] + n]
    energy = 0.5 * np.einsum("ti,ij,tj->t", v, model.M, v) + 0.5 * np.einsum(
        "ti,ij,tj->t", q, model.K, q
    )
    for b, s in enumerate(model.bearing_systems):
        o = off[SL.O_B] + SL.BEARING_STATE * b
        zb, vb = res.state[:, o : o + 2], res.state[:, o + 2 : o + 4]
        energy += 0.5 * s.bearing.mass * (vb**2).sum(1) + 0.5 * s.mount.stiffness * (zb**2).sum(1)
        delta = np.hypot(*(res.station_rotor[:, b] - zb).T) - s.bearing.clearance
        energy += hertz_potential(res.station_force[:, b], delta, s.hertz().K)
    return np.abs(energy - energy[0]).max() / energy[0], res.metrics["contact_events"]


@pytest.mark.parametrize("kind", ["rigid", "shaft"])
def test_energy_is_conserved_without_damping_friction_or_feedback(kind):
    """Magnetic bearings failed, no friction, no mount damping, no unbalance, no material
    damping; spinning (the gyroscopic forces do no work): kinetic + strain + mount + contact
    energy stays constant through some 35 impacts at the two bearings, to RK4's error. That
    error converges more slowly than dt^4 here, since each impact's onset is not smooth (the
    Hertz law's f ~ delta / ln(1/delta)): measured on the rigid rotor 3.3e-5, 6.1e-6, 1.9e-6
    at dt = 1, 0.5, 0.25 us."""
    coarse, events = energy_drift(kind, 5e-7)
    fine, _ = energy_drift(kind, 2.5e-7)
    assert events >= 10
    assert fine < 5e-6
    assert fine < coarse / 2  # converging


# --- the description's paths, errors -------------------------------------------------------
def test_sweep_by_station_name_changes_that_station_only():
    text = study(rigid(), [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}}], t_end=0.01,
                 sweep={"auxiliary_bearings.B.mount.damping": [1000.0, 7000.0]})  # fmt: skip
    cases = load_study_text(text).cases()
    got = [[a.mount.damping for a in c.stations.model.system.auxiliary_bearings] for c in cases]
    assert got == [[2500.0, 1000.0], [2500.0, 7000.0]]
    assert cases[1].name == "c[damping=7000]"


def event(values: dict) -> dict:
    return {"cases": [{"name": "c", "events": [{"t": 0.001, "set": values}]}]}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"sweep": {"auxiliary_bearings.C.mount.damping": [1.0]}}, "no entry 'C'"),
        ({"sweep": {"mount.damping": [1.0]}}, "override one of rotor, unbalances"),
        ({"integration": {"method": "rk4", "dt": 1e-4, "t_end": 0.01}}, "RK4 stability limit"),
        ({"cases": [{"name": "c", "initial": {"rotor_position": [0.0, 0.0]}}]}, "rotor_position"),
        (
            {"cases": [{"name": "c", "actuation": {"kind": "circular", "amplitude": 1e-4}}]},
            "name the auxiliary bearing",
        ),
        (event({"auxiliary_bearings.C.mount.damping": 1.0}), "no auxiliary_bearings 'C'"),
        (event({"mount.damping": 1.0}), "names no station"),
        (event({"auxiliary_bearings.A.mount.damping": 1.0e7}), "RK4 stability limit"),
    ],
)
def test_bad_descriptions_are_one_line_errors(change, message):
    doc = yaml.safe_load(
        study(rigid(), [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}}], t_end=0.01)
    )
    doc.update(change)
    with pytest.raises(StudyError, match=message) as err:
        load_study_text(yaml.safe_dump(doc)).cases()
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "system, message",
    [
        (
            {**POINT, "auxiliary_bearings": [{"name": "AB", "position": 0.1}]},
            "point rotor has one station",
        ),
        ({**rigid(), "auxiliary_bearings": [{"name": "A"}, {"name": "A"}]}, "duplicate names"),
    ],
)
def test_impossible_descriptions_name_the_problem(system, message):
    text = study(system, [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}}], t_end=0.01)
    with pytest.raises(StudyError, match=message):
        load_study_text(text).cases()


def test_station_events_on_the_paper_system_are_one_line_errors():
    case = {
        "name": "c",
        "events": [{"t": 0.01, "set": {"auxiliary_bearings.A.mount.damping": 1.0}}],
    }
    with pytest.raises(StudyError, match="names a station"):
        load_study_text(study(None, [case], t_end=0.02)).cases()


@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_levitated_start_is_the_paper_rotors_levitated_orbit(gravity):
    """The one-station description's levitated start is Newton-refined on the nonlinear
    model, as the paper rotor's is: the same orbit, to 1e-12 c_r (measured 1e-14), under
    gravity too (the integral carrying the weight). The linearised guess it starts from is
    1.5e-3 c_r off."""
    from auxbear.execution.levitated import with_levitated_start
    from auxbear.kernel import layout as L

    cases = [{"name": "c", "initial": {"levitated": True}}]
    (paper,) = load_study_text(study(None, cases, parameters={
        "environment": {"gravity": gravity}})).cases()  # fmt: skip
    (point,) = load_study_text(study({**POINT, "environment": {"gravity": gravity}},
                                     cases)).cases()  # fmt: skip
    c_r = paper.system.bearing.clearance
    a, guess = with_levitated_start(paper).y0, point.y0
    b = with_levitated_start(point).y0
    off = point.stations.model.offsets()
    q, ob, oi = int(off[SL.O_Q]), int(off[SL.O_B]), int(off[SL.O_I])
    assert np.abs(b[q : q + 2] - a[[L.XR, L.YR]]).max() < 1e-12 * c_r
    assert np.abs(b[ob : ob + 2] - a[[L.XB, L.YB]]).max() < 1e-12 * c_r
    w_i = paper.system.magnetic_bearing.w_I
    assert np.abs(b[oi : oi + 2] - a[[L.IX, L.IY]]).max() < 1e-12 * c_r / w_i
    assert np.abs(guess[q : q + 2] - a[[L.XR, L.YR]]).max() > 1e-4 * c_r  # refined, not given
    ((_, run_point),) = run(study(POINT, cases, t_end=0.05))
    assert run_point.metrics["outcome"] == "no_contact"


SHOCK = {"kind": "base_shock", "peak_g": 20, "duration": 0.005, "direction_deg": 45, "start": 0.001}


def test_point_description_takes_a_base_shock_as_the_paper_kernel():
    """A base shock from levitation (studies/shock.yaml's pulse): the one-station
    description's housing acceleration on rotor and ring is the paper kernel's."""
    cases = [{"name": "c", "initial": {"levitated": True}, "disturbance": SHOCK}]
    ((_, paper),) = run(study(None, cases, t_end=0.1))
    ((_, point),) = run(study(POINT, cases, t_end=0.1))
    assert paper.metrics["contact_events"] > 0  # the shock knocks it into the bearing
    assert point.metrics["outcome_at_t_end"] == paper.metrics["outcome_at_t_end"]
    assert point.metrics["contact_events"] == paper.metrics["contact_events"]
    close(paper.metrics, point.metrics, 1e-7)
    assert np.abs(point.rotor - paper.rotor).max() < 1e-11


def test_base_shock_on_a_symmetric_rigid_rotor_is_two_paper_rotors():
    """The housing's acceleration acts on every mass: the symmetric rigid rotor, shocked
    from levitation, stays in translation and each bearing sees the paper rotor's shock."""
    cases = [{"name": "c", "initial": {"levitated": True}, "disturbance": SHOCK}]
    ((_, paper),) = run(study(None, cases, t_end=0.05))
    ((case, res),) = run(study(rigid(), cases, t_end=0.05))
    assert paper.metrics["contact_events"] > 0
    for b, name in enumerate(("A", "B")):
        assert res.metrics[f"{name}.peak_contact_force"] == pytest.approx(
            paper.metrics["peak_contact_force"], rel=1e-6
        )
        assert np.abs(res.station_rotor[:, b] - paper.rotor).max() < 1e-9
    off = case.stations.model.offsets()
    assert np.abs(res.state[:, off[SL.O_Q] + 2 : off[SL.O_Q] + 4]).max() < 1e-12  # no tilt


@pytest.mark.parametrize("drop", [False, True], ids=["rub", "drop"])
def test_point_description_spins_down_with_its_races_as_the_paper_kernel(drop):
    """Spin free and a race with inertia and drag under the regularised friction law
    (tests/test_drop.py's rub and drop): the one-station description's spin, race and
    friction are the paper kernel's."""
    rotor = {"spin": "free", "rundown_speed": 999.5}
    contact = {"friction": 0.15, "friction_law": "regularized", "slip_velocity": 0.05}
    bearing = {"race_inertia": 1.2e-5, "race_drag": 1e-5}
    paper_parameters = {"rotor": {**rotor, "polar_inertia": 2e-3}, "contact": contact,
                        "bearing": bearing}  # fmt: skip
    point = {**POINT, "rotor": {"kind": "point", **rotor, "spin_inertia": 2e-3},
             "auxiliary_bearings": [{"name": "AB", "contact": contact, "bearing": bearing}]}  # fmt: skip
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}}]
    if drop:
        paper_parameters["environment"] = point["environment"] = {"gravity": 9.81}
        # from the same knock, not the levitated start: each kernel's start is its own
        # Newton solve, equal only to its tolerance, which the impacts would amplify
        cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135},
                  "events": [{"t": 0.01, "set": {"magnetic_bearing.enabled": False}}]}]  # fmt: skip
        station_cases = [{**cases[0], "events": [
            {"t": 0.01, "set": {"magnetic_bearings.MB.enabled": False}}]}]  # fmt: skip
    else:
        station_cases = cases
    ((_, paper),) = run(study(None, cases, t_end=0.1, parameters=paper_parameters))
    ((case, got),) = run(study(point, station_cases, t_end=0.1))
    from auxbear.kernel import layout as L

    assert paper.metrics["contact_events"] > 0
    assert got.metrics["outcome_at_t_end"] == paper.metrics["outcome_at_t_end"]
    # the drop's impacts amplify the kernels' different order of arithmetic (the
    # description's matrix products)
    close(paper.metrics, got.metrics, 1e-7)
    assert np.abs(got.rotor - paper.rotor).max() < (1e-9 if drop else 1e-11)
    off = case.stations.model.offsets()
    spin = got.state[:, off[SL.O_TH] + 1]
    race = got.state[:, off[SL.O_RACE]]
    tol = (1e-7 if drop else 1e-8) * spin[0]  # the light race amplifies them most (1.6e-8)
    assert np.abs(spin - paper.state[:, L.SPIN]).max() < tol
    assert np.abs(race - paper.state[:, L.RACE]).max() < tol
    assert spin[-1] < spin[0] and race.max() > 0.0  # the rotor brakes, the race spins up


def test_levitated_rigid_rotor_carries_its_weight():
    """Under gravity the levitated start holds the rigid rotor on its unbalance orbit about
    the centre (the integrals carry the weight): after 0.1 s its orbit at each bearing is
    centred to 2 % of its radius and as wide as the linear response."""
    d = rigid()
    d["environment"] = {"gravity": 9.81}
    ((case, res),) = run(study(d, [{"name": "c", "initial": {"levitated": True}}], t_end=0.1))
    from auxbear.rotors.linearised import unbalance_orbits

    orbit = unbalance_orbits(case.stations.model)
    tail = res.t >= 0.05
    for b in range(2):
        z = complex_xy(res.station_rotor[tail, b])
        assert abs(z.mean()) < 0.02 * orbit[b]
        assert np.abs(z).max() == pytest.approx(orbit[b], rel=0.02)
    assert res.metrics["outcome"] == "no_contact"


def test_station_off_the_shaft_is_an_error():
    d = copy.deepcopy(FLEXIBLE)
    d["auxiliary_bearings"][1]["position"] = 0.9
    with pytest.raises(StudyError, match="off the shaft"):
        load_study_text(
            study(d, [{"name": "c", "initial": {"V": 0.3, "beta_deg": 0}}], t_end=0.01)
        ).cases()
