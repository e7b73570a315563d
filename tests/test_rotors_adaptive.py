"""The adaptive methods (dopri5, adams, auto) and the early exit on rotor descriptions
(``kernel.adaptive.adaptive_run`` over a ``StationSystem``), checked against independent
runs: the paper's own kernel for the one-station description, fixed-step RK4 at its
converged step for rigid and flexible rotors on two bearings, and the same maps run to
t_end without the early exit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from auxbear.execution.simulate import simulate
from auxbear.kernel.accumulate import FREE_REVS
from auxbear.study import load_study_text
from tests.test_rotors import POINT

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = ROOT / "studies/systems"
ADAPTIVE = ("auto", "dopri5", "adams")


def text(system, cases, method, t_end=0.1, early_exit=False, **extra) -> str:
    integ = {"method": method, "t_end": t_end, "horizon": "t_end", "save_every": 1,
             "early_exit": early_exit}  # fmt: skip
    doc = {"name": "s", "integration": integ, "cases": cases,
           "metrics": {"final_window": min(0.05, t_end / 2)}, **extra}  # fmt: skip
    if system is not None:
        doc["system"] = system
    return yaml.safe_dump(doc)


def results(doc: str):
    return [simulate(c) for c in load_study_text(doc, "t").cases()]


def described(name: str) -> dict:
    return yaml.safe_load((SYSTEMS / name).read_text())


def bearings(m: dict) -> list[str]:
    return sorted({k.split(".")[0] for k in m if k.endswith(".outcome")})


# --- the one-station description against the paper's kernel ---------------------------------
@pytest.mark.parametrize("method", ADAPTIVE)
@pytest.mark.parametrize("beta", [135, -135])
def test_point_description_adaptive_is_the_paper_kernels(method, beta):
    """The same method on the same rotor through either kernel: the arithmetic differs in
    order only (1/m as a matrix), so the step sequences part at rounding level and the
    results agree to the tolerance's order (measured: mean force 3e-8, orbit 1e-4 c_r). The
    peak force is taken at the accepted steps, a few us apart in an impact, so it moves with
    the step sequence (measured: up to 3e-3)."""
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": beta}}]
    (paper,) = results(text(None, cases, method, t_end=0.2))
    (point,) = results(text(POINT, cases, method, t_end=0.2))
    a, b = paper.metrics, point.metrics
    assert (b["outcome_at_t_end"], b["whirl"]) == (a["outcome_at_t_end"], a["whirl"])
    assert b["contact_events"] == a["contact_events"]
    assert b["final_mean_contact_force"] == pytest.approx(a["final_mean_contact_force"], rel=1e-6)
    assert b["peak_contact_force"] == pytest.approx(a["peak_contact_force"], rel=1e-2)
    assert b["last_contact_time"] == pytest.approx(a["last_contact_time"], abs=2e-6)
    assert np.array_equal(point.t, paper.t)  # the same sampling grid
    c_r = 2e-4
    assert np.abs(point.rotor - paper.rotor).max() < 1e-3 * c_r


# --- two bearings against RK4 --------------------------------------------------------------
TWO_BEARING = {
    "rigid-conical": ("rigid-two-bearing.yaml", {"V": 0.3, "beta_deg": 135, "shape": "conical"}),
    "rigid-cylindrical": ("rigid-two-bearing.yaml", {"V": 0.3, "beta_deg": 135}),
    "flexible-conical": ("flexible-shaft.yaml", {"V": 0.3, "beta_deg": 135, "shape": "conical"}),
}


@pytest.fixture(scope="module")
def rk4_two_bearing():
    out = {}
    for key, (system, initial) in TWO_BEARING.items():
        cases = [{"name": key, "initial": initial}]
        (out[key],) = results(text(described(system), cases, "rk4"))
    return out


@pytest.mark.parametrize("method", ADAPTIVE)
@pytest.mark.parametrize("key", sorted(TWO_BEARING))
def test_adaptive_methods_follow_rk4_at_every_bearing(rk4_two_bearing, key, method):
    """Every bearing's class, contact events, first and last contact (onsets and
    separations located per bearing), mean and peak force against RK4 at 2 us. The rigid
    conical case rubs at A while B leaves after a few ms; the flexible one recovers."""
    system, initial = TWO_BEARING[key]
    (res,) = results(text(described(system), [{"name": key, "initial": initial}], method))
    ref = rk4_two_bearing[key].metrics
    got = res.metrics
    assert got["outcome"] == ref["outcome"]
    for b in bearings(ref):
        assert got[f"{b}.outcome"] == ref[f"{b}.outcome"], b
        assert got[f"{b}.contact_events"] == ref[f"{b}.contact_events"], b
        assert got[f"{b}.last_contact_time"] == pytest.approx(
            ref[f"{b}.last_contact_time"], abs=1e-5
        ), b
        assert got[f"{b}.final_mean_contact_force"] == pytest.approx(
            ref[f"{b}.final_mean_contact_force"], rel=1e-3, abs=1e-9
        ), b
        assert got[f"{b}.peak_contact_force"] == pytest.approx(
            ref[f"{b}.peak_contact_force"], rel=1e-2
        ), b
    assert res.station_force.shape[1] == 2


def test_adaptive_methods_take_station_events_as_rk4():
    """A damping change at one bearing and a magnetic bearing's failure (breakpoints of
    their own stations' schedules): auto against RK4, every bearing."""
    events = [{"t": 0.01, "set": {"auxiliary_bearings.B.mount.damping": 17500}},
              {"t": 0.03, "set": {"magnetic_bearings.A.enabled": False}}]  # fmt: skip
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}, "events": events}]
    system = described("rigid-two-bearing.yaml")
    (ref,) = results(text(system, cases, "rk4", t_end=0.06))
    (got,) = results(text(system, cases, "auto", t_end=0.06))
    assert got.metrics["outcome"] == ref.metrics["outcome"]
    for b in bearings(ref.metrics):
        for key in ("outcome", "contact_events"):
            assert got.metrics[f"{b}.{key}"] == ref.metrics[f"{b}.{key}"], (b, key)
        for key, tol in (("last_contact_time", 1e-5), ("final_mean_contact_force", 1.0)):
            assert got.metrics[f"{b}.{key}"] == pytest.approx(ref.metrics[f"{b}.{key}"], abs=tol), (
                b,
                key,
            )


