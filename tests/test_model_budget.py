"""The rotor model in the budget (issue #26): a description's size (nodes, DOF, reduced
coordinates, memory, time) estimated from the description before anything is assembled and
refused in one line above the machine's limit; long shafts assembled sparse and reduced with
a sparse eigensolver, to the dense path's reduced model."""

from __future__ import annotations

import collections
import re
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.linalg import eigh
from typer.testing import CliRunner

import auxbear.machine as machine
from auxbear.cli import app
from auxbear.errors import StudyError
from auxbear.execution import budget
from auxbear.rotors import assembly, model
from auxbear.rotors import model_size as sizing
from auxbear.rotors.description import RotorSystem
from auxbear.rotors.linearised import modes
from auxbear.rotors.resolve import build_rotor_system
from auxbear.study import load_study_text

ROOT = Path(__file__).resolve().parents[1]
SYSTEM = ROOT / "studies/systems/flexible-shaft.yaml"
GIB = 2**30
MACHINE_24GB = 22 * GIB  # memory available on the 24 GB machine, nothing else running


def flexible(elements: int = 8, section: int = 1, **reduction) -> dict:
    d = yaml.safe_load(SYSTEM.read_text())
    d["rotor"]["sections"][section]["elements"] = elements
    if reduction:
        d["rotor"]["reduction"] = {"modal_damping": 0.005, **reduction}
    return d


@pytest.fixture
def on_24gb(monkeypatch):
    monkeypatch.setattr(machine, "available_memory", lambda: MACHINE_24GB)
    monkeypatch.setattr(sizing, "_ACCEPTED", set())


@pytest.fixture
def fresh(monkeypatch):
    """No model, shaft or reduction kept from another test."""
    monkeypatch.setattr(model, "_SHARED", collections.OrderedDict())
    model._cached.cache_clear()


def both_paths(monkeypatch, system: RotorSystem):
    """The model of ``system`` built dense and built sparse."""
    out = []
    for dense_max in (10**9, 0):
        monkeypatch.setattr(assembly, "DENSE_MAX_DOF", dense_max)
        monkeypatch.setattr(model, "_SHARED", collections.OrderedDict())
        out.append(model._station_model(system))
    assert not out[0].physical.sparse and out[1].physical.sparse
    return out


def ritz(m):
    return np.sqrt(np.clip(eigh(m.K, m.M, eigvals_only=True), 0.0, None))


def test_sparse_assembly_is_the_dense_one():
    system = RotorSystem.model_validate(flexible(40))
    dense, sparse = assembly._shaft(system, False), assembly._shaft(system, True)
    assert sparse.sparse and not dense.sparse
    np.testing.assert_array_equal(dense.nodes, sparse.nodes)
    for a, b in ((dense.M, sparse.M), (dense.K, sparse.K), (dense.G, sparse.G)):
        np.testing.assert_array_equal(a, b.toarray())
    assert sparse.C.nnz == 0 and not dense.C.any()
    assert dense.mass_and_center() == pytest.approx(sparse.mass_and_center(), rel=1e-14)


def test_sparse_reduction_is_the_dense_one_at_200_elements(monkeypatch):
    """The reduced model of a 200-element shaft (836 DOF) built both ways: the kept modes'
    frequencies agree to 1e-11, the static-correction Ritz modes' to 5e-9. The dense path
    itself moves those by up to 2e-9 when M and K are perturbed by one rounding (their
    static shapes are solves of an ill-conditioned K), so this is agreement to rounding."""
    system = RotorSystem.model_validate(flexible(200, modes=4))
    dense, sparse = both_paths(monkeypatch, system)
    assert dense.physical.size == sparse.physical.size == 836
    assert (dense.basis.kept_modes, dense.basis.static_shapes) == (8, 6)
    assert (sparse.basis.kept_modes, sparse.basis.static_shapes) == (8, 6)
    a, b = ritz(dense), ritz(sparse)
    flexible_ = a > 1.0
    rel = np.abs(a[flexible_] - b[flexible_]) / a[flexible_]
    kept = 8  # the first eight flexible Ritz frequencies are the kept free-free modes
    assert rel[:kept].max() < 1e-11, rel
    assert rel.max() < 5e-9, rel
    assert np.abs(b[~flexible_]).max() < 1e-2  # the rigid-body modes: rad/s at rounding
    # the levitated rotor at speed: the modes a user reads
    for w in (0.0, 1000.0):
        ma, mb = modes(dense, w), modes(sparse, w)
        assert len(ma) == len(mb)
        for x, y in zip(ma, mb, strict=True):
            assert y.frequency_hz == pytest.approx(x.frequency_hz, rel=1e-8)
            assert y.damping_ratio == pytest.approx(x.damping_ratio, rel=1e-6, abs=1e-12)
            assert y.whirl == x.whirl


