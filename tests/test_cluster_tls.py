"""Dask with TLS: a scheduler and a worker on 127.0.0.1 that accept only connections with a
certificate from a self-signed CA made here. auxbear reaches them through Dask's security
configuration and gives the local pool's map bit for bit; without certificates it refuses
in one line. And local:N listens on loopback only."""

import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

pytest.importorskip("distributed")
pytestmark = pytest.mark.slow
if shutil.which("openssl") is None:
    pytest.skip("openssl is needed to make the test certificates", allow_module_level=True)

BIN = os.path.dirname(sys.executable)
BASE = (
    "name: tls\nintegration: {method: rk4, dt: 2.0e-6, t_end: 0.1, save_every: 10, horizon: t_end}\n"
    "metrics: {final_window: 0.04}\ncases:\n  - name: m\n    initial: {V: 0.3, beta_deg: 135}\n"
)
MAP = ["--beta-range", "-180:90:4", "--v-range", "0.3:0.3:1", "--refine", "0", "-q"]


def certificates(d):
    """A CA, and one certificate it signs for 127.0.0.1 (server and client use)."""
    ext = d / "ext.cnf"
    ext.write_text(
        "subjectAltName=IP:127.0.0.1\nextendedKeyUsage=serverAuth,clientAuth\n"
        "basicConstraints=CA:FALSE\n"
    )

    def ssl(*args):
        subprocess.run(["openssl", *map(str, args)], check=True, capture_output=True, cwd=d)

    ssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.pem",
        "-days", "2", "-subj", "/CN=auxbear test CA")  # fmt: skip
    ssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "node.key", "-out", "node.csr",
        "-subj", "/CN=127.0.0.1")  # fmt: skip
    ssl("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
        "-CAcreateserial", "-out", "node.pem", "-days", "2", "-extfile", ext)  # fmt: skip
    return d / "ca.pem", d / "node.pem", d / "node.key"


def auxbear(*args, env, check=True):
    proc = subprocess.run([sys.executable, "-m", "auxbear", *map(str, args)], env=env,
                          capture_output=True, text=True)  # fmt: skip
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


@pytest.fixture
def tls_cluster(tmp_path):
    ca, cert, key = certificates(tmp_path)
    tls = ["--tls-ca-file", ca, "--tls-cert", cert, "--tls-key", key]
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen(
        [f"{BIN}/dask", "scheduler", "--protocol", "tls", "--host", "127.0.0.1", "--port", "0",
         "--no-dashboard", "--scheduler-file", file, *tls],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    )]  # fmt: skip
    deadline = time.time() + 60
    while not file.exists() and time.time() < deadline:
        time.sleep(0.1)
    procs.append(subprocess.Popen(
        [f"{BIN}/dask", "worker", "--scheduler-file", file, "--nthreads", "1", "--no-nanny",
         "--no-dashboard", "--host", "127.0.0.1", "--death-timeout", "20", *tls],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    ))  # fmt: skip
    client_env = {
        **env,
        "DASK_DISTRIBUTED__COMM__TLS__CA_FILE": str(ca),
        "DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT": str(cert),
        "DASK_DISTRIBUTED__COMM__TLS__CLIENT__KEY": str(key),
    }
    import json

    address = json.loads(file.read_text())["address"]
    assert address.startswith("tls://127.0.0.1:")
    yield address, env, client_env
    for p in procs:
        p.kill()
        p.wait()


def test_tls_cluster_through_dask_configuration(tls_cluster, tmp_path):
    address, env, client_env = tls_cluster
    base = tmp_path / "base.yaml"
    base.write_text(BASE)
    pool, remote = tmp_path / "pool.h5", tmp_path / "tls.h5"
    auxbear("map", "--base", base, *MAP, "-o", pool, env=env)
    auxbear("map", "--base", base, *MAP, "-o", remote, "--cluster", address, env=client_env)
    with h5py.File(pool) as a, h5py.File(remote) as b:
        for name in a["map"]:
            np.testing.assert_array_equal(a["map"][name][()], b["map"][name][()])
    # no certificates in the configuration: one line saying what to set, nothing written
    refused = auxbear("map", "--base", base, *MAP, "-o", tmp_path / "no.h5", "--cluster",
                      address, env=env, check=False)  # fmt: skip
    assert refused.returncode == 2, refused.stderr
    assert "needs TLS" in refused.stderr and len(refused.stderr.strip().splitlines()) == 1
    assert not any(p.name.startswith("no.h5") for p in tmp_path.iterdir())  # no lock, no parts


def test_local_cluster_listens_on_loopback_only():
    from auxbear.execution.cluster import DaskRunner

    with DaskRunner("local:2") as runner:
        info = runner.client.scheduler_info()
        addresses = [runner.client.scheduler.address, *info["workers"]]
        assert len(addresses) == 3
        assert all(a.startswith("tcp://127.0.0.1:") for a in addresses), addresses