def test_supervisors_decide_at_the_same_revolution_under_auto():
    """The supervisor at every bearing: auto ends steps at each revolution boundary and
    decides there on each bearing's own contact, as RK4 does; the recovery at 0.4 c_r
    (studies/rigid-supervised.yaml) starts and ends at the same revolutions."""
    sup = {"amplitude": 2.0e-4, "phase_deg": 180, "unbalance_phase": "true"}
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"},
              "supervisor": sup, "actuator": {"stroke": 3.0e-4, "force_limit": 2.0e4}}]  # fmt: skip
    system = described("rigid-two-bearing.yaml")
    (ref,) = results(text(system, cases, "rk4", t_end=0.15))
    (got,) = results(text(system, cases, "auto", t_end=0.15))
    period = 2 * math.pi / 1000.0
    assert got.metrics["outcome"] == ref.metrics["outcome"] == "recovered"
    for key in ("supervisor_detect_time", "supervisor_stop_time"):
        assert got.metrics[key] == pytest.approx(ref.metrics[key], abs=0.5 * period), key
    # each bearing's supervisor on its own contact: A's acts, B's never sees persistent contact
    assert ref.metrics["A.supervisor_starts"] >= 1 and ref.metrics["B.supervisor_starts"] == 0
    for b in ("A", "B"):
        assert got.metrics[f"{b}.supervisor_starts"] == ref.metrics[f"{b}.supervisor_starts"]
    assert got.metrics["A.supervisor_detect_time"] == pytest.approx(
        ref.metrics["A.supervisor_detect_time"], abs=0.5 * period
    )


# Started on its levitated orbit, the rotor of ``one_sided`` stays there: a 1 g base shock
# from 1 ms on knocks bearing B's larger orbit into a rub at 4.9 ms while A never touches.
# (Before the levitated start was Newton-refined on descriptions, the linearised start's
# own transient did that.)
KNOCKED = [{"name": "c", "initial": {"levitated": True},
            "disturbance": {"kind": "base_shock", "peak_g": 1.0, "duration": 0.005,
                            "direction_deg": 0.0, "start": 0.001}}]  # fmt: skip


def one_sided() -> dict:
    """The rigid rotor with its unbalance near bearing B only (``KNOCKED``: B rubs, A never
    touches)."""
    system = described("rigid-two-bearing.yaml")
    system["unbalances"] = [{"position": 0.35, "magnitude": 9e-4}]
    return system


@pytest.fixture(scope="module")
def one_sided_rk4():
    (res,) = results(text(one_sided(), KNOCKED, "rk4", t_end=0.2))
    return res.metrics


