"""Per-trajectory accumulators shared by the integrators (layout in ``layout.A_*``).

``track`` takes whole-run quantities (peaks, contact times and events, energies) at each
step; ``window`` adds a sample to the final-window sums. Fixed-step RK4 calls both at every
step; the adaptive method tracks at every accepted step and samples the window on a uniform
grid through its dense output, so window means weigh time uniformly either way.
"""

import math

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.per_bearing import bearing_count, row


@njit(cache=True)
def add_c(acc, k, z):
    acc[k] += z.real
    acc[k + 1] += z.imag


@njit(cache=True, inline="always")
def heat(acc, t, diag, dt, limit):
    """A thermal network's whole-run quantities at ``t`` (its temperatures and clearance in
    ``diag``): each body's peak and time above ``limit``, the least clearance, when it closed."""
    for i in range(L.THERMAL_BODIES):
        T = diag[L.D_TEMP + i]
        if T > acc[L.A_PEAK_TEMP + i]:
            acc[L.A_PEAK_TEMP + i] = T
        if T > limit:
            acc[L.A_HOT_TIME + i] += dt
    c = diag[L.D_CLEARANCE]
    if c < acc[L.A_MIN_CLEARANCE]:
        acc[L.A_MIN_CLEARANCE] = c
    if c <= 0.0 and acc[L.A_CLOSED_TIME] < 0.0:
        acc[L.A_CLOSED_TIME] = t


@njit(cache=True)
def track(acc, t, y, fc, in_contact_before, diag, dt, P):
    """Whole-run quantities at time ``t``; ``diag`` holds over the following ``dt``.
    Returns whether ``y`` is in contact."""
    in_contact = fc > 0.0
    track_whirl(acc, t, y, in_contact, in_contact_before, dt, 2.0 * math.pi / P[L.P_OMEGA])
    spin = y[L.SPIN]
    if spin < acc[L.A_MIN_SPIN]:
        acc[L.A_MIN_SPIN] = spin
    if acc[L.A_RUNDOWN] < 0.0 and P[L.P_RUNDOWN_SPEED] >= 0.0 and spin <= P[L.P_RUNDOWN_SPEED]:
        acc[L.A_RUNDOWN] = t
    acc[L.A_ACT_ENERGY] += abs(diag[L.D_ACT_POWER]) * dt
    acc[L.A_ACT_NET_ENERGY] += diag[L.D_ACT_POWER] * dt
    acc[L.A_FRICTION_ENERGY] += diag[L.D_FRICTION_POWER] * dt
    if diag[L.D_STROKE] > acc[L.A_STROKE_PEAK]:
        acc[L.A_STROKE_PEAK] = diag[L.D_STROKE]
    if diag[L.D_TEMP] > 0.0:  # a thermal network (kernel.thermal)
        heat(acc, t, diag, dt, P[L.P_T_LIMIT])
    if diag[L.D_BALL_LOAD] > acc[L.A_PEAK_BALL]:  # a ball bearing's most loaded ball
        acc[L.A_PEAK_BALL] = diag[L.D_BALL_LOAD]
        acc[L.A_PEAK_BALL_X], acc[L.A_PEAK_BALL_Y] = y[L.XB], y[L.YB]
    if diag[L.D_SATURATED] > 0.0:
        acc[L.A_SAT_STEPS] += 1.0
    if in_contact:
        if fc > acc[L.A_PEAK_FORCE]:
            acc[L.A_PEAK_FORCE] = fc
            acc[L.A_PEAK_TIME] = t
        if acc[L.A_FIRST_CONTACT] < 0.0:
            acc[L.A_FIRST_CONTACT] = t
        acc[L.A_LAST_CONTACT] = t
        if not in_contact_before:
            acc[L.A_N_CONTACT_EVENTS] += 1.0
    rb = math.sqrt(y[L.XB] ** 2 + y[L.YB] ** 2)
    if rb > acc[L.A_MAX_BEARING]:
        acc[L.A_MAX_BEARING] = rb
    return in_contact


