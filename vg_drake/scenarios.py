"""Scenario files for any task: a task's scenario is a documented dataclass (composed of the blocks' own
config dataclasses), read from YAML with Drake's ``yaml_load_typed`` as an overlay on the task's built-in
file (:func:`load_overlay`), and changed one dotted field at a time from the command line or a study
(:func:`apply_setting`). ``package://vg_drake/...`` URLs name the shipped models (:func:`resolve`)."""

from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load, yaml_load_typed

from vg_drake.robot.models import models_dir


def resolve(url: str) -> Path:
    """A ``package://vg_drake/...`` URL or a file path, as a path."""
    prefix = "package://vg_drake/"
    return models_dir() / url[len(prefix) :] if url.startswith(prefix) else Path(url)


def first_line(error: Exception) -> str:
    """The first line of an error's message (or its type's name)."""
    return str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__


def load_overlay(schema: type, default_file: str | None, file: str | None = None, **overrides):
    """The ``schema`` dataclass's defaults overlaid with ``default_file`` (the task's built-in scenario,
    where its values are not the dataclasses' defaults; None: none), then with ``file`` if given, then with
    the top-level ``overrides`` (:func:`read_overlay`). Not validated here (the task's ``validate`` is)."""
    scenario = schema() if default_file is None else read_overlay(schema, default_file, schema())
    if file is not None and (default_file is None or resolve(file) != resolve(default_file)):
        scenario = read_overlay(schema, file, scenario)
    apply_overrides(scenario, overrides)
    return scenario


def scenario_yaml(scenario) -> str:
    """The scenario dataclass as YAML, every field (what :func:`read_overlay` reads back)."""
    return yaml_dump_typed(scenario)


def apply_overrides(scenario, overrides: dict) -> None:
    """Sets top-level fields of a scenario dataclass (``guides="none"``); an unknown one is an error naming
    it."""
    for name, value in overrides.items():
        if name not in type(scenario).__dataclass_fields__:
            raise ValueError(f"unknown scenario field {name!r}")
        setattr(scenario, name, value)


def read_overlay(schema: type, file: str, defaults=None):
    """The ``schema`` dataclass read from the YAML ``file`` (a path or package URL) over ``defaults``: the
    file may give any subset of the fields (every field when ``defaults`` is None); an unknown key is an
    error naming it. Errors are ValueErrors naming the file."""
    path = resolve(file)
    if not path.is_file():
        raise ValueError(f"scenario file {file!r} does not exist")
    try:
        return yaml_load_typed(
            schema=schema,
            filename=str(path),
            defaults=defaults,
            allow_schema_with_no_yaml=defaults is not None,
            allow_yaml_with_no_schema=False,
        )
    except (RuntimeError, ValueError, TypeError, yaml.YAMLError) as error:
        raise ValueError(f"scenario file {file!r}: {first_line(error)}") from error


def apply_setting(scenario, setting: str) -> None:
    """Applies one ``path.to.field=value`` setting (``operator.preferred_speed_m_per_s=0.3``) to a scenario
    dataclass: the value is read as YAML (a number, a list ``[0.5, -0.2, 0.35]``, a string) and must have the
    field's type; an unknown field is an error naming it. The scenario is not validated here (call
    ``validate``)."""
    if "=" not in setting:
        raise ValueError(f"a setting must be FIELD=VALUE, got {setting!r}")
    dotted, text = setting.split("=", 1)
    names = dotted.strip().split(".")
    owner = scenario
    for depth, name in enumerate(names):
        fields = getattr(type(owner), "__dataclass_fields__", {})
        if name not in fields:
            known = ", ".join(sorted(fields))
            where = ".".join(names[:depth]) or "the scenario"
            raise ValueError(f"unknown scenario field {dotted.strip()!r}: {where} has {known}")
        if depth < len(names) - 1:
            owner = getattr(owner, name)
    current = getattr(owner, names[-1])
    try:
        value = yaml_load(data=f"value: {text}")["value"]
    except (RuntimeError, yaml.YAMLError) as error:
        raise ValueError(f"setting {dotted.strip()!r}: cannot read {text!r}: {first_line(error)}") from error
    if isinstance(current, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if isinstance(current, float) and isinstance(value, str):
        try:  # YAML 1.1 reads 2e9 as a string: a number in Python's notation is a number
            value = float(value)
        except ValueError:
            pass
    expected = list if isinstance(current, list) else type(current)
    if hasattr(type(current), "__dataclass_fields__") or not isinstance(value, expected):
        raise ValueError(
            f"setting {dotted.strip()!r} must be a {type(current).__name__} like {current!r}, got {text!r}"
        )
    setattr(owner, names[-1], value)
