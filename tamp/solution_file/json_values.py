"""Conversion of property values and details to JSON-ready plain data."""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Mapping, Set
from typing import Any

import numpy as np

__all__ = ["finite_or_none", "jsonable"]


def finite_or_none(x: float) -> float | None:
    """``x`` when finite, else None (JSON has no infinity; a failure's cost becomes null)."""
    return x if math.isfinite(x) else None


def jsonable(value: Any) -> Any:
    """``value`` as JSON-ready data: numbers, strings, lists and dicts with string keys.

    Non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"``; numpy arrays become
    nested lists; objects with ``to_dict()`` are converted with it; enums give their value;
    sets become sorted lists; anything else becomes its ``repr``.
    """
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else repr(value)
    if isinstance(value, enum.Enum):
        return jsonable(value.value)
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    to_dict = getattr(value, "to_dict", None)
    if callable(to_dict):
        return jsonable(to_dict())
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, Set):
        items = [jsonable(v) for v in value]
        try:
            return sorted(items)
        except TypeError:
            return items
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    return repr(value)
