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


def test_ratios_to_the_bare_plant_are_per_round(report):
    """in_bare_plant_steps takes each round's ratio to the bare plant of the same round, then the median
    (a drift that slows both alike cancels); the bare entry is left out; a bare name not sampled or a
    round count that differs is a ValueError naming it."""
    samples = {"bare": [10.0, 20.0, 40.0], "part": [50.0, 100.0, 160.0], "other": [30.0, 40.0, 200.0]}
    assert report.in_bare_plant_steps(samples, "bare") == {"part": 5.0, "other": 3.0}
    with pytest.raises(ValueError, match=r"bare must name one of the samples .*'plant'"):
        report.in_bare_plant_steps(samples, "plant")
    with pytest.raises(ValueError, match="'part' has 2 rounds, 'bare' 3"):
        report.in_bare_plant_steps({"bare": [1.0, 2.0, 3.0], "part": [1.0, 2.0]}, "bare")


def test_the_floors_reach_the_page_against_their_targets(report):
    """The push floor, the wiring floor and the ceiling are given in bare-plant steps with what each leaves
    of issue #28's targets; python_floor's in-loop slowdown reaches the page."""
    push = {
        "target_bare_plant_steps": 4.0,
        "floor_part": "push_free_math",
        "parts": {
            "push_free_math": {
                "median_us_per_step": 151.6,
                "best_us_per_step": 147.2,
                "median_realtime_factor": 6.59,
                "bare_plant_steps": 5.43,
            }
        },
    }
    wiring = {
        "target_bare_plant_steps": 12.0,
        "wirings": {
            "state_outputs": {
                "median_us_per_step": 204.8,
                "best_us_per_step": 200.4,
                "bare_plant_steps": 7.24,
            }
        },
    }
    ceiling = {
        "real_us_per_step": 520.0,
        "real_realtime_factor": 1.92,
        "real_bare_plant_steps": 18.5,
        "floor_us_per_step": 300.0,
        "ceiling_realtime_factor": 3.33,
        "floor_bare_plant_steps": 10.25,
        "python_math_us_per_step": 220.0,
        "target_bare_plant_steps": 12.0,
    }
    python_floor = {
        "framework_us_per_system_step": {"discrete update, 5 systems": 5.49},
        "callbacks_per_step": 10.3,
        "tool_load_us_alone": 9.16,
        "tool_load_us_caches_evicted": 18.0,
        "tool_load_us_in_loop": 39.89,
    }
    reports = {
        "push_floor": push,
        "wiring_floor": wiring,
        "buzzwire_ceiling": ceiling,
        "python_floor": python_floor,
    }
    page = report.page(reports, [])
    assert "| `push_free_math` | 151.6 | 147.2 | 6.59× | 5.4 |" in page
    assert "a step of 4 bare-plant steps; the floor of the push diagram" in page
    assert "is 5.4, above the target." in page
    assert "| `state_outputs` | 204.8 | 200.4 | 7.2 |" in page
    assert "(5× real time) leaves 4.8 bare-plant steps for all the math" in page
    assert "| the Python math (the difference) | 220 | | 8.2 |" in page
    assert "leaves 1.8 bare-plant steps for all the Python math, which takes 8.2 now." in page
    assert "| discrete update, 5 systems | 5.5 |" in page
    assert "Python callbacks a Buzz-Wire step (zone C): 10.3." in page
    assert "| inside a Buzz-Wire run | 39.9 |" in page
