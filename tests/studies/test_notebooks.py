"""The example notebooks execute top to bottom without error or warning and show their figures."""
from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))
#: Figures (image/png outputs) each notebook must show.
FIGURES = {"muscle_components": 2, "spatial_ankle": 2, "zajac_gordon": 1}
WARNING_TEXT = re.compile(r"warning|inf detected|nan detected|deprecat", re.IGNORECASE)


def test_there_are_notebooks():
    assert NOTEBOOKS
    assert {p.stem for p in NOTEBOOKS} == set(FIGURES)


@pytest.fixture(scope="module", params=NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def executed(request):
    path = request.param
    notebook = nbformat.read(path, as_version=4)
    NotebookClient(notebook, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    return path.stem, outputs


def test_notebook_runs(executed):
    _, outputs = executed
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert any("text/latex" in o.get("data", {}) for o in outputs)  # the equations rendered


def test_notebook_prints_nothing_on_stderr_and_no_warning(executed):
    _, outputs = executed
    assert [o.text for o in outputs if o.get("output_type") == "stream" and o.get("name") == "stderr"] == []
    texts = [o.get("text", "") for o in outputs] + [o.get("data", {}).get("text/plain", "") for o in outputs]
    assert [t for t in texts if WARNING_TEXT.search(t)] == []


def test_notebook_shows_its_figures(executed):
    name, outputs = executed
    assert sum("image/png" in o.get("data", {}) for o in outputs) == FIGURES[name]
