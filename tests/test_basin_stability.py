"""Monte Carlo basin stability: the sequential Clopper-Pearson procedure's coverage on a
synthetic classifier with a known fraction, and the real pipeline (auxbear map --sample):
reproducible across worker counts, samples from a file, fractions along a parameter."""

from __future__ import annotations

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from auxbear.analysis.basin_stability import Estimate, clopper_pearson, sequential
from auxbear.analysis.classify import CLASS_CODES, CLASSES
from auxbear.errors import StudyError
from auxbear.execution.montecarlo import parse_distribution


def test_clopper_pearson_is_scipys_exact_interval():
    from scipy.stats import binomtest

    for k, n in ((0, 10), (3, 10), (10, 10), (17, 250), (249, 250)):
        ci = binomtest(k, n).proportion_ci(confidence_level=0.9, method="exact")
        assert clopper_pearson(k, n, 0.9) == pytest.approx((ci.low, ci.high), abs=1e-12)


def test_clopper_pearson_closed_forms():
    # k = 0: upper bound 1 - (alpha/2)^(1/n); k = n: lower bound (alpha/2)^(1/n)
    lo, hi = clopper_pearson(0, 50, 0.95)
    assert lo == 0 and hi == pytest.approx(1 - 0.025 ** (1 / 50))
    lo, hi = clopper_pearson(50, 50, 0.95)
    assert hi == 1 and lo == pytest.approx(0.025 ** (1 / 50))


@pytest.mark.parametrize("p,precision", [(0.3, 0.05), (0.05, 0.02), (0.6, None)])
def test_sequential_intervals_cover_at_their_stated_rate(p, precision):
    """A synthetic classifier: class 1 with probability p. Over 1000 independent runs of
    the whole procedure (batches of 64, stopping at the precision), the 95 % interval must
    hold p in at least 95 % of them, allowing for the 1000 runs' own binomial error (3
    standard errors)."""
    rng = np.random.default_rng(7)
    runs, hits, widths = 1000, 0, []
    for _ in range(runs):
        draws = rng.random(4000)
        codes, est, _ = sequential(lambda idx, d=draws: (d[idx] < p).astype(int), 4000 if precision else 300,
                                   2, 0.95, precision)  # fmt: skip
        lo, hi = est.intervals()[1]
        hits += lo <= p <= hi
        widths.append(est.half_width())
    coverage = hits / runs
    assert coverage >= 0.95 - 3 * np.sqrt(0.95 * 0.05 / runs)
    if precision:
        assert max(widths) <= precision  # it stopped because it reached it


def test_sequential_reuses_resumed_codes_in_order():
    calls = []

    def classify(idx):
        calls.append(idx.tolist())
        return np.ones(len(idx), dtype=int)

    known = np.zeros(70, dtype=int)
    codes, est, reason = sequential(classify, 128, 2, batch=64, done=known)
    assert codes[:70].tolist() == [0] * 70 and codes[70:].tolist() == [1] * 58
    assert calls == [list(range(70, 128))]
    assert est.counts.tolist() == [70, 58] and reason == "all samples"


def test_estimate_group_is_the_union():
    est = Estimate(np.array([10, 30, 0, 60]), 100, 0.95)
    f, lo, hi = est.group([0, 1])
    assert f == 0.4 and (lo, hi) == clopper_pearson(40, 100, 0.95)


def test_distribution_parsing_errors():
    assert parse_distribution("initial.V=uniform:0.1:0.5").b == 0.5
    for bad in ("initial.V=uniform:0.5:0.1", "initial.V=normal:0.3:0", "initial.V=beta:1:2",
                "initial.V", "initial.V=uniform:a:b"):  # fmt: skip
        with pytest.raises(StudyError):
            parse_distribution(bad)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "auxbear", *args], capture_output=True, text=True)


SHORT = ["--t-end", "0.06"]
DISTS = ["--dist", "initial.beta_deg=uniform:-180:180", "--dist", "initial.V=uniform:0.05:0.5"]