def test_sparse_max_frequency_keeps_the_dense_paths_modes(monkeypatch):
    """As above with the modes chosen by frequency: the kept modes to 1e-11, the static
    Ritz modes to rounding (5e-9; 1.7e-9 measured with scipy 1.17, under 1e-9 before)."""
    system = RotorSystem.model_validate(flexible(200, max_frequency=1500.0))
    dense, sparse = both_paths(monkeypatch, system)
    kept = dense.basis.kept_modes
    assert kept == sparse.basis.kept_modes > 0
    assert dense.size == sparse.size
    a, b = ritz(dense), ritz(sparse)
    rel = np.abs(a[4:] - b[4:]) / a[4:].max()
    assert rel[:kept].max() < 1e-11, rel
    assert rel.max() < 5e-9, rel


def test_estimate_from_the_description_is_the_built_model(fresh):
    for elements, sparse in ((8, False), (2000, True)):
        system = RotorSystem.model_validate(flexible(elements))
        size = sizing.model_size(system)
        m = model.station_model(system)
        assert size.nodes == len(m.physical.nodes)
        assert size.dof == m.physical.size == 4 * size.nodes
        assert size.sparse == m.physical.sparse == sparse
        assert size.kept_modes == m.basis.kept_modes
        assert size.static_shapes == m.basis.static_shapes
        assert size.reduced == m.size
        assert size.field == "rotor.sections[1].elements"


def largest_accepted(section: int) -> int:
    """The most elements in ``section`` (the others as in the file) that are accepted."""
    lo, hi = 1, 10**9
    while hi - lo > 1:
        mid = (lo + hi) // 2
        try:
            sizing.check_model_size(RotorSystem.model_validate(flexible(mid, section)), "s")
            lo = mid
        except StudyError:
            hi = mid
    return lo


def test_the_largest_shaft_on_the_24gb_machine(on_24gb):
    """The flexible shaft's waist takes up to 9,542 elements (38,204 DOF): there the
    estimate is 30 s to assemble, reduce and find the modes at one speed (measured 30 s at
    40,036 DOF), 0.4 GiB at its peak. One more is refused, by time: the memory would fit."""
    n = largest_accepted(1)
    assert 9000 <= n <= 10000, n
    below = RotorSystem.model_validate(flexible(n))
    size = sizing.check_model_size(below, "s")
    assert size.seconds <= sizing.MODEL_SECONDS and size.memory < 1 * GIB
    assert 36_000 <= size.dof <= 40_000
    above = RotorSystem.model_validate(flexible(n + 1))
    with pytest.raises(StudyError) as err:
        sizing.check_model_size(above, "s.yaml")
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"s.yaml: system: rotor.sections[1].elements = {n + 1:,}: ")
    assert "DOF" in msg and "longer than the 30 s allowed" in msg
    assert "this machine can give" not in msg
    # the fix names a count that is accepted (a station on an element end saves a node, so
    # the count of nodes, not of elements, is what the limit holds)
    fix = int(re.search(r"use at most ([\d,]+) elements there$", msg).group(1).replace(",", ""))
    assert n - 3 <= fix <= n
    sizing.check_model_size(RotorSystem.model_validate(flexible(fix)), "s")


def test_refused_by_memory_on_a_small_machine(monkeypatch):
    """400 MiB available: 320 MiB may be used, 300 MiB of it by the process itself."""
    monkeypatch.setattr(machine, "available_memory", lambda: 400 * 2**20)
    monkeypatch.setattr(sizing, "_ACCEPTED", set())
    system = RotorSystem.model_validate(flexible(9000))
    with pytest.raises(StudyError) as err:
        sizing.check_model_size(system, "s")
    msg = str(err.value)
    assert "more than the 0.3 GiB this machine can give; use at most" in msg
    assert "allowed" not in msg  # within the time
    fix = int(re.search(r"use at most ([\d,]+) elements there$", msg).group(1).replace(",", ""))
    assert 2000 < fix < 4000
    sizing.check_model_size(RotorSystem.model_validate(flexible(fix)), "s")


