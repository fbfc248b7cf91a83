"""Checks shared by the configuration dataclasses."""

import math


def require_positive(config, *names: str) -> None:
    """Raises ValueError ``"<name> must be positive, got <value>"`` for the first of the named attributes of
    ``config`` that is not a finite positive number."""
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive, got {value!r}")


def require_positive_numbers(config, owner: str, *names: str) -> None:
    """Raises ValueError ``"<owner>.<name> must be a positive number, got <value>"`` for the first of the
    named attributes of ``config`` that is not a finite positive number (a scenario's fields: ``owner`` is
    the section that holds them)."""
    for name in names:
        value = getattr(config, name)
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ValueError(f"{owner}.{name} must be a positive number, got {value!r}")
