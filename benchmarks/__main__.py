"""``python -m benchmarks [--what PART] [--t-end S]`` (``make bench``; ``make bench
WHAT=attractors``): every row measured side by side in this run."""

import argparse

from benchmarks import bench

PARTS = (
    "trajectories", "rhs", "maps", "attractors", "start-up", "memory", "runners", "scale",
    "rotors", "rotors-adaptive", "worker-memory", "map-cost", "rotor-orbits", "cold-compile",
    "controllers", "drops", "one-model", "all",
)  # fmt: skip

parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
parser.add_argument(
    "--what",
    choices=PARTS,
    default="all",
    help=(
        "one part; 'all' runs every part but runners (pool vs Dask), scale (10^6 maps) and "
        "worker-memory (10^5 to 10^7 maps), map-cost (maps against plain RK4) and "
        "rotor-orbits (orbit checks against trajectories on each rotor), cold-compile "
        "(the first run's compile on a fresh cache) and controllers (a 6-state transfer "
        "function against the PID, a 10 kHz digital controller against the continuous one) "
        "and drops (a drop to rest and an hour's coast-down, simulated seconds per wall second) "
        "and one-model (the paper kernel against the one-station description)"
    ),
)
parser.add_argument("--t-end", type=float, default=0.2, help="simulated time per trajectory [s]")
args = parser.parse_args()
if args.what == "runners":
    bench.runner_overhead()
elif args.what == "scale":
    from benchmarks.scale import scale

    scale()
elif args.what == "rotors":
    from benchmarks.rotors import rotors

    rotors()
elif args.what == "map-cost":
    from benchmarks.map_cost import map_cost

    map_cost()
elif args.what == "cold-compile":
    from benchmarks.cold_compile import cold_compile

    cold_compile()
elif args.what == "rotor-orbits":
    from benchmarks.rotor_orbits import rotor_orbits

    rotor_orbits()
elif args.what == "controllers":
    from benchmarks.controllers import controllers

    controllers()
elif args.what == "one-model":
    from benchmarks.one_model import one_model

    one_model()
elif args.what == "drops":
    from benchmarks.drops import drops

    drops()
elif args.what == "rotors-adaptive":
    from benchmarks.rotors_adaptive import rotors_adaptive

    rotors_adaptive()
elif args.what == "worker-memory":
    from benchmarks.worker_memory import worker_memory

    worker_memory()
elif args.what == "all":
    bench.main(args.t_end)
else:
    bench.main(args.t_end, parts=(args.what,))
