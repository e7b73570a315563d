"""Pseudo-arclength continuation on a forced Duffing oscillator, whose frequency response has
a closed form (one-term harmonic balance), and the folds where that theory puts them.

    x'' + 2 zeta x' + x + gamma x^3 = F cos(w t)

Harmonic balance, x = A cos(w t - theta): [(1 - w^2 + 3/4 gamma A^2)^2 + (2 zeta w)^2] A^2 = F^2.
Its neglected third harmonic is about gamma A^3 / 32 = 3e-3 of A here, so the folds it
predicts are good to a few 1e-4 in w; the tolerance below is 1e-3.
"""

import numpy as np
import pytest

from auxbear.attractors.continuation import MapPoint, MapProblem, continue_branch
from auxbear.kernel import layout as L

ZETA, GAMMA, FORCE = 0.01, 0.1, 0.02
STEPS = 400  # RK4 steps per period


class Duffing(MapProblem):
    scales = np.array([1.0, 1.0])
    p_scale = 0.1

    def flow(self, X, w):
        """RK4 over one period 2 pi / w[j] of each column X[:, j] = (x, v)."""
        X = X.astype(float).copy()
        dt = 2 * np.pi / w / STEPS

        def f(t, X):
            x, v = X
            return np.array([v, FORCE * np.cos(w * t) - 2 * ZETA * v - x - GAMMA * x**3])

        for k in range(STEPS):
            t = k * dt
            k1 = f(t, X)
            k2 = f(t + dt / 2, X + dt / 2 * k1)
            k3 = f(t + dt / 2, X + dt / 2 * k2)
            k4 = f(t + dt, X + dt * k3)
            X += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return X

    def evaluate(self, x, p, jacobian=True):
        h = 1e-7
        cols = np.array([x, x + [h, 0], x + [0, h], x]).T
        w = np.array([p, p, p, p + h])
        Y = self.flow(cols, w)
        jac_x = (Y[:, 1:3] - Y[:, [0]]) / h
        jac_p = (Y[:, 3] - Y[:, 0]) / h
        return MapPoint(Y[:, 0], jac_x, jac_p, {"amplitude": float(np.hypot(*x))})


def harmonic_balance_folds():
    """The frequencies where the closed-form response curve turns back (extrema of w)."""
    k = 0.75 * GAMMA
    A = np.linspace(0.02, 1.5, 200_001)
    b = 1 + k * A**2 - 2 * ZETA**2
    disc = b**2 - (1 + k * A**2) ** 2 + FORCE**2 / A**2
    ok = disc >= 0
    A, b, disc = A[ok], b[ok], disc[ok]
    lower = np.sqrt(b - np.sqrt(disc))
    upper = np.sqrt(b + np.sqrt(disc))
    curve = np.concatenate([lower, upper[::-1]])  # around the closed response curve
    d = np.diff(curve)
    turns = np.nonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0] + 1
    folds = curve[turns]
    return np.sort(folds[(folds > 0.5) & (folds < 1.5)])


@pytest.fixture(scope="module")
def branch():
    problem = Duffing()
    x = np.zeros(2)
    for _ in range(20):  # Newton to the small orbit at w = 0.9 (unique there)
        pt = problem.evaluate(x, 0.9)
        x = x + np.linalg.solve(pt.jac_x - np.eye(2), -(pt.phi - x))
    return continue_branch(problem, x, 0.9, 1.15, step=0.05, max_step=0.2, max_points=400)


def test_harmonic_balance_has_two_folds_here():
    assert len(harmonic_balance_folds()) == 2


def test_continuation_finds_the_folds_where_theory_puts_them(branch):
    expected = harmonic_balance_folds()
    folds = sorted(b["p"] for b in branch.bifurcations if b["kind"] == "fold")
    assert len(folds) == 2, branch.bifurcations
    np.testing.assert_allclose(folds, expected, atol=1e-3)
    assert branch.stop == "reached 1.15"


def test_stability_flips_at_each_fold(branch):
    # the middle branch between the folds is the unstable saddle of the hysteresis loop
    stable = branch.stable
    p = np.array(branch.p)
    folds = [b["index"] for b in branch.bifurcations if b["kind"] == "fold"]
    assert stable[: folds[0]].all() and stable[folds[1] :].all()
    assert not stable[folds[0] : folds[1]].any()
    assert np.all(np.diff(p[: folds[0]]) > 0)  # the branch turns back between the folds
    assert np.all(np.diff(p[folds[0] : folds[1]]) < 0)


def test_each_multiplier_product_is_the_damping_decay(branch):
    # Liouville: det(dPhi/dx) = exp(-2 zeta T) for this linear damping, at every point
    for p, m in zip(branch.p, branch.multipliers, strict=True):
        assert np.prod(m).real == pytest.approx(np.exp(-2 * ZETA * 2 * np.pi / p), rel=1e-5)


# --- the rotor: auxbear continue on the Figure 4 rub ------------------------------------------
FIG4_STUDY = "studies/paper-fig4.yaml"


