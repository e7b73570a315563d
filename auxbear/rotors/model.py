"""A ``RotorSystem`` made ready for the multi-station kernel: reduced rotor matrices,
station matrices, per-bearing constants and the state layout (``kernel.station_layout``).

Magnetic bearing gains follow the paper's rule per bearing (``System.gains``: ``w_n``,
``zeta``, ``w_I``) with the mass that bearing carries: the lever-rule share of the rotor's
mass about its centre of mass for two bearings, all of it for one. Explicit ``gains``
replace the rule.
"""

from __future__ import annotations

import collections
import functools
import json
import math
from dataclasses import dataclass, field

import numpy as np

from auxbear.errors import StudyError
from auxbear.kernel import layout as L
from auxbear.kernel import station_layout as SL
from auxbear.model.system import (
    AuxiliaryBearing,
    MagneticBearing,
    MagneticBearingGains,
    Rotor,
    System,
)
from auxbear.rotors.assembly import PhysicalRotor, build
from auxbear.rotors.controller import realize
from auxbear.rotors.description import RotorSystem, spin_inertia
from auxbear.rotors.reduction import Basis, project, reduce


@dataclass(frozen=True)
class StationModel:
    system: RotorSystem
    physical: PhysicalRotor
    basis: Basis
    M: np.ndarray  # reduced (n, n)
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    aux_out: np.ndarray  # (na, 2, n): each auxiliary bearing's station in q
    sensor_out: np.ndarray  # (nm, 2, n)
    actuator_out: np.ndarray  # (nm, 2, n)
    gains: tuple[MagneticBearingGains, ...]
    bearing_systems: tuple[System, ...]  # each auxiliary bearing as the paper's one-station system
    magnet_systems: tuple[System, ...]  # each magnetic bearing as the paper's (its gains, schedule)
    mass_shares: tuple[float, ...]  # [kg] carried by each magnetic bearing
    controllers: tuple = ()  # each magnetic bearing's rotors.controller.Realization
    sampled: tuple = ()  # each one's rotors.digital.Sampled where it runs digitally, else None
    # what is derived from the model for every trajectory (kernel arrays, state scales,
    # steady orbits), kept once it is: a map's cells share one model (``station_model``)
    derived: dict = field(default_factory=dict, compare=False, repr=False)

    def once(self, key: str, compute):
        """``compute(self)``, kept under ``key`` after the first call. The values are read
        only: the kernel never writes its inputs."""
        if key not in self.derived:
            self.derived[key] = compute(self)
        return self.derived[key]

    @property
    def size(self) -> int:
        return self.M.shape[0]

    @property
    def speed(self) -> float:
        return self.system.rotor.speed

    @property
    def controller_order(self) -> int:
        """States per axis of every magnetic bearing's controller in the kernel: the largest
        order (a digital one's augmented, ``rotors.digital``; the others padded)."""
        return max(r.order if d is None else d.order
                   for r, d in zip(self.controllers, self.digital_controllers, strict=True))  # fmt: skip

    @property
    def design_order(self) -> int:
        """States per axis of the controllers' continuous designs (``rotors.linearised``)."""
        return max(r.order for r in self.controllers)

    @property
    def digital_controllers(self) -> tuple:
        """Each magnetic bearing's ``rotors.digital.Sampled``, or None where it is continuous."""
        return self.sampled or (None,) * len(self.controllers)

    @property
    def sample_period(self) -> float | None:
        """The digital controllers' sample period as the kernel runs it [s] (None: none)."""
        return next((d.period for d in self.digital_controllers if d is not None), None)

    def offsets(self) -> np.ndarray:
        return np.array(
            SL.state_offsets(
                self.size,
                len(self.aux_out),
                len(self.sensor_out),
                self.system.spin_state,
                self.system.races,
                self.controller_order,
                self.system.amplifiers,
                self.system.thermal,
            ),  # fmt: skip
            dtype=np.int64,
        )

    def unbalance_acceleration(self) -> np.ndarray:
        """(2, n): q'' of the unbalance is ``U[0] cos(Omega t) + U[1] sin(Omega t)``: each
        m e Omega^2 exp(i (Omega t + phi)) at its station."""
        w = self.speed
        F = np.zeros((2, self.size))
        for u in self.system.unbalances:
            out = self.station(u.position)
            phi = math.radians(u.phase_deg)
            f = u.magnitude * w * w
            # x: f cos(wt + phi), y: f sin(wt + phi), split into cos(wt) and sin(wt) parts
            F[0] += out.T @ np.array([f * math.cos(phi), f * math.sin(phi)])
            F[1] += out.T @ np.array([-f * math.sin(phi), f * math.cos(phi)])
        return np.linalg.solve(self.M, F.T).T

    def set_speeds(self, y: np.ndarray) -> np.ndarray:
        """``y`` with its spin state at the start (angle 0, speed Omega), its races at rest
        and its touchdown bearings' temperatures at their start, where the case has them;
        in place."""
        off = self.offsets()
        if off[SL.O_TH] >= 0:
            y[off[SL.O_TH]], y[off[SL.O_TH] + 1] = 0.0, self.speed
        if off[SL.O_RACE] >= 0:
            y[off[SL.O_RACE] : off[SL.O_RACE] + len(self.aux_out)] = 0.0
        if off[SL.O_TEMP] >= 0:  # every body at its start (a bearing without a network: 0)
            for b, a in enumerate(self.system.auxiliary_bearings):
                o = off[SL.O_TEMP] + 5 * b
                y[o : o + 5] = a.thermal.start if a.thermal is not None else 0.0
        return y

    def outputs_at_command(self, y: np.ndarray) -> np.ndarray:
        """``y`` (the design controllers' states zero, as eq. 15 starts them) with every
        digital controller's samples and hold, and every amplifier's output, at what the
        continuous design commands at ``y``: where a continuous controller's output is at
        once. In place."""
        off = self.offsets()
        for k, (r, d) in enumerate(zip(self.controllers, self.digital_controllers, strict=True)):
            mb = self.system.magnetic_bearings[k]
            kp_c, kd_c = (mb.cross_axis.K_p, mb.cross_axis.K_d) if mb.cross_axis else (0, 0)
            for j in range(2):
                z, z_rate, o_, o_rate = self.sensed(k, j, y)
                o = SL.controller_offset(off, k, j)
                if d is not None:
                    y[o : o + d.order] = d.initial(np.zeros(r.order), z, z_rate, o_, o_rate)
                if mb.amplifier is not None:
                    u = r.d0 * z + r.d1 * z_rate + kp_c * o_ + kd_c * o_rate
                    limit = mb.control_limit or math.inf
                    y[off[SL.O_AMP] + 2 * k + j] = np.clip(u, -limit, limit)
        return y

    def sensed(self, k: int, j: int, y: np.ndarray) -> tuple[float, float, float, float]:
        """Magnetic bearing ``k``'s sensor on axis ``j`` at the kernel state ``y``: ``(z,
        z', o, o')``, ``o`` the other axis's displacement times the cross-axis sense's sign
        on y (``description.CrossAxis``: what axis ``j``'s cross terms take)."""
        off = self.offsets()
        q, v = y[off[SL.O_Q] : off[SL.O_Q] + self.size], y[off[SL.O_V] : off[SL.O_V] + self.size]
        S = self.sensor_out[k]
        cross = self.system.magnetic_bearings[k].cross_axis
        sign = 1.0 if j == 0 or cross is None else cross.sign
        return S[j] @ q, S[j] @ v, sign * (S[1 - j] @ q), sign * (S[1 - j] @ v)

    def station(self, position: float) -> np.ndarray:
        return self.physical.station(position) @ self.basis.T

    def gravity_vector(self) -> np.ndarray:
        """(2,): gravity's acceleration [m/s^2] in x, y (``environment``)."""
        env = self.system.environment
        d = math.radians(env.gravity_direction_deg)
        return np.array([env.gravity * math.cos(d), env.gravity * math.sin(d)])

    def gravity_acceleration(self) -> np.ndarray:
        """(n,): q'' of gravity, the weight of every mass of the rotor: M^-1 T^T M_phys u g
        for the unit translation u along gravity (exactly that translation for point and
        rigid rotors)."""
        g = self.gravity_vector()
        norm = float(np.hypot(*g))
        if norm == 0.0:
            return np.zeros(self.size)
        u = self.physical.translation(math.atan2(g[1], g[0]))
        T = self.basis.T
        return np.linalg.solve(self.M, T.T @ self.physical.M @ u) * norm

    def housing_response(self) -> np.ndarray:
        """(2, n): q'' of a unit housing acceleration [1 m/s^2] in x and in y, the inertial
        force on every mass of the rotor, ``M^-1 T^T M_phys u`` for the unit translations u
        (a base shock, ``model.disturbance``)."""
        T = self.basis.T
        rows = [np.linalg.solve(self.M, T.T @ self.physical.M @ self.physical.translation(a))
                for a in (0.0, math.pi / 2)]  # fmt: skip
        return np.ascontiguousarray(rows)


