"""Quick start: a study from Python, run in memory, read as a table and as xarray.

Two disturbances of the paper's rotor (Table 1, eq. 15): V = 0.1 m/s falls back into
levitation; V = 0.3 m/s at beta = 135 deg is Figure 4's forward rub, which the default
asymptotic horizon follows until the rotor leaves it. Run: python examples/quick_start.py
"""

import auxbear

study = auxbear.load_study(
    {
        "name": "quick-start",
        "integration": {"t_end": 0.2},  # no method named: the fast validated path (auto)
        "cases": [{"name": "fig4", "initial": {"V": 0.3, "beta_deg": 135}}],
        "sweep": {"initial.V": [0.1, 0.3]},
    }
)
results = auxbear.run(study)  # every core; output="quick-start.h5" would keep a file

for case in results:
    m = case.metrics
    print(
        f"{case.name:12s} {m['outcome']:14s} peak contact force {m['peak_contact_force']:7.0f} N"
        f"   at t_end: {m['outcome_at_t_end']:15s} rub ends at {m['rub_end_time']:.3f} s"
    )

ds = results.to_xarray()
print(f"method as run: {results.cases[0].integration['method']}")
print(f"largest rotor excursion {abs(ds.rotor).max().item() * 1e3:.3f} mm over {ds.time.size} rows")
