"""Coefficients of the integration methods, as data for their generic steppers.

- Butcher tableaux of the explicit Runge-Kutta methods, for the one stage loop
  ``runge_kutta.rk_stages``. Each checks itself on import: A is strictly lower triangular,
  its rows sum to c, and the weights b (and the embedded weights b*) meet the order
  conditions up to order 4 (``_check``). The stage loop takes A and c as tuples
  (``*_ROWS``, ``*_NODES``, made from the arrays by ``stage_rows``): a tuple's length is
  part of its Numba type, so each stage's sum is compiled with a constant length.
- The Adams-Moulton methods of orders 1 to 12 in Nordsieck form, with their error constants,
  built as in Hindmarsh's LSODE (subroutine CFODE).
"""

import numpy as np

# The classical Runge-Kutta method (Kutta 1901): 4th order, 4 stages, no error estimate, so
# fixed step only. Its weights are kept as whole numbers over one denominator, the form the
# update takes, y + h / 6 (k1 + 2 k2 + 2 k3 + k4) (``runge_kutta.rk_update``): that is the
# rounding of the hand-written step the studies were first run with, so their results stay
# the same bit for bit. Weights 1/6, 1/3 round differently in the last bit: on Figure 4 the
# positions then differ by up to 9e-15 m by t = 0.2 s, the metrics in their 14th digit.
RK4_C = np.array([0.0, 1 / 2, 1 / 2, 1.0])
RK4_A = np.array(
    [
        [0, 0, 0, 0],
        [1 / 2, 0, 0, 0],
        [0, 1 / 2, 0, 0],
        [0, 0, 1, 0],
    ],
    dtype=np.float64,
)
RK4_B_NUMERATORS = np.array([1.0, 2.0, 2.0, 1.0])
RK4_B_DENOMINATOR = 6.0
RK4_B = RK4_B_NUMERATORS / RK4_B_DENOMINATOR
RK4_ORDER = 4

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
# Shampine's (1986) 4th-order continuous extension, as in Hairer's DOPRI5 (CONTD5).
DOPRI5_DENSE = np.array(
    [
        -12715105075 / 11282082432,
        0,
        87487479700 / 32700410799,
        -10690763975 / 1880347072,
        701980252875 / 199316789632,
        -1453857185 / 822651844,
        69997945 / 29380423,
    ]
)
DOPRI5_ORDER = 5
DOPRI5_ERROR_ORDER = 4


def stage_rows(a):
    """A as ``rk_stages`` takes it: for each stage s = 1 .. s-1, the tuple A[s, :s]."""
    return tuple(tuple(float(x) for x in a[i, :i]) for i in range(1, a.shape[0]))


def _order_conditions(a, b, c):
    """The residuals of the eight conditions for order 4 (Butcher): with them zero, a method
    is of order 4 at least."""
    ac = a @ c
    return np.array(
        [
            b.sum() - 1,  # order 1
            b @ c - 1 / 2,  # order 2
            b @ c**2 - 1 / 3,  # order 3
            b @ ac - 1 / 6,
            b @ c**3 - 1 / 4,  # order 4
            b @ (c * ac) - 1 / 8,
            b @ (a @ c**2) - 1 / 12,
            b @ (a @ ac) - 1 / 24,
        ]
    )


def _check(a, b, c, *embedded):
    assert np.all(np.triu(a) == 0), "explicit: A strictly lower triangular"
    assert np.allclose(a.sum(axis=1), c, atol=1e-15), "rows of A must sum to c"
    for weights in (b, *embedded):
        assert np.all(np.abs(_order_conditions(a, weights, c)) < 1e-14), "order 4 at least"


_check(RK4_A, RK4_B, RK4_C)
_check(DOPRI5_A, DOPRI5_B, DOPRI5_C, DOPRI5_B_STAR)
RK4_ROWS, RK4_NODES = stage_rows(RK4_A), tuple(float(c) for c in RK4_C)
RK4_WEIGHTS = tuple(float(w) for w in RK4_B_NUMERATORS)
DOPRI5_ROWS, DOPRI5_NODES = stage_rows(DOPRI5_A), tuple(float(c) for c in DOPRI5_C)


# Adams-Moulton in Nordsieck form. The Nordsieck array holds z_j = h^j y^(j) / j! for
# j = 0..q; a step of order q corrects the predicted array by ADAMS_L[q-1, j] * Delta.
# ADAMS_TEST[q-1] holds the error-test constants: [0] for the estimate at order q-1, [1] at
# order q, [2] at order q+1 (the local error at order q is |Delta| / ADAMS_TEST[q-1, 1]).
ADAMS_MAX_ORDER = 12


def _adams_nordsieck(max_order):
    """The l vectors come from p(x) = (x+1)(x+2)...(x+q-1): l_0 = the integral of p over
    [-1, 0] / (q-1)!, l_j = (coefficient of x^(j-1) in p) / (j (q-1)!) for j >= 2, l_1 = 1."""
    el = np.zeros((max_order, max_order + 1))
    test = np.zeros((max_order, 3))
    el[0, :2] = 1.0
    test[0, 1], test[1, 0] = 2.0, 1.0
    pc = np.zeros(max_order + 1)
    pc[0] = 1.0
    rqfac = 1.0
    for q in range(2, max_order + 1):
        rq1fac = rqfac
        rqfac /= q
        # pc <- coefficients of p(x) (x + q - 1)
        pc[q - 1] = 0.0
        for i in range(q - 1, 0, -1):
            pc[i] = pc[i - 1] + (q - 1) * pc[i]
        pc[0] *= q - 1
        signs = (-1.0) ** np.arange(q)
        pint = np.sum(signs * pc[:q] / np.arange(1, q + 1))  # integral of p over [-1, 0]
        xpin = np.sum(signs * pc[:q] / np.arange(2, q + 2))  # integral of x p over [-1, 0]
        el[q - 1, 0] = pint * rq1fac
        el[q - 1, 1] = 1.0
        el[q - 1, 2 : q + 1] = rq1fac * pc[1:q] / np.arange(2, q + 1)
        ragq = 1.0 / (rqfac * xpin)
        test[q - 1, 1] = ragq
        if q < max_order:
            test[q, 0] = ragq * rqfac / (q + 1)
        test[q - 2, 2] = ragq
    return el, test


ADAMS_L, ADAMS_TEST = _adams_nordsieck(ADAMS_MAX_ORDER)
