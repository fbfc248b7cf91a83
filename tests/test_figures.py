"""Figures a reader understands without the code: every axis of the Buzz-Wire run's figures and the study's
box plots has a label with its unit and every figure a title; a run whose ring never reached the wire draws
no empty path panels; a study's metric that no run of a mode defines reads "undefined", not 0."""

import numpy as np
import pandas as pd
import pytest

import vg_drake.study.summary as summary
import vg_drake.tasks.buzzwire.figures as figures
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario


@pytest.fixture
def drawn(monkeypatch):
    """The figures the modules save, kept (with their file names) instead of closed."""
    kept = {}

    def keep(figure, path, dpi=110):
        kept[path.name] = figure
        return path

    monkeypatch.setattr(figures, "save_figure", keep)
    monkeypatch.setattr(summary, "save_figure", keep)
    return kept


def _labelled(figure, curves: bool = True) -> None:
    """A title, a y label on every axis with data, an x label on the bottom one and, with ``curves``, a
    legend wherever an axis draws several lines."""
    axes = [axis for axis in figure.axes if axis.has_data()]
    assert axes and figure.axes[0].get_title()
    for axis in axes:
        assert axis.get_ylabel(), axis
        assert axis is not axes[-1] or axis.get_xlabel()
        if curves and len(axis.lines) > 1:
            assert axis.get_legend() is not None


def test_a_runs_figures_are_labelled_and_a_run_off_the_wire_has_no_path_panels(drawn, tmp_path):
    """The default run's four figures are titled, every axis labelled, the curves named; a run that ends
    in zone A (0.5 s) writes only the zones and the hand force."""
    _, record, setup = run_buzzwire(load_scenario(duration_s=6.0))
    assert 2 in set(record["zone"])
    paths = figures.save_buzzwire_figures(record, setup, tmp_path)
    assert [path.name for path in paths] == ["fig9.png", "path_error.png", "zones.png", "hand_force.png"]
    for figure in drawn.values():
        _labelled(figure)
    assert [text.get_text() for text in drawn["hand_force.png"].axes[0].get_legend().get_texts()] == [
        "F_x (W)",
        "F_y (W)",
        "F_z (W)",
        "|F_h|",
    ]
    drawn.clear()
    _, short, setup = run_buzzwire(load_scenario(duration_s=0.5))
    assert 2 not in set(short["zone"])
    names = [path.name for path in figures.save_buzzwire_figures(short, setup, tmp_path / "short")]
    assert names == ["zones.png", "hand_force.png"]


def test_study_box_plots_have_a_labelled_axis_with_units(drawn, tmp_path):
    """Each box plot's y axis names the metric with its unit, in that unit (mm for the tracking error: its
    boxes span 2.0-2.3 mm), and its x axis the guide mode."""
    table = pd.DataFrame(
        [
            {"guides": mode, "error": "", "max_path_error_m": 0.002 + k * 1e-4, "contacts": k}
            for mode in ("none", "proxy")
            for k in range(4)
        ]
    )
    summary.save_figures(table, ["guides"], tmp_path)
    box = drawn["box_max_path_error_m.png"].axes[0]
    assert box.get_ylabel() == "largest tracking error [mm]" and box.get_xlabel() == "guide mode"
    low, high = box.get_ylim()
    assert 1.5 < low < 2.0 and 2.3 < high < 3.0
    for figure in drawn.values():
        _labelled(figure, curves=False)


def test_an_undefined_metric_reads_undefined_in_the_mode_table():
    """A mode whose runs never reached the path (no tracking error) shows "undefined", not 0.00 mm; a mode
    with one run that did shows that run's value."""
    rows = [
        {"guides": "none", "error": "", "completed": False, "contacts": 0, "max_path_error_m": np.nan},
        {"guides": "none", "error": "", "completed": False, "contacts": 0, "max_path_error_m": np.nan},
        {"guides": "proxy", "error": "", "completed": True, "contacts": 0, "max_path_error_m": 0.0021},
        {"guides": "proxy", "error": "", "completed": False, "contacts": 0, "max_path_error_m": np.nan},
    ]
    table = summary.mode_table(pd.DataFrame(rows))
    assert "| none | 0/2 | 0/2 | 0 | undefined |" in table
    assert "| proxy | 1/2 | 0/2 | 0 | 2.10 |" in table
