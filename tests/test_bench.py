"""The benchmark runs end to end and reports its rows (no timing is asserted: only that the
rows chosen "at matched accuracy" are matched)."""

import re

from benchmarks import bench


def test_trajectory_rows_are_at_matched_accuracy(capsys):
    bench.main(t_end=0.03, parts=("trajectories",))
    out = capsys.readouterr().out
    rows = [r for r in out.splitlines() if r.startswith("Figure 4")]
    names = " ".join(rows)
    assert "RK4, dt 2 us" in names and "Dormand-Prince 5(4)" in names and "scipy DOP853" in names
    errors = {}
    for row in rows:
        m = re.search(r"\s(\d\.\de[-+]\d\d) m\s", row)
        if m:
            errors[row[:80]] = float(m.group(1))
    rk4 = next(v for k, v in errors.items() if "RK4" in k)
    matched = [v for k, v in errors.items() if "matched" in k or "scipy" in k or "CyRK" in k]
    assert matched and all(v <= rk4 for v in matched)