@pytest.mark.parametrize("method", ADAPTIVE)
def test_a_contact_at_one_bearing_alone_is_located_there(one_sided_rk4, method):
    """Bearing B's onset while A is apart (the methods' longest steps): it is found at B,
    to RK4's resolution of 2 us, and the rub that follows is RK4's."""
    (res,) = results(text(one_sided(), KNOCKED, method, t_end=0.2))
    ref, got = one_sided_rk4, res.metrics
    assert ref["A.outcome"] == got["A.outcome"] == "no_contact"
    assert got["B.outcome"] == ref["B.outcome"] == "persistent_rub"
    assert got["B.first_contact_time"] == pytest.approx(ref["B.first_contact_time"], abs=2e-6)
    assert ref["B.first_contact_time"] > 1e-3  # after a stretch with neither in contact
    assert got["B.contact_events"] == ref["B.contact_events"]
    assert got["B.peak_contact_force"] == pytest.approx(ref["B.peak_contact_force"], rel=1e-3)
    assert got["B.final_mean_contact_force"] == pytest.approx(
        ref["B.final_mean_contact_force"], rel=1e-4
    )


def test_early_exit_waits_for_every_bearing():
    """Bearing A never touches while B rubs: the run goes on to t_end, with B's rub (the
    combination rule itself: ``test_detector_settles_only_when_every_bearing_has``)."""
    (res,) = results(text(one_sided(), KNOCKED, "auto", t_end=0.2, early_exit=True))
    assert math.isnan(res.metrics["early_exit_time"]) and res.t[-1] == pytest.approx(0.2)
    assert res.metrics["B.outcome"] == "persistent_rub"
    assert res.metrics["A.outcome"] == "no_contact"


def test_station_breakpoints_and_early_exit_rule():
    """Breakpoints are every station's schedule changes, actuation switching and law
    starts; the early exit waits for the last of them, and is off under actuation or with a
    failed magnetic bearing."""
    from auxbear.rotors.integration import breakpoints, early_exit_after

    def case(**extra):
        doc = text(described("rigid-two-bearing.yaml"),
                   [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135}, **extra}], "auto",
                   t_end=0.1, early_exit=True)  # fmt: skip
        (c,) = load_study_text(doc, "t").cases()
        return c

    mount = {"t": 0.01, "set": {"auxiliary_bearings.A.mount.damping": 17500}}
    failure = {"t": 0.02, "set": {"magnetic_bearings.B.enabled": False}}
    orbit = {"bearing": "B", "kind": "circular", "amplitude": 5e-5, "start": 0.03, "stop": 0.05}
    both = case(events=[mount, failure], actuation=[orbit])
    np.testing.assert_allclose(breakpoints(both.stations, 0.1), [0.01, 0.02, 0.03, 0.05])
    assert math.isinf(early_exit_after(both))
    assert math.isinf(early_exit_after(case(events=[failure])))
    assert math.isinf(early_exit_after(case(actuation=[orbit])))
    assert early_exit_after(case(events=[mount])) == pytest.approx(0.01)
    assert early_exit_after(case()) == 0.0


# --- the early exit ------------------------------------------------------------------------
MAPS = {
    # the flexible rotor: every conical hit recovers, translational ones partly end at a
    # magnetic bearing's stator
    "flexible": ("flexible-shaft.yaml", {"shape": "conical"}, [0.1, 0.3, 0.6, 1.0]),
    "flexible-cylindrical": ("flexible-shaft.yaml", {}, [0.1, 0.3, 0.6]),
    # the rigid rotor's recovery pocket (beta -130 to -80 deg) and the rubs around it
    "rigid": ("rigid-two-bearing.yaml", {"shape": "conical"}, [0.1, 0.2, 0.3]),
}


FREE = ("recovered", "no_contact")
PERIOD = 2 * math.pi / 1000.0  # both rotors run at 1000 rad/s


