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
    "05_study": (4, 0),  # box plots of contacts, effort and joint speed by mode; time etc. by clearance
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
    text = "".join(output.get("text", "") for output in outputs if output.output_type == "stream")
    for noise in ("UserWarning", "Clarabel returns", "SCS solved", "LOG ERROR"):
        assert noise not in text, f"{path.name} prints {noise!r}"
    assert not {"study.yaml", "study_results"} & {item.name for item in tmp_path.iterdir()}
    CLAIMS.get(path.stem, lambda text: None)(text)


def _closed_forms_hold_with_the_bound_off(text: str) -> None:
    """Notebook 01's claim: with the joint acceleration bound off, the sampled velocity level stays within
    one step's motion of Eq. 17's closed form (F h / D = 0.1 mm for its 2 N, 20 N s/m, 1 ms), and with the
    bound on it misses it by more (the kink it explains)."""
    deviation = {
        line.split(":")[0]: float(line.rsplit("form ", 1)[1].split(" mm")[0])
        for line in text.splitlines()
        if "largest deviation from the closed form" in line
    }
    one_step_mm = 1e3 * 2.0 * 0.001 / 20.0
    assert deviation["velocity (Eq. 17), acceleration bound off"] <= one_step_mm + 1e-3
    assert deviation["velocity (Eq. 17)"] > 3 * one_step_mm


def _clearance_section_shows_the_steering_law(text: str) -> None:
    """Notebook 05's clearance section: it prints, per mode and ring, the means its figure draws, for every
    mode and both rings of the quick study; without guides the narrowest ring takes longer than the widest
    (the steering law: the operator slows where the tunnel is narrow), and it touches the wire more."""
    means = {}
    for line in text.splitlines():
        if line.startswith("clearance: "):
            words = line.split()
            means[(words[1], words[2], words[4])] = float(words[6])
    for mode in ("none", "admittance", "proxy"):
        for ring in ("R=4.5", "R=11.5"):
            assert (f"guides={mode}", ring, "completion_time_s") in means, (mode, ring, sorted(means))
    narrow, wide = ("guides=none", "R=4.5"), ("guides=none", "R=11.5")
    assert means[(*narrow, "completion_time_s")] > 1.2 * means[(*wide, "completion_time_s")]
    assert means[(*narrow, "contacts")] > means[(*wide, "contacts")]


CLAIMS = {
    "01_admittance_virtual_robot": _closed_forms_hold_with_the_bound_off,
    "05_study": _clearance_section_shows_the_steering_law,
}
