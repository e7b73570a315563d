"""``python -m benchmarks --what rotors``: a flexible rotor through one contact trajectory,
auxbear against ROSS's own Newmark time response, every row measured side by side here.

The rotor, ``studies/systems/flexible-shaft.yaml``: a steel shaft of 16 Timoshenko elements
(17 nodes, 68 lateral DOF) with a disk, two magnetic bearings (eq. 3, PID) and two auxiliary
bearings (Hertz line contact, friction with the paper's forward slip, each ring a 0.18 kg
mass on its mount), which auxbear reduces to 4 bending modes plus static shapes (18
coordinates). The trajectory starts conically at both auxiliary bearings (V 0.3 m/s, beta
135 deg), touches down, and recovers; 0.2 s.

Rows: auxbear reduced (RK4 at 2 us and coarser) and full (2 us), best of 3 after a warm-up
call; ROSS 2.3's ``run_time_response(method="newmark")`` on the full rotor, one run per step
(a run expected to exceed ROSS_BUDGET runs a shorter horizon, scaled); the point-mass paper
model (Figures 4, rubbing, and 3, recovering) for the cost per simulated second. Error: the
largest journal-orbit difference at the auxiliary bearings from a reference (auxbear full,
RK4 at 1 us) over the run [c_r]. Matched accuracy: the goal is auxbear's reduced error at
2 us (the reduction's); auxbear runs at its coarsest step whose orbit stays within 10 % of
that from its 2 us orbit; ROSS at the step where a power law ``error ~ dt^p`` fitted through
its runs meets the goal, at the cost per step measured.

The ROSS model, as close to auxbear's as ROSS allows:
- the same M, K, G: ROSS's shaft and disk elements on auxbear's nodes with auxbear's shear
  coefficient (ROSS's "hutchinson" lacks a factor 1 + nu, tests/test_ross.py); auxbear's
  modal damping matrix as ROSS's ``C`` (ROSS's elements have proportional damping only);
- each ring a ROSS ``PointMass`` on a ``BearingElement`` (k_b, c_b) to ground, placed at its
  shaft node by a zero bearing: ROSS integrates rings and mounts implicitly;
- the unbalance in ROSS's force array ``F``; the magnetic bearings (the sensor integral a
  trapezoid sum over the steps) and the contact forces on shaft and ring from ``add_to_RHS``,
  one compiled (Numba) call per step, which ROSS lags one step;
- the initial state: ROSS's Newmark starts at rest (no initial-condition argument), so it
  integrates ``w = u - p(t)``, where ``p(0) = u0``, ``p'(0) = v0`` (auxbear's initial rigid
  tilt and its rate) and p comes to rest at TAU; ``-(M p'' + C p' + K p)`` goes into ``F``
  and the callback adds p back: exact. ROSS's start keeps its zero initial acceleration.
"""

from __future__ import annotations

import contextlib
import io
import math
import time
from pathlib import Path

import numpy as np
import yaml
from numba import njit

from auxbear.execution.simulate import simulate
from auxbear.kernel import station_layout as SL
from auxbear.kernel.forces import hertz_force, magnetic_force_gap
from auxbear.model.ross_import import LATERAL, ROSS_DOF, import_ross
from auxbear.model.shaft import hutchinson_shear_coefficient
from auxbear.rotors.model import kernel_arrays
from auxbear.study import load_study, load_study_text

ROOT = Path(__file__).resolve().parent.parent
T_END, DT, SAMPLE = 0.2, 2e-6, 1e-5  # [s]: horizon, RK4 step, orbit sampling
AUXBEAR_DTS = (2e-6, 5e-6, 1e-5, 2e-5)  # reduced model's steps [s]
ROSS_DTS = (1e-6, 2e-6, 4e-6, 8e-6)  # [s]
ROSS_BUDGET = 90.0  # [s] of one ROSS run
TAU = 2e-3  # [s]: the initial-state path p(t) is at rest from then on


def _case(reduced=True, dt=DT):
    system = yaml.safe_load((ROOT / "studies/systems/flexible-shaft.yaml").read_text())
    if not reduced:
        system["rotor"]["reduction"] = {"method": "none", "modal_damping": 0.005}
    integ = {"method": "rk4", "dt": dt, "t_end": T_END, "horizon": "t_end",
             "save_every": max(1, round(SAMPLE / dt))}  # fmt: skip
    start = {"V": 0.3, "beta_deg": 135, "shape": "conical"}
    doc = {"name": "rotors", "system": system, "integration": integ,
           "cases": [{"name": "c", "initial": start}]}  # fmt: skip
    return load_study_text(yaml.safe_dump(doc), "rotors").cases()[0]


