"""The process pool's warm start: forked workers that inherited the loaded kernel give the
same results as in-process runs, and do not keep the run's lock alive."""

import fcntl
import subprocess
import sys

import numpy as np
import pytest

from auxbear.execution.executors import CaseRunner
from auxbear.execution.simulate import simulate
from tests.helpers import cases_from

BODY = """
cases:
  - name: c
    initial: {V: 0.3, beta_deg: 135}
sweep:
  initial.beta_deg: [-135, 0, 135]
"""

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forks on Linux only")


def test_forked_workers_give_the_in_process_results():
    cases = cases_from(BODY, t_end=0.01)
    with CaseRunner(2, warm_case=cases[0]) as runner:
        assert runner.pool._ctx.get_start_method() == "fork"
        pooled = {case.name: result for case, result in runner.run(cases)}
    for case in cases:
        np.testing.assert_array_equal(pooled[case.name].state, simulate(case).state)


def test_forked_workers_release_the_lock(tmp_path):
    lock = tmp_path / "run.lock"
    held = open(lock, "a+")  # noqa: SIM115
    fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
    cases = cases_from(BODY, t_end=0.01)
    probe = (
        "import fcntl, sys; f = open(sys.argv[1], 'a+')\n"
        "fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)"
    )
    with CaseRunner(2, warm_case=cases[0], parent_fds=(held.fileno(),)) as runner:
        list(runner.run(cases))  # the workers are up
        assert subprocess.run([sys.executable, "-c", probe, str(lock)]).returncode != 0
        held.close()  # the parent lets go; only inherited copies could still hold it
        assert subprocess.run([sys.executable, "-c", probe, str(lock)]).returncode == 0