def _mass_shares(system: RotorSystem, mass: float, center: float) -> list[float]:
    mbs = system.magnetic_bearings
    if len(mbs) == 1:
        return [mass]
    if len(mbs) > 2:
        return [math.nan] * len(mbs)  # explicit gains required (checked by RotorSystem)
    p1, p2 = mbs[0].position, mbs[1].position
    if p1 == p2:
        raise StudyError("system: two magnetic bearings at one position; separate them")
    shares = [mass * (p2 - center) / (p2 - p1), mass * (center - p1) / (p2 - p1)]
    if min(shares) <= 0 and any(m.gains is None for m in mbs):
        raise StudyError(
            f"system: the centre of mass ({center:g} m) is not between the magnetic bearings, "
            "so the lever rule gives one a negative share; give magnetic_bearings[].gains"
        )
    return shares


def _magnet_system(mb, share: float) -> System:
    """The paper's system around magnetic bearing ``mb`` carrying ``share`` [kg]: the vehicle
    of ``System.gains`` and of its event schedule (``kernel.pack.mount_schedule``). Its
    auxiliary bearing takes a clearance below c_m so that any valid magnetic bearing passes
    its check."""
    fields = {k: getattr(mb, k) for k in MagneticBearing.model_fields}
    ring = AuxiliaryBearing(clearance=0.5 * mb.clearance, radius=max(15.4e-3, mb.clearance))
    return System(rotor=Rotor(mass=share if share > 0 else 1.0), bearing=ring,
                  magnetic_bearing=MagneticBearing(**fields))  # fmt: skip


