"""Each magnetic bearing's controller as the kernel runs it, realised from its description
(``rotors.description``: the paper's PID, a transfer function or a state space).

Every controller is one form per axis, from the sensor displacement ``z`` and its velocity
``z'`` to the control voltage: ``V = d0 z + d1 z' + C x`` with ``x' = A x + B z``. ``A`` is
``nc`` x ``nc`` and ``B`` and ``C`` have ``nc`` entries. The PID is ``d0 = K_p``, ``d1 =
K_d`` and one state, the integral: ``A = 0``, ``B = 1``, ``C = K_i``. A transfer function
``N / D`` is split as ``N = (d1 s + d0) D + R``, and ``R / D``, strictly proper, is
realised by python-control (``tf2ss``). This happens here, at the edge; the kernel sees
only the matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Realization:
    d0: float  # [V/m]
    d1: float  # [V s/m]
    A: np.ndarray  # (nc, nc)
    B: np.ndarray  # (nc,)
    C: np.ndarray  # (nc,)
    pid: bool = False  # the paper's PID (its integral's scale is c / w_I)

    @property
    def order(self) -> int:
        return len(self.B)

    def transfer(self, s: complex) -> complex:
        """``V(s) / z(s)`` [V/m]."""
        x = np.linalg.solve(s * np.eye(self.order) - self.A, self.B) if self.order else []
        return self.d0 + self.d1 * s + complex(np.dot(self.C, x))

    @property
    def integrates(self) -> bool:
        """Whether it holds its sensor at the centre under a static load (a pole at s = 0)."""
        return self.order > 0 and bool(np.any(np.abs(np.linalg.eigvals(self.A)) < 1e-12))

    def padded(self, nc: int) -> np.ndarray:
        """``(nc, nc + 2)``: ``[A | B | C]`` padded with zeros to ``nc`` states (padded
        states stay at zero and feed nothing)."""
        out = np.zeros((nc, nc + 2))
        m = self.order
        out[:m, :m] = self.A
        out[:m, nc] = self.B
        out[:m, nc + 1] = self.C
        return out


def pid(K_p: float, K_d: float, K_i: float) -> Realization:
    return Realization(K_p, K_d, np.zeros((1, 1)), np.ones(1), np.array([K_i]), pid=True)


def realize(controller, gains) -> Realization:
    """The ``Realization`` of a bearing's ``controller`` (None or ``kind: pid``: its PID with
    ``gains``, a ``MagneticBearingGains``)."""
    if controller is None or controller.kind == "pid":
        return pid(gains.K_p, gains.K_d, gains.K_i)
    if controller.kind == "state_space":
        return Realization(controller.D, controller.D_velocity,
                           np.array(controller.A, dtype=float).reshape(len(controller.B), -1),
                           np.array(controller.B, float), np.array(controller.C, float))  # fmt: skip
    return _from_transfer(controller.numerator, controller.denominator)


def _from_transfer(numerator, denominator) -> Realization:
    import control

    num = np.trim_zeros(np.asarray(numerator, float), "f")
    den = np.trim_zeros(np.asarray(denominator, float), "f")
    quotient, remainder = np.polydiv(num, den) if len(num) >= len(den) else (np.zeros(1), num)
    quotient = np.concatenate([np.zeros(2 - len(quotient)), quotient])  # [d1, d0]
    remainder = np.trim_zeros(remainder, "f")
    if len(den) == 1 or not remainder.size or not np.any(remainder):
        return Realization(quotient[1], quotient[0], np.zeros((0, 0)), np.zeros(0), np.zeros(0))
    ss = control.tf2ss(control.tf(remainder, den))
    return Realization(quotient[1], quotient[0], np.asarray(ss.A, float),
                       np.asarray(ss.B, float).ravel(), np.asarray(ss.C, float).ravel())  # fmt: skip
