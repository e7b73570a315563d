"""The notebook in the documentation (docs/notebooks/figure4.ipynb), executed as a user runs
it: a fresh Jupyter kernel, every cell in order. Its cells assert what they state (Figure 4's
classes and rub end, the orbit's multiplier, the map's classes), so a failing assertion, or
any error, fails this test."""

from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).resolve().parents[1] / "docs" / "notebooks" / "figure4.ipynb"


@pytest.mark.slow
def test_the_notebook_runs_and_its_results_hold(tmp_path):
    import nbclient  # the test extra's: a missing one fails here, it does not skip
    import nbformat

    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})  # fmt: skip
    client.execute()  # raises CellExecutionError on any failing cell
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "persistent_rub -> transient_rub" in text and "max |mu| = 1.01251" in text
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 1  # the plot, once
