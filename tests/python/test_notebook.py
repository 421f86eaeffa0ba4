"""examples/fuel_cell.ipynb executed headless (nbclient), so the example cannot rot: its cells
assert the design is accepted, certified and verified and that the proposed controller beats
the baseline."""
import os

import pytest

from conftest import SOURCE_DIR

nbformat = pytest.importorskip("nbformat", reason="python3-nbformat is not installed")
nbclient = pytest.importorskip("nbclient", reason="python3-nbclient is not installed")


def test_fuel_cell_notebook_runs(tmp_path):
    path = os.path.join(SOURCE_DIR, "examples", "fuel_cell.ipynb")
    notebook = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    client.execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert (tmp_path / "fuel_cell_states.png").stat().st_size > 1000
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "VERIFIED" in text
