"""The kernel's right-hand side as a C callback for CyRK's compiled solvers (``auxbear
bench``; ``pip install 'auxbear[bench]'``). The callback is the same ``kernel.rhs`` the
integrators use; its arrays travel in CyRK's ``args`` vector."""

from __future__ import annotations

import numpy as np

from auxbear.kernel import layout as L


def cyrk_rhs(P: np.ndarray, mount: np.ndarray, act: np.ndarray, ctrl: np.ndarray):
    """``(address, args)`` of a Numba cfunc ``void(double* dy, double t, double* y,
    double* args)``. Past the contact law's limit it writes NaN, so that an adaptive trial
    step there is rejected."""
    from numba import carray, cfunc, types

    from auxbear.kernel.rhs import rhs

    n_m, n_a = mount.shape[0], act.shape[0]
    args = np.concatenate([P, mount.ravel(), act.ravel(), ctrl, np.zeros(L.N_DIAG)])
    o_m = P.size
    o_a = o_m + mount.size
    o_c = o_a + act.size
    o_d = o_c + ctrl.size
    total = args.size
    n = L.N_STATE
    sig = types.void(
        types.CPointer(types.float64),
        types.float64,
        types.CPointer(types.float64),
        types.CPointer(types.float64),
    )

    @cfunc(sig)
    def callback(dy_, t, y_, a_):
        a = carray(a_, (total,))
        dy = carray(dy_, (n,))
        y = carray(y_, (n,))
        fc = rhs(
            t,
            y,
            a[:o_m],
            a[o_m:o_a].reshape((n_m, 3)),
            a[o_a:o_c].reshape((n_a, 5)),
            a[o_c:o_d],
            dy,
            a[o_d:],
        )
        if fc < 0.0:
            for k in range(n):
                dy[k] = np.nan

    return callback, args