def _best(fn, repeats=3):
    fn()  # warm-up (Numba compiles on the first call)
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return min(walls), out


def _error(t, orbit, ref, c_r):
    """Largest journal-orbit difference [c_r] from ``ref`` at their common sample times."""
    k = np.minimum(np.searchsorted(ref.t, t - 1e-12), ref.t.size - 1)
    ok = np.abs(ref.t[k] - t) < 1e-9
    return float(np.abs(orbit[ok] - ref.station_rotor[k[ok]]).max() / c_r)


@njit(cache=True)
def _forces(w, wd, s, u0, v0, integral, z_prev, dt, first, mag, aux, ring, AUX, MAG, f):
    """At ``u = w + p``: eq. 3 at each magnetic bearing (its sensor integral advanced) and the
    contact at each auxiliary bearing, as ``kernel.station_rhs``, into ``f`` in ROSS's DOF
    order; -1.0 past the contact law's limit."""
    u, v = w + u0 + v0 * s[0], wd + v0 * s[1]
    f[:] = 0.0
    for k in range(mag.shape[0]):
        for a in range(2):
            i = mag[k, a]
            if not first:
                integral[k, a] += 0.5 * dt * (z_prev[k, a] + u[i])
            z_prev[k, a] = u[i]
            vc = MAG[k, SL.MG_KP] * u[i] + MAG[k, SL.MG_KD] * v[i]
            vc += MAG[k, SL.MG_KI] * integral[k, a]
            f[i] += magnetic_force_gap(u[i], vc, MAG[k, SL.MG_C_M], MAG[k, SL.MG_F_MAX],
                                       MAG[k, SL.MG_K_F], MAG[k, SL.MG_V0])  # fmt: skip
    for b in range(aux.shape[0]):
        dx, dy = u[aux[b, 0]] - u[ring[b, 0]], u[aux[b, 1]] - u[ring[b, 1]]
        dr = math.sqrt(dx * dx + dy * dy)
        delta = dr - AUX[b, SL.AX_C_R]
        if delta <= 0.0:
            continue
        if delta >= AUX[b, SL.AX_DELTA_STAR]:
            return -1.0
        fn = hertz_force(delta, AUX[b, SL.AX_HZ_K], AUX[b, SL.AX_HZ_C])
        nx, ny, mu = dx / dr, dy / dr, AUX[b, SL.AX_MU]
        fx, fy = fn * (nx - mu * ny), fn * (ny + mu * nx)  # on the ring; the rotor: -
        f[aux[b, 0]] -= fx
        f[aux[b, 1]] -= fy
        f[ring[b, 0]] += fx
        f[ring[b, 1]] += fy
    return 0.0


