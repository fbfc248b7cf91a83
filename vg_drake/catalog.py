"""The tasks the command line and studies know, by name: each a :class:`TaskEntry` (how to load its
scenario and run it). A task package registers here; nothing in the framework imports this."""

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class TaskEntry:
    """A task as the command line and studies run it.

    Attributes:
        name: the task's name (``vg-drake run NAME``, a study's ``task:``).
        summary: one line for ``--help``.
        schema: its scenario dataclass (a study's rows are read back with it).
        load_scenario: ``(file=None, **overrides) -> scenario``: the built-in scenario overlaid by a file.
        run: ``(scenario, until_complete) -> metrics``: one simulated run.
    """

    name: str
    summary: str
    schema: type
    load_scenario: Callable
    run: Callable


def _buzzwire() -> TaskEntry:
    from vg_drake.tasks.buzzwire.diagram import run_buzzwire
    from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario, load_scenario

    def run(scenario, until_complete: bool) -> dict:
        return run_buzzwire(scenario, until_complete=until_complete)[0]

    return TaskEntry(
        "buzzwire", "the paper's Buzz-Wire experiment (Sec. 4)", BuzzWireScenario, load_scenario, run
    )


def _approach() -> TaskEntry:
    from vg_drake.tasks.approach import ApproachScenario, load_scenario, run_approach

    def run(scenario, until_complete: bool) -> dict:
        return run_approach(scenario, until_complete=until_complete)[0]

    return TaskEntry(
        "approach",
        "approach a path within three walls, then track it with the proxy (Sec. 3.2, Figs. 4-5)",
        ApproachScenario,
        load_scenario,
        run,
    )


# Loaded on demand: a task's modules import Drake's systems, which the command line's --help does not need.
_TASKS: dict[str, Callable[[], TaskEntry]] = {"buzzwire": _buzzwire, "approach": _approach}
TASK_NAMES = tuple(_TASKS)


def task(name: str) -> TaskEntry:
    """The task called ``name``; ValueError naming the known ones otherwise."""
    if name not in _TASKS:
        raise ValueError(f"unknown task {name!r}: the tasks are {', '.join(TASK_NAMES)}")
    return _TASKS[name]()
