"""YAML loading that remembers where every key was, so errors can name file, line and key.

:func:`load_yaml` returns plain Python data in which every mapping is a :class:`LineDict`: a
``dict`` that also knows the line of each of its keys (1-based). :func:`where` formats a location
such as ``panda.yaml:12 (end_effectors.hand.open)`` for an error message.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from tamp.errors import InputError

__all__ = ["LineDict", "load_yaml", "where"]


class LineDict(dict):
    """A ``dict`` read from YAML that records the 1-based line of each key in :attr:`lines`."""

    lines: dict[Any, int]
    line: int

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.lines = {}
        self.line = 0

    def line_of(self, key: Any) -> int:
        """Line of ``key``, or of the mapping itself when the key is absent."""
        return self.lines.get(key, self.line)


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that builds :class:`LineDict` mappings and refuses duplicate keys."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> LineDict:
    loader.flatten_mapping(node)
    result = LineDict()
    result.line = node.start_mark.line + 1
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        result[key] = loader.construct_object(value_node, deep=True)
        result.lines[key] = key_node.start_mark.line + 1
    return result


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


class _Yaml12BoolLoader(_LineLoader):
    """As :class:`_LineLoader`, but only ``true`` and ``false`` are booleans (YAML 1.2): a key
    such as ``on:`` or ``yes:`` stays a string instead of YAML 1.1's boolean."""


_Yaml12BoolLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in _LineLoader.yaml_implicit_resolvers.items()
}
_Yaml12BoolLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    __import__("re").compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)


def load_yaml(path: str | Path, *, text: str | None = None, yaml12_booleans: bool = False) -> Any:
    """Read a YAML file (or ``text``, reported as coming from ``path``). With
    ``yaml12_booleans`` only ``true``/``false`` are booleans (``on``, ``yes``, ``off`` stay
    strings, as in YAML 1.2).

    Raises :class:`~tamp.errors.InputError` naming the file and line when the file is missing or
    is not valid YAML.
    """
    path = Path(path)
    if text is None:
        if not path.is_file():
            raise InputError(f"file not found: {path}")
        text = path.read_text(encoding="utf-8")
    try:
        return yaml.load(text, Loader=_Yaml12BoolLoader if yaml12_booleans else _LineLoader)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line = f":{mark.line + 1}:{mark.column + 1}" if mark is not None else ""
        raise InputError(f"{path}{line}: invalid YAML: {error.problem or error}") from None
    except yaml.YAMLError as error:
        raise InputError(f"{path}: invalid YAML: {error}") from None


def where(path: str | Path, mapping: Any, key: Any, key_path: str) -> str:
    """Location string ``file:line (key.path)`` for an error about ``key`` in ``mapping``."""
    line = mapping.line_of(key) if isinstance(mapping, LineDict) else 0
    return f"{Path(path).name}:{line} ({key_path})" if line else f"{Path(path).name} ({key_path})"
