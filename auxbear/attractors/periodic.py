"""A case seen as a periodically forced system: its stroboscopic map over whole periods.

The model is forced at Omega (MODEL.md), so once every mount change, actuation switch and
law start lies behind, the right-hand side repeats with period 2 pi / Omega whenever every
actuation component turns at a whole multiple of Omega. Its stroboscopic map from a time
t0 = k 2 pi / Omega is then the same for every k: a periodic orbit is a fixed point of it.

The map is integrated by fixed-step RK4 (``kernel.flow``) at the largest step of at most
``max_dt`` that divides the period, so the map is smooth in the start state (the shooting
method differentiates it) and lands exactly on period boundaries.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from auxbear.attractors.kernel_model import KernelModel, kernel_model
from auxbear.errors import StudyError
from auxbear.kernel import layout as L
from auxbear.study import ResolvedCase

DEFAULT_MAX_DT = 2.0e-6  # [s]: RK4's converged step for this model (MODEL.md)
# The monodromy needs less: on the Figure 4 rub orbit its multipliers agree with those at
# 1 us to 1e-8 at steps of 8 and 20 us (the orbit's mean force only to 2e-5 and 3e-4), so
# the differences run at up to 20 us, and at most half RK4's stability limit.
JACOBIAN_MAX_DT = 2.0e-5  # [s]


@dataclass(frozen=True)
class PeriodicSystem:
    """What the stroboscopic map of ``case`` needs, from period boundary ``t0`` on."""

    case: ResolvedCase
    model: KernelModel  # the kernel's system and what the solver needs of it, either rotor
    periods: int  # the map spans this many forcing periods (subharmonic orbits: > 1)
    base_period: float  # 2 pi / Omega [s]
    n_steps: int  # RK4 steps per map
    jacobian_steps: int  # RK4 steps per map for the monodromy's finite differences
    max_dt: float = DEFAULT_MAX_DT  # the map's steps are the largest that divide it below this

    @property
    def active(self) -> np.ndarray:
        return self.model.active

    @property
    def scales(self) -> np.ndarray:
        return self.model.scales

    @property
    def period(self) -> float:
        return self.periods * self.base_period

    @property
    def dt(self) -> float:
        return self.period / self.n_steps

    def flow(
        self,
        Y: np.ndarray,
        t0: float,
        n_steps: int | None = None,
        dt: float | None = None,
        coarse: bool = False,
    ):
        """Advance every row of ``Y`` (m, n), a copy, from ``t0`` over one map (the coarse
        map of ``jacobian_steps`` with ``coarse``, or ``n_steps`` steps of ``dt``). Returns
        ``(Y_end, stats (m, bearings, N_FLOW_STATS), status)``."""
        from auxbear.kernel.flow import N_FLOW_STATS, propagate_columns

        if coarse:
            n_steps, dt = self.jacobian_steps, self.period / self.jacobian_steps
        Y = np.array(Y, dtype=np.float64, ndmin=2)
        m = self.model
        stats = np.zeros((Y.shape[0], len(m.bearings), N_FLOW_STATS))
        status = propagate_columns(
            m.kernel,
            Y,
            t0,
            self.dt if dt is None else dt,
            self.n_steps if n_steps is None else n_steps,
            m.ctrl,
            stats,
        )
        return Y, stats, status

    def advance_to(self, y: np.ndarray, t_from: float, t_to: float) -> np.ndarray:
        """The state at ``t_to`` from ``y`` at ``t_from``, at steps of at most the map's."""
        span = t_to - t_from
        if span <= 1e-12 * max(1.0, t_to):
            return np.array(y, dtype=np.float64)
        n = math.ceil(span / self.dt - 1e-9)
        Y, _, status = self.flow(y, t_from, n_steps=n, dt=span / n)
        if status != L.STATUS_OK:
            raise StudyError(
                f"case {self.case.name}: the trajectory failed ({L.STATUS_NAMES[status]}) "
                f"between {t_from:g} and {t_to:g} s"
            )
        return Y[0]

    def next_boundary(self, t: float) -> float:
        """The first period boundary k 2 pi / Omega at or after ``t``."""
        k = math.ceil(t / self.base_period - 1e-9)
        return k * self.base_period


