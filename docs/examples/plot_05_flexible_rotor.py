"""
A flexible rotor: its Campbell diagram and a knock that it rides out
=====================================================================

``studies/systems/flexible-shaft.yaml`` is a rotor description (:doc:`/guide/rotors`): a
0.7 m steel shaft with 30 mm journals, a 25 mm waist and a 6 kg disk at mid-span, 16
Timoshenko elements reduced to 4 bending modes plus static shapes, on two magnetic and two
auxiliary bearings. Its first critical speed, a bending mode, lies near 300 rad/s (46 Hz),
with a damping ratio of +0.022 with the system's slower integral corner (``w_I`` 2); it
runs at 1000 rad/s, below a well-damped rigid-body mode (zeta 0.22) whose forward branch
meets 1x just above the running speed (at 1030 rad/s; the example finds where). Knocked into both auxiliary bearings in the conical shape (V = 0.3
m/s, beta = 135 deg), it touches and recovers: this rotor never rubs.

The first run of a rotor description compiles the integrators for its model type once
(about half a minute; later builds load the cache).
"""

# %%
# The linearised levitated rotor's roots over speed (what ``auxbear modes`` lists).
import tempfile
from pathlib import Path

import h5py
import matplotlib.pyplot as plt
import numpy as np

import auxbear
from auxbear.rotors.campbell import load_description, root_table

system_file = Path(auxbear.__file__).resolve().parents[1] / "studies/systems/flexible-shaft.yaml"
speeds = np.linspace(0.0, 2000.0, 21)
rows = [r for r in root_table(load_description(system_file), speeds.tolist(), False)
        if not r["static_correction"]]


def branch(speed, pick):
    return pick([r for r in rows if r["speed"] == speed])


def bending(rs):  # the lowest root
    return min(rs, key=lambda r: r["frequency_hz"])


def rigid_forward(rs):  # the best-damped forward root below 300 Hz
    return max((r for r in rs if r["whirl"] == "forward" and r["frequency_hz"] < 300),
               key=lambda r: r["damping_ratio"])


first = branch(0.0, bending)
print("first mode at rest:", round(first["frequency_hz"], 2), "Hz, zeta", round(first["damping_ratio"], 4))
rigid = [2 * np.pi * branch(s, rigid_forward)["frequency_hz"] for s in speeds]
print("forward rigid-body mode at 1000 rad/s:", branch(1000.0, rigid_forward))

# %%
# Checks against :doc:`/guide/rotors` ("The flexible rotor above its first bending
# critical").
assert abs(first["frequency_hz"] - 46) < 0.5  # 291 rad/s: "near 300 rad/s (46 Hz)"
assert abs(first["damping_ratio"] - 0.022) < 1e-3
assert abs(branch(1000.0, rigid_forward)["damping_ratio"] - 0.22) < 5e-3
gap = np.array(rigid) - speeds  # the branch above 1x, then below it
k = int(np.flatnonzero(np.diff(np.sign(gap)))[0])
crossing = speeds[k] + (speeds[k + 1] - speeds[k]) * gap[k] / (gap[k] - gap[k + 1])
print(f"the forward rigid-body branch meets 1x at {crossing:.0f} rad/s")
assert 1000 < crossing < 1100

# %%
# The knock, on the fast path (``auto``, sampled every 2e-5 s) to 0.2 s. Every auxiliary
# bearing's metrics and histories are in the run file (``A.outcome``, ``station_rotor``).
study = auxbear.load_study(
    {
        "name": "flexible-knock",
        "system": str(system_file),
        "integration": {"method": "auto", "t_end": 0.2},
        "cases": [{"name": "conical", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}],
    }
)
with tempfile.TemporaryDirectory() as tmp:
    out = Path(tmp) / "flexible.h5"
    case = auxbear.run(study, workers=1, output=out)["conical"]
    with h5py.File(out) as f:
        g = f["cases/conical"]
        stations = [s.decode() for s in g["station"][()]]
        per_bearing = {s: str(g.attrs[f"{s}.outcome"]) for s in stations}
        station_rotor, t = g["station_rotor"][()], g["t"][()]
print(case.metrics["outcome"], per_bearing)
assert case.metrics["outcome"] == "recovered" and case.metrics["status"] == "ok"
assert set(per_bearing.values()) <= {"recovered", "no_contact"}, per_bearing

# %%
# Left: the Campbell diagram with the 1x line. Right: the journal at each auxiliary bearing
# over the first 20 ms, in units of its clearance.
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
for whirl, marker in (("forward", "^"), ("backward", "v")):
    pts = [(r["speed"], r["frequency_hz"]) for r in rows if r["whirl"] == whirl and r["frequency_hz"] < 400]
    ax1.plot(*zip(*pts, strict=True), marker, ms=3, ls="none", label=f"{whirl} whirl")
ax1.plot(speeds, speeds / (2 * np.pi), "k--", lw=0.8, label="1x")
ax1.axvline(1000, color="0.6", lw=0.8)
ax1.set(xlabel="speed [rad/s]", ylabel="frequency [Hz]", title="Campbell diagram, levitated rotor")
ax1.legend(fontsize=8)
c_r = 5e-4  # the auxiliary bearings' default clearance (Table 1)
early = t <= 0.02
phi = np.linspace(0, 2 * np.pi, 200)
ax2.plot(np.cos(phi), np.sin(phi), "k--", lw=0.8, label="clearance")
for k, s in enumerate(stations):
    ax2.plot(station_rotor[early, k, 0] / c_r, station_rotor[early, k, 1] / c_r, lw=0.6,
             label=f"journal at {s}: {per_bearing[s]}")
ax2.set(xlabel="$x / c_r$", ylabel="$y / c_r$", aspect="equal", title="conical knock, 0 to 20 ms")
ax2.legend(fontsize=8, loc="lower left")
fig.tight_layout()
plt.show()
