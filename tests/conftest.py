"""Session fixtures."""

import pytest

from auxbear.execution.simulate import simulate


@pytest.fixture(scope="session")
def paper_runs():
    """The paper's Figure 3, 4 and 6 cases, each simulated once for the whole session."""
    from auxbear.study import load_study

    out = {}
    for name in ("paper-fig3", "paper-fig4", "paper-fig6"):
        for case in load_study(f"studies/{name}.yaml").cases():
            out[case.name] = (case, simulate(case))
    return out
