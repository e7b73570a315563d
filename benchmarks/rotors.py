"""``python -m benchmarks --what rotors``: a flexible rotor through one contact trajectory,
auxbear against ROSS's own Newmark time response, every row measured side by side here.

The rotor is ``studies/systems/flexible-shaft.yaml``: a 0.7 m steel shaft of 16 Timoshenko
elements (17 nodes, 68 lateral DOF) with a disk, two magnetic bearings (eq. 3, PID) and two
auxiliary bearings (Hertz line contact, friction with the paper's forward slip, each ring a
0.18 kg mass on its mount), reduced by auxbear to 4 bending modes plus static shapes (18
coordinates). The trajectory starts conically at both auxiliary bearings (V 0.3 m/s, beta
135 deg), touches down and recovers; t_end 0.2 s.

Rows: auxbear reduced and full (RK4 at 2 us; best of 3 after a warm-up call), ROSS 2.3's
``run_time_response(method="newmark")`` on the same full rotor (one run each), and the cost
per simulated second against the point-mass paper model (``studies/paper-fig4.yaml``).
Accuracy: the largest difference of the two auxiliary-bearing journal orbits from a reference
(auxbear full, RK4 at 1 us) over the whole run, in units of the clearance c_r.

The ROSS model, made as fair as we could:
- the same M, K, G: ROSS's shaft and disk elements on auxbear's nodes, with auxbear's shear
  coefficient (ROSS's "hutchinson" one lacks a factor 1 + nu; tests/test_ross.py); the
  modal damping matrix auxbear uses is passed as ROSS's ``C`` (ROSS's elements offer only
  proportional damping);
- each ring is a ROSS ``PointMass`` on a ``BearingElement`` (k_b, c_b) to ground, linked to
  its shaft node by a zero bearing (ROSS's way of placing a point mass), so ROSS integrates
  the ring and its mount implicitly;
- the unbalance is ROSS's force array ``F``; the magnetic bearings (eq. 3 with the sensor
  integral as a trapezoid sum over the steps) and the contact forces on shaft and ring come
  from ``add_to_RHS``, one compiled (Numba) call per step, lagged one step as ROSS applies it;
- initial state: ROSS's Newmark starts from rest (no initial-condition argument, and zero
  initial acceleration). We integrate the deviation ``w = u - p(t)`` from a smooth path with
  ``p(0) = u0, p'(0) = v0, p''(0) = a0`` (auxbear's initial state and its acceleration) that
  settles to rest after TAU; ``-(M p'' + C p' + K p)`` goes into ``F`` and the callback adds
  ``p`` back. This is exact, not an approximate impulse.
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
TAU, TAU_A = 2e-3, 1e-4  # [s]: p(t)'s velocity and acceleration parts end then
ROSS_DTS = (2e-6, 1e-6)  # Newmark steps always run [s]; then coarser ones while accurate enough:
ROSS_COARSER = (5e-6, 1e-5, 2e-5, 5e-5)
ROSS_BUDGET = 120.0  # [s]: a ROSS run expected to take longer runs a shorter horizon


def _case(reduced=True, dt=DT, t_end=T_END):
    system = yaml.safe_load((ROOT / "studies/systems/flexible-shaft.yaml").read_text())
    if not reduced:
        system["rotor"]["reduction"] = {"method": "none", "modal_damping": 0.005}
    integ = {"method": "rk4", "dt": dt, "t_end": t_end, "horizon": "t_end",
             "save_every": round(SAMPLE / dt)}  # fmt: skip
    doc = {"name": "rotors", "system": system, "integration": integ,
           "metrics": {"final_window": min(0.05, t_end / 2)},
           "cases": [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}]}  # fmt: skip
    (case,) = load_study_text(yaml.safe_dump(doc), "rotors").cases()
    return case


def _best(fn, repeats=3):
    fn()  # warm-up (Numba compiles on the first call)
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return min(walls), out


def _error(t, orbit, ref, c_r):
    """Largest journal-orbit difference [c_r] from ``ref`` at the common sample times."""
    k = np.minimum(np.searchsorted(ref.t, t - 1e-12), ref.t.size - 1)
    ok = np.abs(ref.t[k] - t) < 1e-9
    return float(np.abs(orbit[ok] - ref.station_rotor[k[ok]]).max() / c_r)


@njit(cache=True)
def _forces(u, v, integral, mag, aux, ring, AUX, MAG, f):
    """Eq. 3 at each magnetic bearing and the contact at each auxiliary bearing (as
    ``kernel.station_rhs``) into ``f``, ROSS DOF order; -1.0 past the contact law's limit."""
    f[:] = 0.0
    for k in range(mag.shape[0]):
        c_m, f_max, k_f, v0 = (
            MAG[k, SL.MG_C_M],
            MAG[k, SL.MG_F_MAX],
            MAG[k, SL.MG_K_F],
            MAG[k, SL.MG_V0],
        )
        for a in range(2):
            i = mag[k, a]
            vc = (
                MAG[k, SL.MG_KP] * u[i]
                + MAG[k, SL.MG_KD] * v[i]
                + MAG[k, SL.MG_KI] * integral[k, a]
            )
            f[i] += magnetic_force_gap(u[i], vc, c_m, f_max, k_f, v0)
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
        fx, fy = fn * (nx - mu * ny), fn * (ny + mu * nx)
        f[aux[b, 0]] -= fx
        f[aux[b, 1]] -= fy
        f[ring[b, 0]] += fx
        f[ring[b, 1]] += fy
    return 0.0


