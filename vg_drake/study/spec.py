"""A study file: a base scenario and the factors to vary, expanded into runs.

The YAML holds:

- ``task``: the task of the catalog the runs are of (:mod:`vg_drake.catalog`: ``buzzwire``, the default,
  or ``approach``);
- ``base``: a scenario overlay (any subset of the scenario's fields, as a scenario file), or
  ``base_file``: a scenario file (relative to the study file's folder); both may be given, ``base`` last;
- ``grid``: factors of a full grid, ``FIELD: [values]`` with the scenario's dotted field names
  (``guides``, ``operator.preferred_speed_m_per_s``, ``wire.csv``, ``admittance.damping``...); a seed range
  may be written ``{range: [first, stop]}`` (stop excluded, as Python's ``range``);
- ``runs``: an explicit list of ``{FIELD: value}`` settings, each a run (crossed with the grid if both);
- ``repetitions``: how many times each cell runs (repetition k adds ``k * seed_stride`` to the operator's
  seed, default stride 1000, so repetitions are other operators);
- ``until_complete``: end each run when the task is done (default true).

Every run's scenario is complete and validated when the study is loaded, so a bad field fails before any
run, naming the field and the run. A run's key is a hash of its full scenario: the same run in another study
or a rerun has the same key.
"""

import copy
import dataclasses
import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from vg_drake.catalog import task
from vg_drake.scenarios import apply_setting

STUDY_FIELDS = (
    "task",
    "base",
    "base_file",
    "grid",
    "runs",
    "repetitions",
    "seed_stride",
    "until_complete",
    "name",
)


@dataclass(frozen=True)
class StudyRun:
    """One run of a study: the settings that made it (dotted field -> value), its repetition, its full
    scenario and the key (a hash of the scenario)."""

    settings: dict
    repetition: int
    scenario: object
    key: str


@dataclass
class Study:
    """A parsed study file (see the module doc)."""

    name: str
    task: str = "buzzwire"
    runs: list[StudyRun] = field(default_factory=list)
    until_complete: bool = True
    factors: list[str] = field(default_factory=list)


def scenario_json(scenario) -> str:
    """The whole scenario as JSON, its fields sorted (the same text for the same scenario)."""
    return json.dumps(dataclasses.asdict(scenario), sort_keys=True, default=float)


def scenario_key(scenario) -> str:
    """A stable hash of :func:`scenario_json`: 16 hex digits."""
    return hashlib.sha256(scenario_json(scenario).encode()).hexdigest()[:16]


def _values(name: str, spec) -> list:
    if isinstance(spec, dict) and set(spec) == {"range"}:
        bounds = spec["range"]
        if not (isinstance(bounds, list) and len(bounds) == 2 and all(isinstance(b, int) for b in bounds)):
            raise ValueError(f"grid.{name}: range must be [first, stop] integers, got {bounds!r}")
        return list(range(*bounds))
    if not isinstance(spec, list) or not spec:
        raise ValueError(f"grid.{name} must be a non-empty list of values or {{range: [first, stop]}}")
    return spec


def _setting(name: str, value) -> str:
    return f"{name}={json.dumps(value)}"


def load_study(file: str | Path) -> Study:
    """Reads and expands a study file; raises ValueError naming the field (and the run) that is wrong."""
    path = Path(file)
    if not path.is_file():
        raise ValueError(f"study file {str(file)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as error:
        raise ValueError(f"study file {str(file)!r}: {str(error).splitlines()[0]}") from error
    if not isinstance(data, dict):
        raise ValueError(f"study file {str(file)!r} must be a mapping of {', '.join(STUDY_FIELDS)}")
    unknown = sorted(set(data) - set(STUDY_FIELDS))
    if unknown:
        raise ValueError(
            f"study file {str(file)!r}: unknown fields {unknown}; known: {', '.join(STUDY_FIELDS)}"
        )
    base_file = data.get("base_file")
    if base_file is not None:
        base_file = str((path.parent / base_file).resolve())
    base_overlay = data.get("base") or {}
    if not isinstance(base_overlay, dict):
        raise ValueError(f"study field 'base' must be a scenario overlay (a mapping), got {base_overlay!r}")
    grid = data.get("grid") or {}
    explicit = data.get("runs") or [{}]
    if not isinstance(grid, dict) or not isinstance(explicit, list):
        raise ValueError("study fields 'grid' (a mapping) and 'runs' (a list) have the wrong form")
    repetitions, stride = data.get("repetitions", 1), data.get("seed_stride", 1000)
    for label, value in (("repetitions", repetitions), ("seed_stride", stride)):
        if not (isinstance(value, int) and value >= 1):
            raise ValueError(f"study field {label!r} must be a positive integer, got {value!r}")
    until_complete = data.get("until_complete", True)
    if not isinstance(until_complete, bool):
        raise ValueError(f"study field 'until_complete' must be true or false, got {until_complete!r}")
    task_name = data.get("task", "buzzwire")
    try:
        entry = task(task_name)
    except ValueError as error:
        raise ValueError(f"study field 'task': {error}") from error
    base = entry.load_scenario(base_file)
    for name, value in _flatten(base_overlay):
        try:
            _apply(base, name, value, path.parent)
        except ValueError as error:
            raise ValueError(f"study base: {error}") from error
    names = list(grid)
    cells = [
        dict(zip(names, combo, strict=True))
        for combo in itertools.product(*(_values(n, grid[n]) for n in names))
    ]
    study = Study(name=str(data.get("name") or path.stem), task=task_name, until_complete=until_complete)
    factors = set(names)
    for number, extra in enumerate(explicit):
        if not isinstance(extra, dict):
            raise ValueError(f"study runs[{number}] must be a mapping FIELD: value, got {extra!r}")
        factors |= set(extra)
        for cell in cells:
            settings = {**cell, **extra}
            for repetition in range(repetitions):
                scenario = copy.deepcopy(base)
                for name, value in settings.items():
                    try:
                        _apply(scenario, name, value, path.parent)
                    except ValueError as error:
                        raise ValueError(f"study run {settings}: {error}") from error
                scenario.operator.seed += repetition * stride
                try:
                    scenario.validate()
                except ValueError as error:
                    raise ValueError(f"study run {settings}: {error}") from error
                study.runs.append(StudyRun(settings, repetition, scenario, scenario_key(scenario)))
    study.factors = sorted(factors)
    keys = [run.key for run in study.runs]
    if len(set(keys)) != len(keys):
        raise ValueError("study has runs with the same scenario twice: vary the seed or drop repetitions")
    return study


def _apply(scenario, name: str, value, folder: Path) -> None:
    """One setting; a relative ``wire.csv`` is taken from the study file's folder."""
    if name == "wire.csv" and isinstance(value, str) and not value.startswith("package://"):
        value = str((folder / value).resolve())
    apply_setting(scenario, _setting(name, value))


def _flatten(mapping: dict, prefix: str = ""):
    for name, value in mapping.items():
        if isinstance(value, dict):
            yield from _flatten(value, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", value
