"""The two models the integrators run, as typed tuples: ``PointSystem`` (the paper's rotor,
``rhs``) and ``StationSystem`` (a rotor on several bearings, ``station_rhs``), and the
operations an integrator needs of either, chosen at compile time by the tuple's type.

Why tuples and ``overload``, not the right-hand side passed as a function: Numba keys a
function that takes another jitted function by that function's identity, so it would
recompile in every process instead of loading its cache (measured: a cache miss on every
run). A named tuple is a type like any other: ``adaptive``, ``dopri5`` and the stage loop
``runge_kutta.rk_stages`` are compiled once per system type and cached.

Per-bearing arrays are 1-D for the point rotor and 2-D for a station system
(``per_bearing``); contact is a bit mask over the bearings.
"""

import math
from collections import namedtuple

from numba import njit, types
from numba.extending import overload

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as S
from auxbear.kernel.accumulate import check_state, keep_final
from auxbear.kernel.digital import next_instant, sample_at
from auxbear.kernel.forces import hertz_force
from auxbear.kernel.packed import unpack
from auxbear.kernel.per_bearing import bearing_count, row
from auxbear.kernel.rhs import contact_force, rhs
from auxbear.kernel.station_rhs import station_motion, station_rhs
from auxbear.kernel.thermal import clearance
from auxbear.kernel.vec import copy_into

PointSystem = namedtuple("PointSystem", "P mount act")
# A description's arrays packed in one buffer (``packed``: passed as three values, not 25
# arrays); ``packed.unpack`` gives them back by name.
StationSystem = namedtuple("StationSystem", "off F omega")


# The operations compile as functions of their own without reference counting (as ``rhs``,
# kernel/__init__): inlined instead, each read of a tuple's array would be counted, with
# atomic instructions, in the NRT-managed integrator around it (measured: 10 % of an
# adaptive step of the paper's rotor).
NO_REFCOUNT = {"cache": True, "_nrt": False}


def _is(system, cls) -> bool:
    return isinstance(system, types.BaseNamedTuple) and system.instance_class is cls


# --- the model's operations ---------------------------------------------------------------


@njit(cache=True)
def gap(y, c_r):
    """The point rotor's contact gap |z_r - z_b| - c_r: positive in contact."""
    dx = y[L.XR] - y[L.XB]
    dy = y[L.YR] - y[L.YB]
    return math.sqrt(dx * dx + dy * dy) - c_r


def system_rhs(system, t, y, ctrl, dydt, fcv, diag):
    """dy/dt into ``dydt``, each bearing's contact force into ``fcv``, diagnostics into
    ``diag``; returns the total contact force (negative past a contact law's limit)."""
    raise NotImplementedError


@overload(system_rhs, jit_options=NO_REFCOUNT)
def _system_rhs(system, t, y, ctrl, dydt, fcv, diag):
    if _is(system, PointSystem):

        def point(system, t, y, ctrl, dydt, fcv, diag):
            f = rhs(t, y, system.P, system.mount, system.act, ctrl, dydt, diag)
            fcv[0] = f
            return f

        return point
    if _is(system, StationSystem):

        def station(system, t, y, ctrl, dydt, fcv, diag):
            return station_rhs(system, t, y, ctrl, dydt, fcv, diag)

        return station


def forcing_speed(system):
    """The constant speed Omega [rad/s] the unbalance forces at."""
    raise NotImplementedError


@overload(forcing_speed, jit_options=NO_REFCOUNT)
def _forcing_speed(system):
    if _is(system, PointSystem):
        return lambda system: system.P[L.P_OMEGA]
    if _is(system, StationSystem):
        return lambda system: system.omega


def spin_speed(system, y):
    """The rotor's spin speed [rad/s] at ``y``: its spin state, or the constant speed."""
    raise NotImplementedError


@overload(spin_speed, jit_options=NO_REFCOUNT)
def _spin_speed(system, y):
    if _is(system, PointSystem):

        def point(system, y):
            if system.P[L.P_SPIN_MODE] == L.SPIN_CONSTANT:
                return system.P[L.P_OMEGA]
            return y[L.SPIN]

        return point
    if _is(system, StationSystem):

        def station(system, y):
            ot = system.off[S.O_TH]
            return y[ot + 1] if ot >= 0 else system.omega

        return station


def contact_forces(system, y, fcv):
    """Each bearing's contact force at ``y`` into ``fcv`` (0 apart, -1.0 past the law's
    limit), without the rest of the right-hand side: for interpolated states."""
    raise NotImplementedError


@overload(contact_forces, jit_options=NO_REFCOUNT)
def _contact_forces(system, y, fcv):
    if _is(system, PointSystem):

        def point(system, y, fcv):
            fcv[0] = contact_force(y, system.P)

        return point
    if _is(system, StationSystem):
        return lambda system, y, fcv: _station_forces(system, y, fcv)