@njit(cache=True)
def _callback(w, wd, s, u0, v0, a0, integral, z_prev, dt, first, mag, aux, ring, AUX, MAG, f):
    """The physical state ``u = w + p`` and the forces at it; the sensor integral advanced."""
    u = w + u0 + v0 * s[0] + a0 * s[2]
    v = wd + v0 * s[1] + a0 * s[3]
    for k in range(mag.shape[0]):
        for a in range(2):
            z = u[mag[k, a]]
            if not first:
                integral[k, a] += 0.5 * dt * (z_prev[k, a] + z)
            z_prev[k, a] = z
    return _forces(u, v, integral, mag, aux, ring, AUX, MAG, f)


def _path(t):
    """``(s1, s1', s2, s2')`` at times ``t``: ``p = u0 + v0 s1 + a0 s2`` (and ``s1'', s2''``)."""
    x = np.clip(1.0 - t / TAU_A, 0.0, None)
    on = t < TAU
    s1 = np.where(on, t - t**3 / (3 * TAU**2), 2 * TAU / 3)
    d1 = np.where(on, 1.0 - (t / TAU) ** 2, 0.0)
    dd1 = np.where(on, -2 * t / TAU**2, 0.0)
    s2 = 0.5 * t**2 * x**3
    d2 = t * x**3 - 1.5 / TAU_A * t**2 * x**2
    dd2 = x**3 - 6 / TAU_A * t * x**2 + 3 / TAU_A**2 * t**2 * x
    return np.stack([s1, d1, s2, d2], axis=1), dd1, dd2


