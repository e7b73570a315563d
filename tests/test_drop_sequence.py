"""Repeated drops (issue #28, a study's ``sequence``): each case starts with its bearing's
bodies where the case before left them, cooled in between; the cooling against the network's
closed form, the carried temperatures against the file, a resumed sequence against an
uninterrupted one, and the refusals."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import yaml
from scipy.linalg import expm

from auxbear.errors import StudyError
from auxbear.execution.pipeline import Interrupted, run_study
from auxbear.execution.progress import Progress
from auxbear.kernel import station_layout as SL
from auxbear.rotors.cooling import cool
from auxbear.rotors.thermal import NODES
from auxbear.study import load_study_text
from tests.test_thermal import AMBIENT, CAPACITY, LINK, network

CONVECTION = (0.1, 0.2, 0.3, 0.4, 0.5)
DROP = {"initial": {"levitated": True},
        "events": [{"t": 0.01, "set": {"magnetic_bearings.MB.enabled": False}}]}  # fmt: skip


def sequence_study(cooling: float, cases=3, thermal=None) -> str:
    contact = {"friction": 0.1, "friction_law": "regularized", "slip_velocity": 0.05}
    aux = {"name": "AB", "contact": contact, "thermal": network() if thermal is None else thermal}
    system = {"rotor": {"kind": "point", "spin": "free", "spin_inertia": 5e-3},
              "unbalances": [{"magnitude": 4.25e-4}],
              "magnetic_bearings": [{"name": "MB"}], "auxiliary_bearings": [aux],
              "environment": {"gravity": 9.81, "gravity_direction_deg": -90}}  # fmt: skip
    doc = {"name": "seq", "system": system, "sequence": {"cooling": cooling},
           "integration": {"method": "auto", "t_end": 0.08},
           "metrics": {"final_window": 0.02},
           "cases": [{"name": f"drop-{k + 1}", **DROP} for k in range(cases)]}  # fmt: skip
    return yaml.safe_dump(doc)


def chain_matrix() -> np.ndarray:
    """dT/dt = M (T - T_amb) of ``network()`` with the journal apart, written here."""
    G = np.zeros((5, 5))
    for i, g in enumerate(LINK[1:], start=1):
        G[[i, i + 1], [i, i + 1]] += g
        G[i, i + 1] -= g
        G[i + 1, i] -= g
    return -np.diag(1 / np.array(CAPACITY)) @ (G + np.diag(CONVECTION))


def bodies(h5, case: str, when: str) -> np.ndarray:
    return np.array([h5["cases"][case].attrs[f"AB.{when}_temperature_{n}"] for n in NODES])


def test_cooling_is_the_networks_closed_form():
    """``rotors.cooling.cool`` from uneven temperatures over 30 s: ``T_amb + expm(M t)(T0 -
    T_amb)`` to 1e-9 K; and nothing changes over no time."""
    (case,) = load_study_text(sequence_study(0.0, cases=1)).cases()
    T0 = np.array([[420.0, 380.0, 350.0, 320.0, 300.0]])
    got = cool(case.stations.model, T0, 30.0)
    want = AMBIENT + expm(chain_matrix() * 30.0) @ (T0[0] - AMBIENT)
    assert np.abs(got[0] - want).max() < 1e-9 * 420.0
    assert (got[0] < T0[0].max()).all() and got[0, 0] < 420.0 - 5.0  # it did cool
    assert (cool(case.stations.model, T0, 0.0) == T0).all()


@pytest.fixture(scope="module")
def chained(tmp_path_factory):
    out = tmp_path_factory.mktemp("seq") / "seq.h5"
    path = out.with_suffix(".yaml")
    path.write_text(sequence_study(5.0))
    run_study(path, out, workers=1)
    return path, out


def test_each_drop_starts_where_the_one_before_ended_cooled(chained):
    """Drop k + 1's start temperatures are drop k's final ones cooled 5 s by the closed form
    (to 1e-9 K); the first starts at the ambient; the friction heats every drop, and the
    second starts warmer than the first."""
    _, out = chained
    with h5py.File(out) as h5:
        assert (bodies(h5, "drop-1", "start") == AMBIENT).all()
        for k in (1, 2):
            before, start = bodies(h5, f"drop-{k}", "final"), bodies(h5, f"drop-{k + 1}", "start")
            want = AMBIENT + expm(chain_matrix() * 5.0) @ (before - AMBIENT)
            assert np.abs(start - want).max() < 1e-9 * before.max()
            assert h5["cases"][f"drop-{k + 1}"].attrs["cooling_before"] == 5.0
            assert bodies(h5, f"drop-{k + 1}", "final")[0] > start[0]  # heated again
        assert bodies(h5, "drop-1", "final")[0] > AMBIENT + 0.5
        assert bodies(h5, "drop-2", "start")[0] > AMBIENT + 0.1
        assert "cooling_before" not in h5["cases"]["drop-1"].attrs


def test_the_history_ends_at_the_final_temperatures(chained):
    """What a sequence carries is what the kernel left: the saved history's last row of
    temperatures (the run saves every row) is the final temperature metric."""
    _, out = chained
    with h5py.File(out) as h5:
        last = h5["cases"]["drop-2"]["station_temperature"][-1, 0]
        assert np.abs(last - bodies(h5, "drop-2", "final")).max() < 1e-12 * last.max()


class StopAfterOne(Progress):
    def advance(self):
        raise KeyboardInterrupt


def test_a_resumed_sequence_carries_on_from_the_saved_case(chained, tmp_path):
    """Interrupted after its first drop, resumed: the same numbers as the run that was not
    interrupted (the saved case's final temperatures carried on)."""
    path, whole = chained
    out = tmp_path / "resumed.h5"
    with pytest.raises(Interrupted):
        run_study(path, out, workers=1, progress=StopAfterOne())
    run_study(path, out, workers=1, resume=True)
    with h5py.File(out) as a, h5py.File(whole) as b:
        for k in (1, 2, 3):
            for when in ("start", "final"):
                assert (bodies(a, f"drop-{k}", when) == bodies(b, f"drop-{k}", when)).all()


def test_per_body_initial_temperatures():
    """``thermal.initial`` per body: the state starts there, a body left out at the ambient."""
    thermal = network(initial={"journal": 350.0, "housing": 310.0})
    (case,) = load_study_text(sequence_study(0.0, cases=1, thermal=thermal)).cases()
    o = case.stations.model.offsets()[SL.O_TEMP]
    assert list(case.y0[o : o + 5]) == [350.0, AMBIENT, AMBIENT, AMBIENT, 310.0]


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        (
            lambda d: d["system"]["auxiliary_bearings"][0].pop("thermal"),
            "no touchdown bearing with a thermal network",
        ),
        (lambda d: d["sequence"].update(cooling=-1.0), "sequence.cooling"),
        (lambda d: d["system"]["auxiliary_bearings"][0]["thermal"].update(initial=-3.0), "kelvin"),
    ],
)
def test_refused(tmp_path, change, needle):
    doc = yaml.safe_load(sequence_study(1.0))
    change(doc)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(StudyError, match=needle):
        run_study(path, tmp_path / "bad.h5", workers=1)
    assert not (tmp_path / "bad.h5").exists()


def test_report_writes_the_drop_summary_and_figure(chained, tmp_path):
    """``auxbear report`` of a drop file: the summary's CSV holds the file's metrics (each
    bearing's peak force, friction heat, start and peak temperature), and the drop figure."""
    import csv

    from auxbear.report.results_figures import report_run

    _, out = chained
    paths = report_run(out, tmp_path)
    table = tmp_path / "seq-drop-summary.csv"
    assert table in paths and (tmp_path / "seq-drop.png") in paths
    rows = list(csv.DictReader(table.open()))
    assert [r["case"] for r in rows] == ["drop-1", "drop-2", "drop-3"]
    with h5py.File(out) as h5:
        for r in rows:
            a = h5["cases"][r["case"]].attrs
            assert float(r["peak f_c [N]"]) == pytest.approx(a["AB.peak_contact_force"], rel=1e-9)
            assert float(r["friction heat [J]"]) == pytest.approx(a["AB.friction_energy"], rel=1e-9)
            assert float(r["start T [K]"]) == pytest.approx(bodies(h5, r["case"], "start").max())
            peak = max(a[f"AB.peak_temperature_{n}"] for n in NODES)
            assert float(r["peak T [K]"]) == pytest.approx(peak, rel=1e-9)
