"""The magnetic bearing (eq. 3), its derived constants, and the linearised closed loop.

The closed-loop check differentiates the kernel's own right-hand side numerically and takes
eigenvalues, so it tests the gains as the simulation uses them, not the formula back.
"""

import math

import numpy as np
import pytest

from auxbear.kernel import layout as L
from auxbear.kernel.forces import magnetic_force
from auxbear.kernel.pack import mount_schedule, pack_parameters
from auxbear.kernel.rhs import rhs
from auxbear.model.control import control_array
from auxbear.model.system import MagneticBearing, Rotor, System

SYS = System()
G = SYS.gains()
NO_CONTROL = control_array(None, None, None)


def eq3(z, vc, mb: MagneticBearing, g):
    """Eq. 3 as printed, with k_m and k_f from the derived constants."""
    k_m, k_f, V0, c_m = g.k_m, g.k_f, g.V0, mb.clearance
    inner = (V0 + vc) ** 2 / (c_m + z) ** 2 - (V0 - vc) ** 2 / (c_m - z) ** 2
    return -(k_m / k_f) * np.tanh(k_f * inner)


def test_derived_constants_follow_the_performance_figures():
    mb = SYS.magnetic_bearing
    assert G.k_m / G.k_f == pytest.approx(2500.0)  # F_max
    assert 4 * G.k_m * G.V0 / mb.clearance**2 == pytest.approx(241.0)  # current gain k_i
    assert G.V0 == pytest.approx(2500.0 / 241.0)
    assert G.k_s == pytest.approx(3.125e6, rel=1e-3)  # MODEL.md
    assert SYS.unbalance_force == pytest.approx(425.0, rel=1e-3)  # paper: 425 N


@pytest.mark.parametrize("z", [-7e-4, -3e-4, 0.0, 1e-4, 5e-4, 7.5e-4])
@pytest.mark.parametrize("v", [-0.5, 0.0, 0.3])
def test_force_matches_eq3(z, v):
    mb = SYS.magnetic_bearing
    integral = 2e-6
    vc = G.K_p * z + G.K_d * v + G.K_i * integral
    got = magnetic_force(z, v, integral, mb.clearance, mb.F_max, G.k_f, G.V0, G.K_p, G.K_d, G.K_i)
    assert got == pytest.approx(eq3(z, vc, mb, G), rel=1e-12, abs=1e-9)


def test_force_saturates_at_f_max():
    # Uncontrolled (Vc = 0) rotor near the pole at +c_m: the pull tends to +F_max, never past it.
    mb = SYS.magnetic_bearing
    forces = [
        magnetic_force(z, 0.0, 0.0, mb.clearance, mb.F_max, G.k_f, G.V0, 0.0, 0.0, 0.0)
        for z in np.linspace(0.0, 0.999 * mb.clearance, 200)
    ]
    assert np.all(np.diff(forces) >= 0)  # saturated values tie at F_max in float64
    assert forces[-1] == pytest.approx(mb.F_max, rel=1e-6)
    assert max(forces) <= mb.F_max
    # Full control voltage Vc = V0 at the centre: k_i V0 = F_max before saturation (MODEL.md),
    # tanh(1) of it after.
    f = magnetic_force(0.0, 0.0, 0.0, mb.clearance, mb.F_max, G.k_f, G.V0, 0.0, 0.0, 0.0)
    assert f == 0.0
    vc_v0 = magnetic_force(0.0, G.V0, 0.0, mb.clearance, mb.F_max, G.k_f, G.V0, 0.0, 1.0, 0.0)
    assert vc_v0 == pytest.approx(-mb.F_max * math.tanh(1.0), rel=1e-12)


def test_linearisation_is_negative_stiffness_plus_voltage_gain():
    mb = SYS.magnetic_bearing
    h = 1e-8
    # open loop (no control voltage): df/dz = +k_s
    dfdz = (eq3(h, 0.0, mb, G) - eq3(-h, 0.0, mb, G)) / (2 * h)
    assert dfdz == pytest.approx(G.k_s, rel=1e-6)
    # df/dVc = -k_i
    dfdv = (eq3(0.0, h, mb, G) - eq3(0.0, -h, mb, G)) / (2 * h)
    assert dfdv == pytest.approx(-mb.k_i, rel=1e-6)


def rotor_eigenvalues(system: System) -> np.ndarray:
    """Eigenvalues of the rotor's x-axis block [x_r, x_r', I_x] of the kernel's Jacobian at rest."""
    system = system.model_copy(update={"rotor": Rotor(eccentricity=0.0)})
    P = pack_parameters(system)
    mount = mount_schedule(system)
    act = np.zeros((0, 5))
    idx = [L.XR, L.VXR, L.IX]
    scale = {L.XR: 1e-9, L.VXR: 1e-6, L.IX: 1e-12}
    J = np.zeros((3, 3))
    for col, k in enumerate(idx):
        yp, ym = np.zeros(L.N_STATE), np.zeros(L.N_STATE)
        yp[k], ym[k] = scale[k], -scale[k]
        fp, fm = np.empty(L.N_STATE), np.empty(L.N_STATE)
        rhs(0.0, yp, P, mount, act, NO_CONTROL, fp, np.empty(L.N_DIAG))
        rhs(0.0, ym, P, mount, act, NO_CONTROL, fm, np.empty(L.N_DIAG))
        J[:, col] = (fp[idx] - fm[idx]) / (2 * scale[k])
    return np.linalg.eigvals(J)


def test_pd_loop_has_440_rad_s_and_damping_ratio_0_1(validation):
    # The paper's PD design point: w_I = 0 leaves the integral state decoupled (eigenvalue 0).
    system = System(magnetic_bearing=MagneticBearing(w_I=0.0))
    lam = rotor_eigenvalues(system)
    osc = lam[np.argmax(lam.imag)]
    w_n = abs(osc)
    reference = "the paper's design point, from the kernel's own Jacobian"
    validation(
        "Levitated rotor (PD): natural frequency",
        abs(w_n / 440 - 1),
        1e-5,
        "440 rad/s: " + reference,
        value=w_n,
        unit="relative",
    )
    validation(
        "Levitated rotor (PD): damping ratio",
        abs(-osc.real / w_n / 0.1 - 1),
        1e-4,
        "0.1: " + reference,
        value=-osc.real / w_n,
        unit="relative",
    )
    assert w_n == pytest.approx(440.0, rel=1e-5)
    assert -osc.real / w_n == pytest.approx(0.1, rel=1e-4)


def test_integral_action_keeps_the_frequency_but_takes_damping():
    # With the default w_I = 10 rad/s (K_i = K_p w_I) the frequency stays within 1 % of
    # 440 rad/s; the integral pole near -48 rad/s takes part of the damping (zeta ~ 0.045).
    # Kept as MODEL.md prescribes: with these defaults the paper's outcome table holds.
    lam = rotor_eigenvalues(SYS)
    osc = lam[np.argmax(lam.imag)]
    real_pole = lam[np.argmin(abs(lam.imag))]
    assert abs(osc) == pytest.approx(440.0, rel=0.01)
    assert np.all(lam.real < 0)  # stable
    # The trace, -2 zeta w_n of the PD design, is shared with the integral pole.
    assert lam.sum().real == pytest.approx(-2 * 0.1 * 440.0, rel=1e-4)
    assert real_pole.real == pytest.approx(lam.sum().real - 2 * osc.real, rel=1e-6)
    assert -osc.real / abs(osc) == pytest.approx(0.045, abs=0.005)
    assert math.isclose(real_pole.imag, 0.0, abs_tol=1e-9)
