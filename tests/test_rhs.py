"""The kernel's right-hand side against eqs. 1-3 written out independently in complex form.

The reference solves eq. 7 with a bracketing root finder (not Lambert W) and drives the mount
with the actuator displacement z_p from the mount's complex gain (MODEL.md), where the kernel
uses the equivalent impedance form.
"""

import cmath
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from auxbear.kernel import layout as L
from auxbear.kernel.pack import mount_schedule, pack_parameters
from auxbear.kernel.rhs import rhs
from auxbear.model.actuation import Actuation, actuation_array
from auxbear.model.control import control_array
from auxbear.model.system import Contact, Environment, Rotor, System
from tests.test_magnetic_bearing import eq3


def reference_derivative(system: System, t, y, actuations):
    r, b, m = system.rotor, system.bearing, system.mount
    g, h = system.gains(), system.hertz()
    zr, vr = y[0] + 1j * y[1], y[2] + 1j * y[3]
    zb, vb = y[4] + 1j * y[5], y[6] + 1j * y[7]
    integ = y[8] + 1j * y[9]
    mb = system.magnetic_bearing

    def axis(z, v, i):
        return eq3(z, g.K_p * z + g.K_d * v + g.K_i * i, mb, g)

    fm = axis(zr.real, vr.real, integ.real) + 1j * axis(zr.imag, vr.imag, integ.imag)
    dr = abs(zr - zb)
    contact = 0j
    friction_work = 0.0
    if dr > b.clearance:
        delta = dr - b.clearance

        def eq7(f):
            a2 = 4 * h.R_star * f / (math.pi * h.E_star * b.length)
            k = math.pi * h.E_star * b.length
            return f / k * (2 / 3 + math.log(4 * r.radius * b.radius / a2)) - delta

        fc = brentq(eq7, 1e-30, h.f_star, xtol=1e-300, rtol=1e-15)
        n = (zr - zb) / dr
        contact = (1 + 1j * system.contact.friction) * fc * n
        # work against friction: mu f_c times the slip, surface speed plus tangential motion
        friction_work = (
            system.contact.friction * fc * (r.speed * r.radius + ((vr - vb) * n.conjugate()).imag)
        )
    unb = (
        r.mass
        * r.eccentricity
        * r.speed**2
        * cmath.exp(1j * (r.speed * t + math.radians(r.unbalance_phase_deg)))
    )
    zp = vp = 0j
    for row in actuation_array(actuations, system):
        if row[3] <= t < row[4]:
            w = row[2]
            gain = (m.stiffness - b.mass * w**2 + 1j * w * m.damping) / (
                m.stiffness + 1j * w * m.damping
            )
            comp = gain * (row[0] + 1j * row[1]) * cmath.exp(1j * w * t)
            zp += comp
            vp += 1j * w * comp
    env = system.environment
    gravity = env.gravity * cmath.exp(1j * math.radians(env.gravity_direction_deg))
    ar = (fm - contact + unb) / r.mass + gravity
    ab = (m.stiffness * zp + m.damping * vp + contact - m.damping * vb - m.stiffness * zb) / b.mass
    ab += gravity
    return np.array(
        [
            vr.real,
            vr.imag,
            ar.real,
            ar.imag,
            vb.real,
            vb.imag,
            ab.real,
            ab.imag,
            zr.real,
            zr.imag,
            0.0,
            0.0,
            0.0,  # constant speed, fixed race: angle, spin and race speed stay
            0.0,
            0.0,
            friction_work,
            m.damping * abs(vp - vb) ** 2,  # the mount damper's power
        ]  # no closed-loop law: the actuator state stays
    )


NO_CONTROL = control_array(None, None, None)

SYSTEMS = {
    "table1": System(),
    "phased-unbalance-high-friction": System(
        rotor=Rotor(unbalance_phase_deg=40.0, eccentricity=2e-4), contact=Contact(friction=0.3)
    ),
    "gravity": System(environment=Environment(gravity=9.81, gravity_direction_deg=-60.0)),
}
ACTUATIONS = {
    "none": [],
    "circular": [Actuation(kind="circular", amplitude=1e-4, phase_deg=30.0)],
    "elliptical-detuned": [
        Actuation(
            kind="elliptical",
            amplitude=1e-4,
            minor_amplitude=4e-5,
            detuning=150.0,
            orientation_deg=20.0,
            sign=-1,
        )
    ],
}