@pytest.fixture(scope="module")
def w_i_branch():
    from auxbear.attractors.branch import continue_case
    from auxbear.study import load_study

    return continue_case(
        load_study(FIG4_STUDY), None, "magnetic_bearing.w_I", 10.0, 8.0, step=0.1, max_step=0.3
    )


def test_rotor_branch_points_are_the_orbits_shooting_finds_from_trajectories(w_i_branch):
    """Each branch point against an independent solve: the case run at that w_I to its
    t_end, and the orbit shot from where the trajectory is."""
    import dataclasses

    from auxbear.attractors.asymptotic import check_orbit
    from auxbear.attractors.periodic import DEFAULT_MAX_DT
    from auxbear.execution.simulate import integrate
    from auxbear.study import load_study_text

    problem, branch = w_i_branch
    assert branch.stop == "reached 8" and len(branch.p) >= 3
    text = open(FIG4_STUDY).read()
    for k in (1, len(branch.p) - 1):
        p = branch.p[k]
        study = text.replace(
            "system: paper-table1",
            f"system: paper-table1\nparameters: {{magnetic_bearing: {{w_I: {p!r}}}}}",
        )
        (case,) = load_study_text(study, "s").cases()
        case = dataclasses.replace(case, save_every=case.n_steps)
        check = check_orbit(case, integrate(case), max_dt=DEFAULT_MAX_DT)  # the branch's step
        assert check.found
        assert branch.info[k]["mean_contact_force"] == pytest.approx(
            check.orbit.mean_contact_force, rel=1e-6
        )
        assert np.max(np.abs(branch.multipliers[k])) == pytest.approx(
            check.orbit.floquet.max_multiplier, abs=1e-6
        )


def test_continue_writes_a_branch_file_that_report_draws(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "branch.h5"
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "continue", FIG4_STUDY, "--param",
         "mount.damping=2500:3500", "--json", "-o", str(out)],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    summary = json.loads(proc.stdout)
    assert summary["param"] == "mount.damping" and summary["stop"] == "reached 3500"
    assert all(not r["stable"] for r in summary["branch"])  # the rub stays unstable
    import h5py

    with h5py.File(out) as h5:
        assert h5.attrs["file_kind"] == "branch"
        assert h5["branch/state"].shape == (summary["points"], L.N_STATE)
    subprocess.run(
        [sys.executable, "-m", "auxbear", "report", str(out), "-o", str(tmp_path)], check=True
    )
    assert (tmp_path / "branch-bifurcation.png").stat().st_size > 10_000


def test_continue_rejects_a_bad_range():
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", "continue", FIG4_STUDY, "--param", "mount.damping=5"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 2 and "PATH=start:stop" in proc.stderr


def test_stable_rub_above_the_neimark_sacker_point_is_the_time_domain_steady_state():
    """The rub orbit continued in speed turns stable at a Neimark-Sacker point near
    1383 rad/s. At 1450 rad/s: a trajectory started near the orbit (2 % of each scale off),
    integrated by the adaptive method, settles on it (its final window has the orbit's
    statistics) and is classed a persistent rub, an attractor."""
    from auxbear.attractors.branch import continue_case
    from auxbear.execution.simulate import simulate
    from auxbear.study import load_study, load_study_text

    speed = 1450.0
    problem, branch = continue_case(
        load_study(FIG4_STUDY), None, "rotor.speed", 1000.0, speed, step=0.1, max_step=0.3
    )
    ns = [b for b in branch.bifurcations if b["kind"] == "neimark_sacker"]
    assert len(ns) == 1 and 1350 < ns[0]["p"] < 1420
    assert branch.stable[-1] and branch.p[-1] == speed
    y = problem.full(branch.x[-1])
    scales = problem.system_at(speed).scales
    y = y + 0.02 * scales * np.cos(np.arange(len(y)))  # a fixed, mixed perturbation
    pairs = {"rotor_position": (0, 1), "rotor_velocity": (2, 3), "bearing_position": (4, 5),
             "bearing_velocity": (6, 7), "pid_integral": (8, 9)}  # fmt: skip
    initial = ", ".join(f"{k}: [{float(y[i])!r}, {float(y[j])!r}]" for k, (i, j) in pairs.items())
    text = (
        "name: s\nintegration: {method: auto, dt: 2.0e-5, t_end: 0.5, horizon: t_end}\n"
        f"parameters: {{rotor: {{speed: {speed}}}}}\n"
        f"cases:\n  - name: near-orbit\n    initial: {{{initial}}}\n"
    )
    (case,) = load_study_text(text, "s").cases()
    m = simulate(case).metrics
    assert m["outcome"] == "persistent_rub" and m["orbit_stable"] is True
    info = branch.info[-1]
    assert m["final_mean_contact_force"] == pytest.approx(info["mean_contact_force"], rel=1e-3)
    assert m["sync_amplitude"] == pytest.approx(info["sync_amplitude"], rel=1e-3)
    assert m["sync_phase_lag_deg"] == pytest.approx(info["sync_phase_lag_deg"], abs=0.2)


