"""examples/waverider.ipynb runs from top to bottom without an error (nbclient, the .venv's
ipykernel), so that the notebook cannot rot (issue 14). Needs dist/*.fmu (`make fmus`)."""
import nbformat
from nbclient import NotebookClient

from conftest import ROOT


def test_notebook_runs():
    path = ROOT / "examples" / "waverider.ipynb"
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT / "examples")}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "fmpy through the FMUs vs native" in text and "diverged" in text
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= 2  # the two figures