def states():
    rng = np.random.default_rng(7)
    out = []
    for penetration in (-5e-5, 0.0, 2e-7, 1e-5, 8e-5):
        zb = 3e-5 * (rng.normal() + 1j * rng.normal())
        n = cmath.exp(1j * rng.uniform(-math.pi, math.pi))
        zr = zb + (5e-4 + penetration) * n
        y = np.array(
            [
                zr.real,
                zr.imag,
                *rng.normal(0, 0.2, 2),
                zb.real,
                zb.imag,
                *rng.normal(0, 0.05, 2),
                *rng.normal(0, 1e-6, 2),
                0.0,
                0.0,
                *rng.normal(0, 1, 1),  # rotation angle, spin, race: unused at constant speed
                1000.0,
                0.0,
                *rng.normal(0, 1, 2),  # work sums: never fed back
            ]
        )
        out.append(y)
    return out


@pytest.mark.parametrize("sys_name", SYSTEMS)
@pytest.mark.parametrize("act_name", ACTUATIONS)
@pytest.mark.parametrize("k", range(5))
def test_rhs_matches_equations(sys_name, act_name, k):
    system, acts = SYSTEMS[sys_name], ACTUATIONS[act_name]
    y = states()[k]
    t = 0.0123
    dydt = np.empty(L.N_STATE)
    fc = rhs(
        t,
        y,
        pack_parameters(system),
        mount_schedule(system),
        actuation_array(acts, system),
        NO_CONTROL,
        dydt,
        np.empty(L.N_DIAG),
    )
    ref = reference_derivative(system, t, y, acts)
    assert fc >= 0
    np.testing.assert_allclose(dydt, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


def test_friction_acts_tangentially_in_the_direction_of_rotation_on_the_bearing():
    system = System(rotor=Rotor(eccentricity=0.0))
    y = np.zeros(L.N_STATE)
    y[L.XR] = 5.1e-4  # contact at +x, normal n = +1
    dydt = np.empty(L.N_STATE)
    fc = rhs(
        0.0,
        y,
        pack_parameters(system),
        mount_schedule(system),
        np.zeros((0, 5)),
        NO_CONTROL,
        dydt,
        np.empty(L.N_DIAG),
    )
    bearing_force = system.bearing.mass * complex(dydt[L.VXB], dydt[L.VYB])
    assert bearing_force == pytest.approx((1 + 0.05j) * fc, rel=1e-12)


@pytest.mark.parametrize("act_name", ACTUATIONS)
@pytest.mark.parametrize("k", range(5))
def test_plain_python_rhs_used_by_the_benchmark_matches_the_kernel(act_name, k):
    from benchmarks.reference_rhs import make_python_rhs

    system = SYSTEMS["phased-unbalance-high-friction"]
    acts = actuation_array(ACTUATIONS[act_name], system)
    P, mount = (
        pack_parameters(system),
        mount_schedule(system, [(0.01, {"mount.damping": 17500.0, "mount.stiffness": 6e7})]),
    )
    y, t = states()[k], 0.0123
    dydt = np.empty(L.N_STATE)
    rhs(t, y, P, mount, acts, NO_CONTROL, dydt, np.empty(L.N_DIAG))
    np.testing.assert_allclose(make_python_rhs(P, mount, acts)(t, y), dydt, rtol=1e-12, atol=1e-12)


def test_numba_cache_is_keyed_by_every_kernel_source():
    """Numba's cache checks only a function's own file; a kernel edit elsewhere (rhs.py,
    layout.py) must still force a recompile, so the cache directory hashes them all."""
    import hashlib
    import os
    from pathlib import Path

    import auxbear.kernel as kernel

    here = Path(kernel.__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode() + source.read_bytes())
    assert digest.hexdigest()[:16] in os.environ["NUMBA_CACHE_DIR"]