def _gains(mb, system: System) -> MagneticBearingGains:
    derived = system.gains()
    if mb.gains is None:
        return derived
    return MagneticBearingGains(derived.k_m, derived.k_f, derived.V0, derived.k_s,
                                mb.gains.K_p, mb.gains.K_d, mb.gains.K_i)  # fmt: skip


def _bearing_system(system: RotorSystem, aux, mass: float) -> System:
    r = system.rotor
    me = sum(u.magnitude for u in system.unbalances)
    phase = system.unbalances[0].phase_deg if system.unbalances else 0.0
    mb = system.magnetic_bearings[0]
    spin = {"spin": r.spin, "polar_inertia": spin_inertia(system), "drive_torque": r.drive_torque,
            "rundown_speed": r.rundown_speed} if r.spin != "constant" else {}  # fmt: skip
    return System(
        rotor=Rotor(mass=mass, radius=aux.journal_radius, eccentricity=me / mass,
                    unbalance_phase_deg=phase, speed=r.speed, youngs_modulus=r.youngs_modulus,
                    poisson_ratio=r.poisson_ratio, **spin),
        bearing=aux.bearing, mount=aux.mount, contact=aux.contact,
        magnetic_bearing=MagneticBearing(**{k: getattr(mb, k) for k in MagneticBearing.model_fields}),
    )  # fmt: skip


@functools.lru_cache(maxsize=64)
def _cached(text: str) -> StationModel:
    return _station_model(RotorSystem.model_validate_json(text))


def station_model(system: RotorSystem) -> StationModel:
    """The kernel-ready model of ``system`` (cached: maps reuse one model for every cell).
    A description whose model cannot be built here is refused first, in one line
    (``rotors.model_size.check_model_size``): so for ``auxbear modes`` on a system file."""
    from auxbear.rotors.model_size import check_model_size

    check_model_size(system, None)
    return _cached(system.model_dump_json())


