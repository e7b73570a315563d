"""Session fixtures, and the fuzzers' Hypothesis profiles."""

import os
from pathlib import Path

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


# --- the validation record: measured errors against their tolerances ---------------------------
# Key physics tests call ``validation(name, error, tolerance, reference)`` beside their own
# assert. At the end of the session every record goes to results/validation.json, which the
# documentation's validation page renders (docs/theory/validation.md). Recording asserts
# nothing: the test's own assert decides, and the record says whether its tests passed.
# Records of one name (a test's parameters) keep the worst, the largest error over its
# tolerance; names not measured in this session keep the record of the session that did.
VALIDATION_FILE = Path(__file__).resolve().parents[1] / "results" / "validation.json"
_VALIDATION: dict[str, dict] = {}
_NODES: dict[str, set] = {}  # name -> the test ids that recorded it
_FAILED: set = set()  # test ids whose call failed


@pytest.fixture
def validation(request):
    """``validation(name, error, tolerance, reference, value=None, unit="")``: record the
    error this test measured against the tolerance it asserts, and what it is measured
    against; ``value`` is the measured quantity itself where that says more (a slope)."""

    def record(name, error, tolerance, reference, value=None, unit=""):
        error, tolerance = float(error), float(tolerance)
        entry = {
            "name": name,
            "test": request.node.nodeid,
            "error": error,
            "tolerance": tolerance,
            "reference": reference,
            "value": None if value is None else float(value),
            "unit": unit,
        }
        old = _VALIDATION.get(name)
        if old is None or error / tolerance > old["error"] / old["tolerance"]:
            _VALIDATION[name] = entry
        _NODES.setdefault(name, set()).add(request.node.nodeid)

    return record


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.when == "call" and report.failed:
        _FAILED.add(item.nodeid)


def pytest_sessionfinish(session, exitstatus):
    if not _VALIDATION:
        return
    import datetime
    import json

    from auxbear.store.provenance import git_commit

    now = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    try:
        records = json.loads(VALIDATION_FILE.read_text())["records"]
    except (OSError, ValueError, KeyError, TypeError):
        records = []
    by_name = {r["name"]: r for r in records if isinstance(r, dict) and "name" in r}
    commit = git_commit()
    for name, entry in _VALIDATION.items():
        nodes = _NODES[name]
        by_name[name] = {
            **entry,
            "within": entry["error"] <= entry["tolerance"],  # the worst case's
            "cases": len(nodes),
            "tests_passed": not (nodes & _FAILED),
            "recorded_utc": now,
            "commit": commit,
        }
    VALIDATION_FILE.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"written_utc": now, "records": list(by_name.values())}, indent=1)
    VALIDATION_FILE.write_text(text + "\n")