def _last_contact(m: dict, bearing: str) -> float:
    t = m[f"{bearing}.last_contact_time"]
    return 0.0 if math.isnan(t) else t


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(MAPS))
def test_early_exit_keeps_every_class_of_rotor_maps(name):
    """beta x V grids at the studies' t_end (0.3 s) with the fast path (auto, 2e-5 s):
    stopping where every bearing's detector says the recovery is final gives every cell's
    class, and every bearing's, of running to t_end."""
    system, initial, speeds = MAPS[name]
    betas = [-180, -135, -110, -90, -45, 0, 45, 90, 135] if name != "rigid" else [
        -150, -130, -115, -100, -90, -80, -60]  # fmt: skip
    sweep = {"initial.beta_deg": betas, "initial.V": speeds}
    cases = [{"name": "c", "initial": {"V": 0.3, "beta_deg": 0, **initial}}]
    full = results(text(described(system), cases, "auto", t_end=0.3, sweep=sweep))
    early = results(text(described(system), cases, "auto", t_end=0.3, early_exit=True,
                         sweep=sweep))  # fmt: skip
    exits = 0
    for a, b in zip(full, early, strict=True):
        assert b.metrics["outcome"] == a.metrics["outcome"], a.name
        for k in bearings(a.metrics):
            assert b.metrics[f"{k}.outcome"] == a.metrics[f"{k}.outcome"], (a.name, k)
        if not math.isnan(b.metrics["early_exit_time"]):
            exits += 1
            assert b.metrics["outcome"] in FREE  # rubs are never a candidate here
            assert b.t[-1] < 0.3
            # decided only once every bearing has been free for FREE_REVS revolutions
            last = max(_last_contact(b.metrics, k) for k in bearings(a.metrics))
            assert b.metrics["early_exit_time"] >= last + (FREE_REVS - 1) * PERIOD, a.name
    recovered = sum(r.metrics["outcome"] in FREE for r in full)
    assert recovered > 0 and exits == recovered  # it acts on every recovery


def test_early_exit_is_off_where_its_rule_does_not_hold():
    """Gravity (the rotor is not the levitated rotor the detector bounds) and actuation
    keep a description running to t_end; without either it stops."""
    system = described("flexible-shaft.yaml")
    heavy = {**system, "environment": {"gravity": 9.81}}
    base = {"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}
    orbit = {**base, "actuation": {"bearing": "A", "kind": "circular", "amplitude": 5e-5}}
    (plain,) = results(text(system, [base], "auto", t_end=0.2, early_exit=True))
    (g,) = results(text(heavy, [base], "auto", t_end=0.2, early_exit=True))
    (act,) = results(text(system, [orbit], "auto", t_end=0.2, early_exit=True))
    assert plain.metrics["early_exit_time"] < 0.2
    assert math.isnan(g.metrics["early_exit_time"]) and g.t[-1] == pytest.approx(0.2)
    assert math.isnan(act.metrics["early_exit_time"]) and act.t[-1] == pytest.approx(0.2)


def test_detector_reference_orbit_is_the_paper_rotors_closed_form():
    """The early exit's reference at each bearing (the forward steady orbit of the
    linearised multi-station rotor) against the paper rotor's closed-form unbalance
    response (``model.linear``, what its own detector uses), for the one-station
    description."""
    from auxbear.kernel import layout as L
    from auxbear.kernel.pack import pack_parameters
    from auxbear.model.system import System
    from auxbear.rotors.description import RotorSystem
    from auxbear.rotors.linearised import forward_orbits
    from auxbear.rotors.model import station_model

    (x,) = forward_orbits(station_model(RotorSystem.model_validate(POINT)))
    P = pack_parameters(System())
    assert x == pytest.approx(complex(P[L.P_XSS_RE], P[L.P_XSS_IM]), rel=1e-6)


def test_detector_settles_only_when_every_bearing_has():
    """``steady_all`` on two bearings' revolution statistics: bearing 0 contact-free inside
    its bound, bearing 1 still in contact, is not settled however long it lasts; once
    bearing 1 is free too, recovery is final after FREE_REVS revolutions of both."""
    from auxbear.kernel import layout as L
    from auxbear.kernel.accumulate import N_REV, N_STEADY, R_CONTACT, R_COUNT, R_FORCE, steady_all
    from auxbear.kernel.pack import pack_parameters
    from auxbear.model.system import System

    Pb = np.tile(pack_parameters(System()), (2, 1))
    memory = np.zeros((2, N_STEADY))
    free = np.zeros(N_REV)
    free[R_COUNT] = 100.0
    touching = free.copy()
    touching[R_CONTACT], touching[R_FORCE] = 30.0, 3.0e4
    codes = [steady_all(Pb, np.stack([free, touching]), memory) for _ in range(3 * FREE_REVS)]
    assert set(codes) == {L.EARLY_NONE}
    codes = [steady_all(Pb, np.stack([free, free]), memory) for _ in range(FREE_REVS)]
    assert codes[:-1] == [L.EARLY_NONE] * (FREE_REVS - 1) and codes[-1] == L.EARLY_RECOVERED