@pytest.mark.parametrize("elements", [200_000, 20_000_000, 10**9])
def test_too_large_is_one_line_fast_and_nothing_is_assembled(
    elements, tmp_path, monkeypatch, on_24gb
):
    """The issue's shafts (a MemoryError after trying 4.66 TiB, and no answer at all):
    refused in one line naming the field, the estimate, the limit and the fix, within two
    seconds, before anything is assembled; by ``run``'s loading, by ``modes`` on the study
    and on the system file alike."""

    def never(*a, **k):
        raise AssertionError("assembled")

    monkeypatch.setattr(assembly, "build", never)
    monkeypatch.setattr(model, "build", never)
    system = flexible(elements, section=0)
    (tmp_path / "sys.yaml").write_text(yaml.safe_dump(system))
    study = yaml.safe_load((ROOT / "studies/flexible-shaft.yaml").read_text())
    study["system"] = "sys.yaml"
    (tmp_path / "study.yaml").write_text(yaml.safe_dump(study))
    text = (tmp_path / "study.yaml").read_text()
    expected = f"system: rotor.sections[0].elements = {elements:,}: the model would have "

    t = time.perf_counter()
    with pytest.raises(StudyError) as err:
        load_study_text(text, str(tmp_path / "study.yaml"))
    assert time.perf_counter() - t < 2.0
    msg = str(err.value)
    assert "\n" not in msg and expected in msg
    assert f"{4 * (elements + 13):,} DOF" in msg  # 12 more elements, a node at each end
    assert "allowed" in msg and "use at most" in msg

    runner = CliRunner()
    for path in (tmp_path / "study.yaml", tmp_path / "sys.yaml"):
        t = time.perf_counter()
        res = runner.invoke(app, ["modes", str(path)])
        assert time.perf_counter() - t < 2.0
        assert res.exit_code == 2, res.output
        assert res.output.strip().count("\n") == 0 and expected in res.output, res.output


def test_absurd_counts_are_validation_errors():
    for path, value in ((("rotor", "sections", 0, "elements"), 10**18),
                        (("rotor", "reduction", "modes"), 10**18)):  # fmt: skip
        d = flexible()
        node = d
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
        t = time.perf_counter()
        with pytest.raises(StudyError, match="less than or equal to 1000000000"):
            build_rotor_system(d, {}, "s.yaml", "")
        assert time.perf_counter() - t < 1.0


def test_too_many_reduced_coordinates_names_the_reduction(on_24gb):
    with pytest.raises(StudyError, match=r"system: rotor.reduction.modes = 300: the reduced "
                                         r"rotor would have 610 coordinates.*keep at most 245 "
                                         r"modes"):  # fmt: skip
        build_rotor_system(flexible(1000, modes=300), {}, "s", "")
    d = flexible(200)
    d["rotor"]["reduction"] = {"method": "none"}
    with pytest.raises(StudyError, match=r"rotor.reduction.method.*836 coordinates.*"
                                         r"use method: modal_static"):  # fmt: skip
        build_rotor_system(d, {}, "s", "")
    # an override that makes the shaft too long is refused as the description itself
    with pytest.raises(StudyError, match=r"s: cases\[0\].parameters: system: "
                                         r"rotor.sections\[1\].elements = 50,000"):  # fmt: skip
        build_rotor_system(flexible(), {"rotor": {"sections.1.elements": 50_000}}, "s",
                           "cases[0].parameters: ")  # fmt: skip


def test_descriptions_differing_off_the_shaft_share_its_reduction(fresh):
    a = RotorSystem.model_validate(flexible(2000))
    d = flexible(2000)
    d["auxiliary_bearings"][0]["mount"] = {"damping": 9000.0}
    d["rotor"]["speed"] = 700.0
    b = RotorSystem.model_validate(d)
    ma, mb = model.station_model(a), model.station_model(b)
    assert ma is not mb
    assert ma.physical is mb.physical and ma.basis is mb.basis
    d["magnetic_bearings"][0]["w_n"] = 300.0  # the supports' stiffness: another reduction
    mc = model.station_model(RotorSystem.model_validate(d))
    assert mc.physical is ma.physical and mc.basis is not ma.basis


def test_the_run_budget_holds_the_models(fresh):
    study = yaml.safe_load((ROOT / "studies/flexible-shaft.yaml").read_text())
    study["system"] = flexible(2000)
    study["integration"]["t_end"] = 0.01
    study["metrics"] = {"final_window": 0.005}
    cases = load_study_text(yaml.safe_dump(study), "s.yaml").cases()
    one, two = budget.estimate(cases, 1), budget.estimate(cases, 2)
    m = cases[0].stations.model
    held = m.basis.T.nbytes + sum(
        x.data.nbytes + x.indices.nbytes + x.indptr.nbytes
        for x in (m.physical.M, m.physical.K, m.physical.C, m.physical.G)
    )
    assert held <= one.models <= 1.01 * held  # the cases share one model
    assert two.models >= 5 * held  # a copy in each worker and in each case on its way
    assert two.memory - one.memory > two.models - one.models  # in the memory checked
