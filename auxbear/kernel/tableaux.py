"""Butcher tableaux of the embedded Runge-Kutta methods, as data for one generic stepper.

Each tableau checks itself on import: the rows of A sum to c, and the weights b and the
embedded weights b* each sum to one.
"""

import numpy as np

# Dormand & Prince (1980), RK5(4)7M: 5th-order solution, embedded 4th-order error estimate,
# first-same-as-last (the last stage is f at the new point).
DOPRI5_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
DOPRI5_A = np.array(
    [
        [0, 0, 0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0, 0],
        [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0],
    ]
)
DOPRI5_B = DOPRI5_A[6].copy()
DOPRI5_B_STAR = np.array(
    [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]
)
DOPRI5_E = DOPRI5_B - DOPRI5_B_STAR  # error weights
DOPRI5_ORDER = 5
DOPRI5_ERROR_ORDER = 4


def _check(a, b, b_star, c):
    assert np.allclose(a.sum(axis=1), c, atol=1e-15), "rows of A must sum to c"
    assert abs(b.sum() - 1) < 1e-15 and abs(b_star.sum() - 1) < 1e-15, "weights sum to 1"
    assert np.all(np.triu(a) == 0), "explicit: A strictly lower triangular"


_check(DOPRI5_A, DOPRI5_B, DOPRI5_B_STAR, DOPRI5_C)