class RossModel:
    """The full rotor in ROSS (module docstring) and the maps to and from auxbear's DOF."""

    def __init__(self, case):
        rs = import_ross()
        model = case.stations.model
        phys, system = model.physical, model.system
        r = system.rotor
        mat = r.material
        E, nu = mat.youngs_modulus, mat.poisson_ratio
        steel = rs.Material(name="bench_steel", rho=mat.density, E=E, Poisson=nu)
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
        for b, (a, bs) in enumerate(zip(system.auxiliary_bearings, model.bearing_systems,
                                        strict=True)):  # fmt: skip
            ring = n_nodes + b
            masses.append(rs.PointMass(n=ring, m=bs.bearing.mass))
            bearings.append(rs.BearingElement(n=phys.node_at(a.position), n_link=ring,
                                              kxx=0.0, cxx=0.0, tag=f"gap {a.name}"))  # fmt: skip
            bearings.append(rs.BearingElement(n=ring, kxx=bs.mount.stiffness,
                                              cxx=bs.mount.damping, tag=f"mount {a.name}"))  # fmt: skip
        self.rotor = rotor = rs.Rotor(elements, disks, bearings, masses)
        self.speed = model.speed
        n = rotor.ndof
        # auxbear DOF i (node i // 4, x y theta_x theta_y) is ROSS's ``self.lateral[i]``
        self.lateral = (ROSS_DOF * np.arange(n_nodes)[:, None] + np.array(LATERAL)).ravel()
        dof = lambda p: ROSS_DOF * phys.node_at(p) + np.array([0, 1])  # noqa: E731
        assert np.array_equal(model.sensor_out, model.actuator_out), "sensor = actuator here"
        self.mag = np.array([dof(m.position) for m in system.magnetic_bearings])
        self.aux = np.array([dof(a.position) for a in system.auxiliary_bearings])
        self.ring = np.array([[p.dof_global_index[f"{c}_{p.n}"] for c in "xy"] for p in masses])
        self.M, self.K = rotor.M(self.speed), rotor.K(self.speed)
        self.C = rotor.C(self.speed)
        self.C[np.ix_(self.lateral, self.lateral)] += model.C  # auxbear's modal damping
        self.Ceff = self.C + self.speed * rotor.G()
        arrays = kernel_arrays(model)
        self.AUX, self.MAG = arrays["AUX"], arrays["MAG"]
        self.unbalances = [(phys.node_at(u.position), u.magnitude * self.speed**2,
                            math.radians(u.phase_deg)) for u in system.unbalances]  # fmt: skip
        off = model.offsets()
        self.u0, self.v0 = np.zeros(n), np.zeros(n)
        self.u0[self.lateral] = case.y0[off[SL.O_Q] : off[SL.O_Q] + off[SL.O_N]]
        self.v0[self.lateral] = case.y0[off[SL.O_V] : off[SL.O_V] + off[SL.O_N]]
        f = np.zeros(n)
        _forces(self.u0, self.v0, np.zeros((len(self.mag), 2)), self.mag, self.aux, self.ring,
                self.AUX, self.MAG, f)  # fmt: skip
        f += self.unbalance(np.zeros(1))[0] - self.Ceff @ self.v0 - self.K @ self.u0
        self.a0 = np.linalg.solve(self.M, f)

    def unbalance(self, t):
        F = np.zeros((t.size, self.rotor.ndof))
        for node, f, phi in self.unbalances:
            F[:, ROSS_DOF * node] += f * np.cos(self.speed * t + phi)
            F[:, ROSS_DOF * node + 1] += f * np.sin(self.speed * t + phi)
        return F

    def run(self, dt, t_end):
        """``(wall [s], t, journal orbits (N, 2 bearings, 2))`` of one Newmark run."""
        n_steps = round(t_end / dt)
        t = np.arange(n_steps + 1) * dt
        s, dd1, dd2 = _path(t)
        u0, v0, a0 = self.u0, self.v0, self.a0
        F = self.unbalance(t) - self.K @ u0
        for c, m, d, k in ((v0, dd1, s[:, 1], s[:, 0]), (a0, dd2, s[:, 3], s[:, 2])):
            F -= np.outer(m, self.M @ c) + np.outer(d, self.Ceff @ c) + np.outer(k, self.K @ c)
        integral, z_prev = np.zeros((len(self.mag), 2)), np.zeros((len(self.mag), 2))
        f = np.zeros(self.rotor.ndof)
        args = (self.mag, self.aux, self.ring, self.AUX, self.MAG, f)

        def add_to_RHS(step, *, time_step, disp_resp, velc_resp, accl_resp):
            n = step - 1  # ROSS passes the state at the previous step
            if _callback(disp_resp, velc_resp, s[n], u0, v0, a0, integral, z_prev, dt, n == 0,
                         *args) < 0:  # fmt: skip
                raise RuntimeError(f"ROSS run past the contact law's limit at t = {t[n]:g} s")
            return f

        with contextlib.redirect_stdout(io.StringIO()):  # ROSS prints "Running direct method"
            t0 = time.perf_counter()
            res = self.rotor.run_time_response(self.speed, F, t, method="newmark",
                                               add_to_RHS=add_to_RHS, C=self.C)  # fmt: skip
            wall = time.perf_counter() - t0
        every = max(1, round(SAMPLE / dt))
        idx = self.aux.ravel()
        u = res.yout[::every, idx] + u0[idx] + np.outer(s[::every, 0], v0[idx])
        u += np.outer(s[::every, 2], a0[idx])
        return wall, t[::every], u.reshape(-1, len(self.aux), 2)