def test_sample_map_is_the_same_on_one_and_two_workers(tmp_path):
    outs = []
    for j in ("1", "2"):
        out = tmp_path / f"s{j}.h5"
        proc = run_cli("map", "--sample", "70", *DISTS, *SHORT, "-j", j, "-q", "-o", str(out))
        assert proc.returncode == 0, proc.stderr
        outs.append(out)
    with h5py.File(outs[0]) as a, h5py.File(outs[1]) as b:
        for key in ("class", "initial.V", "initial.beta_deg", "peak_contact_force"):
            assert np.array_equal(a["samples"][key][()], b["samples"][key][()], equal_nan=True)
        assert np.array_equal(a["basin_stability"]["count"][()], b["basin_stability"]["count"][()])
        n = int(a["basin_stability"]["n"][0])
        counts = np.bincount(a["samples"]["class"][()], minlength=len(CLASSES))
        assert n == 70 and a["basin_stability"]["count"][0].tolist() == counts.tolist()
        lo, hi = a["basin_stability"]["ci_low"][0], a["basin_stability"]["ci_high"][0]
        k = CLASS_CODES["recovered"]
        assert (lo[k], hi[k]) == pytest.approx(clopper_pearson(counts[k], 70, 0.95))
        # the samples are those of the seeded generator, in order
        rng = np.random.default_rng(1)
        beta = rng.uniform(-180, 180, 70)
        assert np.array_equal(a["samples"]["initial.beta_deg"][()], beta)
        assert json.loads(a.attrs["sampling"])["seed"] == 1
    proc = run_cli("show", str(outs[0]), "--json")
    summary = json.loads(proc.stdout)
    assert summary["steps"][0]["n"] == 70 and summary["file_kind"] == "sample"


def test_samples_from_a_file_and_along_a_parameter(tmp_path):
    table = tmp_path / "shocks.csv"
    table.write_text("initial.beta_deg,initial.V\n135,0.3\n-135,0.3\n0,0.05\n")
    out = tmp_path / "file.h5"
    proc = run_cli("map", "--samples-file", str(table), *SHORT, "-j", "2", "-q",
                   "--over", "mount.damping=2500:17500:2", "-o", str(out))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out) as h5:
        s, b = h5["samples"], h5["basin_stability"]
        assert s["step"][()].tolist() == [0, 0, 0, 1, 1, 1]
        assert s["initial.V"][()].tolist() == [0.3, 0.3, 0.05] * 2
        assert b["mount.damping"][()].tolist() == [2500.0, 17500.0]
        assert b["n"][()].tolist() == [3, 3]
        classes = s["class"][()]
    # Figure 3's beta = -135 deg recovers; Figure 6a: c_b = 17500 from the start recovers
    assert classes[1] == CLASS_CODES["recovered"]
    assert classes[3] in (CLASS_CODES["recovered"], CLASS_CODES["no_contact"])


def test_sample_errors_are_one_line_and_write_nothing(tmp_path):
    out = tmp_path / "bad.h5"
    cases = [
        ["--sample", "10"],
        ["--sample", "10", "--dist", "initial.V=uniform:0.1:0.5", "--precision", "0.7"],
        ["--sample", "10", "--dist", "mount.damping=normal:100:5000"],  # negative dampings
        ["--sample", "10", "--dist", "initial.V=uniform:0.1:0.5", "--beta-range", "0:10:2"],
        ["--samples-file", str(tmp_path / "missing.csv")],
        ["--sample", "10", "--dist", "initial.V=uniform:0.1:0.5", "--success", "fine"],
    ]
    for args in cases:
        proc = run_cli("map", *args, "-o", str(out), "-q")
        assert proc.returncode == 2, (args, proc.stderr)
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert not out.exists()


def test_python_api_sample_and_its_xarray(tmp_path):
    import auxbear

    out = tmp_path / "api.h5"
    r = auxbear.run_sample(
        {"initial.beta_deg": "uniform:-180:180", "initial.V": "uniform:0.05:0.5"},
        40, output=out, workers=2, t_end=0.06,
    )  # fmt: skip
    assert isinstance(r, auxbear.SampleResults) and r.n.tolist() == [40]
    with h5py.File(out) as h5:
        counts = h5["basin_stability"]["count"][0]
    ok = sum(counts[CLASS_CODES[c]] for c in ("no_contact", "recovered"))
    assert r.success[0][0] == ok / 40
    ds = r.to_xarray()
    assert float(ds["fraction"].sel(class_name="recovered")[0]) == r.fraction["recovered"][0]
    assert (ds["sample_class"].values == r.samples["class"]).all()


def test_structure_command_on_a_map(tmp_path):
    import auxbear

    out = tmp_path / "m.h5"
    auxbear.run_map({"initial.beta_deg": np.arange(-180, 180, 20.0), "initial.V": [0.1, 0.2, 0.3, 0.4, 0.5]},
                    output=out, workers=2, refine=0, t_end=0.06)  # fmt: skip
    proc = run_cli("structure", str(out), "--json", "--box", "2")
    assert proc.returncode == 0, proc.stderr
    s = json.loads(proc.stdout)
    from auxbear.analysis.basin_structure import basin_entropy

    with h5py.File(out) as h5:
        e = basin_entropy(h5["map"]["class"][()], 2)
        n_cells = h5["map"]["class"].size
    assert s["basin_entropy"]["S_b"] == pytest.approx(e.S_b)
    assert s["recovered_within"]["cells"] == n_cells  # a full grid: every cell counts
    assert run_cli("structure", str(out), "--box", "40").returncode == 2
