"""``python -m benchmarks.versus COMMIT``: this checkout against an earlier commit, side by
side in one run (these machines are shared and noisy: only ratios within one run mean
anything).

The earlier commit is checked out into a temporary git worktree. Each round runs the same
workload once in each tree, in a fresh process per tree and round (with a warm Numba cache:
a first untimed round compiles), alternating which goes first; the best of the rounds is
kept. The workload: Figure 4 (rubbing) and Figure 3 (recovering) at RK4 2 us and ``auto``
(rtol 1e-6, sampling 2e-5 s), t_end 0.2 s, each trajectory's kernel time only.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

WORKLOAD = r"""
import json, sys, time
try:
    from auxbear.execution.simulate import integrate
except ImportError:  # before the package layout of issue 14
    from auxbear.simulate import integrate
from auxbear.study import load_study_text

def case(beta, method, dt):
    text = (f"name: b\nintegration: {{method: {method}, dt: {dt}, t_end: 0.2, save_every: 1000, "
            "horizon: t_end}\ncases:\n  - name: c\n    initial: {V: 0.3, beta_deg: %s}\n" % beta)
    return load_study_text(text, "bench").cases()[0]

rows = {}
for name, beta in (("Figure 4", 135), ("Figure 3", -135)):
    for method, dt in (("rk4", 2e-6), ("auto", 2e-5)):
        c = case(beta, method, dt)
        integrate(c)
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter(); integrate(c); best = min(best, time.perf_counter() - t0)
        rows[f"{name}, {method}"] = best
print(json.dumps(rows))
"""


def run_in(tree: Path, python: str) -> dict:
    proc = subprocess.run(
        [python, "-c", WORKLOAD], cwd=tree, capture_output=True, text=True,
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"},
    )  # fmt: skip
    if proc.returncode != 0:
        raise SystemExit(f"workload failed in {tree}:\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.versus", description=__doc__)
    parser.add_argument("commit", help="the earlier commit (any git revision)")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    here = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory(prefix="auxbear-versus-") as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "worktree", "add", "--detach", str(old), args.commit], cwd=here,
                       check=True, capture_output=True)  # fmt: skip
        try:
            trees = {"old": old, "new": here}
            for tree in trees.values():
                run_in(tree, sys.executable)  # compile into each tree's cache
            best: dict[str, dict] = {"old": {}, "new": {}}
            for r in range(args.rounds):
                order = ("old", "new") if r % 2 == 0 else ("new", "old")
                for label in order:
                    for key, value in run_in(trees[label], sys.executable).items():
                        best[label][key] = min(best[label].get(key, value), value)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=here,
                           capture_output=True)  # fmt: skip
    print(f"{'trajectory (kernel only, best of rounds)':40s} {args.commit[:10]:>12s} "
          f"{'this tree':>12s} {'new / old':>10s}")  # fmt: skip
    for key in best["old"]:
        o, n = best["old"][key], best["new"][key]
        print(f"{key:40s} {o:12.4f} {n:12.4f} {n / o:10.3f}")


if __name__ == "__main__":
    main()
