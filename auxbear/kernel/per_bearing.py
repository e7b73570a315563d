"""Per-bearing arrays of the integrators, for either model (``systems``).

Accumulators, control rows, diagnostics, the bearings' views in the point layout and their
parameters are 1-D for the point rotor (its one bearing) and 2-D (bearing, slot) for a
station system; ``row(a, b)`` and ``bearing_count(a)`` read either, chosen at compile time
by the array's dimension, so the integrators loop over bearings without knowing which.
Contact is a bit mask over the bearings (``contact_mask``): a step is smooth where no
bearing's bit changes.
"""

import numpy as np
from numba import njit
from numba.extending import overload


def row(a, b):
    """Bearing ``b``'s row of a per-bearing array (the array itself where it is 1-D)."""
    raise NotImplementedError  # for compiled code only: the overload below


@overload(row, inline="always", jit_options={"cache": True})
def _row(a, b):
    if a.ndim == 1:
        return lambda a, b: a
    return lambda a, b: a[b]


def bearing_count(a):
    """Bearings a per-bearing array holds (1 where it is 1-D)."""
    raise NotImplementedError


@overload(bearing_count, inline="always", jit_options={"cache": True})
def _bearing_count(a):
    if a.ndim == 1:
        return lambda a: 1
    return lambda a: a.shape[0]


@njit(cache=True, inline="always")
def contact_mask(fcv, nb):
    """Bit b set where bearing b's contact force ``fcv[b]`` is positive, of the first ``nb``.
    Callers pass ``nb`` from ``bearing_count``, a constant for the point rotor: a loop over
    ``fcv.shape[0]`` instead, on every stage, measured 8 to 18 % of an RK4 step there."""
    m = 0
    for b in range(nb):
        if fcv[b] > 0.0:
            m |= 1 << b
    return m


def save_forces(out_fc, k, fcv):
    """Row ``k`` of the saved contact forces: (n_save,) for one bearing, else (n_save, na)."""
    raise NotImplementedError


@overload(save_forces, inline="always", jit_options={"cache": True})
def _save_forces(out_fc, k, fcv):
    if out_fc.ndim == 1:

        def one(out_fc, k, fcv):
            out_fc[k] = fcv[0]

        return one

    def each(out_fc, k, fcv):
        for b in range(fcv.shape[0]):
            out_fc[k, b] = fcv[b]

    return each


def rows_like(Pb, width):
    """A new per-bearing array of ``width`` slots, shaped as the parameters ``Pb`` are."""
    raise NotImplementedError


@overload(rows_like, jit_options={"cache": True})
def _rows_like(Pb, width):
    if Pb.ndim == 1:
        return lambda Pb, width: np.zeros(width)
    return lambda Pb, width: np.zeros((Pb.shape[0], width))


@njit(cache=True, inline="always")
def set_slot(a, slot, value):
    """Slot ``slot`` of every bearing's row of ``a``."""
    for b in range(bearing_count(a)):
        row(a, b)[slot] = value


@njit(cache=True, inline="always")
def copy_rows_of(dst, src):
    """``dst[...] = src`` for per-bearing arrays, as loops (``vec``)."""
    for b in range(bearing_count(src)):
        d, s = row(dst, b), row(src, b)
        for k in range(s.shape[0]):
            d[k] = s[k]


def move_forces(out_fc, dst, src):
    """Row ``src`` of the saved contact forces into row ``dst``."""
    raise NotImplementedError


@overload(move_forces, inline="always", jit_options={"cache": True})
def _move_forces(out_fc, dst, src):
    if out_fc.ndim == 1:

        def one(out_fc, dst, src):
            out_fc[dst] = out_fc[src]

        return one

    def each(out_fc, dst, src):
        for b in range(out_fc.shape[1]):
            out_fc[dst, b] = out_fc[src, b]

    return each


@njit(cache=True, _nrt=False)
def halve_history(out_t, out_y, out_fc, n):
    """Keep rows 0, 2, 4, ... of the ``n`` (even) saved: the history at twice its interval,
    in the first half of the arrays (``pack.history_rows``: memory bounded whatever the
    duration). Returns the rows kept."""
    for i in range(n // 2):
        out_t[i] = out_t[2 * i]
        for j in range(out_y.shape[1]):
            out_y[i, j] = out_y[2 * i, j]
        move_forces(out_fc, i, 2 * i)
    return n // 2
