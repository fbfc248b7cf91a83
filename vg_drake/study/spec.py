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

A study file must define its runs: a non-empty ``grid``, a non-empty ``runs`` list or ``repetitions`` above
one (an empty file, or an empty grid, is an error rather than one default run).

Every run's scenario is complete and validated when the study is loaded (for Buzz-Wire that includes
fitting its wire), so a bad field or an unfittable wire fails before any run starts, naming the field, the
file and the run. A run's key is a hash of what determines its result: its full scenario, the content of
every file the scenario names (a wire CSV changed in place is a new run) and the package's version. The same
run in another study or a rerun has the same key.
"""

import copy
import dataclasses
import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from vg_drake import __version__
from vg_drake.catalog import task
from vg_drake.scenarios import apply_setting, resolve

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
    """A stable hash (16 hex digits) of what determines a run's result: :func:`scenario_json`, the content
    of every file the scenario names (:func:`files_named`) and the package's version."""
    digest = hashlib.sha256(scenario_json(scenario).encode())
    digest.update(__version__.encode())
    for path in files_named(scenario):  # (their names are in the scenario; their place on disk is not)
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def files_named(scenario) -> list[Path]:
    """The files a scenario names: every text field that is a ``package://vg_drake/`` URL or looks like a
    path (a ``/`` or a file suffix) and names an existing file, resolved, in field order."""

    def texts(value):
        if isinstance(value, str):
            yield value
        elif isinstance(value, dict):
            for item in value.values():
                yield from texts(item)
        elif isinstance(value, list | tuple):
            for item in value:
                yield from texts(item)

    paths = []
    for text in texts(dataclasses.asdict(scenario)):
        if text.startswith("package://") or "/" in text or Path(text).suffix:
            path = resolve(text)
            if path.is_file() and path not in paths:
                paths.append(path)
    return paths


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
    grid = data.get("grid", {})
    explicit = data.get("runs", [{}])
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
    _require_runs(file, data, grid, explicit, repetitions)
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


def _require_runs(file, data: dict, grid: dict, explicit: list, repetitions: int) -> None:
    """An empty grid or runs list, or a file that defines no runs, is an error (not one default run)."""
    for label, given in (("grid", grid), ("runs", explicit)):
        if label in data and not given:
            raise ValueError(f"study file {str(file)!r}: {label!r} is empty: give it at least one entry")
    if "grid" not in data and "runs" not in data and repetitions == 1:
        raise ValueError(
            f"study file {str(file)!r} defines no runs: give a 'grid' of factors, a list of 'runs' or "
            "'repetitions' above 1"
        )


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
