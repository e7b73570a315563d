"""The benchmark runs end to end and reports its ratio (no timing is asserted)."""

import re

from auxbear.bench import main


def test_bench_prints_matched_accuracy_table(capsys):
    main(t_end=0.03, repeats=1)
    out = capsys.readouterr().out
    assert "Numba RK4 dt=2us" in out and "scipy DOP853 rtol=" in out
    ratio = re.search(r"wall-time ratio: ([0-9.]+)", out)
    assert ratio and float(ratio.group(1)) > 0
    # scipy's row was chosen at matched accuracy: its 20 ms error is no worse than RK4's
    errors = {
        row.split()[0] + row.split()[1]: float(row.split()[-6])
        for row in out.splitlines()
        if row.startswith(("Numba", "scipy DOP853 rtol"))
    }
    assert errors["scipyDOP853"] <= errors["NumbaRK4"]
