"""
A small basin map over eq. 15's disturbance
============================================

:func:`auxbear.run_map <auxbear.api.run_map>` over beta (every 45 deg, so that the paper's beta = +135 deg of
Figure 4 and -135 deg of Figure 3 are grid points) and four incidence speeds V: 32 cells of
the default map base (Table 1, the fast path, t_end 0.2 s, asymptotic horizon), every cell
simulated (``refine=0``). :doc:`/guide/paper-figures` describes the 72 x 10 map this is a
coarse sample of: rubbing needs V >= 0.2 m/s and incidence angles between about -5 and
165 deg; at 0.2 s those rubs look persistent, but every one is a ``transient_rub`` whose
rotor recovers by itself, so at the asymptotic horizon nothing is trapped.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

import auxbear

beta = np.arange(-180.0, 180.0, 45.0)
V = np.array([0.1, 0.2, 0.3, 0.5])
m = auxbear.run_map({"initial.beta_deg": beta, "initial.V": V}, refine=0, workers=1)
print(m)
print("class at the horizon, rows beta, columns V:")
print(m.classes)
print("destination fractions:", {k: round(f, 3) for k, (f, _) in m.destination_fractions.items() if f})

# %%
# Checks against the statements of :doc:`/guide/paper-figures` ("Basin of attraction").
classes = m.classes  # (beta, V)
assert m.simulated.all() and classes.shape == (8, 4)
rub = classes == "transient_rub"
assert not rub[:, V < 0.2].any(), "rubbing needs V >= 0.2 m/s"
assert rub.any() and (classes == "recovered").any() and (classes == "no_contact").any()
assert np.all((beta[rub.any(axis=1)] >= -5) & (beta[rub.any(axis=1)] <= 165))
assert not (classes == "persistent_rub").any(), "no rub is an attractor"
assert set(np.unique(m.destination)) <= {"recovered", "no_contact"}, "every rub ends"
i135, i_135, i03 = list(beta).index(135), list(beta).index(-135), list(V).index(0.3)
assert classes[i135, i03] == "transient_rub", "Figure 4: inside the rub region"
assert classes[i_135, i03] == "recovered", "Figure 3: deep in the recovering basin"
rub_end = m.grids["rub_end_time"][rub]
assert np.all((rub_end > 2.0) & (rub_end < 3.0)), rub_end  # 2.12 to 2.92 s on the 72 x 10 map

# %%
# The class at the asymptotic horizon (left) and when each transient rub ends (right).
names = ["no_contact", "recovered", "transient_rub"]
colors = ["0.85", "C0", "C3"]
codes = np.vectorize(names.index)(classes)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
ax1.imshow(codes, origin="lower", aspect="auto", cmap=ListedColormap(colors), vmin=-0.5, vmax=2.5)
for color, name in zip(colors, names, strict=True):
    ax1.plot([], [], "s", color=color, label=name)
ax1.legend(fontsize=8, loc="upper left")
ax1.set_title("class at the asymptotic horizon")
ends = np.where(rub, m.grids["rub_end_time"], np.nan)
image = ax2.imshow(ends, origin="lower", aspect="auto", cmap="viridis")
fig.colorbar(image, ax=ax2, label="rub_end_time [s]")
ax2.set_title("when each transient rub ends")
for ax in (ax1, ax2):
    ax.set(xticks=range(len(V)), xticklabels=[f"{v:g}" for v in V], xlabel="V [m/s]",
           yticks=range(len(beta)), yticklabels=[f"{b:g}" for b in beta], ylabel="beta [deg]")
fig.tight_layout()
plt.show()
