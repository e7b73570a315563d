"""Dask distributed: a real scheduler and two real worker processes on 127.0.0.1, started
and stopped by the tests. Maps and runs must equal the local pool's bit for bit, also when a
worker is killed mid-run or when the scheduler goes away (then the run resumes on the pool)."""

import json
import os
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from tests.helpers import start_until_saved

pytest.importorskip("distributed")
pytestmark = pytest.mark.slow

BIN = os.path.dirname(sys.executable)
ENV = {**os.environ, "AUXBEAR_BATCH_CASES": "1", "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
BASE = (
    "name: cl\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.1, save_every: 10, horizon: t_end}\n"
    "metrics: {final_window: 0.04}\ncases:\n  - name: m\n    initial: {V: 0.3, beta_deg: 135}\n"
)


def auxbear(*args, check=True, **kw):
    proc = subprocess.run(
        [sys.executable, "-m", "auxbear", *map(str, args)],
        env=ENV,
        capture_output=True,
        text=True,
        **kw,
    )
    if check and proc.returncode != 0:
        raise AssertionError(proc.stderr)
    return proc


class Cluster:
    """``dask scheduler`` plus two ``dask worker --no-nanny`` processes on loopback."""

    def __init__(self, tmp):
        self.file = tmp / "scheduler.json"
        self.scheduler = subprocess.Popen(
            [
                f"{BIN}/dask",
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                self.file,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=ENV,
        )
        deadline = time.time() + 60
        while not self.file.exists() and time.time() < deadline:
            time.sleep(0.1)
        self.address = json.loads(self.file.read_text())["address"]
        self.workers = [self.start_worker() for _ in range(2)]
        self.wait_for(2)

    def start_worker(self):
        return subprocess.Popen(
            [
                f"{BIN}/dask",
                "worker",
                "--scheduler-file",
                self.file,
                "--nthreads",
                "1",
                "--no-nanny",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                "--death-timeout",
                "20",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=ENV,
        )

    def wait_for(self, n):
        from distributed import Client

        with Client(self.address, timeout="20s") as c:
            c.wait_for_workers(n, timeout=60)

    def stop(self):
        for p in [*self.workers, self.scheduler]:
            if p.poll() is None:
                p.kill()
            p.wait()


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    yield c
    c.stop()


@pytest.fixture(scope="module")
def pool_map(tmp_path_factory):
    d = tmp_path_factory.mktemp("pool")
    base = d / "base.yaml"
    base.write_text(BASE)
    out = d / "pool.h5"
    auxbear(*map_args(base, out))
    return base, out


def same_map(a_path, b_path):
    with h5py.File(a_path) as a, h5py.File(b_path) as b:
        assert sorted(a["map"]) == sorted(b["map"])
        for name in a["map"]:
            np.testing.assert_array_equal(a["map"][name][()], b["map"][name][()])


def map_args(base, out):
    return [
        "map",
        "--base",
        base,
        "--beta-range",
        "-180:170:36",
        "--v-range",
        "0.2:0.4:2",
        "--refine",
        "1",
        "-q",
        "-o",
        out,
    ]


def test_map_on_a_cluster_equals_the_pool(cluster, pool_map, tmp_path):
    base, ref = pool_map
    out = tmp_path / "dask.h5"
    auxbear(*map_args(base, out), "--cluster", cluster.address)
    same_map(ref, out)


def test_killing_a_worker_mid_run_still_completes_identically(cluster, pool_map, tmp_path):
    base, ref = pool_map
    out = tmp_path / "dask.h5"
    parts = tmp_path / "dask.h5.parts"
    run = start_until_saved([*map_args(base, out), "--cluster", cluster.address], ENV, parts)
    assert run.poll() is None  # the map is still running
    cluster.workers[0].kill()  # SIGKILL one of the two workers mid-run
    _, err = run.communicate(timeout=300)
    assert run.returncode == 0, err
    same_map(ref, out)


def test_lost_scheduler_ends_cleanly_and_resumes_on_the_pool(cluster, pool_map, tmp_path):
    base, ref = pool_map
    out = tmp_path / "dask.h5"
    parts = tmp_path / "dask.h5.parts"
    run = start_until_saved([*map_args(base, out), "--cluster", cluster.address], ENV, parts)
    assert run.poll() is None  # the map is still running
    cluster.scheduler.kill()
    _, err = run.communicate(timeout=300)
    assert run.returncode == 130, err
    assert "--resume" in err and "scheduler" in err
    assert list(parts.glob("batch-*.h5")) and not out.exists()
    auxbear(*map_args(base, out), "--resume")
    same_map(ref, out)


def test_run_on_a_local_cluster_equals_the_pool(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(BASE + "sweep:\n  initial.beta_deg: [-135, 135]\n")
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    auxbear("run", study, "-o", a, "-q")
    auxbear("run", study, "-o", b, "-q", "--cluster", "local:2")
    with h5py.File(a) as fa, h5py.File(b) as fb:
        for name in fa["cases"]:
            for ds in ("t", "rotor", "bearing", "contact_force"):
                np.testing.assert_array_equal(fa["cases"][name][ds][()], fb["cases"][name][ds][()])


def test_unreachable_scheduler_is_a_clean_error(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(BASE)
    proc = auxbear(
        "run",
        study,
        "-o",
        tmp_path / "x.h5",
        "--cluster",
        "tcp://127.0.0.1:9",
        check=False,
        timeout=120,
    )
    assert proc.returncode == 2 and "cannot reach a Dask scheduler" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_no_dask_import_without_cluster(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(BASE)
    code = (
        "import sys\nfrom auxbear.execution.pipeline import run_study\n"
        f"run_study({str(study)!r}, {str(tmp_path / 'o.h5')!r})\n"
        "print('dask' in sys.modules, 'distributed' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert out.stdout.strip() == "False False", out.stderr
