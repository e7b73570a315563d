"""A custom basin map: mount damping against the angle of incidence, at V = 0.3 m/s.

Where does the rotor end up, and how does damping in the auxiliary bearing's mount change
it? The map refines only where neighbouring classes disagree. Writes custom-map.h5 and
custom-map.png in the working folder. Run: python examples/custom_map.py
"""

import numpy as np

import auxbear
from auxbear.report.basin import basin_figure

result = auxbear.run_map(
    {
        "initial.beta_deg": np.arange(-180.0, 180.0, 30.0),
        "mount.damping": [2500.0, 10000.0, 20000.0],
    },
    output="custom-map.h5",
    force=True,
    refine=1,
)
print(result)
for name, (fraction, stderr) in result.fractions.items():
    if fraction:
        print(f"  at t_end  {name:15s} {fraction:6.3f} +- {stderr:.3f}")
for name, (fraction, stderr) in result.destination_fractions.items():
    if fraction:
        print(f"  ends up   {name:15s} {fraction:6.3f} +- {stderr:.3f}")
ds = result.to_xarray()
by_damping = (ds["destination"] == "recovered").mean("initial.beta_deg")
for damping, share in zip(ds["mount.damping"].values, by_damping.values, strict=True):
    print(f"mount damping {damping:7.0f} N s/m: {share:.2f} of launches recover")
print(f"wrote {basin_figure('custom-map.h5', 'custom-map.png', 'damping x beta')}")
