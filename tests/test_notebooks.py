"""Every notebook runs top to bottom (short horizon: SPRAYER_DRAKE_FAST=1),
and every figure it draws is shown as an image.

Policy: notebooks are kept in git without outputs, so nothing stale is
ever shown; running them makes the outputs. A cell whose last line returns
a figure carries the tag ``figure``."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from sprayer_drake.core.settings import FAST_ENV

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

NOTEBOOKS = sorted(
    (Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb")
)


def test_there_are_notebooks():
    assert [p.name[:2] for p in NOTEBOOKS] == [
        "01",
        "02",
        "03",
        "04",
        "05",
        "06",
        "07",
    ]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_stored_without_outputs(path):
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path, tmp_path, monkeypatch):
    monkeypatch.setenv(FAST_ENV, "1")
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError on any failing cell
    for index, cell in enumerate(notebook.cells):
        outputs = cell.get("outputs", [])
        for output in outputs:
            assert output.get("output_type") != "error"
            text = output.get("data", {}).get("text/plain", "")
            assert not (
                "<Figure size" in text
                and "image/png" not in output.get("data", {})
            ), f"cell {index} shows a figure as text, not as an image"
        if "figure" in cell.get("metadata", {}).get("tags", []):
            assert any("image/png" in o.get("data", {}) for o in outputs), (
                f"figure cell {index} produced no image"
            )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_figure_cells_are_tagged(path):
    """Every cell that ends by returning a figure is tagged ``figure`` (so
    the test above checks it drew one)."""
    notebook = nbformat.read(path, as_version=4)
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type != "code" or not cell.source.strip():
            continue
        last = cell.source.strip().splitlines()[-1]
        returns_figure = "_figure(" in last or last.strip() == "fig"
        tagged = "figure" in cell.metadata.get("tags", [])
        assert returns_figure == tagged, f"cell {index}: {last!r}"
