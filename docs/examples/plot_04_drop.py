"""
A drop: the magnetic bearing fails at full speed
=================================================

``studies/drop.yaml`` drops Table 1's rotor under gravity: it starts on its levitated orbit
under its weight, the magnetic bearing fails at t = 10 ms, and the spinning rotor falls onto
its auxiliary bearing with its spin (and the touchdown race's) as states
(:doc:`/guide/drops`). Two cases: a rolling touchdown bearing whose race the friction spins
up (``drop``, mu 0.1), which settles into a forward synchronous rub, and a dry ring that
does not turn (``drop-dry``, mu 0.3), where the rotor whirls backward until it reaches the
magnetic bearing's stator.
"""

# %%
import tempfile
from pathlib import Path

import h5py
import matplotlib.pyplot as plt
import numpy as np

import auxbear

study = auxbear.load_study(
    {
        "name": "drop",
        "system": "paper-table1",
        "integration": {"method": "auto", "t_end": 0.5},
        "metrics": {"final_window": 0.2},
        "parameters": {
            "environment": {"gravity": 9.81, "gravity_direction_deg": -90},
            "rotor": {"spin": "free", "polar_inertia": 5.0e-3, "rundown_speed": 900},
            "bearing": {"race_inertia": 1.2e-5, "race_drag": 1.0e-5},
            "contact": {"friction": 0.1, "friction_law": "regularized", "slip_velocity": 0.05},
        },
        "cases": [
            {"name": "drop", "initial": {"levitated": True},
             "events": [{"t": 0.01, "set": {"magnetic_bearing.enabled": False}}]},
            {"name": "drop-dry", "initial": {"levitated": True},
             "parameters": {"bearing": {"race_inertia": 0.0}, "contact": {"friction": 0.3}},
             "events": [{"t": 0.01, "set": {"magnetic_bearing.enabled": False}}]},
        ],
    }
)
with tempfile.TemporaryDirectory() as tmp:
    out = Path(tmp) / "drop.h5"
    results = auxbear.run(study, workers=1, output=out)
    with h5py.File(out) as f:  # the speed histories are in the run file
        speeds = {c: {k: f[f"cases/{c}/{k}"][()] for k in ("t", "spin_speed", "race_speed")
                      if k in f[f"cases/{c}"]} for c in results.names}
roll, dry = results["drop"].metrics, results["drop-dry"].metrics
for name, m in (("drop", roll), ("drop-dry", dry)):
    print(name, {k: m[k] for k in ("outcome", "whirl", "first_contact_time", "peak_contact_force",
                                   "whirl_onset_time", "peak_whirl_frequency", "friction_work",
                                   "heat_rate", "status", "status_time")})

# %%
# What :doc:`/guide/drops` reports for these two drops ("Measured").
# Rolling touchdown bearing: first contact 10 ms after the failure; a forward synchronous
# rub, peak 6716 N, mean 2770 N, 12 W of friction heat, no backward whirl.
assert abs(roll["first_contact_time"] - 0.01 - 0.010) < 5e-4
assert roll["outcome"] == "persistent_rub" and roll["whirl"] == "forward"
assert abs(roll["peak_contact_force"] - 6716) < 5 and abs(roll["final_mean_contact_force"] - 2770) < 5
assert abs(roll["heat_rate"] - 12) < 0.5 and np.isnan(roll["whirl_onset_time"])
# Dry ring: backward whirl from 30.5 ms, whirl speed 2382 rad/s (0.079 of the dry-whirl
# limit), 18.6 kN, the stator reached at 48 ms, 213 J into friction (7.6 kW of heat).
assert dry["outcome"] == "backward_whirl" and dry["status"] == "stator_contact"
assert abs(dry["whirl_onset_time"] - 0.0305) < 5e-4
assert abs(dry["peak_whirl_frequency"] - 2382) < 2 and abs(dry["whirl_frequency_ratio"] - 0.079) < 1e-3
assert abs(dry["peak_contact_force"] - 18.6e3) < 100 and abs(dry["status_time"] - 0.048) < 5e-4
assert abs(dry["friction_work"] - 213) < 1 and abs(dry["heat_rate"] - 7.6e3) < 100

# %%
# Contact force (left) and the speeds (right): the rotor's spin and the rolling bearing's
# race, which the impacts spin up.
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
for name, color in (("drop", "C0"), ("drop-dry", "C3")):
    c = results[name]
    ax1.plot(c.t * 1e3, c.contact_force / 1e3, color=color, lw=0.6, label=f"{name}: {c.metrics['outcome']}")
ax1.set(xlabel="t [ms]", ylabel="contact force [kN]", xlim=(0, 100), title="after the failure at 10 ms")
ax1.legend(fontsize=8)
s = speeds["drop"]
ax2.plot(s["t"] * 1e3, s["spin_speed"], label="rotor spin (drop)")
ax2.plot(s["t"] * 1e3, s["race_speed"], label="race (drop)")
d = speeds["drop-dry"]
ax2.plot(d["t"] * 1e3, d["spin_speed"], color="C3", label="rotor spin (drop-dry)")
ax2.set(xlabel="t [ms]", ylabel="speed [rad/s]", xlim=(0, 150), title="spin and race speeds")
ax2.legend(fontsize=8)
fig.tight_layout()
plt.show()