SHARED_MODELS = 4  # physical rotors and their reductions kept for descriptions that share them
_SHARED: collections.OrderedDict = collections.OrderedDict()


def _shared(key: str, compute):
    """``compute()``, kept under ``key`` for the last ``SHARED_MODELS`` keys: descriptions
    that differ only where the shaft and its reduction do not depend (an auxiliary bearing's
    mount, the speed, a magnetic bearing's saturation, the unbalance's size) share one
    assembly and reduction, the costly part of a long shaft, and its memory."""
    if key in _SHARED:
        _SHARED.move_to_end(key)
        return _SHARED[key]
    value = compute()
    _SHARED[key] = value
    while len(_SHARED) > SHARED_MODELS:
        _SHARED.popitem(last=False)
    return value


def _station_model(system: RotorSystem) -> StationModel:
    rotor = system.rotor.model_dump(
        mode="json", exclude={"speed", "youngs_modulus", "poisson_ratio"}
    )
    where = sorted(set(system.positions()))
    shape = json.dumps({"rotor": rotor, "positions": where}, sort_keys=True)
    phys = _shared(shape, lambda: build(system))
    if system.rotor.kind == "ross":  # its size is known once ROSS has built it
        from auxbear.rotors.model_size import check_model_size

        check_model_size(system, None, dof=phys.size)
    mass, center = phys.mass_and_center()
    shares = _mass_shares(system, mass, center)
    magnets = tuple(
        _magnet_system(mb, s) for mb, s in zip(system.magnetic_bearings, shares, strict=True)
    )
    gains = tuple(_gains(mb, m) for mb, m in zip(system.magnetic_bearings, magnets, strict=True))
    held = [(mb.position, max(mb.k_i * g.K_p - g.k_s, 0.0))  # the levitated bearing's net stiffness
            for mb, g in zip(system.magnetic_bearings, gains, strict=True)]  # fmt: skip
    red = getattr(system.rotor, "reduction", None)

    def reduced():
        stations = [phys.station(p) for p in where]
        support = [(phys.station(p), k) for p, k in held]
        basis = reduce(phys, red.method if red else "none", red.modes if red else None,
                       red.max_frequency if red else None, stations, support)  # fmt: skip
        _check_reduced(basis, red)
        return basis, project(phys, basis, red.modal_damping if red else 0.0)

    basis, (M, K, C, G) = _shared(json.dumps({"shape": shape, "held": held}), reduced)

    def outs(positions):
        return np.array([phys.station(p) @ basis.T for p in positions]).reshape(-1, 2, basis.size)

    mbs = system.magnetic_bearings
    controllers = tuple(realize(m.controller, g) for m, g in zip(mbs, gains, strict=True))
    return StationModel(
        system=system, physical=phys, basis=basis, M=M, K=K, C=C, G=G,
        aux_out=outs([a.position for a in system.auxiliary_bearings]),
        sensor_out=outs([m.position if m.sensor_position is None else m.sensor_position for m in mbs]),
        actuator_out=outs([m.position for m in mbs]),
        gains=gains,
        bearing_systems=tuple(_bearing_system(system, a, mass) for a in system.auxiliary_bearings),
        magnet_systems=magnets,
        mass_shares=tuple(shares),
        controllers=controllers,
        sampled=tuple(_sampled(system, m, c) for m, c in zip(mbs, controllers, strict=True)),
    )  # fmt: skip


def _sampled(system: RotorSystem, mb, design):
    """``rotors.digital.Sampled`` of a bearing run digitally, else None."""
    if mb.digital is None:
        return None
    from auxbear.rotors.digital import sample, sample_period

    period = sample_period(mb.digital.sample_rate, system.rotor.speed, not system.spin_state)
    cross = (mb.cross_axis.K_p, mb.cross_axis.K_d) if mb.cross_axis else (0.0, 0.0)
    return sample(design, period, mb.digital.delay_samples, cross)


