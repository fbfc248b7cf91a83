"""The notebooks run start to end (shortened by VG_DRAKE_NOTEBOOK_QUICK=1) in a scratch directory with
Jupyter's own inline figures, show the figures (and the Meshcat replay) they are meant to, and are committed
with their outputs cleared."""

import os
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))

# Per notebook: the figures it shows (image outputs) and the inline Meshcat replays (an HTML iframe).
SHOWN = {
    "01_admittance_virtual_robot": (1, 0),  # the three step responses against their closed forms
    "02_virtual_guides": (1, 0),  # the wall
    "03_buzzwire": (5, 1),  # Fig. 9, path error, zones, hand force; the mode comparison; the replay
    "04_passivity_and_stability": (3, 0),  # passivity over frequency, stability maps, run-time energy
    "05_study": (3, 0),  # box plots of contacts, effort and joint speed by mode
    "06_approach": (2, 0),  # the approach and tracking run; the operator pushing out through a wall
}


def test_there_are_the_six_notebooks():
    assert [path.stem for path in NOTEBOOKS] == sorted(SHOWN)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: path.stem)
def test_notebook_is_committed_without_outputs(path):
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{path.name} has outputs"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: path.stem)
def test_notebook_runs_and_shows_its_figures(path, tmp_path, monkeypatch):
    """No error output, and exactly the figures and replays of SHOWN: the kernel uses Jupyter's inline
    backend (MPLBACKEND is unset), so a library that switched the backend would show none."""
    monkeypatch.setenv("VG_DRAKE_NOTEBOOK_QUICK", "1")
    monkeypatch.delenv("MPLBACKEND", raising=False)
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute(env=dict(os.environ))
    outputs = [output for cell in notebook.cells for output in cell.get("outputs", [])]
    assert not [output for output in outputs if output.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    replays = [o for o in outputs if "<iframe srcdoc=" in o.get("data", {}).get("text/html", "")]
    assert (len(images), len(replays)) == SHOWN[path.stem]
    for image in images:
        assert len(image["data"]["image/png"]) > 5000  # a drawn figure, not an empty canvas
    for replay in replays:
        assert len(replay["data"]["text/html"]) > 100_000  # the scene and its recording inside
