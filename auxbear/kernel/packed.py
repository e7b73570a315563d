"""A rotor description's kernel arrays in one buffer: how a ``systems.StationSystem`` is
passed cheaply.

Numba passes a tuple of arrays by value, every array's data pointer, shape and strides
flattened into the call: the 25 arrays of a description were 280 words pushed onto the stack
at every call of the right-hand side and of each operation that takes the system (measured:
34 ns a call, where the one-station rotor's right-hand side took 180 ns). Packed, the
system is three values: the offsets ``off`` (the layout's ``station_layout.OFFSETS``, then a
directory), one float buffer ``F`` and the speed. ``unpack`` gives back the arrays, by name,
as views into ``F`` made in a few instructions each; called where the arrays are read, and
inlined there, it costs nothing to pass.

The directory holds, per array of ``FIELDS``, its start in ``F`` and its shape
(``DIRECTORY`` slots, after ``N_OFFSETS``).
"""

from collections import namedtuple

import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import populate_array

from auxbear.kernel import station_layout as S

FIELDS = (  # (name, dimensions): the arrays of ``rotors.model.kernel_arrays``, and the case's
    ("AK", 2), ("AC", 2), ("AC0", 2), ("AG", 2), ("SA", 3), ("BA", 3), ("SS", 3), ("SM", 3),
    ("BM", 3), ("UNB", 2), ("UNB1", 2), ("GQ", 1), ("GXY", 1), ("TQ", 2), ("SHK", 1),
    ("AUX", 2), ("MAG", 2), ("CTL", 3), ("DCTL", 3), ("MNT", 3), ("MBS", 3), ("act", 3),
    ("SPN", 1), ("INJ", 2), ("THM", 2),
)  # fmt: skip
DIRECTORY = 4  # an array's start in F, then its shape (unused dimensions 1)

StationArrays = namedtuple("StationArrays", ["off", *(name for name, _ in FIELDS), "omega"])


def pack(off, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    """``(off, F)``: the layout's offsets with the directory after them, and the arrays of
    ``FIELDS`` (by name in ``arrays``) one after another in ``F``."""
    directory = np.zeros((len(FIELDS), DIRECTORY), dtype=np.int64)
    parts, at = [], 0
    for k, (name, ndim) in enumerate(FIELDS):
        a = np.ascontiguousarray(arrays[name], dtype=np.float64)
        if a.ndim != ndim:
            raise ValueError(f"kernel array {name} has {a.ndim} dimensions, not {ndim}")
        directory[k, 0] = at
        directory[k, 1 : 1 + ndim] = a.shape
        directory[k, 1 + ndim :] = 1
        parts.append(a.ravel())
        at += a.size
    head = np.asarray(off, dtype=np.int64)[: S.N_OFFSETS]
    F = np.concatenate(parts)
    return np.concatenate([head, directory.ravel()]), F


@intrinsic
def _view(typingctx, buf, start, shape):
    """The C-contiguous array of ``shape`` at ``buf[start:]``, without checks: the packer
    laid it out so (``numpy.reshape`` of a slice calls a helper, 13 ns a view)."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C"
            and isinstance(start, types.Integer)
            and all(isinstance(d, types.Integer) for d in shape)):  # fmt: skip
        return None  # a 1-D C buffer, an integer start and an integer shape only
    nd = len(shape)
    result = types.Array(buf.dtype, nd, "C")

    def codegen(context, builder, sig, args):
        source = context.make_array(sig.args[0])(context, builder, args[0])
        dims = [
            context.cast(builder, d, ty, types.intp)
            for d, ty in zip(cgutils.unpack_tuple(builder, args[2], nd), shape, strict=True)
        ]
        begin = context.cast(builder, args[1], start, types.intp)
        item = context.get_constant(types.intp, context.get_abi_sizeof(
            context.get_data_type(buf.dtype)))  # fmt: skip
        strides, step = [], item
        for d in reversed(dims):
            strides.insert(0, step)
            step = builder.mul(step, d)
        out = context.make_array(result)(context, builder)
        populate_array(out, data=builder.gep(source.data, [begin]), shape=dims,
                       strides=strides, itemsize=item, meminfo=source.meminfo,
                       parent=source.parent)  # fmt: skip
        value = out._getvalue()
        if context.enable_nrt:  # a view shares the buffer: one more reference to it
            context.nrt.incref(builder, result, value)
        return value

    return result(buf, start, shape), codegen


@njit(cache=True, inline="always")
def _v1(s, k):
    d = S.N_OFFSETS + DIRECTORY * k
    return _view(s.F, s.off[d], (s.off[d + 1],))


@njit(cache=True, inline="always")
def _v2(s, k):
    d = S.N_OFFSETS + DIRECTORY * k
    return _view(s.F, s.off[d], (s.off[d + 1], s.off[d + 2]))


@njit(cache=True, inline="always")
def _v3(s, k):
    d = S.N_OFFSETS + DIRECTORY * k
    return _view(s.F, s.off[d], (s.off[d + 1], s.off[d + 2], s.off[d + 3]))


@njit(cache=True, inline="always")
def unpack(s):
    """The ``StationArrays`` of the packed system ``s``; the views a caller does not read
    are never made (each is plain arithmetic the compiler drops)."""
    return StationArrays(
        s.off, _v2(s, 0), _v2(s, 1), _v2(s, 2), _v2(s, 3), _v3(s, 4), _v3(s, 5), _v3(s, 6),
        _v3(s, 7), _v3(s, 8), _v2(s, 9), _v2(s, 10), _v1(s, 11), _v1(s, 12), _v2(s, 13),
        _v1(s, 14), _v2(s, 15), _v2(s, 16), _v3(s, 17), _v3(s, 18), _v3(s, 19), _v3(s, 20),
        _v3(s, 21), _v1(s, 22), _v2(s, 23), _v2(s, 24), s.omega,
    )  # fmt: skip