def _check_reduced(basis: Basis, red) -> None:
    """A ``max_frequency`` keeps as many modes as lie below it, known once they are found:
    the reduced model's coordinates are held to ``model_size.MAX_REDUCED_STATES`` here."""
    from auxbear.rotors.model_size import MAX_REDUCED_STATES

    if basis.size > MAX_REDUCED_STATES and red is not None and red.method != "none":
        field = "modes" if red.modes is not None else "max_frequency"
        raise StudyError(
            f"system: rotor.reduction.{field}: the reduced rotor has {basis.size:,} coordinates "
            f"({basis.kept_modes:,} mode shapes, {basis.static_shapes:,} static shapes), more "
            f"than the {MAX_REDUCED_STATES} auxbear integrates and analyses in reasonable time; "
            "keep fewer modes"
        )


def _ball_row(bearing) -> tuple[float, float, float]:
    """``(Z, K_n, P_d / 2)`` of a ball bearing (``model.ball_bearing``); zeros for the ring."""
    if bearing.kind != "ball":
        return 0.0, 0.0, 0.0
    from auxbear.model.ball_bearing import series_constant

    balls = bearing.balls
    return float(balls.count), series_constant(balls), balls.internal_clearance / 2


def thermal_rows(model: StationModel) -> np.ndarray:
    """``kernel.thermal.THERMAL`` rows, one per auxiliary bearing (zeros: no network)."""
    from auxbear.kernel import thermal as T

    rows = np.zeros((len(model.aux_out), T.N_THERMAL))
    for b, (a, s) in enumerate(zip(model.system.auxiliary_bearings, model.bearing_systems,
                                   strict=True)):  # fmt: skip
        th = a.thermal
        if th is None:
            continue
        r = rows[b]
        r[[T.TH_ON, T.TH_AMBIENT, T.TH_SHARE, T.TH_GROWTH_J, T.TH_GROWTH_I]] = (
            1.0, th.ambient, th.journal_share, th.journal_expansion * s.rotor.radius,
            th.race_expansion * s.bearing.radius)  # fmt: skip
        bodies = th.bodies()
        r[T.TH_C : T.TH_C + 5] = [x.capacity for x in bodies]
        r[T.TH_CONV : T.TH_CONV + 5] = [x.convection for x in bodies]
        r[T.TH_RAD : T.TH_RAD + 5] = [x.radiation for x in bodies]
        links = th.links
        r[T.TH_G : T.TH_G + 4] = (links.journal_inner_race, links.inner_race_elements,
                                  links.elements_outer_race, links.outer_race_housing)  # fmt: skip
    return rows


