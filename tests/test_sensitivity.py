"""ISO 14839-3 sensitivity (issue #29, ``rotors.sensitivity``): against the paper rotor's
closed form, against python-control's MIMO loop algebra on the flexible rotor, and its
zones."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from auxbear.cli import app
from auxbear.model.system import System
from auxbear.rotors.campbell import load_description, paper_description
from auxbear.rotors.model import station_model
from auxbear.rotors.sensitivity import loop, peaks, sensitivities, zone

ROOT = Path(__file__).resolve().parents[1]
FREQS = np.geomspace(0.5, 5000.0, 31)


def paper_closed_form(system: System, s: complex) -> complex:
    """The paper rotor's one axis: ``m z'' = k_s z - k_i V_c``, ``V_c = K_p z + K_d z' +
    K_i int z + d`` (eq. 3 linearised at the centre), so ``S = V / d = s (m s^2 - k_s) /
    (s (m s^2 - k_s) + k_i (K_d s^2 + K_p s + K_i))``."""
    g, m, k_i = system.gains(), system.rotor.mass, system.magnetic_bearing.k_i
    open_rotor = s * (m * s * s - g.k_s)
    return open_rotor / (open_rotor + k_i * (g.K_d * s * s + g.K_p * s + g.K_i))


def test_the_paper_rotors_sensitivity_is_its_closed_form(validation):
    system = System()
    lp = loop(station_model(paper_description(system)), system.rotor.speed)
    assert [c[1] for c in lp.channels] == ["x", "y"]
    got = sensitivities(lp, FREQS)
    want = np.array([paper_closed_form(system, 2j * math.pi * f) for f in FREQS])
    err = np.abs(got - want[:, None]).max() / np.abs(want).max()
    validation("sensitivity: paper rotor against its closed form", err, 1e-10,
               "S = s(m s^2 - k_s) / (s(m s^2 - k_s) + k_i(K_d s^2 + K_p s + K_i))")  # fmt: skip
    assert err < 1e-10
    # the peak: the closed form's, found on a fine grid around the loop's resonance
    fine = np.linspace(60.0, 80.0, 200_001)
    closed = np.abs([paper_closed_form(system, 2j * math.pi * f) for f in fine])
    p = peaks(lp)[0]
    assert p.peak == pytest.approx(closed.max(), rel=1e-8)
    assert p.frequency_hz == pytest.approx(fine[np.argmax(closed)], abs=2e-4)
    assert p.zone == "D" and 53.0 < p.peak < 53.5  # the paper's PID: zone D (docs)


def test_a_flexible_rotors_loops_agree_with_python_control():
    """Four channels, every mode coupled: the plant as python-control's first-order state
    space, each PID as its transfer function, both evaluated by python-control; the loops
    closed as ``S = (I + C P)^-1``, the diagonal compared."""
    import control

    system = load_description(ROOT / "studies/systems/flexible-shaft.yaml")
    lp = loop(station_model(system), system.rotor.speed)
    n, m = lp.M.shape[0], len(lp.channels)
    Minv = np.linalg.inv(lp.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lp.K, -Minv @ lp.C]])
    B = np.vstack([np.zeros((n, m)), Minv @ lp.Bu])
    plant = control.ss(A, B, np.hstack([lp.Cy, np.zeros((m, n))]), np.zeros((m, m)))
    gains = [(lp.k_i[c] * r.d1, lp.k_i[c] * r.d0, lp.k_i[c] * r.C[0]) for c, r in
             enumerate(lp.controllers)]  # the PID's (K_d, K_p, K_i) times k_i  # fmt: skip
    assert all(r.pid for r in lp.controllers)
    pid = [control.tf(list(g), [1, 0]) for g in gains]
    ours = sensitivities(lp, FREQS)
    theirs = []
    for f in FREQS:
        s = 2j * math.pi * f
        C = np.diag([complex(p(s)) for p in pid])
        theirs.append(np.diag(np.linalg.inv(np.eye(m) + C @ plant(s))))
    theirs = np.array(theirs)
    assert np.abs(ours - theirs).max() < 1e-9 * np.abs(theirs).max()
    assert len({round(p.peak, 9) for p in peaks(lp)}) <= 2  # the symmetric rotor's channels


@pytest.mark.parametrize("peak, name", [(1.2, "A"), (2.999, "A"), (3.0, "B"), (3.99, "B"),
                                        (4.0, "C"), (4.99, "C"), (5.0, "D"), (53.0, "D")])  # fmt: skip
def test_iso_14839_3_zones(peak, name):
    assert zone(peak) == name


def test_the_command_reports_every_channel_and_refuses_bad_ranges(tmp_path):
    runner = CliRunner()
    r = runner.invoke(app, ["sensitivity", str(ROOT / "studies/systems/rigid-two-bearing.yaml"),
                            "--json", "--plot", str(tmp_path / "s.png")])  # fmt: skip
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert [(c["bearing"], c["axis"]) for c in data["channels"]] == [
        ("A", "x"), ("A", "y"), ("B", "x"), ("B", "y")]  # fmt: skip
    assert (tmp_path / "s.png").stat().st_size > 0
    r = runner.invoke(app, ["sensitivity", str(ROOT / "studies/paper-fig4.yaml"), "--f-min", "100",
                            "--f-max", "10"])  # fmt: skip
    assert r.exit_code == 2 and "--f-min" in r.output
    failed = tmp_path / "failed.yaml"
    doc = yaml.safe_load((ROOT / "studies/systems/rigid-two-bearing.yaml").read_text())
    for mb in doc["magnetic_bearings"]:
        mb["enabled"] = False
    failed.write_text(yaml.safe_dump(doc))
    r = runner.invoke(app, ["sensitivity", str(failed)])
    assert r.exit_code == 2 and "no working magnetic bearing" in r.output


# --- measured in the time domain, as at commissioning ------------------------------------------
def _balanced(system):
    """``system`` (a rotor description) with no unbalance: the rotor rests at the centre,
    where the linear loop is linearised."""
    doc = system.model_dump(mode="json")
    for u in doc["unbalances"]:
        u["magnitude"] = 0.0
    return type(system).model_validate(doc)


@pytest.mark.parametrize("name, bearing, axis", [("paper", 0, 0), ("rigid", 1, 1)])
def test_the_sensitivity_measured_in_the_kernel_is_the_linear_one(name, bearing, axis,
                                                                   validation):  # fmt: skip
    """A multisine at the controller output of the nonlinear kernel, every loop closed: at
    the centre (a balanced rotor) and at 0.1 % of V0 the measured S is the linear loop's
    (measured: 0.3 % at worst, at the paper loop's 70 Hz peak of |S| = 53)."""
    from auxbear.rotors.sensitivity_measure import levitated_case, measure

    if name == "paper":
        system = paper_description(System())
    else:
        system = load_description(ROOT / "studies/systems/rigid-two-bearing.yaml")
    system = _balanced(system)
    stations = levitated_case(system)
    f, got = measure(stations, bearing, axis)
    lp = loop(stations.model, system.rotor.speed)
    c = lp.channels.index((system.magnetic_bearings[bearing].name, "xy"[axis]))
    want = sensitivities(lp, f)[:, c]
    err = np.max(np.abs(got - want) / np.abs(want))
    validation(f"sensitivity: measured in the kernel against linear, {name} rotor", err, 5e-3,
               "the linear loop's S (rotors.sensitivity), at the tones")  # fmt: skip
    assert err < 5e-3
    assert np.abs(want).max() > 5  # the tones take in the loop's resonance


def test_the_closed_loops_roots_are_the_paper_axis_polynomials():
    """``auxbear modes``' stability margin on the paper rotor: every root of the linearised
    loop is a root of one axis's characteristic polynomial
    ``s (m s^2 - k_s) + k_i (K_d s^2 + K_p s + K_i)`` (twice: x and y), the 70 Hz pair and the
    integral's real root among them."""
    from auxbear.rotors.loop_stability import stability

    system = System()
    g, m, k_i = system.gains(), system.rotor.mass, system.magnetic_bearing.k_i
    roots = np.roots([m, k_i * g.K_d, k_i * g.K_p - g.k_s, k_i * g.K_i])
    st = stability(station_model(paper_description(system)), system.rotor.speed)
    assert st.stable and st.largest_real_part == pytest.approx(roots.real.max(), rel=1e-9)
    real = roots[np.abs(roots.imag) < 1e-9].real
    assert np.allclose(st.real_roots, [real[0], real[0]], rtol=1e-9)
    pair = roots[roots.imag > 0][0]
    assert st.least_damping_ratio == pytest.approx(-pair.real / abs(pair), rel=1e-9)
    assert abs(pair.imag / (2 * math.pi) - 69.61) < 0.01


def test_modes_prints_the_margin_and_keeps_its_json_rows():
    r = CliRunner().invoke(app, ["modes", str(ROOT / "studies/paper-fig4.yaml")])
    assert (
        r.exit_code == 0 and "the closed loop is stable: largest real part -19.77 1/s" in r.output
    )
    r = CliRunner().invoke(app, ["modes", str(ROOT / "studies/paper-fig4.yaml"), "--json"])
    rows = json.loads(r.stdout)
    assert len(rows) == 2 and all(row["stable"] for row in rows)
    assert rows[0]["largest_real_part"] == pytest.approx(-19.77, abs=0.01)


def test_measure_in_json_is_one_object_at_the_speed_asked_for():
    """``--measure --json`` is one JSON object, and ``--speed`` sets the speed of the
    measured loop as of the linear one: the measurement at 600 rad/s is not the one at the
    rotor's own 1000 (its unbalance orbit differs), and its linear column is the linear
    loop's at 600."""

    def measured(*speed):
        r = CliRunner().invoke(app, ["sensitivity", str(ROOT / "studies/paper-fig4.yaml"),
                                     *speed, "--measure", "--json"])  # fmt: skip
        assert r.exit_code == 0, r.output
        return json.loads(r.stdout)

    at_600, own = measured("--speed", "600"), measured()
    assert at_600["speed"] == 600.0 and own["speed"] == 1000.0
    rows = at_600["measured"]
    assert len(rows) == 2 * 13
    assert np.allclose([r["frequency_hz"] for r in rows],
                       [r["frequency_hz"] for r in own["measured"]], rtol=1e-12)  # fmt: skip
    assert all(a["measured"] != b["measured"] for a, b in zip(rows, own["measured"], strict=True))
    doc = paper_description(System()).model_dump(mode="json")
    doc["rotor"]["speed"] = 600.0
    model = station_model(type(paper_description(System())).model_validate(doc))
    f = np.array([r["frequency_hz"] for r in rows[:13]])
    linear = np.abs(sensitivities(loop(model, 600.0), f)[:, 0])
    assert np.allclose([r["linear"] for r in rows[:13]], linear, rtol=1e-12)
