"""Scenario files for any task: a task's scenario is a documented dataclass (composed of the blocks' own
config dataclasses), read from YAML with Drake's ``yaml_load_typed`` as an overlay on the task's built-in
file (:func:`load_overlay`), and changed one dotted field at a time from the command line or a study
(:func:`apply_setting`). ``package://vg_drake/...`` URLs name the shipped models (:func:`resolve`)."""

import dataclasses
import typing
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
    check_fields(schema, _parsed(file, path), f"scenario file {file!r}")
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


def _parsed(file: str, path: Path) -> dict:
    """The YAML file's mapping (a syntax error named with its line and column; an empty file or one that
    is not a mapping of fields refused)."""
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        problem = getattr(error, "problem", None) or first_line(error)
        raise ValueError(f"scenario file {file!r}: YAML syntax error{where}: {problem}") from error
    if data is None:
        raise ValueError(f"scenario file {file!r} is empty: give the fields to change (or no --scenario)")
    if not isinstance(data, dict):
        raise ValueError(f"scenario file {file!r} must be a mapping of scenario fields, got {data!r}")
    return data


def check_fields(schema: type, data: dict, where: str, prefix: str = "") -> None:
    """Raises ValueError naming the first field of ``data`` (a YAML mapping for the ``schema`` dataclass)
    that the schema does not have or whose value is not of its type (a number, an integer, a string, a
    boolean, a list, a section of fields), with the value: the errors ``yaml_load_typed`` gives without
    the field's name. ``where`` starts the message (the file); ``prefix`` is the section's dotted path."""
    hints = typing.get_type_hints(schema)
    for name, value in data.items():
        if name not in hints:
            section = prefix.rstrip(".") or "the scenario"
            known = ", ".join(sorted(hints))
            raise ValueError(f"{where}: unknown field {prefix + name!r} ({section} has {known})")
        _check_value(hints[name], value, where, f"{prefix}{name}")


_KINDS = {float: ((int, float), "a number"), int: ((int,), "an integer"), str: ((str,), "a string")}


def _check_value(expected, value, where: str, field: str) -> None:
    """``value`` of a field of type ``expected`` (see :func:`check_fields`)."""
    if dataclasses.is_dataclass(expected):
        if not isinstance(value, dict):
            raise ValueError(f"{where}: {field} is a section of fields, got {value!r}")
        check_fields(expected, value, where, f"{field}.")
    elif typing.get_origin(expected) is list:
        if not isinstance(value, list):
            raise ValueError(f"{where}: {field} must be a list, got {value!r}")
        (item,) = typing.get_args(expected)
        for k, element in enumerate(value):
            _check_value(item, element, where, f"{field}[{k}]")
    elif expected is bool and not isinstance(value, bool):
        raise ValueError(f"{where}: {field} must be true or false, got {value!r}")
    elif expected in _KINDS:
        kinds, name = _KINDS[expected]
        if expected is float and isinstance(value, str) and _is_number(value):
            return  # (YAML 1.1 reads 1e-3 as a string; Drake's loader reads it as the number)
        if isinstance(value, bool) or not isinstance(value, kinds):
            raise ValueError(f"{where}: {field} must be {name}, got {value!r}")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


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
    if dataclasses.is_dataclass(current):
        fields = ", ".join(f"{dotted.strip()}.{name}" for name in type(current).__dataclass_fields__)
        raise ValueError(f"setting {dotted.strip()!r} is a section: set one of its fields ({fields})")
    expected = list if isinstance(current, list) else type(current)
    if not isinstance(value, expected) or (isinstance(value, bool) and expected is not bool):
        kind = {list: "a list", bool: "true or false"}.get(expected) or _KINDS.get(expected, ((), "a value"))[
            1
        ]
        raise ValueError(f"setting {dotted.strip()!r} must be {kind} like {current!r}, got {text!r}")
    setattr(owner, names[-1], value)