def kernel_arrays(model: StationModel) -> dict:
    """The kernel's arrays by name (``rotors.integration.station_system`` makes the
    ``kernel.systems.StationSystem`` of them), and each bearing's point-layout parameters."""
    Minv = np.linalg.inv(model.M)
    w = model.speed
    aux = np.empty((len(model.aux_out), SL.N_AUX))
    for b, (s, a) in enumerate(zip(model.bearing_systems, model.system.auxiliary_bearings,
                                   strict=True)):  # fmt: skip
        h = s.hertz()
        aux[b, [SL.AX_M_B, SL.AX_C_R, SL.AX_MU, SL.AX_HZ_K, SL.AX_HZ_C, SL.AX_DELTA_STAR,
                SL.AX_R_R, SL.AX_R_B, SL.AX_FRICTION_LAW, SL.AX_V_EPS, SL.AX_RACE_INERTIA,
                SL.AX_RACE_DRAG, SL.AX_BALLS, SL.AX_BALL_K, SL.AX_BALL_GAP]] = (
            s.bearing.mass, s.bearing.clearance, s.contact.friction, h.K, h.C, h.delta_star,
            s.rotor.radius, s.bearing.radius, L.FRICTION_NAMES.index(a.contact.friction_law),
            a.contact.slip_velocity, a.bearing.race_inertia, a.bearing.race_drag,
            *_ball_row(a.bearing))  # fmt: skip
    r = model.system.rotor
    spin = np.zeros(SL.N_SPIN)
    spin[SL.SP_MODE] = L.SPIN_NAMES.index(r.spin)
    spin[SL.SP_I_P] = spin_inertia(model.system) or 0.0
    spin[SL.SP_DRIVE] = r.drive_torque if r.spin == "driven" else 0.0
    mag = np.empty((len(model.gains), SL.N_MAG))
    nc = model.controller_order
    ctl = np.zeros((len(model.gains), nc, nc + 2))
    dctl = np.zeros((len(model.gains), nc, nc + 2))  # a digital controller's sample map
    for k, (mb, g, c, d) in enumerate(zip(model.system.magnetic_bearings, model.gains,
                                          model.controllers, model.digital_controllers,
                                          strict=True)):  # fmt: skip
        # MG_KP and MG_KD: the controller's feedthrough of z and z' (a PID's K_p and K_d;
        # a digital one's voltage is its hold, a state)
        d0, d1, k_i = (c.d0, c.d1, g.K_i if c.pid else 0.0) if d is None else (0.0, 0.0, 0.0)
        amp, cross = mb.amplifier, mb.cross_axis
        # the cross-axis gains where the kernel adds them continuously (a digital
        # controller samples them in its map); the sense's sign either way
        kp_c, kd_c = (cross.K_p, cross.K_d) if cross and d is None else (0.0, 0.0)
        mag[k, [SL.MG_C_M, SL.MG_F_MAX, SL.MG_K_F, SL.MG_V0, SL.MG_KP, SL.MG_KD, SL.MG_KI,
                SL.MG_V_LIMIT, SL.MG_SAMPLE_PERIOD, SL.MG_AMP_RATE, SL.MG_SLEW, SL.MG_XKP,
                SL.MG_XKD, SL.MG_XSIGN]] = (
            mb.clearance, mb.F_max, g.k_f, g.V0, d0, d1, k_i,
            math.inf if mb.control_limit is None else mb.control_limit,
            0.0 if d is None else d.period,
            0.0 if amp is None else 2 * math.pi * amp.bandwidth_hz,
            math.inf if amp is None or amp.slew_rate is None else amp.slew_rate,
            kp_c, kd_c, cross.sign if cross else 1.0)  # fmt: skip
        if d is None:
            ctl[k] = c.padded(nc)
        else:
            ctl[k], dctl[k] = d.padded(nc)
    from auxbear.kernel.pack import pack_parameters

    Pst = np.array([pack_parameters(s) for s in model.bearing_systems]).reshape(-1, L.N_PARAMS)
    Pst[:, L.P_RUNDOWN_SPEED] = -1.0 if r.rundown_speed is None else r.rundown_speed
    for b, a in enumerate(model.system.auxiliary_bearings):  # a thermal network's limit
        if a.thermal is not None and a.thermal.temperature_limit is not None:
            Pst[b, L.P_T_LIMIT] = a.thermal.temperature_limit
    return {
        "off": model.offsets(),
        "AK": Minv @ model.K,
        "AC": Minv @ (model.C + w * model.G),
        "AC0": Minv @ model.C,  # a spin state: AC = AC0 + spin AG at the spin of the moment
        "AG": Minv @ model.G,
        "SA": np.ascontiguousarray(model.aux_out),
        "BA": np.ascontiguousarray(np.einsum("ij,bkj->bik", Minv, model.aux_out)),
        "SS": np.ascontiguousarray(model.sensor_out),
        "SM": np.ascontiguousarray(model.actuator_out),
        "BM": np.ascontiguousarray(np.einsum("ij,bkj->bik", Minv, model.actuator_out)),
        "UNB": np.ascontiguousarray(model.unbalance_acceleration()),
        "UNB1": np.ascontiguousarray(model.unbalance_acceleration() / w**2)
        if w > 0
        else np.zeros((2, model.size)),  # per unit of (spin)^2: a spin state's unbalance
        "GQ": model.gravity_acceleration(),
        "GXY": model.gravity_vector(),
        "TQ": model.housing_response(),
        "AUX": aux,
        "MAG": mag,
        "CTL": ctl,
        "DCTL": dctl,
        "THM": thermal_rows(model),
        "SPN": spin,
        "omega": float(w),
        "Pst": Pst,
    }
