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
        name="levitated", system=system, y0=steady_state(system),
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
    if orbit.stats[F_CONTACT_STEPS] > 0:
        raise StudyError(
            "initial: levitated: the levitated orbit touches the auxiliary bearing; there is "
            "no contact-free state to start from (less unbalance or more clearance)"
        )
    return ps, orbit.state


def levitated_state(case) -> np.ndarray:
    """The steady contact-free orbit's state at t = 0 for ``case``'s system. The unbalance
    phase only shifts the orbit in time (the forcing is exp(i (Omega t + phi))), so the
    orbit is solved once at phase 0 and followed for phi / Omega: any number of phases
    (a Monte Carlo sample over them) costs one Newton solve."""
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
    return Y[0]


def with_levitated_start(case):
    """``case`` starting on its levitated orbit, where it asks for it."""
    if not case.levitated:
        return case
    return dataclasses.replace(case, y0=levitated_state(case), levitated=False)