@njit(cache=True)
def track_whirl(acc, t, y, in_contact, in_contact_before, dt, gap):
    """The relative orbit r = z_r - z_b around the clearance: its net backward turning
    (angular speed Im(conj(r) r') / |r|^2, MODEL.md) over a run of contacts that follow
    each other within ``gap``, flights between them included (a dry whirl often bounces
    before it locks in), restarted when it turns forward on balance; its largest backward
    speed in contact; and the onset of backward whirl, the start of the first such run that
    turned BW_TURNS times backward."""
    r2 = y[L.XR] * y[L.XR] + y[L.YR] * y[L.YR]
    if r2 > acc[L.A_MAX_ORBIT]:
        acc[L.A_MAX_ORBIT] = r2  # squared here, the metric takes the root
    if not in_contact and acc[L.A_BW_START] < 0.0:
        return
    last = acc[L.A_LAST_CONTACT]
    if in_contact and not in_contact_before and (last < 0.0 or t - last > gap):
        _new_run(acc, t)
    if acc[L.A_BW_START] < 0.0 or not (in_contact or t - last <= gap):
        return
    rel = complex(y[L.XR] - y[L.XB], y[L.YR] - y[L.YB])
    rel_dot = complex(y[L.VXR] - y[L.VXB], y[L.VYR] - y[L.VYB])
    w = (rel.conjugate() * rel_dot).imag / (rel.real * rel.real + rel.imag * rel.imag)
    acc[L.A_BW_ANGLE] -= w * dt
    if acc[L.A_BW_ANGLE] < 0.0:  # forward on balance: no backward run under way
        _new_run(acc, t)
    backward = in_contact and w < 0.0
    if backward:
        acc[L.A_LAST_BW] = t
        acc[L.A_PEAK_WHIRL] = max(acc[L.A_PEAK_WHIRL], -w)
        acc[L.A_RUN_PEAK] = max(acc[L.A_RUN_PEAK], -w)
    if acc[L.A_BW_ANGLE] >= 2.0 * math.pi * L.BW_TURNS:
        if acc[L.A_WHIRL_ONSET] < 0.0:
            acc[L.A_WHIRL_ONSET] = acc[L.A_BW_START]
        if acc[L.A_IN_EPISODE] == 0.0:  # the run has turned far enough: an episode
            acc[L.A_IN_EPISODE] = 1.0
            acc[L.A_EPISODES] += 1.0
            _episode(acc, 0, acc[L.A_BW_START])
            _episode(acc, 1, acc[L.A_LAST_BW] if acc[L.A_LAST_BW] >= acc[L.A_BW_START] else t)
    if acc[L.A_IN_EPISODE] != 0.0:
        if backward:
            _episode(acc, 1, t)
        _episode(acc, 2, acc[L.A_RUN_PEAK])


@njit(cache=True, inline="always")
def _new_run(acc, t):
    """A run of contacts starts at ``t`` (after a gap, or after turning forward on balance):
    any backward whirl episode under way has ended."""
    acc[L.A_BW_ANGLE] = 0.0
    acc[L.A_BW_START] = t
    acc[L.A_IN_EPISODE] = 0.0
    acc[L.A_RUN_PEAK] = 0.0


@njit(cache=True, inline="always")
def _episode(acc, field, value):
    """Field 0 (start), 1 (last backward turn in contact) or 2 (peak speed) of the current
    episode, where it is one of the first MAX_EPISODES."""
    k = int(acc[L.A_EPISODES]) - 1
    if k < L.MAX_EPISODES:
        acc[L.A_EPISODE + 3 * k + field] = value


@njit(cache=True)
def window(acc, t, y, fc, starts, window_start, window_mid, omega):
    """Add the sample ``(t, y, fc)`` to the final-window sums (``starts``: a contact
    interval begins at it)."""
    in_contact = fc > 0.0
    if t >= window_start:
        acc[L.A_WIN_STEPS] += 1.0
        if t < window_mid:
            acc[L.A_H1_STEPS] += 1.0
        if in_contact:
            acc[L.A_WIN_CONTACT_STEPS] += 1.0
            acc[L.A_WIN_FORCE_SUM] += fc
            if t < window_mid:
                acc[L.A_H1_CONTACT_STEPS] += 1.0
                acc[L.A_H1_FORCE_SUM] += fc
            if starts:
                acc[L.A_WIN_EVENTS] += 1.0
        e1 = complex(math.cos(omega * t), -math.sin(omega * t))  # exp(-i Omega t)
        e1c = e1.conjugate()
        zr = complex(y[L.XR], y[L.YR])
        rel = zr - complex(y[L.XB], y[L.YB])
        rel_dot = complex(y[L.VXR] - y[L.VXB], y[L.VYR] - y[L.VYB])
        acc[L.A_WIN_REL_ANGMOM] += (rel.conjugate() * rel_dot).imag
        add_c(acc, L.A_WIN_SYNC, zr * e1)
        add_c(acc, L.A_WIN_ANTI, zr * e1c)
        e2 = e1 * e1
        add_c(acc, L.A_WIN_P5, zr * e2 * e2 * e1)
        add_c(acc, L.A_WIN_M3, zr * e1c * e1c * e1c)
        add_c(acc, L.A_WIN_REL_FWD, rel * e1)
        add_c(acc, L.A_WIN_REL_BWD, rel * e1c)
        add_c(acc, L.A_WIN_FORCE_4X, fc * e2 * e2)


