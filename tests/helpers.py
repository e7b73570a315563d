"""Test helpers: building cases from small YAML snippets, simulating them, and running
auxbear in a subprocess until it has saved work."""

import subprocess
import sys
import textwrap
import time

import numpy as np

from auxbear.execution.simulate import simulate
from auxbear.study import load_study_text


def study_text(
    body: str,
    t_end: float = 0.01,
    dt: float = 2e-6,
    save_every: int = 1,
    final_window: float | None = None,
) -> str:
    final_window = final_window or min(0.05, t_end / 2)
    window = f"metrics: {{final_window: {final_window}}}\n"
    return (
        "name: test\n"
        f"integration: {{method: rk4, dt: {dt}, t_end: {t_end}, save_every: {save_every}}}\n"
        + window
        + textwrap.dedent(body)
    )


def cases_from(body: str, **kw):
    return load_study_text(study_text(body, **kw), "<test>").cases()


def run_one(body: str, **kw):
    (case,) = cases_from(body, **kw)
    return case, simulate(case)


def complex_xy(a: np.ndarray) -> np.ndarray:
    return a[:, 0] + 1j * a[:, 1]


# The keys `auxbear show --json` must give every object (issue: core, and maps).
SHOW_JSON_KEYS = (
    "case",
    "outcome",
    "peak_contact_force",
    "final_mean_contact_force",
    "final_contact_fraction",
    "sync_amplitude",
    "sync_phase_lag_deg",
    "max_bearing_deflection_cr",
    "last_contact_time",
    "parameters",
)


def start_until_saved(args, env, parts_dir, timeout=60.0) -> subprocess.Popen:
    """Start ``python -m auxbear *args`` and return once its first batch is saved in
    ``parts_dir`` (the run is then mid-way: something to kill or interrupt)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "auxbear", *map(str, args)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + timeout
    while not list(parts_dir.glob("batch-*.h5")) and time.time() < deadline:
        time.sleep(0.02)
    return proc


def forget_orbits() -> None:
    """Empty this process's orbit and manifold caches (``attractors.orbit_cache``,
    ``attractors.manifold``): a test then meets its orbits anew."""
    from auxbear.attractors import manifold, orbit_cache

    manifold._CACHE.clear()
    orbit_cache._CACHE.clear()