def test_the_rub_orbit_is_stable_only_without_integral_action():
    """max |mu| - 1 of the Figure 4 rub orbit falls in proportion to w_I (growth rate
    about w_I / 5), and at w_I = 0, where the integral states no longer feed back (trivial
    multipliers), the same orbit is stable."""
    from auxbear.attractors.branch import continue_case
    from auxbear.attractors.periodic import periodic_system
    from auxbear.attractors.shooting import find_orbit
    from auxbear.study import load_study, load_study_text

    problem, branch = continue_case(
        load_study(FIG4_STUDY), None, "magnetic_bearing.w_I", 10.0, 0.5, step=0.1, max_step=0.3
    )
    assert not branch.stable.any()
    p = np.array(branch.p)
    excess = np.array([np.max(np.abs(m)) for m in branch.multipliers]) - 1.0
    np.testing.assert_allclose(excess / p, excess[0] / p[0], rtol=0.1)  # proportional to w_I
    text = (
        open(FIG4_STUDY)
        .read()
        .replace(
            "system: paper-table1",
            "system: paper-table1\nparameters: {magnetic_bearing: {w_I: 0.0}}",
        )
    )
    (case,) = load_study_text(text, "s").cases()
    from auxbear.attractors.periodic import shifted

    ps = periodic_system(shifted(case, problem.t0), t_from=0.0)
    orbit = find_orbit(ps, problem.full(branch.x[-1]), 0.0)
    assert orbit.converged and orbit.contact_fraction == 1.0
    # the PID integral and the actuator lag; and at constant speed the rotation angle, the
    # spin and race speeds and the two work sums, which nothing feeds back
    assert orbit.floquet.trivial.sum() == 4 + 5
    assert orbit.floquet.stable and orbit.floquet.max_multiplier < 0.7


# --- bifurcations with closed forms: maps whose fixed points are known ------------------------
class Logistic(MapProblem):
    """x -> r x (1 - x): fixed point 1 - 1/r, multiplier 2 - r; it crosses -1 at r = 3."""

    scales = np.array([1.0])
    p_scale = 1.0

    def evaluate(self, x, p, jacobian=True):
        return MapPoint(p * x * (1 - x), np.array([[p * (1 - 2 * x[0])]]), x * (1 - x), {})


class DelayedLogistic(MapProblem):
    """(x, y) -> (r x (1 - y), x): fixed point x = y = 1 - 1/r, multipliers with
    |mu|^2 = r - 1; the complex pair crosses the unit circle at r = 2."""

    scales = np.array([1.0, 1.0])
    p_scale = 1.0

    def evaluate(self, z, p, jacobian=True):
        x, y = z
        jac = np.array([[p * (1 - y), -p * x], [1.0, 0.0]])
        return MapPoint(np.array([p * x * (1 - y), x]), jac, np.array([x * (1 - y), 0.0]), {})


def test_period_doubling_where_the_multiplier_crosses_minus_one():
    branch = continue_branch(Logistic(), np.array([1 - 1 / 2.5]), 2.5, 3.5, step=0.05)
    found = [b for b in branch.bifurcations if b["kind"] == "period_doubling"]
    assert len(found) == 1 and found[0]["p"] == pytest.approx(3.0, abs=1e-6)
    assert [b["kind"] for b in branch.bifurcations] == ["period_doubling"]
    np.testing.assert_allclose(np.array(branch.x)[:, 0], 1 - 1 / np.array(branch.p), atol=1e-9)


def test_neimark_sacker_where_the_complex_pair_crosses_the_circle():
    x0 = np.full(2, 1 - 1 / 1.5)
    branch = continue_branch(DelayedLogistic(), x0, 1.5, 2.5, step=0.05)
    found = [b for b in branch.bifurcations if b["kind"] == "neimark_sacker"]
    assert len(found) == 1 and found[0]["p"] == pytest.approx(2.0, abs=1e-6)
    assert [b["kind"] for b in branch.bifurcations] == ["neimark_sacker"]


class _Linear(MapProblem):
    """x -> 0.5 x + p: the fixed point 2 p, with a stop rule at p >= 0.99 (a condition that
    first holds at the branch's last point, where it lands on its stop value)."""

    scales = np.array([1.0])
    p_scale = 1.0

    def evaluate(self, x, p, jacobian=True):
        return MapPoint(0.5 * x + p, np.array([[0.5]]), np.array([1.0]), {"p": float(p)})

    def stop_reason(self, prev, this):
        return "the rule holds" if this["p"] >= 0.99 else ""


def test_the_stop_rule_is_checked_at_the_point_landed_on_the_stop_value():
    """The last point, landed on ``p_stop``, is checked by the problem's stop rule as every
    other point is: the rule's reason, not "reached", where it holds there."""
    problem = _Linear()
    branch = continue_branch(problem, np.array([0.0]), 0.0, 1.0, step=0.4, max_step=0.4)
    assert branch.p[-1] == pytest.approx(1.0) and branch.stop == "the rule holds"
    assert all(p < 0.99 for p in branch.p[:-1])  # it held nowhere before
    assert np.allclose(np.concatenate(branch.x), 2 * np.array(branch.p))
