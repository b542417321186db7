"""Loading HTN methods from files: YAML (:mod:`symbolic.htn_yaml`) or Python.

Kept apart from :mod:`symbolic.htn` (the planner and the method types) so that the YAML reader,
which builds those types, and the planner do not import each other.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from symbolic.errors import SymbolicInputError
from symbolic.htn import MethodLibrary
from symbolic.htn_yaml import read_methods_yaml
from symbolic.model import Domain

__all__ = ["load_methods"]


def load_methods(path: str | Path, domain: Domain) -> MethodLibrary:
    """Methods from a YAML file (see ``docs/symbolic.md``) or a Python file or module.

    A Python source defines ``METHODS`` (a :class:`MethodLibrary`) or ``make_methods(domain)``
    returning one. A YAML file is checked against ``domain``: every subtask must be an action
    (with its arity) or a task that has methods.
    """
    text_path = Path(path)
    if text_path.suffix.lower() in (".yaml", ".yml"):
        return read_methods_yaml(text_path, domain)
    if text_path.suffix == ".py":
        spec = importlib.util.spec_from_file_location(f"_htn_methods_{text_path.stem}", text_path)
        if spec is None or spec.loader is None:
            raise SymbolicInputError(f"cannot load Python methods from {text_path}")
        module = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(module)
        except FileNotFoundError:
            raise SymbolicInputError(f"cannot read {text_path}: no such file") from None
    else:
        try:
            module = importlib.import_module(str(path))
        except ImportError as error:
            raise SymbolicInputError(f"cannot import methods module {path}: {error}") from None
    library = getattr(module, "METHODS", None)
    if library is None and hasattr(module, "make_methods"):
        library = module.make_methods(domain)
    if not isinstance(library, MethodLibrary):
        raise SymbolicInputError(
            f"{path} defines neither METHODS (a MethodLibrary) nor make_methods(domain)"
        )
    return library