@njit(cache=True)
def init_accumulators(acc):
    acc[:] = 0.0
    acc[L.A_FIRST_CONTACT] = -1.0
    acc[L.A_LAST_CONTACT] = -1.0
    acc[L.A_STATUS_TIME] = -1.0
    acc[L.A_SUP_DETECT] = -1.0
    acc[L.A_SUP_STOP] = -1.0
    acc[L.A_EARLY_EXIT] = -1.0
    acc[L.A_FINAL_T] = -1.0
    acc[L.A_BW_START] = -1.0
    acc[L.A_WHIRL_ONSET] = -1.0
    acc[L.A_RUNDOWN] = -1.0
    acc[L.A_LAST_BW] = -1.0
    acc[L.A_MIN_SPIN] = math.inf
    acc[L.A_MIN_CLEARANCE] = math.inf
    acc[L.A_CLOSED_TIME] = -1.0
    for k in range(L.MAX_EPISODES):
        acc[L.A_EPISODE + 3 * k] = -1.0
        acc[L.A_EPISODE + 3 * k + 1] = -1.0


@njit(cache=True)
def supervise(ctrl, acc, t, rev_fraction, persist, free):
    """The recovery procedure of the paper's conclusion 3, once per revolution: start the
    synchronous bearing orbit after ``detect_revs`` revolutions of persistent contact, stop it
    after ``stop_revs`` contact-free ones. Returns the updated run counters."""
    persist = persist + 1 if rev_fraction >= ctrl[L.C_SUP_DETECT_FRAC] else 0
    free = free + 1 if rev_fraction == 0.0 else 0
    if ctrl[L.C_SUP_ON] == 0.0 and persist >= ctrl[L.C_SUP_DETECT_REVS]:
        ctrl[L.C_SUP_ON] = 1.0
        acc[L.A_SUP_STARTS] += 1.0
        if acc[L.A_SUP_DETECT] < 0.0:
            acc[L.A_SUP_DETECT] = t
        free = 0
    elif ctrl[L.C_SUP_ON] != 0.0 and free >= ctrl[L.C_SUP_STOP_REVS]:
        ctrl[L.C_SUP_ON] = 0.0
        acc[L.A_SUP_STOP] = t
        persist = 0
    acc[L.A_SUP_ON] = ctrl[L.C_SUP_ON]
    return persist, free


@njit(cache=True)
def keep_final(acc, t, y):
    """The state where the run ended (its end, or a stator contact)."""
    acc[L.A_FINAL_T] = t
    for k in range(y.shape[0]):
        acc[L.A_FINAL_STATE + k] = y[k]


@njit(cache=True)
def check_state(y, P):
    for k in range(y.shape[0]):
        if not math.isfinite(y[k]):
            return L.STATUS_NONFINITE
    c_m = P[L.P_C_M]
    if abs(y[L.XR]) >= c_m or abs(y[L.YR]) >= c_m:
        return L.STATUS_STATOR_CONTACT
    return L.STATUS_OK


# --- steady-state detection (early exit) ------------------------------------------------------
FREE_REVS = 10  # contact-free revolutions before a recovery can be final
RUB_REVS = 10  # revolutions of converged rub before it can be final
RUB_FRACTION = 0.99  # contact fraction of a rub revolution
RUB_SPREAD = 0.01  # spread of per-revolution mean forces of a converged rub, relative
CLEARANCE_MARGIN = 0.8  # a final recovery's orbit bound stays inside this share of c_r


# Statistics of the current revolution, for the supervisor and the steady-state detector.
R_COUNT, R_CONTACT, R_FORCE, R_TRANSIENT, R_BEARING = range(5)
N_REV = 5


