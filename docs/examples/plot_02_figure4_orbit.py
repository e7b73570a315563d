"""
The periodic orbit of Figure 4's rub and its Floquet multipliers
=================================================================

``auxbear orbit studies/paper-fig4.yaml`` runs the case to t_end, carries the state to the
next period boundary and solves for the fixed point of the stroboscopic map over one period
T = 2 pi / Omega by Newton shooting; the monodromy matrix's eigenvalues are the Floquet
multipliers (:doc:`/guide/attractors`). The same call from Python is
:func:`auxbear.attractors.orbit_file.case_orbit`. For Figure 4 the orbit is the forward
synchronous rub of the 0.2 s window (mean contact force 2031 N, contact fraction 1, lag
42.7 deg), and it is unstable: a complex pair of multipliers of modulus 1.01251 lies just
outside the unit circle, a growth rate of 1.98 1/s.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

import auxbear
from auxbear.attractors.kernel_model import bearing_tracks
from auxbear.attractors.orbit_file import case_orbit, one_period

study = auxbear.load_study(
    {
        "name": "paper-fig4",
        "system": "paper-table1",
        "integration": {"method": "rk4", "dt": 2.0e-6, "t_end": 0.2, "save_every": 5},
        "cases": [{"name": "beta+135", "initial": {"V": 0.3, "beta_deg": 135}}],
    }
)
summary, check = case_orbit(study, None)
mu = np.array([complex(re, im) for re, im in summary["floquet_multipliers"]])
trivial = np.array(summary["trivial_multipliers"])
for key in ("converged", "iterations", "mean_contact_force", "contact_fraction",
            "sync_phase_lag_deg", "whirl", "max_multiplier", "growth_rate", "stable"):
    print(f"{key:20s} {summary[key]}")
print("multipliers:", np.array2string(mu, precision=5))

# %%
# What :doc:`/guide/attractors` states for this orbit ("Figure 4's rub is not an
# attractor"), asserted before anything is drawn.
assert summary["converged"] and summary["whirl"] == "forward"
assert abs(summary["mean_contact_force"] - 2031) < 1, summary["mean_contact_force"]
assert summary["contact_fraction"] == 1
assert abs(summary["sync_phase_lag_deg"] - 42.7) < 0.05
assert not summary["stable"]
assert abs(summary["max_multiplier"] - 1.01251) < 5e-6, summary["max_multiplier"]
leading = mu[np.argsort(-abs(mu))[:2]]
assert np.allclose(sorted(leading.imag), [-0.00682, 0.00682], atol=5e-6), leading  # a pair
assert np.allclose(leading.real, 1.01248, atol=5e-6), leading
assert abs(summary["growth_rate"] - 1.98) < 0.005
# the other multipliers: 0.566 and 0.224 in modulus, the rest near 0
others = np.sort(abs(mu[~trivial]))[::-1][2:]
assert abs(others[0] - 0.566) < 5e-4 and abs(others[2] - 0.224) < 5e-4, others
assert len(others) == 8 and np.all(others[4:] < 1e-6), others  # four near 0

# %%
# Left: the multipliers against the unit circle, with the leading pair magnified. Right:
# one period of the orbit, the rotor centre in the rotating frame ``z_r exp(-i Omega t)``
# (the rotor and the bearing in units of c_r).
t, states, fc = one_period(check.orbit)
rotor, bearing = bearing_tracks(check.orbit.system.case, states)
omega = 2 * np.pi / summary["period"]
c_r = 5e-4  # Table 1's radial clearance
spin = np.exp(-1j * omega * t)
z_r = (rotor[:, 0] + 1j * rotor[:, 1]) * spin / c_r
z_b = (bearing[:, 0] + 1j * bearing[:, 1]) * spin / c_r

fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(12, 4))
phi = np.linspace(0, 2 * np.pi, 400)
for ax in (ax1, ax2):
    ax.plot(np.cos(phi), np.sin(phi), "k", lw=0.8)
    ax.plot(mu[~trivial].real, mu[~trivial].imag, "o", color="C3")
    ax.set(xlabel="Re $\\mu$", ylabel="Im $\\mu$", aspect="equal")
ax1.set_title(f"Floquet multipliers, max $|\\mu|$ = {summary['max_multiplier']:.5f}")
ax2.set(xlim=(0.99, 1.02), ylim=(-0.015, 0.015), title="the leading pair")
ax3.plot(np.cos(phi), np.sin(phi), "k--", lw=0.8, label="clearance $c_r$")
ax3.plot(z_r.real, z_r.imag, label="rotor")
ax3.plot(z_b.real, z_b.imag, label="bearing")
ax3.set(xlabel="u / $c_r$", ylabel="v / $c_r$", aspect="equal", xlim=(-1.2, 1.2), ylim=(-1.2, 1.2),
        title=f"one period, mean contact force {summary['mean_contact_force']:.0f} N")
ax3.legend(fontsize=8)
fig.tight_layout()
plt.show()
