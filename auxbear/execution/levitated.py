"""The levitated rotor's steady contact-free orbit as an initial state (``initial:
{levitated: true}``): the linearised orbit (``model.linear.steady_state``) refined by
Newton shooting on the full nonlinear model (``attractors.shooting``), so a trajectory that
starts there stays there until something disturbs it.

Solved in the worker that simulates the case, once per system but its unbalance phase (the
orbit depends on the system only: not on actuation, control or the disturbance, which act
on top of it).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from auxbear.errors import StudyError
from auxbear.kernel import layout as L
from auxbear.model.control import control_array


@functools.lru_cache(maxsize=64)
def _phase_zero_orbit(system):
    """The periodic system of ``system`` (unbalance phase 0) and its levitated orbit's
    state at t = 0."""
    from auxbear.attractors.periodic import periodic_system
    from auxbear.attractors.shooting import find_orbit
    from auxbear.kernel.flow import F_CONTACT_STEPS
    from auxbear.kernel.pack import mount_schedule
    from auxbear.model.linear import steady_state
    from auxbear.study.resolve import ResolvedCase

    bare = ResolvedCase(  # the system alone: no actuation, control, events or disturbance
        name="levitated", system=system, y0=steady_state(system) + static_offset(system),
        actuation=np.zeros((0, 5)), mount=mount_schedule(system), ctrl=control_array(None, None, None),
        dt=2e-6, n_steps=1, save_every=1, t_end=1.0, method="rk4", early_exit=False,
        rtol=1e-6, atol=None, window_start=0.0, window_mid=0.0, window_revolutions=0,
    )  # fmt: skip
    ps = periodic_system(bare)
    orbit = find_orbit(ps, bare.y0, 0.0)
    if not orbit.converged:
        raise StudyError(
            "initial: levitated: the levitated orbit was not found (the contact-free rotor "
            "has no steady orbit for these parameters)"
        )
    if orbit.stats[:, F_CONTACT_STEPS].any():
        raise StudyError(
            "initial: levitated: the levitated orbit touches the auxiliary bearing; there is "
            "no contact-free state to start from (less unbalance or more clearance)"
        )
    return ps, orbit.state


def static_offset(system) -> np.ndarray:
    """The static load's share of the levitated state: under gravity the PID integral
    carries the rotor's weight at the centre (each axis: f_m(0, 0, I) = -m_r g), or, with
    no integral action, the rotor sags to where the proportional action does; the bearing
    sags on its mount by m_b g / k_b. Zero without gravity."""
    from scipy.optimize import brentq

    from auxbear.kernel.forces import magnetic_force

    y = np.zeros(L.N_STATE)
    env = system.environment
    if env.gravity == 0.0:
        return y
    if not system.magnetic_bearing.enabled:
        raise StudyError(
            "initial: levitated: the magnetic bearing is disabled (magnetic_bearing.enabled: "
            "false), so nothing levitates the rotor; start it elsewhere or fail the bearing by an event"
        )
    g = system.gains()
    mb = system.magnetic_bearing
    d = math.radians(env.gravity_direction_deg)
    weight = system.rotor.mass * env.gravity * np.array([math.cos(d), math.sin(d)])

    def force(z, i):
        return magnetic_force(z, 0.0, i, mb.clearance, mb.F_max, g.k_f, g.V0, g.K_p, g.K_d, g.K_i)

    if abs(system.rotor.mass * env.gravity) >= 0.999 * mb.F_max:
        raise StudyError(
            f"initial: levitated: the rotor's weight ({system.rotor.mass * env.gravity:.4g} N) "
            f"is beyond the magnetic bearing's capacity F_max = {mb.F_max:g} N"
        )
    for axis, (pos, integ) in enumerate(((L.XR, L.IX), (L.YR, L.IY))):
        w = weight[axis]
        if w == 0.0:
            continue
        if g.K_i > 0:  # the integral carries the load with the rotor at the centre
            span = 10.0 * mb.clearance / max(mb.w_I, 1e-9)
            y[integ] = brentq(lambda i, w=w: force(0.0, i) + w, -span, span, xtol=1e-18)
        else:  # proportional action alone: a sag
            y[pos] = brentq(lambda z, w=w: force(z, 0.0) + w, -0.9 * mb.clearance,
                            0.9 * mb.clearance, xtol=1e-15)  # fmt: skip
    k_b = system.mount.stiffness
    sag = system.bearing.mass * env.gravity / k_b
    y[L.XB], y[L.YB] = sag * math.cos(d), sag * math.sin(d)
    return y


def levitated_state(case) -> np.ndarray:
    """The steady contact-free orbit's state at t = 0 for ``case``'s system. The unbalance
    phase only shifts the orbit in time (the forcing is exp(i (Omega t + phi))), so the
    orbit is solved once at phase 0 and followed for phi / Omega: any number of phases
    (a Monte Carlo sample over them) costs one Newton solve. A rotor description's orbit
    (its unbalances have phases of their own) is solved at the case's own phases, from
    its linearised orbit (``rotors.linearised.levitated_state``)."""
    if case.stations is not None:
        return _description_orbit(case)
    system = case.system
    rotor = system.rotor
    zero = system.model_copy(
        update={"rotor": rotor.model_copy(update={"unbalance_phase_deg": 0.0})}
    )
    ps, state = _phase_zero_orbit(zero)
    t_phi = math.radians(rotor.unbalance_phase_deg) % (2 * math.pi) / rotor.speed
    if t_phi == 0.0:
        return state.copy()

    n = max(1, math.ceil(t_phi / ps.dt))
    Y, _, _ = ps.flow(state, 0.0, n, t_phi / n)
    y = Y[0]
    # the rotation angle counts from the case's own t = 0, and the work sums start there
    y[[L.TH, L.W_FRIC, L.W_DAMP]] = 0.0
    return y


_DESCRIBED: dict = {}  # a description's system and initial schedules -> its levitated state
DESCRIBED_KEPT = 64


def _description_orbit(case) -> np.ndarray:
    """A rotor description's levitated orbit at t = 0: the system as it starts (each
    schedule's first row, no actuation, control or supervisor), Newton-refined from the
    linearised orbit in ``case.y0``; once per system."""
    from auxbear.attractors.orbit_cache import system_key
    from auxbear.attractors.periodic import periodic_system
    from auxbear.attractors.shooting import find_orbit
    from auxbear.kernel.flow import F_CONTACT_STEPS

    bare = _bare_description(case)
    key = system_key(bare)
    if key not in _DESCRIBED:
        orbit = find_orbit(periodic_system(bare), bare.y0, 0.0, multipliers=False)
        if not orbit.converged:
            raise StudyError(
                f"case {case.name}: initial: levitated: the levitated orbit was not found (the "
                "contact-free rotor has no steady orbit for these parameters)"
            )
        if orbit.stats[:, F_CONTACT_STEPS].any():
            raise StudyError(
                f"case {case.name}: initial: levitated: the levitated orbit touches an "
                "auxiliary bearing; there is no contact-free state to start from (less "
                "unbalance or more clearance)"
            )
        if len(_DESCRIBED) >= DESCRIBED_KEPT:  # dicts keep insertion order: oldest out
            del _DESCRIBED[next(iter(_DESCRIBED))]
        y = orbit.state.copy()
        y[orbit.system.model.unfed] = 0.0  # the work sums start at the case's t = 0
        _DESCRIBED[key] = y
    return _DESCRIBED[key].copy()


def _bare_description(case):
    """``case`` as its system starts (``rotors.integration.as_it_starts``): no actuation,
    law or supervisor."""
    from auxbear.rotors.integration import as_it_starts

    return dataclasses.replace(
        case, stations=as_it_starts(case.stations), supervisor=None, shock=None,
        levitated=False, t_end=1.0,
    )  # fmt: skip


def with_levitated_start(case):
    """``case`` starting on its levitated orbit, where it asks for it."""
    if not case.levitated:
        return case
    return dataclasses.replace(case, y0=levitated_state(case), levitated=False)
