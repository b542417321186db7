"""Conversion of property values and details to JSON-ready plain data
(:mod:`tamp.solution_file.json_values`, re-exported for the framework's modules)."""

from tamp.solution_file.json_values import finite_or_none as finite_or_none
from tamp.solution_file.json_values import jsonable as jsonable

__all__ = ["finite_or_none", "jsonable"]
