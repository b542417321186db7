"""YAML loading that remembers where every key was, so errors can name file, line and key.

:func:`load_yaml` returns plain Python data in which every mapping is a :class:`LineDict`: a
``dict`` that also knows the line of each of its keys (1-based). :func:`where` formats a location
such as ``panda.yaml:12 (end_effectors.hand.open)`` for an error message.

Whatever the text, :func:`load_yaml` returns data or raises :class:`~tamp.errors.InputError`
naming the file, and the line and column where YAML knows them. Besides syntax errors and
duplicate keys it refuses, the same way:

- a key that is a list or a mapping (``[a]: 1``), which no reader of ours can use;
- an integer too long for ``int()`` (more than ``sys.get_int_max_str_digits()`` digits);
- lists and mappings nested deeper than :data:`MAX_DEPTH`: PyYAML's composer recurses once per
  level and so do our validators, so a deep file would end in a ``RecursionError``;
- a document larger than :data:`MAX_NODES` values once its aliases are expanded: an alias is
  one node in the file but a whole copy for a validator walking the data, so nine anchors of
  nine aliases each ("billion laughs") would take hours to check.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from tamp.errors import InputError

__all__ = ["MAX_DEPTH", "MAX_NODES", "LineDict", "load_yaml", "where"]

#: Deepest nesting of lists and mappings accepted. Our files nest a dozen levels; the bound keeps
#: the composer, the constructor and recursive validators well inside Python's recursion limit.
MAX_DEPTH = 100

#: Most values (scalars, lists, mappings) in a document with its aliases expanded. The shipped
#: files have a few hundred; a scene of a thousand objects has about 30 000.
MAX_NODES = 200_000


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


def _expanded_size(node: yaml.Node, sizes: dict[int, int]) -> int:
    """Number of values under ``node`` (itself included) with every alias expanded; linear in
    the file's size because a shared node is counted once and its size reused. A node that
    contains itself (``&a [*a]``) counts once here; the constructor refuses it."""
    known = sizes.get(id(node))
    if known is not None:
        return known
    sizes[id(node)] = 1
    size = 1
    if isinstance(node, yaml.SequenceNode):
        size += sum(_expanded_size(item, sizes) for item in node.value)
    elif isinstance(node, yaml.MappingNode):
        size += sum(_expanded_size(k, sizes) + _expanded_size(v, sizes) for k, v in node.value)
    sizes[id(node)] = size
    return size


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that builds :class:`LineDict` mappings and refuses what the module docstring
    lists: duplicate or unhashable keys, huge integers, deep nesting, alias bombs."""

    _depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"lists and mappings nested deeper than {MAX_DEPTH} levels",
                    self.peek_event().start_mark,
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def get_single_node(self) -> Any:
        node = super().get_single_node()
        if node is not None and _expanded_size(node, {}) > MAX_NODES:
            raise yaml.composer.ComposerError(
                None,
                None,
                f"more than {MAX_NODES} values once the aliases (*name) are expanded",
                node.start_mark,
            )
        return node


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> LineDict:
    loader.flatten_mapping(node)
    result = LineDict()
    result.line = node.start_mark.line + 1
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if isinstance(key, list | dict):
            kind = "a list" if isinstance(key, list) else "a mapping"
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a single value, not {kind}", key_node.start_mark
            )
        if key in result:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        result[key] = loader.construct_object(value_node, deep=True)
        result.lines[key] = key_node.start_mark.line + 1
    return result


def _construct_int(loader: _LineLoader, node: yaml.ScalarNode) -> int:
    try:
        return loader.construct_yaml_int(node)
    except ValueError as error:  # more digits than int() converts (sys.get_int_max_str_digits)
        raise yaml.constructor.ConstructorError(
            None, None, f"cannot read the integer: {error}", node.start_mark
        ) from None


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)


class _Yaml12Loader(_LineLoader):
    """As :class:`_LineLoader`, with two scalars read as YAML 1.2 reads them: only ``true`` and
    ``false`` are booleans (a key such as ``on:`` or ``yes:`` stays a string instead of YAML
    1.1's boolean), and a number with an exponent is a number (``1e-3``, ``2.5E3``; YAML 1.1
    wants a dot and a signed exponent, ``1.0e-3``, and reads the others as strings)."""


_Yaml12Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in _LineLoader.yaml_implicit_resolvers.items()
}
_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)
_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def load_yaml(path: str | Path, *, text: str | None = None, yaml12_booleans: bool = False) -> Any:
    """Read a YAML file (or ``text``, reported as coming from ``path``). With
    ``yaml12_booleans`` booleans and numbers follow YAML 1.2: only ``true``/``false`` are
    booleans (``on``, ``yes``, ``off`` stay strings) and ``1e-3`` is a number.

    Raises :class:`~tamp.errors.InputError` naming the file and line when the file is missing,
    cannot be read, or is not valid YAML (see the module docstring for what else is refused).
    """
    path = Path(path)
    if text is None:
        try:  # is_file() raises for a name too long for the file system
            if not path.is_file():
                raise InputError(f"file not found: {path}")
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise InputError(f"{path}: cannot read the file: {error}") from None
    try:
        return yaml.load(text, Loader=_Yaml12Loader if yaml12_booleans else _LineLoader)
    except yaml.reader.ReaderError as error:  # a character YAML does not allow; no mark
        line = text.count("\n", 0, error.position) + 1
        column = error.position - (text.rfind("\n", 0, error.position) + 1) + 1
        code = int(error.character)
        escaped = f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"
        raise InputError(
            f"{path}:{line}:{column}: invalid YAML: the character U+{code:04X} is not allowed "
            f'(in a double-quoted string, write it escaped: "{escaped}")'
        ) from None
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