@njit(cache=True)
def rev_add(rev, t, y, fc, xss, omega, bound):
    """Add the sample ``(t, y, fc)`` to the revolution's statistics; with ``bound``, also
    the orbit-bound terms the steady-state detector needs (``xss``: steady orbit)."""
    rev[R_COUNT] += 1.0
    if fc > 0.0:
        rev[R_CONTACT] += 1.0
        rev[R_FORCE] += fc
    if bound:
        ph = complex(math.cos(omega * t), math.sin(omega * t))
        rev[R_TRANSIENT] = max(rev[R_TRANSIENT], abs(complex(y[L.XR], y[L.YR]) - xss * ph))
        rev[R_BEARING] = max(rev[R_BEARING], math.hypot(y[L.XB], y[L.YB]))


@njit(cache=True)
def rev_fraction(rev):
    return rev[R_CONTACT] / max(rev[R_COUNT], 1.0)


@njit(cache=True)
def settle(acc, t, code, window_start, window_mid, t_stop):
    """Record an early exit decided at ``t``: the final window becomes ``[t, t_stop]``.
    Returns its start and mid-point."""
    acc[L.A_EARLY_EXIT] = t
    acc[L.A_EARLY_REASON] = code
    acc[L.A_WIN_START] = t
    acc[L.A_WIN_END] = t_stop
    return t, t + (window_mid - window_start)


@njit(cache=True)
def steady(P, rev, state):
    """The steady-state detector, at the end of revolution ``rev`` (R_* statistics).
    ``state`` (5 + RUB_REVS + 3,) holds
    its memory: free run, rub run, then the last RUB_REVS mean forces and the last three
    transient peaks. Returns an ``EARLY_*`` code: the class can no longer change.

    Recovery is final when contact-free for FREE_REVS revolutions with the orbit bound
    |X| + (peak transient |z_r - X exp(i(Omega t + phi))|) + (peak |z_b|) inside
    CLEARANCE_MARGIN c_r and the transient not growing over three revolutions: a decaying
    linear transient can then not reach the clearance. A rub is a candidate when each of
    RUB_REVS revolutions is in contact and their mean forces agree within RUB_SPREAD. The
    integrators take candidates only until P_EARLY_RUB, and ``attractors.asymptotic``
    accepts a stop there only if the rub's periodic orbit is stable (otherwise the case
    runs again without candidates).
    """
    frac = rev_fraction(rev)
    transient, bearing = rev[R_TRANSIENT], rev[R_BEARING]
    free = state[0] + 1 if frac == 0.0 else 0.0
    rub = state[1] + 1 if frac >= RUB_FRACTION else 0.0
    state[0], state[1] = free, rub
    for k in range(RUB_REVS - 1):
        state[5 + k] = state[6 + k]
    state[5 + RUB_REVS - 1] = rev[R_FORCE] / max(rev[R_COUNT], 1.0)
    t3 = 5 + RUB_REVS
    state[t3], state[t3 + 1], state[t3 + 2] = state[t3 + 1], state[t3 + 2], transient
    if free >= FREE_REVS:
        xss = math.hypot(P[L.P_XSS_RE], P[L.P_XSS_IM])
        if xss + transient + bearing < CLEARANCE_MARGIN * P[L.P_C_R] and transient <= state[t3]:
            return L.EARLY_RECOVERED
    if rub >= RUB_REVS:
        lo = hi = state[5]
        for k in range(RUB_REVS):
            lo = min(lo, state[5 + k])
            hi = max(hi, state[5 + k])
        if hi - lo <= RUB_SPREAD * hi:
            return L.EARLY_RUB
    return L.EARLY_NONE


N_STEADY = 5 + RUB_REVS + 3


@njit(cache=True)
def steady_all(Pb, revs, memory):
    """``steady`` at every bearing (per-bearing arrays as in ``per_bearing``): the class is
    settled only when it is at each, a rub where it is one at any."""
    none = rub = False
    for b in range(bearing_count(revs)):
        code = steady(row(Pb, b), row(revs, b), row(memory, b))
        none = none or code == L.EARLY_NONE
        rub = rub or code == L.EARLY_RUB
    if none:
        return L.EARLY_NONE
    return L.EARLY_RUB if rub else L.EARLY_RECOVERED
