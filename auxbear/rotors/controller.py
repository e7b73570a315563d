"""Each magnetic bearing's controller as the kernel runs it, realised from its description
(``rotors.description``: the paper's PID, a transfer function, zeros poles and gain, a state
space or stages).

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

    def scales(self, c: float, w: float) -> np.ndarray:
        """The states' typical sizes for a sensor displacement of ``c`` at the speed ``w``:
        ``c |(i w - A)^-1 B|``, at least a millionth of the largest (the adaptive methods'
        absolute tolerance)."""
        x = np.abs(np.linalg.solve(1j * max(w, 1.0) * np.eye(self.order) - self.A, self.B)) * c
        return np.maximum(x, 1e-6 * x.max()) if x.size and x.max() > 0 else np.full(self.order, c)

    def fed_states(self) -> list[int]:
        """The states the voltage depends on, through any chain of ``A`` (a PID's integral at
        K_i = 0 feeds nothing: its root is no root of the loop)."""
        return feeding(self.A, C=self.C) if self.order else []

    def padded(self, nc: int) -> np.ndarray:
        """``(nc, nc + 2)``: ``[A | B | C]`` padded with zeros to ``nc`` states (padded
        states stay at zero and feed nothing)."""
        out = np.zeros((nc, nc + 2))
        m = self.order
        out[:m, :m] = self.A
        out[:m, nc] = self.B
        out[:m, nc + 1] = self.C
        return out


def feeding(A: np.ndarray, *outputs: int, C: np.ndarray | None = None) -> list[int]:
    """Indices of the states that reach the ``outputs`` (or any state with ``C != 0``)
    through ``A``'s nonzero entries, in order."""
    fed = set(outputs) | (set(np.flatnonzero(C)) if C is not None else set())
    grown = True
    while grown:
        more = {j for i in fed for j in np.flatnonzero(A[i])}
        grown = not more <= fed
        fed |= more
    return sorted(int(i) for i in fed)


def pid(K_p: float, K_d: float, K_i: float) -> Realization:
    return Realization(K_p, K_d, np.zeros((1, 1)), np.ones(1), np.array([K_i]), pid=True)


def realize(controller, gains) -> Realization:
    """The ``Realization`` of a bearing's ``controller`` (None or ``kind: pid``: its PID with
    ``gains``, a ``MagneticBearingGains``)."""
    if controller is None or controller.kind == "pid":
        return pid(gains.K_p, gains.K_d, gains.K_i)
    if controller.kind == "stages":
        num, den = stages_transfer(controller.stages, gains)
        return _from_transfer(num, den)
    if controller.kind == "state_space":
        return Realization(controller.D, controller.D_velocity,
                           np.array(controller.A, dtype=float).reshape(len(controller.B), -1),
                           np.array(controller.B, float), np.array(controller.C, float))  # fmt: skip
    if controller.kind == "zero_pole_gain":
        return _from_transfer(*controller.polynomials())
    return _from_transfer(controller.numerator, controller.denominator)


def stages_transfer(stages, gains) -> tuple[np.ndarray, np.ndarray]:
    """``(numerator, denominator)`` of the product of ``stages`` (``rotors.description``'s
    PID, lead-lag, notch and low-pass), highest power of s first."""
    num, den = np.ones(1), np.ones(1)
    for st in stages:
        n, d = _stage(st, gains)
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def _stage(st, gains) -> tuple[list[float], list[float]]:
    two_pi = 2 * np.pi
    if st.kind == "pid":
        return [gains.K_d, gains.K_p, gains.K_i], [1.0, 0.0]
    if st.kind == "lead_lag":
        return [1.0 / (two_pi * st.zero_hz), 1.0], [1.0 / (two_pi * st.pole_hz), 1.0]
    if st.kind == "notch":
        w = two_pi * st.frequency_hz
        zeta = st.width_hz / (2.0 * st.frequency_hz)
        depth = 10.0 ** (-st.depth_db / 20.0)
        return [1.0, 2.0 * depth * zeta * w, w * w], [1.0, 2.0 * zeta * w, w * w]
    w = two_pi * st.frequency_hz  # low_pass
    return [1.0], list(np.poly(np.full(st.order, -w)) / w**st.order)


def _from_transfer(numerator, denominator) -> Realization:
    import control

    num = np.trim_zeros(np.asarray(numerator, float), "f")
    den = np.trim_zeros(np.asarray(denominator, float), "f")
    quotient, remainder = np.polydiv(num, den) if len(num) >= len(den) else (np.zeros(1), num)
    quotient = np.concatenate([np.zeros(2 - len(quotient)), quotient])  # [d1, d0]
    remainder = np.trim_zeros(remainder, "f")
    if not np.any(remainder):  # a constant denominator among them
        return Realization(quotient[1], quotient[0], np.zeros((0, 0)), np.zeros(0), np.zeros(0))
    from scipy.linalg import matrix_balance

    ss = control.tf2ss(control.tf(remainder, den))
    A = np.asarray(ss.A, float)
    # the companion form's entries span powers of the corners (1e24 for a notched PID):
    # a diagonal similarity brings them to one scale, the transfer unchanged
    A, (scale, _) = matrix_balance(A, permute=False, separate=True)
    B = np.asarray(ss.B, float).ravel() / scale
    C = np.asarray(ss.C, float).ravel() * scale
    return Realization(quotient[1], quotient[0], A, B, C)
