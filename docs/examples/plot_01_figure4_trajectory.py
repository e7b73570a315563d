"""
Figure 4: the paper's persistent rub, and where it goes
========================================================

Table 1's rotor is knocked into its auxiliary bearing at V = 0.3 m/s, beta = +135 deg
(eq. 15), the case of the paper's Figures 4 and 5, integrated as ``studies/paper-fig4.yaml``
says: RK4 at 2 us to t_end = 0.2 s. At t_end the final window is a forward synchronous rub
(``outcome_at_t_end`` is ``persistent_rub``), which is what the paper's 0.2 s figures show.
At the default asymptotic horizon auxbear checks that rub against its periodic orbit, finds
the orbit unstable, and integrates on until the rotor leaves it: the class is
``transient_rub`` and the rub ends at about 2.153 s (:doc:`/guide/attractors`).
"""

# %%
# Run the study in memory through the Python API (:doc:`/guide/python-api`).
import matplotlib.pyplot as plt
import numpy as np

import auxbear

study = auxbear.load_study(
    {
        "name": "paper-fig4",
        "system": "paper-table1",
        "integration": {"method": "rk4", "dt": 2.0e-6, "t_end": 0.2, "save_every": 5},
        "cases": [{"name": "beta+135", "initial": {"V": 0.3, "beta_deg": 135}}],
    }
)
results = auxbear.run(study, workers=1)
case = results["beta+135"]
m = case.metrics
for key in ("outcome_at_t_end", "outcome", "whirl", "final_mean_contact_force",
            "peak_contact_force", "sync_phase_lag_deg", "max_bearing_deflection_cr",
            "orbit_growth_rate", "rub_end_time"):
    print(f"{key:28s} {m[key]}")

# %%
# The numbers these pages state for this case (:doc:`/guide/paper-figures`: the table of
# Figures 4 and 5; :doc:`/guide/attractors`: "What it finds for the paper's system"). The
# page is only built if they still hold.
assert m["outcome_at_t_end"] == "persistent_rub" and m["whirl"] == "forward"
assert m["outcome"] == "transient_rub"
assert abs(m["final_mean_contact_force"] - 2032) < 2, m["final_mean_contact_force"]
assert abs(m["peak_contact_force"] - 5870) < 5, m["peak_contact_force"]
assert abs(m["sync_phase_lag_deg"] - 42.7) < 0.05, m["sync_phase_lag_deg"]
assert abs(m["max_bearing_deflection_cr"] - 0.19) < 0.005
assert abs(m["orbit_growth_rate"] - 1.98) < 0.005, m["orbit_growth_rate"]
assert abs(m["rub_end_time"] - 2.153) < 0.001, m["rub_end_time"]  # RK4: 2.153132 s

# %%
# The first 0.2 s: the rotor centre against the clearance circle (left), and the contact
# force with the final window's mean (right).
c_r = case.parameters["bearing"]["clearance"]
t, rotor, bearing, fc = case.t, case.rotor, case.bearing, case.contact_force
window = t >= case.integration["final_window_start"]

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2), width_ratios=(1, 1.6))
phi = np.linspace(0, 2 * np.pi, 200)
ax1.plot(np.cos(phi), np.sin(phi), "k--", lw=0.8, label="clearance $c_r$")
ax1.plot(rotor[:, 0] / c_r, rotor[:, 1] / c_r, lw=0.5, label="rotor centre")
ax1.plot(bearing[:, 0] / c_r, bearing[:, 1] / c_r, lw=0.5, label="bearing centre")
ax1.set(xlabel="$x / c_r$", ylabel="$y / c_r$", aspect="equal", title="orbits, 0 to 0.2 s")
ax1.legend(loc="lower left", fontsize=8)
ax2.plot(t * 1e3, fc, lw=0.5)
ax2.axhline(m["final_mean_contact_force"], color="C3", lw=1,
            label=f"final-window mean {m['final_mean_contact_force']:.0f} N")
ax2.axvspan(t[window][0] * 1e3, t[-1] * 1e3, color="0.9", zorder=0)
ax2.set(xlabel="t [ms]", ylabel="contact force [N]",
        title=f"at t_end: {m['outcome_at_t_end']}; rub ends at {m['rub_end_time']:.3f} s")
ax2.legend(loc="upper right", fontsize=8)
fig.tight_layout()
plt.show()
