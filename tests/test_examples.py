"""The examples run as they are shipped: the walkthrough notebook, executed.

It needs Jupyter's client and kernel, pandas, scikit-learn and matplotlib
(all in the test extra) and skips without them.
"""

from __future__ import annotations

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "door_walkthrough.ipynb"


def _outputs(notebook) -> str:
    texts = []
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "error":
                raise AssertionError(f"{output['ename']}: {output['evalue']}")
            texts.append(output.get("text", "") or output.get("data", {}).get("text/plain", ""))
    return "\n".join(texts)


def test_the_walkthrough_notebook_runs_and_writes_only_into_a_temporary_folder(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    for module in ("ipykernel", "pandas", "sklearn", "matplotlib"):
        pytest.importorskip(module)
    examples_before = sorted(p.name for p in NOTEBOOK.parent.iterdir())
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not cell.get("outputs") for cell in notebook.cells)   # shipped unexecuted
    nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = _outputs(notebook)
    assert "learnt from 60 doors" in text and "5-fold accuracy" in text
    assert "open it with 'down' at its 'left'" in text
    assert "['door_model.pl', 'new_door.png']" in text
    assert list(tmp_path.iterdir()) == []          # its working folder stays empty
    assert sorted(p.name for p in NOTEBOOK.parent.iterdir()) == examples_before
