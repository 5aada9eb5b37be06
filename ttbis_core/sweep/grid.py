"""Grid parsing: ``--grid`` specifications and values as text, grids as lists of points.

Text comes from the command line (:func:`parse_value`, :func:`parse_grid_spec`); a grid is a
mapping ``name -> values`` or a list of override dicts (:func:`grid_points`). Names are checked
against a scenario by :func:`check_names`, with the same one-line "did you mean" message as
the overrides of a single run.
"""

from __future__ import annotations

import decimal
import itertools
import re
from collections.abc import Iterable, Mapping

import numpy as np

from ..cases import override_names, unknown_name_message
from ..errors import ParameterError, TTBISError

__all__ = ["check_names", "grid_points", "parse_grid_spec", "parse_value"]

_INT_TEXT = re.compile(r"[+-]?\d+")
_MAX_RANGE = 10_000_000


def parse_value(text: str) -> bool | int | float | str:
    """Convert command-line text to a Python value.

    Parameters
    ----------
    text : str
        The text, e.g. ``"true"``, ``"3"``, ``"0.5"`` or ``"newmark"``.

    Returns
    -------
    bool or int or float or str
        ``True``/``False`` for true/false (any case), an int if the text looks like an integer,
        a float if it parses as one, else the stripped text itself.
    """
    stripped = text.strip()
    lowered = stripped.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    if _INT_TEXT.fullmatch(stripped):
        return int(stripped)
    try:
        return float(stripped)
    except ValueError:
        return stripped


def parse_grid_spec(spec: str) -> list:
    """Expand a grid specification into a list of values.

    Parameters
    ----------
    spec : str
        Either ``start:stop:step`` (stop included when it lands on the grid, e.g. ``2:150:1``
        gives 149 values; ints when all three are integers, floats otherwise) or a comma list
        such as ``true,false`` or ``0.1,0.5,1`` (each item read with :func:`parse_value`).

    Returns
    -------
    list
        The values, in order.

    Raises
    ------
    ttbis_core.TTBISError
        If the specification is malformed or gives no value.
    """
    if ":" in spec:
        return _parse_range(spec)
    items = spec.split(",")
    if any(not item.strip() for item in items):
        raise TTBISError(f"empty value in list {spec!r}")
    return [parse_value(item) for item in items]


def _parse_range(spec):
    """Expand ``start:stop:step`` exactly (decimal arithmetic, no float drift)."""
    parts = spec.split(":")
    if len(parts) != 3:
        raise TTBISError(f"expected start:stop:step, got {spec!r}")
    start, stop, step = (_decimal(part, spec) for part in parts)
    if step == 0:
        raise TTBISError(f"step is zero in {spec!r}")
    count = int((stop - start) / step) + 1
    if (stop - start) / step < 0:
        raise TTBISError(f"range {spec!r} is empty")
    if count > _MAX_RANGE:
        raise TTBISError(f"range {spec!r} has {count} values, more than {_MAX_RANGE}")
    cast = int if all(_INT_TEXT.fullmatch(part.strip()) for part in parts) else float
    return [cast(start + i * step) for i in range(count)]


def _decimal(text, spec):
    """Parse one bound of a range as a finite decimal."""
    try:
        value = decimal.Decimal(text.strip())
    except decimal.InvalidOperation:
        raise TTBISError(f"{text!r} is not a number in {spec!r}") from None
    if not value.is_finite():
        raise TTBISError(f"{text!r} is not a finite number in {spec!r}")
    return value


def grid_points(grid: Mapping | Iterable[Mapping]) -> list[dict]:
    """List the points of a parameter grid.

    Parameters
    ----------
    grid : dict or list of dict
        Either a mapping ``name -> list of values`` (all combinations, the first name varying
        slowest; a scalar counts as a one-value list) or an explicit list of override dicts.

    Returns
    -------
    list of dict
        One override dict per point, in order. NumPy scalars are turned into Python scalars.

    Raises
    ------
    ttbis_core.TTBISError
        If ``grid`` is neither form.
    """
    if isinstance(grid, Mapping):
        names = [_check_name(name) for name in grid]
        columns = [_as_values(grid[name]) for name in names]
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]
    if isinstance(grid, Iterable) and not isinstance(grid, str):
        return [_as_point(point) for point in grid]
    raise TTBISError("grid must be a dict of name -> values or a list of override dicts")


def check_names(scenario: object, names: Iterable[str]) -> None:
    """Refuse override names the scenario does not have (a typo would fail every run).

    Parameters
    ----------
    scenario : Scenario
        The scenario the names are meant for.
    names : iterable of str
        The names, e.g. the keys of a grid or of its points.

    Raises
    ------
    ttbis_core.ParameterError
        For the first unknown name, in one line with close matches ("did you mean").
    """
    valid = set(override_names(scenario))
    unknown = next((name for name in names if name not in valid), None)
    if unknown is not None:
        raise ParameterError(unknown_name_message(scenario, unknown))


def _check_name(name):
    """Accept a parameter name only if it is a non-empty string."""
    if not isinstance(name, str) or not name:
        raise TTBISError(f"parameter names must be non-empty strings, got {name!r}")
    return name


def _as_values(values):
    """Turn one grid entry into a list of plain Python values."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        values = [values]
    return [_plain(value) for value in values]


def _as_point(point):
    """Validate one explicit override dict."""
    if not isinstance(point, Mapping):
        raise TTBISError(f"grid points must be dicts of overrides, got {point!r}")
    return {_check_name(name): _plain(value) for name, value in point.items()}


def _plain(value):
    """Turn a NumPy scalar into the matching Python scalar."""
    return value.item() if isinstance(value, np.generic) else value
