"""``python -m benchmarks.manifold_samples``: how many samples an unstable orbit's manifold
needs, and where they start. Every transient rub of the default 72 x 10 map (all 720 cells
at t_end = 0.2 s, the built-in base) is followed on by itself (brute force), and its
destination and rub end are then predicted from manifolds of N_PHASES samples started
EPSILON state scales from the orbit, for each pair below. Prints, per pair, how many cells
the manifold predicts, how many destinations differ from brute force, the rub ends' largest,
95th-percentile and median error, and the build's cost (the samples' own integration, one
process). The defaults in ``attractors.manifold`` are the cheapest pair measured whose
largest error is below 0.2 s (docs/guide/attractors.md, Classes at a horizon). About 3 minutes on 2 cores.
"""

from __future__ import annotations

import multiprocessing
import time

import numpy as np

PAIRS = ((8, 0.01), (12, 0.01), (12, 0.03), (16, 0.03), (16, 0.05), (20, 0.03), (24, 0.01))


def _cell(idx):
    """One cell's case and orbit check, and brute force's end, if it is a transient rub."""
    from auxbear.attractors.asymptotic import check_orbit, follow
    from auxbear.execution.simulate import integrate

    case = _grid().case_at(idx)
    result = integrate(case)
    if result.metrics["outcome"] != "persistent_rub":
        return None
    check = check_orbit(case, result)
    if not check.found or check.orbit.floquet.stable:
        return None
    return idx, follow(case, check.start, check.orbit.t0)


def _grid():
    from auxbear.execution.mapping import MapGrid, base_study
    from auxbear.execution.maps import Axis

    axes = [Axis("initial.beta_deg", tuple(np.linspace(-180, 175, 72))),
            Axis("initial.V", tuple(np.linspace(0.05, 0.5, 10)))]  # fmt: skip
    return MapGrid(base_study(None), None, axes, False)


def main() -> None:
    from auxbear.attractors import manifold, orbit_cache
    from auxbear.attractors.asymptotic import check_orbit, follow_each
    from auxbear.execution.simulate import integrate

    t0 = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(2) as pool:
        brute = [r for r in pool.map(_cell, list(np.ndindex(72, 10))) if r is not None]
    grid = _grid()
    rubs = []
    for idx, end in brute:
        case = grid.case_at(idx)
        rubs.append((case, check_orbit(case, integrate(case)), end))
    print(f"{len(rubs)} transient rubs, brute force {time.perf_counter() - t0:.0f} s (2 processes)")
    print(f"{'N':>3s} {'eps':>5s} {'predicted':>10s} {'dest. differ':>12s} {'max [s]':>8s} "
          f"{'p95 [s]':>8s} {'median [s]':>10s} {'build [s]':>9s}")  # fmt: skip
    for n, eps in PAIRS:
        manifold.N_PHASES, manifold.EPSILON = n, eps
        manifold._CACHE.clear()
        orbit_cache._CACHE.clear()
        errors, predicted, differ = [], 0, 0
        t0 = time.perf_counter()
        for case, check, (dest, after, _) in rubs:
            guess = manifold.predict(case, check, follow_each)
            if guess is None:
                continue
            predicted += 1
            if guess[0] != dest:
                differ += 1
            elif dest == "recovered":
                errors.append(abs(guess[1] - after))
        e = np.array(errors or [np.nan])
        print(f"{n:3d} {eps:5.2f} {predicted:4d} / {len(rubs):3d} {differ:12d} {e.max():8.3f} "
              f"{np.percentile(e, 95):8.3f} {np.median(e):10.4f} {time.perf_counter() - t0:9.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
