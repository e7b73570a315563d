"""Running cases on a Dask distributed cluster (``--cluster ADDRESS`` or ``local:N``).

Same interface as ``executors.CaseRunner``: results stream back, as chunks complete, to the one
process that writes HDF5. Cases go out in chunks sized so that scheduling overhead is small
next to the work. Dask reruns the chunk of a worker that dies (the chunk returns only when
complete, so each case is stored once). A lost scheduler raises ``ClusterLost``, and the
pipeline keeps what is done for ``--resume``. Imported only when a cluster is asked for.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

from auxbear.errors import StudyError
from auxbear.study import ResolvedCase

CHUNKS_PER_WORKER = 4  # enough chunks to balance load and to lose little when a worker dies
MAX_CHUNK = 32


class ClusterLost(StudyError):
    """The connection to the Dask scheduler was lost mid-run."""


def _simulate_chunk(items: list[tuple[int, ResolvedCase]]):
    from auxbear.execution.simulate import simulate

    return [(position, simulate(case)) for position, case in items]  # results only


def _warm() -> bool:
    import auxbear.kernel.rk4  # noqa: F401  (loads the compiled kernel once per worker)

    return True


def chunk(cases: list, workers: int) -> list[list]:
    size = max(1, min(MAX_CHUNK, math.ceil(len(cases) / (CHUNKS_PER_WORKER * max(workers, 1)))))
    return [cases[i : i + size] for i in range(0, len(cases), size)]


class DaskRunner:
    def __init__(self, address: str):
        self.address = address
        self.cluster = None
        self.client = None

    def __enter__(self):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise StudyError(
                "--cluster needs Dask distributed: pip install 'auxbear[cluster]'"
            ) from None
        try:
            if self.address.startswith("local:"):
                n = int(self.address.split(":", 1)[1])
                if n < 1:
                    raise ValueError
                # scheduler and workers listen on loopback only: nothing off this machine
                # can reach them
                self.cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    host="127.0.0.1",
                )
                self.client = Client(self.cluster)
            else:
                # tls:// addresses take their certificates from Dask's configuration
                # (distributed.comm.tls.*, or DASK_DISTRIBUTED__COMM__TLS__* variables)
                from distributed.security import Security

                self.client = Client(self.address, timeout="10s", security=Security())
        except ValueError:
            raise StudyError(f"--cluster {self.address}: write local:N with N >= 1") from None
        except TypeError as e:
            if "ssl" not in str(e).lower():
                raise
            raise StudyError(
                f"--cluster {self.address}: the scheduler needs TLS, and Dask's configuration "
                "has no certificates; set distributed.comm.tls.ca-file, .client.cert and "
                ".client.key (docs/guide/cluster.md)"
            ) from None
        except (OSError, TimeoutError) as e:
            raise StudyError(
                f"--cluster {self.address}: cannot reach a Dask scheduler there ({e.__class__.__name__}); "
                "start one with 'dask scheduler' or use local:N"
            ) from None
        self.client.run(_warm)
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if self.client is not None:
                self.client.close(timeout=5)
            if self.cluster is not None:
                self.cluster.close(timeout=5)
        except Exception:  # noqa: BLE001 - closing a broken connection must not mask the error
            pass
        return False

    def workers(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def run(self, cases: list[ResolvedCase]) -> Iterator:
        if not cases:
            return
        from dask.distributed import as_completed

        chunks = chunk(list(enumerate(cases)), self.workers())
        futures = self.client.map(_simulate_chunk, chunks, pure=False)
        with self._connection():
            for fut in as_completed(futures):
                results = fut.result()
                fut.release()
                for position, result in results:
                    yield cases[position], result

    def map(self, fn, items: list) -> list:
        """``[fn(x) for x in items]`` on the cluster, in order (``fn`` picklable)."""
        if not items:
            return []
        with self._connection():
            return self.client.gather(self.client.map(fn, items, pure=False))

    @contextlib.contextmanager
    def _connection(self):
        """A lost scheduler as ``ClusterLost``."""
        try:
            yield
        except (OSError, TimeoutError) as e:
            raise ClusterLost(
                f"lost the Dask scheduler at {self.address} ({e.__class__.__name__})"
            ) from None
        except Exception as e:  # CancelledError, CommClosedError: the scheduler went away
            if e.__class__.__name__ in (
                "CancelledError",
                "CommClosedError",
                "FutureCancelledError",
            ):
                raise ClusterLost(f"lost the Dask scheduler at {self.address}") from None
            raise


def make_runner(workers: int, cluster: str | None, warm_case=None, parent_fds=(),
                watcher=None):  # fmt: skip
    """The runner a command asked for: a local pool (``executors.CaseRunner``, with its warm
    start; ``watcher`` sees its workers' trajectories as they run), or a Dask cluster."""
    if cluster is None:
        from auxbear.execution.executors import CaseRunner

        return CaseRunner(workers, warm_case, parent_fds, watcher)
    return DaskRunner(cluster)