def periodic_system(
    case: ResolvedCase, periods: int = 1, max_dt: float = DEFAULT_MAX_DT, t_from: float = 0.0
) -> PeriodicSystem:
    """``case`` as a periodic system from ``t_from`` on, or a one-line error saying why it
    is not one."""
    where = f"case {case.name}"
    if periods < 1:
        raise StudyError(f"{where}: --periods must be a whole number >= 1")
    model = kernel_model(case)
    if model.supervised:
        raise StudyError(
            f"{where}: a supervisor switches its orbit on and off, so the system has no fixed "
            "periodic orbit; give the orbit as an open-loop actuation instead"
        )
    omega = case.system.rotor.speed
    for w in model.frequencies:
        ratio = w / omega
        if abs(ratio - round(ratio)) > 1e-9:
            raise StudyError(
                f"{where}: an actuation component turns at {w:g} rad/s, not a whole "
                f"multiple of Omega = {omega:g} rad/s, so the motion is quasi-periodic and has "
                "no periodic orbit; set detuning: 0"
            )
    late = [t for t in model.changes if t > t_from]
    if late:
        raise StudyError(
            f"{where}: the system still changes at t = {late[-1]:g} s (an event, actuation "
            "switch or law start); lengthen integration.t_end past it"
        )
    base = 2 * math.pi / omega
    n_steps = math.ceil(periods * base / max_dt - 1e-9)
    jac_dt = min(JACOBIAN_MAX_DT, 0.5 * model.step_limit)
    return PeriodicSystem(
        case=case,
        model=model,
        periods=periods,
        base_period=base,
        n_steps=n_steps,
        jacobian_steps=max(n_steps // 8, math.ceil(periods * base / jac_dt - 1e-9)),
        max_dt=max_dt,
    )


def shifted(case, t0: float):
    """``case`` with its schedules (mount changes, actuation switching, law start) moved by
    ``-t0``: the same system seen from a period boundary ``t0`` as t = 0. The forcing repeats
    every period, so nothing else changes. ``t0`` is past every breakpoint, so a base shock
    is over, and the run starts from the state it is given, not a levitated one."""
    mount = case.mount.copy()
    mount[1:, 0] -= t0
    act = case.actuation.copy()
    act[:, 3:5] -= t0
    ctrl = case.ctrl.copy()
    ctrl[L.C_LAW_START] -= t0
    stations = case.stations
    if stations is not None:  # a description's schedules, per station (inf: padding, stays)
        mounts, magnetic = stations.mounts.copy(), stations.magnetic.copy()
        mounts[:, 1:, L.M_T_FROM] -= t0
        magnetic[:, 1:, L.M_T_FROM] -= t0
        rows = stations.actuation.copy()
        rows[:, :, [L.ACT_ON, L.ACT_OFF]] -= t0
        rows_ctrl = stations.ctrl.copy()
        rows_ctrl[:, L.C_LAW_START] -= t0
        stations = dataclasses.replace(
            stations, mounts=mounts, magnetic=magnetic, actuation=rows, ctrl=rows_ctrl
        )
    return dataclasses.replace(
        case, mount=mount, actuation=act, ctrl=ctrl, shock=None, levitated=False,
        stations=stations,
    )  # fmt: skip


def supervised(case) -> bool:
    """Whether a supervisor decides, at any auxiliary bearing of ``case``."""
    rows = case.ctrl if case.stations is None else case.stations.ctrl
    return bool(np.any(np.asarray(rows)[..., L.C_SUP] != 0.0))


def bearing_controls(case) -> list[tuple[str, np.ndarray]]:
    """``(metric prefix, control row)`` of each auxiliary bearing of ``case``: ``""`` and the
    paper rotor's one row, or ``"<bearing>."`` and its row on a description."""
    if case.stations is None:
        return [("", case.ctrl)]
    names = [a.name for a in case.stations.model.system.auxiliary_bearings]
    return [(f"{name}.", row) for name, row in zip(names, case.stations.ctrl, strict=True)]


def switching_supervisor(case, on, contact_fractions) -> str:
    """Why a supervisor of ``case``, its orbits on or off as ``on`` says, would switch on a
    motion whose revolutions see ``contact_fractions`` (one per bearing), or "" if none
    would: one that is on stops after contact-free revolutions, one that is off starts
    where a revolution's contact reaches its detection fraction."""
    for (key, row), running, contact in zip(bearing_controls(case), on, contact_fractions,
                                            strict=True):  # fmt: skip
        if row[L.C_SUP] and (contact == 0.0 if running else contact >= row[L.C_SUP_DETECT_FRAC]):
            where = f" at {key[:-1]}" if key else ""
            return (f"the supervisor{where} is on, but its revolutions are free of contact: "
                    "it would stop" if running else f"the supervisor{where} is off, but its "
                    "revolutions' contact would start it")  # fmt: skip
    return ""


def supervisors_as_at_end(case, on, deciding: bool = True):
    """``case`` with each supervisor's orbit on or off from t = 0 as ``on`` says (one flag
    per auxiliary bearing; a bearing without a supervisor keeps its row): a supervised
    trajectory as it stands at the end of a run. Deciding, the case is still supervised,
    and its run phases each orbit as the case's own run did. With ``deciding`` False the
    supervisors no longer switch: each orbit that is on is an open-loop actuation at Omega,
    phased here (the true or estimated unbalance phase), and the case a periodic system
    whose orbits are the supervised rub's while no supervisor would switch."""
    if case.stations is None:
        ctrl = case.ctrl.copy()
        ctrl[L.C_SUP_ON] = 1.0 if on[0] else 0.0
    else:
        ctrl = case.stations.ctrl.copy()
        for b, running in enumerate(on):
            if ctrl[b, L.C_SUP] != 0.0:
                ctrl[b, L.C_SUP_ON] = 1.0 if running else 0.0
    if not deciding:  # the phase the run would give it, once, and no more decisions
        if case.stations is None:
            from auxbear.execution.trajectory import supervisor_reference

            ctrl[L.C_SUP_PHASE], _ = supervisor_reference(case)
        else:
            from auxbear.rotors.simulate import supervisor_rows

            ctrl[:, L.C_SUP_PHASE] = supervisor_rows(case)[0][:, L.C_SUP_PHASE]
        ctrl[..., L.C_SUP] = 0.0
    supervisor = case.supervisor if deciding else None
    if case.stations is None:
        return dataclasses.replace(case, ctrl=ctrl, supervisor=supervisor)
    stations = dataclasses.replace(case.stations, ctrl=ctrl)
    return dataclasses.replace(case, stations=stations, supervisor=supervisor)