def rotors() -> None:
    reduced, full = _case(True), _case(False)
    c_r = reduced.stations.model.system.auxiliary_bearings[0].bearing.clearance
    t0 = time.perf_counter()
    ref = simulate(_case(False, dt=1e-6))
    t_ref = time.perf_counter() - t0
    rows = []  # (name, wall [s], simulated [s], error [c_r] or None, note)

    def row(name, wall, sim, err, note=""):
        rows.append((name, wall, sim, err, note))

    w_red, r_red = _best(lambda: simulate(reduced))
    err_red = _error(r_red.t, r_red.station_rotor, ref, c_r)
    row(f"auxbear, {reduced.stations.model.size} coordinates, RK4 2 us", w_red, T_END, err_red,
        "best of 3")  # fmt: skip
    w_full, r_full = _best(lambda: simulate(full))
    row("auxbear, full 68 DOF, RK4 2 us", w_full, T_END,
        _error(r_full.t, r_full.station_rotor, ref, c_r), "best of 3")  # fmt: skip
    row("reference: auxbear full 68 DOF, RK4 1 us", t_ref, T_END, None, "one run")

    ross = RossModel(full)
    t0 = time.perf_counter()
    ross.run(DT, 2e-3)  # warm-up: ROSS's Newmark solver compiles (Numba) on first use
    per_step = (time.perf_counter() - t0) / 1000
    ross_rows = []
    for dt in ROSS_DTS + ROSS_COARSER:
        if dt in ROSS_COARSER and (ross_rows[-1][2] is None or ross_rows[-1][2] > err_red):
            break
        t_end = min(T_END, max(0.02, ROSS_BUDGET / per_step * dt))
        t_end = round(t_end / max(dt, SAMPLE)) * max(dt, SAMPLE)
        try:
            wall, t, orbit = ross.run(dt, t_end)
            err = _error(t, orbit, ref, c_r)
            err = None if not math.isfinite(err) else err
        except RuntimeError:
            wall, err = math.nan, None
        per_step = wall / round(t_end / dt) if math.isfinite(wall) else per_step
        ross_rows.append((dt, wall * T_END / t_end, err, t_end))
        note = "one run" if t_end == T_END else f"one run of {t_end:g} s, scaled to {T_END:g} s"
        row(f"ROSS Newmark, full, dt {dt * 1e6:g} us", wall * T_END / t_end, T_END, err,
            note if err is not None else "diverged")  # fmt: skip

    paper = load_study(ROOT / "studies/paper-fig4.yaml").cases()[0]
    w_pt, r_pt = _best(lambda: simulate(paper))
    row("point mass (paper Fig. 4), RK4 2 us", w_pt, float(r_pt.t[-1]), None, "best of 3")

    print(f"Flexible rotor, one {T_END:g} s contact trajectory (studies/systems/flexible-shaft"
          ".yaml); error: max journal-orbit difference from the reference [c_r]; ratio: wall "
          "time / auxbear reduced")  # fmt: skip
    print(f"{'':44} {'wall [s]':>9} {'per sim. s':>11} {'error [c_r]':>12} {'ratio':>8}")
    for name, wall, sim, err, note in rows:
        e = "-" if err is None else f"{err:.2e}"
        print(f"{name:44} {wall:9.3f} {wall / sim:11.2f} {e:>12} {wall / w_red:8.1f}  {note}")
    print(f"cost per simulated second, flexible (reduced) / point mass: "
          f"{(w_red / T_END) / (w_pt / float(r_pt.t[-1])):.1f}")  # fmt: skip
    ok = [r for r in ross_rows if r[2] is not None and r[2] <= err_red]
    if ok:
        dt, wall, err, _ = max(ok)
        bound = (
            ""
            if max(ok) != ross_rows[-1] or len(ross_rows) < len(ROSS_DTS + ROSS_COARSER)
            else " (its coarsest step: an upper bound on the matched ratio)"
        )
        print(f"matched accuracy: ROSS's coarsest step at least as accurate as auxbear's "
              f"reduced model is {dt * 1e6:g} us ({err:.2e} vs {err_red:.2e} c_r): "
              f"ROSS / auxbear = {wall / w_red:.1f}{bound} (goal >= 50)")  # fmt: skip
    else:
        dt, wall, err, _ = ross_rows[0]
        print(f"matched accuracy: ROSS at {dt * 1e6:g} us is less accurate than auxbear's "
              f"reduced model; ROSS / auxbear = {wall / w_red:.1f} there is a lower bound "
              "(goal >= 50)")  # fmt: skip