class RossModel:
    """The full rotor in ROSS (module docstring)."""

    def __init__(self, case):
        rs = import_ross()
        model = case.stations.model
        phys, system, r = model.physical, model.system, model.system.rotor
        E, nu = r.material.youngs_modulus, r.material.poisson_ratio
        steel = rs.Material(name="bench_steel", rho=r.material.density, E=E, Poisson=nu)
        ends = np.cumsum([s.length for s in r.sections])
        elements = []
        for a, b in zip(phys.nodes[:-1], phys.nodes[1:], strict=True):
            sec = r.sections[int(np.searchsorted(ends, 0.5 * (a + b)))]
            el = rs.ShaftElement(L=b - a, idl=sec.inner_diameter, odl=sec.outer_diameter,
                                 material=steel)  # fmt: skip
            el.kappa = hutchinson_shear_coefficient(nu, sec.inner_diameter, sec.outer_diameter)
            el.phi = 12 * E * el.Ie / (steel.G_s * el.kappa * el.A * el.L**2)
            elements.append(el)
        disks = [rs.DiskElement(n=phys.node_at(d.position), m=d.mass, Id=d.diametral_inertia,
                                Ip=d.polar_inertia) for d in r.disks]  # fmt: skip
        n_nodes, masses, bearings = len(phys.nodes), [], []
        for b, (a, s) in enumerate(zip(system.auxiliary_bearings, model.bearing_systems,
                                               strict=True)):  # fmt: skip
            masses.append(rs.PointMass(n=n_nodes + b, m=s.bearing.mass))
            bearings += [
                rs.BearingElement(n=phys.node_at(a.position), n_link=n_nodes + b, kxx=0.0,
                                  cxx=0.0, tag=f"gap {a.name}"),
                rs.BearingElement(n=n_nodes + b, kxx=s.mount.stiffness, cxx=s.mount.damping,
                                  tag=f"mount {a.name}"),
            ]  # fmt: skip
        self.rotor = rotor = rs.Rotor(elements, disks, bearings, masses)
        self.speed = w = model.speed
        xy = lambda p: ROSS_DOF * phys.node_at(p) + np.array([0, 1])  # noqa: E731
        assert np.array_equal(model.sensor_out, model.actuator_out)  # collocated sensors
        self.mag = np.array([xy(m.position) for m in system.magnetic_bearings])
        self.aux = np.array([xy(a.position) for a in system.auxiliary_bearings])
        self.ring = np.array([[p.dof_global_index[f"{c}_{p.n}"] for c in "xy"] for p in masses])
        lateral = (ROSS_DOF * np.arange(n_nodes)[:, None] + np.array(LATERAL)).ravel()
        self.M, self.K, self.C = rotor.M(w), rotor.K(w), rotor.C(w)
        self.C[np.ix_(lateral, lateral)] += model.C  # auxbear's modal damping
        self.CG = self.C + w * rotor.G()
        arrays = kernel_arrays(model)
        self.AUX, self.MAG = arrays["AUX"], arrays["MAG"]
        self.unbalances = [(phys.node_at(u.position), u.magnitude * w * w,
                            math.radians(u.phase_deg)) for u in system.unbalances]  # fmt: skip
        off, n = model.offsets(), model.size
        self.u0, self.v0 = np.zeros(rotor.ndof), np.zeros(rotor.ndof)
        self.u0[lateral] = case.y0[off[SL.O_Q] : off[SL.O_Q] + n]
        self.v0[lateral] = case.y0[off[SL.O_V] : off[SL.O_V] + n]

    def run(self, dt, t_end):
        """``(wall [s], t, journal orbits (N, 2 bearings, 2))`` of one Newmark run."""
        t = np.arange(round(t_end / dt) + 1) * dt
        on = t < TAU  # p = u0 + v0 s, s = t - t^3 / (3 TAU^2) up to TAU
        s = np.stack([np.where(on, t - t**3 / (3 * TAU**2), 2 * TAU / 3),
                      np.where(on, 1 - (t / TAU) ** 2, 0.0)], axis=1)  # fmt: skip
        ds = np.where(on, -2 * t / TAU**2, 0.0)
        u0, v0 = self.u0, self.v0
        F = -np.outer(ds, self.M @ v0) - np.outer(s[:, 1], self.CG @ v0)
        F -= self.K @ u0 + np.outer(s[:, 0], self.K @ v0)
        for node, f, phi in self.unbalances:
            F[:, ROSS_DOF * node] += f * np.cos(self.speed * t + phi)
            F[:, ROSS_DOF * node + 1] += f * np.sin(self.speed * t + phi)
        integral, z_prev = np.zeros((len(self.mag), 2)), np.zeros((len(self.mag), 2))
        f = np.zeros(self.rotor.ndof)
        args = (self.mag, self.aux, self.ring, self.AUX, self.MAG, f)

        def add_to_RHS(step, *, time_step, disp_resp, velc_resp, accl_resp):
            n = step - 1  # ROSS passes the state at the previous step
            if _forces(disp_resp, velc_resp, s[n], u0, v0, integral, z_prev, dt, n == 0,
                       *args) < 0:  # fmt: skip
                raise RuntimeError("past the contact law's limit")
            return f

        with contextlib.redirect_stdout(io.StringIO()):  # ROSS prints "Running direct method"
            t0 = time.perf_counter()
            res = self.rotor.run_time_response(self.speed, F, t, method="newmark",
                                               add_to_RHS=add_to_RHS, C=self.C)  # fmt: skip
            wall = time.perf_counter() - t0
        k, idx = max(1, round(SAMPLE / dt)), self.aux.ravel()
        u = res.yout[::k, idx] + u0[idx] + np.outer(s[::k, 0], v0[idx])
        return wall, t[::k], u.reshape(-1, len(self.aux), 2)


