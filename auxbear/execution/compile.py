"""The kernel's one-time compilation, measured and announced.

Numba compiles the integrators on their first call and caches the machine code
(``auxbear.kernel`` keys the cache directory by the kernel's sources), so a fresh install
pays once (docs/getting-started.md). Before a run's first trajectory, ``ensure_compiled`` compiles
every integrator and the orbit check's flow at once if the cache does not have them yet,
saying so while it happens, and leaves a marker in the cache directory with the measured
time; a rotor description's multi-station kernels and flow are compiled (and marked) the
first time one runs. Later runs, in any process, find the marker and go
straight on (they load the cache: well under a second).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from auxbear.execution.progress import SILENT, Progress

MARKER = "compiled.json"
STATION_MARKER = "compiled-stations.json"  # a rotor description's kernels, compiled apart
# Numba's cache index of each kernel ensure_compiled compiles: module.function
KERNELS = {
    MARKER: ("rk4.integrate_rk4", "adaptive.integrate_adaptive", "flow.propagate_columns"),
    STATION_MARKER: ("rk4.rk4_run", "adaptive.adaptive_run", "flow.propagate_columns"),
}


def cache_dir() -> Path:
    import auxbear.kernel  # noqa: F401  (sets NUMBA_CACHE_DIR)

    return Path(os.environ["NUMBA_CACHE_DIR"])


def compiled_info(marker: str = MARKER) -> dict | None:
    """What the compile of this install measured, or None if it has not happened."""
    try:
        return json.loads((cache_dir() / marker).read_text())
    except (OSError, ValueError):
        return None


def _orbit_flow(case) -> None:
    import numpy as np

    from auxbear.attractors.kernel_model import kernel_model
    from auxbear.kernel.flow import N_FLOW_STATS, propagate_columns

    model = kernel_model(case)
    Y = case.y0[None, :].copy()
    stats = np.zeros((1, len(model.bearings), N_FLOW_STATS))
    propagate_columns(model.kernel, Y, 0.0, 1e-7, 2, model.ctrl, stats)


def _marker(case) -> str:
    """The marker of the kernels ``case`` runs on: a rotor description's multi-station ones,
    or the paper rotor's."""
    return STATION_MARKER if case.stations is not None else MARKER


def _in_cache(marker: str) -> bool:
    """Whether Numba's cache holds every kernel of ``marker`` (compiled by any path)."""
    return all(any(cache_dir().glob(f"*/{name}-*.nbi")) for name in KERNELS[marker])


def compile_state(case) -> dict:
    """What the kernels ``case`` runs on need before its first trajectory (``auxbear
    check``): whether they are compiled, what their compile measured, where the cache is and
    whether this process may write there (a read-only cache compiles in every process)."""
    marker = _marker(case)
    info = compiled_info(marker)
    folder = cache_dir()
    probe = folder
    while not probe.exists() and probe != probe.parent:  # made on the first compile
        probe = probe.parent
    return {"compiled": info is not None or _in_cache(marker), "measured": info,
            "cache_dir": str(folder), "cache_writable": os.access(probe, os.W_OK),
            "kernels": "rotor description" if case.stations is not None else "paper rotor"}  # fmt: skip


def ensure_compiled(case, progress: Progress = SILENT) -> float:
    """Compile (or load) every integrator, using ``case`` for argument types. Returns the
    seconds spent; announces a compile through ``progress.note``."""
    from auxbear.execution.executors import short_case
    from auxbear.execution.simulate import integrate

    marker = _marker(case)
    if compiled_info(marker) is not None:
        return 0.0
    # Kernels some other path compiled (a test, a worker) are in Numba's cache without the
    # marker: load them quietly and write it.
    cached = _in_cache(marker)
    announce = SILENT if cached else progress
    announce.note(
        "compiling the integration kernels (once per install; about 30 s on one core) ..."
    )
    t0 = time.perf_counter()
    seconds = {}
    for method in ("rk4", "auto"):
        integrate(short_case(case, method=method))
        seconds[method] = time.perf_counter() - t0 - sum(seconds.values())
    _orbit_flow(case)  # the periodic-orbit map that checks every rub (attractors)
    seconds["orbit flow"] = time.perf_counter() - t0 - sum(seconds.values())
    total = time.perf_counter() - t0
    announce.note(f"compiled in {total:.1f} s; later runs load them from {cache_dir()}")
    try:
        cache_dir().mkdir(parents=True, exist_ok=True)
        record = {"seconds": seconds, "total": total, "from_cache": cached}
        (cache_dir() / marker).write_text(json.dumps(record))
    except OSError:  # a read-only install still runs; it just announces again next time
        pass
    return total
