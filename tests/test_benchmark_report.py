"""benchmarks/report.py's page: the default diagram's Python systems are the ones the Buzz-Wire diagram
really holds, and every figure of a benchmark's JSON reaches the page with its command and date."""

import json
from pathlib import Path

import pytest
from pydrake.systems.framework import Diagram, LeafSystem


@pytest.fixture
def report(monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import report

    return report


def test_the_python_systems_are_the_diagrams_own(report):
    """The listed systems are exactly the Python LeafSystems of make_buzzwire's diagram, found
    independently (the Fig. 1 blocks among them), none of Drake's C++ ones."""
    from vg_drake.tasks.buzzwire.diagram import make_buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    names = report.python_systems()
    diagram, _, _ = make_buzzwire(load_scenario())
    expected = set()
    stack = [diagram]
    while stack:
        system = stack.pop()
        for child in system.GetSystems():
            if isinstance(child, Diagram):
                stack.append(child)
            elif isinstance(child, LeafSystem) and type(child).__module__.startswith("vg_drake"):
                expected.add(type(child).__name__)
    assert {name.split("(")[-1].rstrip(")") for name in names} == expected
    for block in ("HumanOperator", "AdmittanceVirtualRobot", "GuideSelector", "PathProxy"):
        assert block in expected
    assert not any("MultibodyPlant" in name for name in names)


def test_every_figure_of_a_report_reaches_the_page(report, tmp_path):
    """A realtime report's runs, ratio and date appear on the page, with the command that made them; a
    benchmark without a report says it has not run."""
    realtime = {
        "runs": [
            {
                "realtime_factor": 2.345,
                "us_per_step": 426.4,
                "bare_plant_us_per_step": 21.25,
                "steps_per_bare_plant_step": 20.07,
            }
        ],
        "median_realtime_factor": 2.345,
        "median_steps_per_bare_plant_step": 20.07,
        "machine": "Linux-test",
        "measured": "2026-12-18T19:00:00",
    }
    page = report.page({"buzzwire_realtime": json.loads(json.dumps(realtime))}, ["operator (HumanOperator)"])
    assert "| 0 | 2.35× | 426 | 21.2 | 20.1 |" in page
    assert "**2.35×** real time, 20.1 bare-plant steps a step" in page
    assert "`python benchmarks/buzzwire_realtime.py`, measured 2026-12-18T19:00:00 on `Linux-test`" in page
    assert "`python benchmarks/push_floor.py`, not run yet." in page
    assert "## Python systems in the default Buzz-Wire diagram: 1" in page


def test_the_cold_start_reaches_the_page(report):
    """benchmarks/cold_start.py's report: both warm-ups with their parts and the first progress line."""
    cold = {
        "cpu_count": 2,
        "parallel": {
            "wall_s": 37.12,
            "total_s": 35.6,
            "parts_s": {"robot": 28.2, "task": 23.4, "commands": 6.1},
        },
        "serial": {
            "wall_s": 70.04,
            "total_s": 68.0,
            "parts_s": {"robot": 40.0, "task": 22.0, "commands": 6.0},
        },
        "first_progress_line_s": 7.25,
    }
    page = report.page({"cold_start": cold}, [])
    assert "| default jobs (parallel) | 37.1 | robot 28.2, task 23.4, commands 6.1 |" in page
    assert "| `--jobs 1` | 70.0 | robot 40.0, task 22.0, commands 6.0 |" in page
    assert (
        "On 2 cores. The first `vg-drake buzzwire` on that cache printed its first progress line after 7.2 s"
        in page
    )
