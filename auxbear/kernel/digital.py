"""Digital controllers in the multi-station kernel (``rotors.digital``): each one's sample
instants ``k T`` (``MAG[k, MG_SAMPLE_PERIOD]``, 0 for a continuous controller) and the map
``X <- Ad X + Bd z + Bc o`` its states take there (``DCTL[k] = [Ad | Bd | Bc]``, from the
sensor's displacement ``z`` at the instant and the other axis's ``o``, times the cross-axis
sense's sign on y). Between instants those states do not move, and the
right-hand side reads the held voltage as one of them (``station_rhs._controller``).

The instants are in absolute time; a state at an instant is the state after its sample, so
a run from ``t0`` samples first at the first instant after ``t0`` and runs compose. The
integrators end steps at the instants (``rk4``, ``flow`` split a fixed step there;
``adaptive`` takes them as breakpoints) and call ``sample_at`` there.
"""

import math

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as S
from auxbear.kernel.rhs import mount_at
from auxbear.kernel.station_rhs import station_motion

# a time within this many periods of an instant is at it: instants are a period apart, and
# t / T keeps this to rounding after hours of simulated time
AT_INSTANT = 1e-6


@njit(cache=True, _nrt=False)
def next_instant(MAG, nm, t):
    """The first sample instant of any digital controller after ``t`` [s] (inf: none)."""
    nxt = math.inf
    for k in range(nm):
        T = MAG[k, S.MG_SAMPLE_PERIOD]
        if T > 0.0:
            nxt = min(nxt, (math.floor(t / T + AT_INSTANT) + 1.0) * T)
    return nxt


@njit(cache=True, _nrt=False)
def sample_at(off, SS, MAG, MBS, DCTL, t, y, work):
    """Apply the sample map of every digital controller whose instant ``t`` is, on both
    axes, in place in ``y`` (``work``: room for ``nc`` states). A bearing failed at ``t``
    (its schedule ``MBS[k]``) keeps its controller as it was, as a continuous one does."""
    n, nm, nc = off[S.O_N], off[S.O_NM], off[S.O_NC]
    oq, ov = off[S.O_Q], off[S.O_V]
    for k in range(nm):
        T = MAG[k, S.MG_SAMPLE_PERIOD]
        if T <= 0.0 or MBS[k, mount_at(t, MBS[k]), L.M_MB_ON] == 0.0:
            continue
        u = t / T
        if abs(u - round(u)) > AT_INSTANT:
            continue
        zx, zy, _, _ = station_motion(SS, k, y, oq, ov, n)
        for axis in range(2):
            o = off[S.O_I] + (2 * k + axis) * nc
            z = zx if axis == 0 else zy
            other = zy if axis == 0 else MAG[k, S.MG_XSIGN] * zx  # the cross-axis terms' input
            for i in range(nc):
                acc = DCTL[k, i, nc] * z + DCTL[k, i, nc + 1] * other
                for j in range(nc):
                    acc += DCTL[k, i, j] * y[o + j]
                work[i] = acc
            for i in range(nc):
                y[o + i] = work[i]