def rotors() -> None:
    reduced = {dt: _case(True, dt) for dt in AUXBEAR_DTS}
    c_r = reduced[DT].stations.model.system.auxiliary_bearings[0].bearing.clearance
    simulate(reduced[DT])  # Numba compiles the kernel on the first call
    t0 = time.perf_counter()
    ref = simulate(_case(False, 1e-6))
    t_ref = time.perf_counter() - t0
    rows = []  # (name, wall [s], simulated [s], error [c_r] or None, note)
    red, first = {}, None  # dt: (wall, error, difference from the 2 us run [c_r])
    for dt, case in reduced.items():
        wall, res = _best(lambda case=case: simulate(case))
        first = first or res
        own = _error(res.t, res.station_rotor, first, c_r)
        red[dt] = wall, _error(res.t, res.station_rotor, ref, c_r), own
        rows.append((f"auxbear, {case.stations.model.size} coordinates, RK4 {dt * 1e6:g} us",
                     wall, T_END, red[dt][1], f"best of 3; {own:.1e} from 2 us"))  # fmt: skip
    base, err_red, _ = red[DT]
    w_full, res = _best(lambda: simulate(_case(False)))
    err_full = _error(res.t, res.station_rotor, ref, c_r)
    rows.append(("auxbear, full 68 DOF, RK4 2 us", w_full, T_END, err_full, "best of 3"))
    rows.append(("reference: auxbear full, RK4 1 us", t_ref, T_END, None, "one run"))

    ross = RossModel(_case(False))
    ross.run(DT, 2e-4)  # warm-up: ROSS's Newmark compiles (Numba) on first use
    per_step = ross.run(DT, 2e-3)[0] / 1000
    # matched: auxbear's coarsest step within 10 % of its error from its 2 us orbit
    dt_a = max(dt for dt, (_, _, own) in red.items() if own <= 0.1 * err_red)
    goal, ross_runs = err_red, {}
    for dt in ROSS_DTS:
        span = min(T_END, max(0.02, math.floor(ROSS_BUDGET / per_step * dt / 0.01) * 0.01))
        try:
            wall, t, orbit = ross.run(dt, span)
            err = _error(t, orbit, ref, c_r)
        except RuntimeError:
            wall, err = math.nan, math.inf
        per_step = wall / round(span / dt) if math.isfinite(wall) else per_step
        ross_runs[dt] = wall * T_END / span, err
        note = "one run" if span == T_END else f"one run of {span:g} s, scaled to {T_END:g} s"
        rows.append((f"ROSS Newmark, full, dt {dt * 1e6:g} us", wall * T_END / span, T_END,
                     err, note if math.isfinite(err) else "diverged"))  # fmt: skip
    points = {}
    for fig in ("4", "3"):
        wall, res = _best(lambda fig=fig: simulate(
            load_study(ROOT / f"studies/paper-fig{fig}.yaml").cases()[0]))  # fmt: skip
        points[fig] = wall / float(res.t[-1])
        rows.append((f"point mass, paper Figure {fig} ({res.metrics['outcome']}), RK4 2 us",
                     wall, float(res.t[-1]), None, "best of 3"))  # fmt: skip

    print(f"Flexible rotor (studies/systems/flexible-shaft.yaml), one {T_END:g} s trajectory; "
          "error: largest journal-orbit difference from the reference [c_r]; ratio: wall "
          "time / auxbear's at 2 us")  # fmt: skip
    print(f"{'':52} {'wall [s]':>9} {'s/sim. s':>9} {'error':>9} {'ratio':>7}")
    for name, wall, sim, err, note in rows:
        e = "-" if err is None else f"{err:.2e}"
        print(f"{name:52} {wall:9.3f} {wall / sim:9.2f} {e:>9} {wall / base:7.1f}  {note}")
    flex = base / T_END
    print(f"cost per simulated second, flexible (18 coordinates, 2 us) / point mass: "
          f"{flex / points['4']:.2f} (Figure 4), {flex / points['3']:.2f} (Figure 3)")  # fmt: skip
    wall_2 = ross_runs[DT][0]
    print(f"ROSS / auxbear, both at 2 us: {wall_2 / base:.1f} (ROSS's error "
          f"{ross_runs[DT][1] / err_red:.2f} x auxbear's); goal >= 50; the same full model "
          f"in both at 2 us: {wall_2 / w_full:.1f} (errors {ross_runs[DT][1]:.1e} and "
          f"{err_full:.1e} c_r)")  # fmt: skip
    # ROSS's error against its step: a power law fitted through the runs, solved for the goal
    ok = [(dt, w, e) for dt, (w, e) in ross_runs.items() if math.isfinite(e)]
    p, c = np.polyfit(np.log([r[0] for r in ok]), np.log([r[2] for r in ok]), 1)
    dt_g = math.exp((math.log(goal) - c) / p)
    wall_g = float(np.median([w * dt for dt, w, _ in ok])) / dt_g  # cost ~ 1 / dt
    where = "" if ok[0][0] <= dt_g <= ok[-1][0] else " (extrapolated)"
    print(
        f"matched accuracy (goal {goal:.2e} c_r, auxbear's reduced error at 2 us): auxbear "
        f"at {dt_a * 1e6:g} us {red[dt_a][0]:.3f} s; ROSS's error ~ dt^{p:.2f} meets it at "
        f"dt {dt_g * 1e6:.1f} us{where}, {wall_g:.1f} s: ROSS / auxbear = "
        f"{wall_g / red[dt_a][0]:.0f} ({wall_g / base:.0f} against auxbear at 2 us); goal >= 50"
    )
