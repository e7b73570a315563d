"""The Python interface: load_study from a path, a mapping or YAML text; run and run_map
in memory and to HDF5; open_results; to_xarray. Results are checked against simulating
the same cases directly, and against the file read with h5py and xarray."""

import textwrap

import h5py
import numpy as np
import pytest
import yaml

import auxbear
from auxbear.errors import StudyError
from auxbear.execution.simulate import simulate

STUDY = textwrap.dedent(
    """\
    name: api
    integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 20, early_exit: true,
                  horizon: t_end}
    metrics: {final_window: 0.04}
    cases:
      - name: fig4
        initial: {V: 0.3, beta_deg: 135}
    sweep:
      initial.V: [0.05, 0.3]
    """
)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("api")
    path = d / "api.yaml"
    path.write_text(STUDY)
    memory = auxbear.run(STUDY, workers=2)
    on_disk = auxbear.run(path, workers=1, output=d / "api.h5")
    return path, memory, on_disk


def test_load_study_from_path_mapping_and_text(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(STUDY)
    loaded = [
        auxbear.load_study(path),
        auxbear.load_study(str(path)),
        auxbear.load_study(STUDY),
        auxbear.load_study(yaml.safe_load(STUDY)),
    ]
    reference = loaded[0].cases()
    for other in loaded[1:]:
        cases = other.cases()
        assert [c.name for c in cases] == [c.name for c in reference]
        for a, b in zip(cases, reference, strict=True):
            np.testing.assert_array_equal(a.y0, b.y0)
            assert (a.method, a.dt, a.n_steps) == (b.method, b.dt, b.n_steps)


@pytest.mark.parametrize(
    "source, message",
    [
        (42, "give a path, a mapping or YAML text"),
        ({"name": "x", "integration": {"t_end": 0.1}, "cases": [{"name": "a", "initail": {}}]},
         "initail"),
        ("no/such/study.yaml", "no/such/study.yaml"),
    ],
)  # fmt: skip
def test_load_study_bad_input_is_one_clear_error(source, message):
    with pytest.raises(StudyError, match=message):
        auxbear.load_study(source)


def test_run_gives_what_simulating_each_case_gives(runs):
    path, memory, on_disk = runs
    assert memory.names == on_disk.names == ["fig4[V=0.05]", "fig4[V=0.3]"]
    assert memory.path is None and on_disk.path.exists()
    for case in auxbear.load_study(path).cases():
        direct = simulate(case)
        for results in (memory, on_disk):  # 2 workers and 1 worker, memory and file
            got = results[case.name]
            np.testing.assert_array_equal(got.t, direct.t)
            np.testing.assert_array_equal(got.rotor, direct.rotor)
            np.testing.assert_array_equal(got.contact_force, direct.contact_force)
            for key, value in direct.metrics.items():
                if isinstance(value, float) and np.isnan(value):
                    assert np.isnan(got.metrics[key]), key
                else:
                    assert got.metrics[key] == value, key
    assert {memory["fig4[V=0.05]"].metrics["outcome"], memory["fig4[V=0.3]"].metrics["outcome"]} \
        == {"recovered", "transient_rub"}  # an early-exit rub is orbit-checked  # fmt: skip
    assert memory.attrs["study_yaml"] == STUDY and memory.attrs["format_version"] == 3


def test_results_to_xarray(runs):
    pytest.importorskip("xarray")
    _, memory, on_disk = runs
    ds = on_disk.to_xarray()
    assert ds.sizes["case"] == 2 and list(ds["case"].values) == on_disk.names
    assert list(ds["initial.V"].values) == [0.05, 0.3]  # the swept path as a coordinate
    assert ds["peak_contact_force"].attrs["units"] == "N"
    assert ds["time"].attrs["units"] == "s" and ds["rotor"].attrs["units"] == "m"
    assert ds["rotor"].dims == ("case", "time", "xy")
    for case in on_disk:
        n = len(case.t)
        row = ds["rotor"].sel(case=case.name).values
        np.testing.assert_array_equal(row[:n], case.rotor)
        np.testing.assert_array_equal(ds["time"].values[:n], case.t)
        assert np.isnan(row[n:]).all()  # an early exit saves fewer rows: padded with NaN
        assert ds["outcome"].sel(case=case.name).item() == case.metrics["outcome"]
    # the recovered case stopped early, the rub ran to t_end: padding was exercised
    assert len(on_disk["fig4[V=0.05]"].t) < len(on_disk["fig4[V=0.3]"].t)
    # and the same numbers as xarray's own reading of one case group
    import xarray as xr

    group = xr.open_dataset(on_disk.path, engine="h5netcdf", group="cases/fig4[V=0.3]")
    np.testing.assert_array_equal(group["rotor"].values, on_disk["fig4[V=0.3]"].rotor)
    group.close()


def test_run_map_matches_its_file_and_direct_simulation(tmp_path):
    pytest.importorskip("xarray")
    base = STUDY.replace("sweep:\n  initial.V: [0.05, 0.3]\n", "")
    axes = {"initial.beta_deg": [-135.0, 0.0, 135.0], "initial.V": [0.05, 0.3]}
    result = auxbear.run_map(axes, base=base, refine=0, output=tmp_path / "m.h5", workers=2)
    assert result.classes.shape == (3, 2) and result.simulated.all()
    with h5py.File(tmp_path / "m.h5", "r") as h5:
        from auxbear.analysis.classify import CLASSES

        np.testing.assert_array_equal(result.classes, np.array(CLASSES)[h5["map/class"][()]])
    for i, beta in enumerate(axes["initial.beta_deg"]):
        for j, v in enumerate(axes["initial.V"]):
            text = base.replace("{V: 0.3, beta_deg: 135}", f"{{V: {v}, beta_deg: {beta}}}")
            (case,) = auxbear.load_study(text).cases()
            assert result.classes[i, j] == simulate(case).metrics["outcome"]
    ds = result.to_xarray()
    assert ds["class"].dims == ("initial.beta_deg", "initial.V")
    assert ds["peak_contact_force"].attrs["units"] == "N"
    np.testing.assert_array_equal(ds["class"].values, result.classes)
    assert float(ds["class_fraction"].sum()) == pytest.approx(1.0)
    assert result.integration["method"] == "rk4"


def test_run_map_refuses_an_unknown_override():
    with pytest.raises(StudyError, match="unknown integration override"):
        auxbear.run_map({"initial.V": [0.1]}, stepsize=1e-6)


def test_open_results_errors(tmp_path):
    with pytest.raises(StudyError, match="no such file"):
        auxbear.open_results(tmp_path / "missing.h5")
    (tmp_path / "junk.h5").write_bytes(b"not hdf5")
    with pytest.raises(StudyError, match="not a readable HDF5 file"):
        auxbear.open_results(tmp_path / "junk.h5")


def test_workers_default_to_the_available_cores(monkeypatch, tmp_path):
    import os

    from auxbear.execution import cluster, pipeline

    seen = []
    real = cluster.make_runner

    def spy(workers, *args, **kwargs):
        seen.append(workers)
        return real(1, *args, **kwargs)

    monkeypatch.setattr(cluster, "make_runner", spy)
    pipeline.run_study(auxbear.load_study(STUDY), tmp_path / "r.h5")
    assert seen == [len(os.sched_getaffinity(0))]


def test_resume_of_a_finished_file_returns_its_results(runs):
    path, _, on_disk = runs
    before = on_disk.path.read_bytes()
    again = auxbear.run(path, output=on_disk.path, resume=True)
    assert again.names == on_disk.names
    assert again["fig4[V=0.3]"].metrics == on_disk["fig4[V=0.3]"].metrics
    assert on_disk.path.read_bytes() == before  # nothing rerun or rewritten
    with pytest.raises(StudyError, match="output exists"):
        auxbear.run(path, output=on_disk.path)
