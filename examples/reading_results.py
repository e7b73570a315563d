"""Reading results: the same run file through auxbear, h5py and xarray.

Runs Figure 3's study (studies/paper-fig3.yaml: recovery, RK4 as the paper's figures use)
to fig3.h5 unless a file is given, then reads it three ways and checks one number, the
peak contact force, from the stored history against the stored metric.
Run: python examples/reading_results.py [results.h5]
"""

import sys
from pathlib import Path

import h5py
import xarray as xr

import auxbear

if len(sys.argv) > 1:
    path = Path(sys.argv[1])
else:
    study = Path(__file__).resolve().parent.parent / "studies" / "paper-fig3.yaml"
    path = Path("fig3.h5")
    auxbear.run(study, output=path, force=True)

# 1. auxbear's own reader
results = auxbear.open_results(path)
print(results, "written by auxbear", results.attrs["auxbear_version"], results.attrs["git_commit"])
case = results.cases[0]
print(
    f"{case.name}: {case.metrics['outcome']}, integration {case.integration['method']} "
    f"dt {case.integration['dt']:g} s"
)

# 2. h5py: groups, datasets and attributes, units on each
with h5py.File(path) as f:
    g = f["cases"][case.name]
    force = g["contact_force"][()]
    print(
        f"h5py: contact_force {force.shape} [{g['contact_force'].attrs['units']}], "
        f"format_version {f.attrs['format_version']}"
    )

# 3. xarray: one case group as a Dataset, or the whole run
one = xr.open_dataset(path, engine="h5netcdf", group=f"cases/{case.name}")
run = results.to_xarray()
peak_saved = float(run.contact_force.sel(case=case.name).max())
print(
    f"xarray: rotor over t {one.rotor.dims}; peak of the saved history {peak_saved:.1f} N, "
    f"metric (every step) {case.metrics['peak_contact_force']:.1f} N"
)