def gap_mask(system, y):
    """The contact mask of ``y`` by the gaps alone (an interpolated state's)."""
    raise NotImplementedError


@overload(gap_mask, jit_options=NO_REFCOUNT)
def _gap_mask(system, y):
    if _is(system, PointSystem):
        return lambda system, y: 1 if gap(y, system.P[L.P_C_R]) > 0.0 else 0
    if _is(system, StationSystem):
        return lambda system, y: _station_gap_mask(system, y)


def corrected_gap_mask(system, z, el, acor, q, s, work):
    """The contact mask at ``t_n + s h`` on an Adams step's corrected Nordsieck polynomial
    ``z + el acor`` (``work``: a state's room)."""
    raise NotImplementedError


@overload(corrected_gap_mask, jit_options=NO_REFCOUNT)
def _corrected_gap_mask(system, z, el, acor, q, s, work):
    if _is(system, PointSystem):
        return lambda system, z, el, acor, q, s, work: _point_corrected_gap_mask(
            system.P, z, el, acor, q, s
        )
    if _is(system, StationSystem):

        def station(system, z, el, acor, q, s, work):
            _corrected(z, el, acor, q, s, work)
            return _station_gap_mask(system, work)

        return station


def state_status(system, y):
    """``layout.STATUS_*`` of the state: non-finite, or a stator contact."""
    raise NotImplementedError


@overload(state_status, jit_options=NO_REFCOUNT)
def _state_status(system, y):
    if _is(system, PointSystem):
        return lambda system, y: check_state(y, system.P)
    if _is(system, StationSystem):
        return lambda system, y: _station_status(system, y)


def next_sample(system, t):
    """The next sample instant of a digital controller after ``t`` [s] (``kernel.digital``;
    inf: none, as on the paper's rotor): a step must end there."""
    raise NotImplementedError


@overload(next_sample, jit_options=NO_REFCOUNT)
def _next_sample(system, t):
    if _is(system, PointSystem):
        return lambda system, t: math.inf
    if _is(system, StationSystem):
        return lambda system, t: next_instant(unpack(system).MAG, system.off[S.O_NM], t)


def take_controller_samples(system, t, y, work):
    """The digital controllers' sample maps at instant ``t``, in place in ``y``."""
    raise NotImplementedError


@overload(take_controller_samples, jit_options=NO_REFCOUNT)
def _take_controller_samples(system, t, y, work):
    if _is(system, PointSystem):
        return lambda system, t, y, work: None
    if _is(system, StationSystem):

        def station(system, t, y, work):
            s = unpack(system)
            sample_at(s.off, s.SS, s.MAG, s.MBS, s.DCTL, t, y, work)

        return station


# --- the station system's work (plain functions: the overloads above only dispatch) --------


@njit(cache=True, inline="always")
def _gap_at(s, y, b):
    """Bearing ``b``'s contact gap |z_r - z_b| - c_r at ``y``: positive in contact (the
    clearance at the bearing's temperatures, ``kernel.thermal``)."""
    off = s.off
    xr, yr, _, _ = station_motion(s.SA, b, y, off[S.O_Q], off[S.O_V], off[S.O_N])
    o = off[S.O_B] + S.BEARING_STATE * b
    dx, dy = xr - y[o], yr - y[o + 1]
    c_r = clearance(s.THM, s.AUX[b, S.AX_C_R], b, y, off[S.O_TEMP])
    return math.sqrt(dx * dx + dy * dy) - c_r  # as station_rhs has it


@njit(**NO_REFCOUNT)
def _station_forces(system, y, fcv):
    s = unpack(system)
    AUX = s.AUX
    for b in range(s.off[S.O_NA]):
        delta = _gap_at(s, y, b)
        if delta <= 0.0:
            fcv[b] = 0.0
        elif delta >= AUX[b, S.AX_DELTA_STAR]:
            fcv[b] = -1.0
        else:
            fcv[b] = hertz_force(delta, AUX[b, S.AX_HZ_K], AUX[b, S.AX_HZ_C])


@njit(**NO_REFCOUNT)
def _station_gap_mask(system, y):
    s = unpack(system)
    m = 0
    for b in range(s.off[S.O_NA]):
        if _gap_at(s, y, b) > 0.0:
            m |= 1 << b
    return m


@njit(cache=True)
def _corrected(z, el, acor, q, s, out):
    """The state at ``t_n + s h`` on the corrected polynomial ``z + el acor``."""
    for k in range(out.shape[0]):
        v = 0.0
        for j in range(q, -1, -1):
            v = v * s + z[j, k] + el[j] * acor[k]
        out[k] = v


