"""Session fixtures, and the fuzzers' Hypothesis profiles."""

import os

import pytest
from hypothesis import settings

from auxbear.execution.simulate import simulate

# The fuzzers (test_fuzz_*.py): ``fast`` in ``make test``, ``long`` in ``make fuzz``.
settings.register_profile("fast", max_examples=40, deadline=None, derandomize=True)
settings.register_profile("long", max_examples=1500, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fast"))


@pytest.fixture(scope="session")
def paper_runs():
    """The paper's Figure 3, 4 and 6 cases, each simulated once for the whole session."""
    from auxbear.study import load_study

    out = {}
    for name in ("paper-fig3", "paper-fig4", "paper-fig6"):
        for case in load_study(f"studies/{name}.yaml").cases():
            out[case.name] = (case, simulate(case))
    return out
