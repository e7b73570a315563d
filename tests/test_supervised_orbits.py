"""Supervised rubs at the asymptotic horizon (issue #25: "a supervised rub is orbit-checked
like any other"): the orbit of a rub under a supervisor is the orbit of the system with the
supervisor's orbit running, written independently as an open-loop actuation; the rub goes
on from t_end with the supervisor live, as the whole trajectory integrated on does; and
the point description's supervised rub is the paper rotor's."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from auxbear.attractors.asymptotic import rub_check
from auxbear.attractors.periodic import periodic_system, supervisors_as_at_end
from auxbear.attractors.shooting import find_orbit
from auxbear.execution.simulate import integrate, simulate
from auxbear.kernel import layout as L
from auxbear.study import load_study_text
from tests.test_rotors import POINT

# Figure 4's case with a supervisor too weak to free it: its orbit (0.04 c_r, phase 180 deg)
# starts after five revolutions of contact and runs to the end; the rub stays a transient
SUPERVISOR = {"amplitude": 2.0e-5, "phase_deg": 180, "detect_revolutions": 5,
              "detect_fraction": 0.9, "stop_revolutions": 10, "unbalance_phase": "true"}  # fmt: skip


def supervised(t_end=0.25, horizon="t_end", system=None, **integration) -> str:
    doc = {"name": "sup", "integration": {"method": "rk4", "dt": 2e-6, "t_end": t_end,
                                          "save_every": 50, "horizon": horizon, **integration},
           "cases": [{"name": "rub", "initial": {"V": 0.3, "beta_deg": 135},
                      "supervisor": SUPERVISOR}]}  # fmt: skip
    if system is not None:
        doc["system"] = system
    return yaml.safe_dump(doc)


@pytest.fixture(scope="module")
def rub():
    (case,) = load_study_text(supervised()).cases()
    return case, integrate(case)


def test_the_supervised_rub_is_checked_on_its_running_orbit(rub):
    """The rub's orbit (the supervisor's orbit on, no longer deciding) against the same
    system written as a circular actuation of the same amplitude and phase from t = 0, no
    supervisor: the same orbit from the same start (1e-8 in every state's scale) and the same
    multipliers (1e-7: the monodromy's finite differences, from two solves)."""
    case, result = rub
    assert result.metrics["supervisor_on_at_end"] is True
    check = rub_check(case, result)
    assert check.found and not check.orbit.floquet.stable  # a transient rub still
    doc = yaml.safe_load(supervised())
    doc["cases"][0].pop("supervisor")
    doc["cases"][0]["actuation"] = {"kind": "circular", "amplitude": 2.0e-5, "phase_deg": 180,
                                    "sign": 1, "start": 0.0}  # fmt: skip
    (actuated,) = load_study_text(yaml.safe_dump(doc)).cases()
    o = check.orbit
    ps = periodic_system(actuated, max_dt=o.system.max_dt, t_from=o.t0)
    other = find_orbit(ps, check.start, o.t0)
    assert other.converged
    assert np.abs(o.scaled_deviation(other.state)).max() < 1e-8
    mu, nu = np.sort_complex(o.floquet.multipliers), np.sort_complex(other.floquet.multipliers)
    assert np.abs(mu - nu).max() < 1e-7


def test_the_rub_goes_on_with_the_supervisor_live():
    """At the asymptotic horizon the transient rub is followed on from t_end with the
    supervisor running (it stops its orbit ten contact-free revolutions after the rub ends):
    its rub end is the last contact of the same case integrated straight to 3 s, to 1e-5 s
    (under auto, rtol 1e-6)."""
    fast = {"method": "auto", "dt": 2e-5}
    (asymptotic,) = load_study_text(supervised(horizon="asymptotic", **fast)).cases()
    m = simulate(asymptotic).metrics
    assert m["outcome"] == "transient_rub" and m["destination"] == "recovered"
    (straight,) = load_study_text(supervised(t_end=3.0, save_every=5000, **fast)).cases()
    s = simulate(straight).metrics
    assert s["outcome"] == "recovered" and s["supervisor_stop_time"] > s["last_contact_time"]
    assert m["rub_end_time"] == pytest.approx(s["last_contact_time"], abs=1e-5)
    assert m["rub_end_time"] > 1.0  # long after t_end, the supervisor's orbit on throughout


def test_the_point_descriptions_supervised_rub_is_the_papers(rub):
    """The ``kind: point`` description under the same supervisor: its rub's multipliers are
    the paper rotor's (1e-7)."""
    case, result = rub
    (point,) = load_study_text(supervised(system=POINT)).cases()
    described = integrate(point)
    assert described.metrics["AB.supervisor_on_at_end"] is True
    a, b = rub_check(case, result), rub_check(point, described)
    assert b.found
    assert b.orbit.floquet.max_multiplier == pytest.approx(a.orbit.floquet.max_multiplier, abs=1e-7)


def test_a_supervisor_that_would_switch_is_not_checked():
    """A supervisor whose orbit is on while the final window is free of contact (it would
    stop), or off while the window's contact would start it: the rub is no periodic
    system's, and keeps its class at t_end, saying why."""
    (case,) = load_study_text(supervised()).cases()
    result = integrate(case)
    result.metrics["final_contact_fraction"] = 0.0
    check = rub_check(case, result)
    assert check.orbit is None and "it would stop" in check.reason
    result.metrics.update(final_contact_fraction=1.0, supervisor_on_at_end=False)
    check = rub_check(case, result)
    assert check.orbit is None and "would start it" in check.reason
    frozen = supervisors_as_at_end(case, [True], deciding=False)
    assert frozen.supervisor is None and frozen.ctrl[L.C_SUP] == 0 and frozen.ctrl[L.C_SUP_ON] == 1


def test_a_supervised_rub_goes_through_its_manifold_as_integrating_on_does():
    """Where many cases share the system (a map's parent, ``manifold_reuse``), the rub's end
    comes from its orbit's unstable manifold: built on the orbit with the supervisor's orbit
    running, its samples going on with the supervisor live. Its destination is the one the
    case finds alone, integrating on, and its rub end within 0.02 s of it."""
    import dataclasses

    from auxbear.attractors.asymptotic import follow_on

    (case,) = load_study_text(supervised(horizon="asymptotic", method="auto", dt=2e-5)).cases()
    shared = dataclasses.replace(case, manifold_reuse=True, defer_follow_on=True)
    result = simulate(shared)
    assert result.follow_on is not None  # left to the caller, as in a map
    follow_on([(shared, result)])
    m, alone = result.metrics, simulate(case).metrics
    assert m["destination_found"] == "from the unstable manifold of its orbit"
    assert alone["destination_found"] == "by integrating on"
    assert m["destination"] == alone["destination"] == "recovered"
    assert m["rub_end_time"] == pytest.approx(alone["rub_end_time"], abs=0.02)


def _branch(text: str, stop: float = 9.0):
    from auxbear.attractors.branch import continue_case

    return continue_case(load_study_text(text), None, "magnetic_bearing.w_I", 10.0, stop,
                         step=0.1, max_step=0.3, max_points=6)  # fmt: skip


def test_a_supervised_rub_is_continued_as_its_running_orbit():
    """``auxbear continue`` of the supervised rub: its branch over w_I is the branch of the
    same system written as a circular actuation from t = 0 without a supervisor, continued
    from the same orbit, point for point (the parameter to 1e-9, each orbit to 1e-7 in its
    scales, the multipliers to 1e-6)."""
    from auxbear.attractors.branch import RotorBranch
    from auxbear.attractors.continuation import continue_branch

    problem, branch = _branch(supervised())
    assert problem.supervisors_on == [True] and branch.stop == "reached 9"
    assert branch.info[0]["contact_fraction"] == 1.0  # the rub's orbit
    free = {**branch.info[0], "contact_fraction": 0.0}  # where the supervisor would stop
    assert "it would stop, so the branch leaves" in problem.stop_reason(branch.info[0], free)
    doc = yaml.safe_load(supervised())
    doc["cases"][0].pop("supervisor")
    doc["cases"][0]["actuation"] = {"kind": "circular", "amplitude": 2.0e-5, "phase_deg": 180,
                                    "sign": 1, "start": 0.0}  # fmt: skip
    loaded = load_study_text(yaml.safe_dump(doc))
    actuated = RotorBranch(loaded, loaded.raw["cases"][0], "cases[0]", problem.path,
                           problem.t0, 10.0, problem.p_scale)  # fmt: skip
    other = continue_branch(actuated, branch.x[0], 10.0, 9.0, step=0.1, max_step=0.3,
                            max_points=6)  # fmt: skip
    assert len(branch.p) == len(other.p) >= 3
    assert np.abs(np.array(branch.p) - np.array(other.p)).max() < 1e-9
    for x, z in zip(branch.x, other.x, strict=True):
        assert np.abs((x - z) / problem.scales).max() < 1e-7
    for mu, nu in zip(branch.multipliers, other.multipliers, strict=True):
        assert np.abs(np.sort_complex(mu) - np.sort_complex(nu)).max() < 1e-6


def test_a_supervised_case_whose_supervisor_would_switch_is_not_continued():
    """A supervisor that would switch at the end (still off, as it waits for more
    revolutions of contact than the run has): no periodic orbit to continue, and the
    one-line error says why."""
    from auxbear.errors import StudyError

    doc = yaml.safe_load(supervised())
    doc["cases"][0]["supervisor"]["detect_revolutions"] = 10_000
    with pytest.raises(StudyError, match="no periodic orbit at magnetic_bearing.w_I = 10.*"
                                         "would start it"):  # fmt: skip
        _branch(yaml.safe_dump(doc))


def test_the_point_descriptions_supervised_branch_is_the_papers():
    """The ``kind: point`` description's supervised rub continued over its magnetic bearing's
    w_I (a station path) is the paper rotor's branch: the same points (1e-10), multipliers
    (1e-8) and mean contact forces (1e-9 relative)."""
    _, paper = _branch(supervised())
    from auxbear.attractors.branch import continue_case

    problem, described = continue_case(load_study_text(supervised(system=POINT)), None,
                                       "magnetic_bearings.MB.w_I", 10.0, 9.0, step=0.1,
                                       max_step=0.3, max_points=6)  # fmt: skip
    assert problem.supervisors_on == [True] and described.stop == paper.stop == "reached 9"
    assert np.abs(np.array(described.p) - np.array(paper.p)).max() < 1e-10
    for mu, nu in zip(described.multipliers, paper.multipliers, strict=True):
        assert abs(np.abs(mu).max() - np.abs(nu).max()) < 1e-8
    for a, b in zip(described.info, paper.info, strict=True):
        assert a["mean_contact_force"] == pytest.approx(b["mean_contact_force"], rel=1e-9)