@njit(cache=True)
def _point_corrected_gap_mask(P, z, el, acor, q, s):
    """``corrected_gap_mask`` of the point rotor, on its four positions only."""
    dx = 0.0
    dy = 0.0
    for j in range(q, -1, -1):
        dx = dx * s + (z[j, L.XR] + el[j] * acor[L.XR]) - (z[j, L.XB] + el[j] * acor[L.XB])
        dy = dy * s + (z[j, L.YR] + el[j] * acor[L.YR]) - (z[j, L.YB] + el[j] * acor[L.YB])
    return 1 if math.sqrt(dx * dx + dy * dy) - P[L.P_C_R] > 0.0 else 0


@njit(**NO_REFCOUNT)
def _station_status(system, y):
    s = unpack(system)
    off, SM, MAG = s.off, s.SM, s.MAG
    for k in range(y.shape[0]):
        if not math.isfinite(y[k]):
            return L.STATUS_NONFINITE
    n, oq, ov = off[S.O_N], off[S.O_Q], off[S.O_V]
    for m in range(off[S.O_NM]):
        x, z, _, _ = station_motion(SM, m, y, oq, ov, n)
        if abs(x) >= MAG[m, S.MG_C_M] or abs(z) >= MAG[m, S.MG_C_M]:
            return L.STATUS_STATOR_CONTACT
    return L.STATUS_OK


def bearing_views(system, y, room):
    """Each bearing's view of ``y`` in the point layout (``layout.STATE``), for the
    accumulators: ``y`` itself for the point rotor, else ``room`` (na, N_STATE) with the
    slots they read filled: the journal's and the ring's positions and velocities, and the
    spin (``full_views`` fills the rest). Inlined: it hands back an array it was given,
    which must not cross the boundary of a function compiled without reference counting.
    The per-step callers are such functions (``adaptive._track``, ``sampling.take_sample``),
    where inlining costs nothing either."""
    raise NotImplementedError


@overload(bearing_views, inline="always", jit_options={"cache": True})
def _bearing_views(system, y, room):
    if _is(system, PointSystem):
        return lambda system, y, room: y
    if _is(system, StationSystem):

        def station(system, y, room):
            _fill_motion(system, y, room)
            return room

        return station


@njit(**NO_REFCOUNT)
def _fill_motion(system, y, room):
    """The slots of each bearing's view that move at every step (measured: filling the
    whole view at every step cost 10 % of an RK4 step of the one-station rotor)."""
    off, SA, omega = system.off, unpack(system).SA, system.omega
    n, oq, ov, ob, ot = off[S.O_N], off[S.O_Q], off[S.O_V], off[S.O_B], off[S.O_TH]
    for b in range(off[S.O_NA]):
        xr, yr, vxr, vyr = station_motion(SA, b, y, oq, ov, n)
        o = ob + S.BEARING_STATE * b
        room[b, L.XR], room[b, L.YR], room[b, L.VXR], room[b, L.VYR] = xr, yr, vxr, vyr
        room[b, L.XB], room[b, L.YB] = y[o], y[o + 1]
        room[b, L.VXB], room[b, L.VYB] = y[o + 2], y[o + 3]
        room[b, L.SPIN] = y[ot + 1] if ot >= 0 else omega


@njit(**NO_REFCOUNT)
def _fill_rest(off, y, room):
    """The rest of each bearing's view: the angle, the race and the work sums (zeros where
    the layout has no such state)."""
    ot, orace = off[S.O_TH], off[S.O_RACE]
    for b in range(off[S.O_NA]):
        for k in (L.IX, L.IY, L.XP, L.YP):
            room[b, k] = 0.0
        room[b, L.TH] = y[ot] if ot >= 0 else 0.0
        room[b, L.RACE] = y[orace + b] if orace >= 0 else 0.0
        room[b, L.W_FRIC] = y[off[S.O_WF]]
        room[b, L.W_DAMP] = y[off[S.O_WD]]


def full_views(system, y, room):
    """``bearing_views`` with every slot filled: the state a run ends in."""
    raise NotImplementedError


@overload(full_views, inline="always", jit_options={"cache": True})
def _full_views(system, y, room):
    if _is(system, PointSystem):
        return lambda system, y, room: y
    if _is(system, StationSystem):

        def station(system, y, room):
            _fill_motion(system, y, room)
            _fill_rest(system.off, y, room)
            return room

        return station


@njit(cache=True, _nrt=False)
def keep_finals(system, acc, t, y, room, final):
    """The state where the run ended, into each bearing's accumulators (its view) and
    ``final``."""
    views = full_views(system, y, room)
    for b in range(bearing_count(acc)):
        keep_final(row(acc, b), t, row(views, b))
    copy_into(final, y)
