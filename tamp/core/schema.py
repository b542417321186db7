"""A small declarative schema for YAML files read with line numbers (task specs, robot configs),
and the three things made from one schema: the validation (errors naming file, line and key
path), the JSON Schema that YAML editors use for completion, and the key-by-key reference page
of the docs.

Why our own rather than ``jsonschema``: its errors know a JSON pointer but not the line of the
YAML file, and a nearest-key suggestion ("frictoin: did you mean friction?") needs the list of
known keys at the point of the error. The schema here is a few node types:

- :class:`Number`, :class:`Integer`, :class:`String`, :class:`Bool`: scalars with bounds,
  enumerations and units;
- :class:`Vector`: a fixed-length list of numbers (a position, a size, a colour);
- :class:`ListOf`: a list of one kind of item;
- :class:`Fields`: a mapping with known keys (unknown keys are errors), each a :class:`Field`
  with its node, whether it is required, its default, its unit and a description;
- :class:`MapOf`: a mapping with free keys (names) and one kind of value;
- :class:`OneOf`: the first alternative whose YAML kind (scalar, list, mapping) fits;
- :class:`Tagged`: a mapping whose ``type`` key chooses the fields (a shape, a stage).

:func:`validate` returns the data with defaults filled in; mappings stay
:class:`~tamp.core.yaml_io.LineDict` so later checks (references between parts) can still
name the line.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp.core.yaml_io import LineDict
from tamp.errors import InputError

__all__ = [
    "Bool",
    "Field",
    "Fields",
    "Integer",
    "Lazy",
    "ListOf",
    "MapOf",
    "Node",
    "Number",
    "OneOf",
    "Raw",
    "String",
    "Tagged",
    "Vector",
    "json_schema",
    "markdown_reference",
    "validate",
]

_REQUIRED = object()


class _Context:
    """Where a value came from: the file, and for an error the line and key path."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def error(self, message: str, key_path: str, line: int) -> InputError:
        name = self.path.name
        key_path = key_path or "$"  # the document itself
        where = f"{name}:{line} ({key_path})" if line else f"{name} ({key_path})"
        return InputError(message, where=where)


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _show(value: Any) -> str:
    if isinstance(value, int) and value.bit_length() > 128:  # repr refuses > 4300 digits
        return f"(an integer of {value.bit_length()} bits)"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class Node:
    """A schema node: validates a value, and describes itself for JSON Schema and the docs."""

    description: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> Any:
        raise NotImplementedError

    def json(self) -> dict[str, Any]:
        raise NotImplementedError

    def type_text(self) -> str:
        raise NotImplementedError

    def yaml_kind(self) -> str:
        """``"scalar"``, ``"list"`` or ``"mapping"``: what :class:`OneOf` dispatches on."""
        return "scalar"


@dataclass(frozen=True)
class Number(Node):
    """A real number (``int`` or ``float`` in YAML, never a boolean), finite, within bounds."""

    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    unit: str = ""
    description: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ctx.error(f"expected a number, got {_kind(value)} {_show(value)}", key_path, line)
        try:
            v = float(value)
        except OverflowError:  # an integer beyond the largest float, 1.8e308
            raise ctx.error(
                f"expected a finite number, got {_show(value)}", key_path, line
            ) from None
        if not math.isfinite(v):
            raise ctx.error(f"expected a finite number, got {value!r}", key_path, line)
        if self.minimum is not None:
            if self.exclusive_minimum and not v > self.minimum:
                raise ctx.error(f"must be > {self.minimum:g}, got {v:g}", key_path, line)
            if not self.exclusive_minimum and not v >= self.minimum:
                raise ctx.error(f"must be >= {self.minimum:g}, got {v:g}", key_path, line)
        if self.maximum is not None and not v <= self.maximum:
            raise ctx.error(f"must be <= {self.maximum:g}, got {v:g}", key_path, line)
        return v

    def json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "number"}
        if self.minimum is not None:
            out["exclusiveMinimum" if self.exclusive_minimum else "minimum"] = self.minimum
        if self.maximum is not None:
            out["maximum"] = self.maximum
        return out

    def type_text(self) -> str:
        bound = ""
        if self.minimum is not None:
            bound = f" {'>' if self.exclusive_minimum else '>='} {self.minimum:g}"
        if self.maximum is not None:
            bound += f"{',' if bound else ''} <= {self.maximum:g}"
        return f"number{bound}"


@dataclass(frozen=True)
class Integer(Node):
    """An integer (not a boolean, not a float) within bounds."""

    minimum: int | None = None
    maximum: int | None = None
    unit: str = ""
    description: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ctx.error(
                f"expected an integer, got {_kind(value)} {_show(value)}", key_path, line
            )
        if self.minimum is not None and value < self.minimum:
            raise ctx.error(f"must be >= {self.minimum}, got {value}", key_path, line)
        if self.maximum is not None and value > self.maximum:
            raise ctx.error(f"must be <= {self.maximum}, got {value}", key_path, line)
        return int(value)

    def json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "integer"}
        if self.minimum is not None:
            out["minimum"] = self.minimum
        if self.maximum is not None:
            out["maximum"] = self.maximum
        return out

    def type_text(self) -> str:
        return "integer" + (f" >= {self.minimum}" if self.minimum is not None else "")


@dataclass(frozen=True)
class String(Node):
    """A string, optionally one of ``enum`` or matching ``pattern``; ``non_empty`` refuses
    ``""``."""

    enum: tuple[str, ...] | None = None
    pattern: str | None = None
    description: str = ""
    unit: str = ""
    non_empty: bool = False

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> str:
        if not isinstance(value, str):
            raise ctx.error(f"expected a string, got {_kind(value)} {_show(value)}", key_path, line)
        if self.non_empty and not value:
            raise ctx.error("expected a non-empty string", key_path, line)
        if self.enum is not None and value not in self.enum:
            near = difflib.get_close_matches(value, self.enum, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ctx.error(
                f"expected one of {', '.join(self.enum)}; got {value!r}{hint}", key_path, line
            )
        if self.pattern is not None and not re.fullmatch(self.pattern, value):
            raise ctx.error(
                f"{value!r} is not a valid name (lower-case letters, digits, '_' and '-', "
                "starting with a letter)",
                key_path,
                line,
            )
        return value

    def json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "string"}
        if self.non_empty:
            out["minLength"] = 1
        if self.enum is not None:
            out["enum"] = list(self.enum)
        if self.pattern is not None:
            out["pattern"] = f"^{self.pattern}$"
        return out

    def type_text(self) -> str:
        if self.enum is not None:
            return " \\| ".join(f"`{e}`" for e in self.enum)
        return "string"


@dataclass(frozen=True)
class Bool(Node):
    """``true`` or ``false``."""

    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> bool:
        if not isinstance(value, bool):
            raise ctx.error(
                f"expected true or false, got {_kind(value)} {_show(value)}", key_path, line
            )
        return value

    def json(self) -> dict[str, Any]:
        return {"type": "boolean"}

    def type_text(self) -> str:
        return "boolean"


@dataclass(frozen=True)
class Vector(Node):
    """A list of ``size`` numbers (any length from ``size`` if it is a tuple of lengths), each
    checked by ``item``."""

    size: int | tuple[int, ...]
    item: Number = field(default_factory=Number)
    unit: str = ""
    description: str = ""

    def _sizes(self) -> tuple[int, ...]:
        return (self.size,) if isinstance(self.size, int) else tuple(self.size)

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> list[float]:
        sizes = self._sizes()
        want = " or ".join(str(s) for s in sizes)
        if not isinstance(value, list):
            raise ctx.error(
                f"expected a list of {want} numbers, got {_kind(value)} {_show(value)}",
                key_path,
                line,
            )
        if len(value) not in sizes:
            raise ctx.error(f"expected {want} numbers, got {len(value)}", key_path, line)
        return [self.item.check(v, ctx, f"{key_path}[{i}]", line) for i, v in enumerate(value)]

    def yaml_kind(self) -> str:
        return "list"

    def json(self) -> dict[str, Any]:
        sizes = self._sizes()
        return {
            "type": "array",
            "items": self.item.json(),
            "minItems": min(sizes),
            "maxItems": max(sizes),
        }

    def type_text(self) -> str:
        n = " or ".join(str(s) for s in self._sizes())
        bound = f", {self.item.type_text()[6:].strip()}" if self.item.minimum is not None else ""
        return f"[{n} numbers{bound}]"


@dataclass(frozen=True)
class ListOf(Node):
    """A list of items of one kind, at least ``min_items`` long."""

    item: Node
    min_items: int = 0
    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> list[Any]:
        if not isinstance(value, list):
            raise ctx.error(f"expected a list, got {_kind(value)} {_show(value)}", key_path, line)
        if len(value) < self.min_items:
            raise ctx.error(
                f"expected at least {self.min_items} item(s), got {len(value)}", key_path, line
            )
        out = []
        for i, v in enumerate(value):
            item_line = v.line if isinstance(v, LineDict) and v.line else line
            out.append(self.item.check(v, ctx, f"{key_path}[{i}]", item_line))
        return out

    def yaml_kind(self) -> str:
        return "list"

    def json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "array", "items": self.item.json()}
        if self.min_items:
            out["minItems"] = self.min_items
        return out

    def type_text(self) -> str:
        return f"list of {self.item.type_text()}"


@dataclass(frozen=True)
class Field:
    """A key of a :class:`Fields` mapping: its node, default (or required), unit, description."""

    node: Node
    description: str = ""
    default: Any = None
    required: bool = False
    unit: str = ""


@dataclass(frozen=True)
class Fields(Node):
    """A mapping with known keys; an unknown key is an error that names the nearest known one.
    ``name`` titles the mapping in the reference page."""

    fields: Mapping[str, Field]
    name: str = ""
    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> LineDict:
        if not isinstance(value, dict):
            raise ctx.error(
                f"expected a mapping, got {_kind(value)} {_show(value)}", key_path, line
            )
        lines = value.line_of if isinstance(value, LineDict) else (lambda _k: line)
        for key in value:
            if key not in self.fields:
                near = difflib.get_close_matches(str(key), list(self.fields), n=1, cutoff=0.6)
                hint = f"did you mean {near[0]!r}?" if near else f"known: {', '.join(self.fields)}"
                raise ctx.error(
                    f"unknown key {key!r}; {hint}", _join(key_path, key), lines(key) or line
                )
        out = LineDict()
        out.line = value.line if isinstance(value, LineDict) else line
        for key, f in self.fields.items():
            sub = _join(key_path, key)
            if key in value and not (value[key] is None and not f.required):
                out[key] = f.node.check(value[key], ctx, sub, lines(key) or line)
                out.lines[key] = lines(key) or line
            elif f.required:
                raise ctx.error(f"missing required key {key!r}", key_path or "$", out.line or line)
            elif isinstance(f.default, dict) and isinstance(f.node, Fields):
                out[key] = f.node.check(LineDict(), ctx, sub, out.line or line)  # its defaults
            else:
                out[key] = f.default
        return out

    def yaml_kind(self) -> str:
        return "mapping"

    def json(self) -> dict[str, Any]:
        props = {}
        for key, f in self.fields.items():
            sub = f.node.json()
            text = f.description + (f" ({f.unit})" if f.unit else "")
            if text:
                sub = {**sub, "description": text}
            if f.default is not None and not isinstance(f.default, dict | list):
                sub = {**sub, "default": f.default}
            props[key] = sub
        out: dict[str, Any] = {
            "type": "object",
            "properties": props,
            "additionalProperties": False,
        }
        required = [k for k, f in self.fields.items() if f.required]
        if required:
            out["required"] = required
        return out

    def type_text(self) -> str:
        return f"mapping ({self.name})" if self.name else "mapping"


@dataclass(frozen=True)
class MapOf(Node):
    """A mapping with free keys (names checked by ``key``) and values of one kind."""

    value: Node
    key: String = field(default_factory=String)
    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> LineDict:
        if not isinstance(value, dict):
            raise ctx.error(
                f"expected a mapping, got {_kind(value)} {_show(value)}", key_path, line
            )
        out = LineDict()
        out.line = value.line if isinstance(value, LineDict) else line
        for k, v in value.items():
            kl = value.line_of(k) if isinstance(value, LineDict) else line
            self.key.check(k, ctx, _join(key_path, k), kl)
            out[k] = self.value.check(v, ctx, _join(key_path, k), kl)
            out.lines[k] = kl
        return out

    def yaml_kind(self) -> str:
        return "mapping"

    def json(self) -> dict[str, Any]:
        return {"type": "object", "additionalProperties": self.value.json()}

    def type_text(self) -> str:
        return f"mapping of name to {self.value.type_text()}"


@dataclass(frozen=True)
class OneOf(Node):
    """The first alternative whose YAML kind (scalar, list, mapping) fits the value."""

    options: tuple[Node, ...]
    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> Any:
        kind = (
            "list"
            if isinstance(value, list)
            else "mapping"
            if isinstance(value, dict)
            else "scalar"
        )
        for option in self.options:
            if option.yaml_kind() == kind:
                return option.check(value, ctx, key_path, line)
        raise ctx.error(
            f"expected {self.type_text()}, got {_kind(value)} {_show(value)}", key_path, line
        )

    def yaml_kind(self) -> str:
        return "scalar"

    def json(self) -> dict[str, Any]:
        return {"anyOf": [o.json() for o in self.options]}

    def type_text(self) -> str:
        return " or ".join(o.type_text() for o in self.options)


@dataclass(frozen=True)
class Tagged(Node):
    """A mapping whose ``tag`` key (``type``) names one of ``variants``; the variant's fields
    (plus the tag) are the mapping's known keys."""

    variants: Mapping[str, Fields]
    tag: str = "type"
    name: str = ""
    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> LineDict:
        if not isinstance(value, dict):
            raise ctx.error(
                f"expected a mapping, got {_kind(value)} {_show(value)}", key_path, line
            )
        own = value.line if isinstance(value, LineDict) and value.line else line
        if self.tag not in value:
            raise ctx.error(
                f"missing key {self.tag!r} (one of {', '.join(self.variants)})", key_path, own
            )
        tl = value.line_of(self.tag) if isinstance(value, LineDict) else own
        kind = String(enum=tuple(self.variants)).check(
            value[self.tag], ctx, _join(key_path, self.tag), tl
        )
        rest = LineDict({k: v for k, v in value.items() if k != self.tag})
        if isinstance(value, LineDict):
            rest.lines = {k: n for k, n in value.lines.items() if k != self.tag}
            rest.line = value.line
        out = self.variants[kind].check(rest, ctx, key_path, own)
        out[self.tag] = kind
        out.lines[self.tag] = tl
        return out

    def yaml_kind(self) -> str:
        return "mapping"

    def json(self) -> dict[str, Any]:
        options = []
        for kind, variant in self.variants.items():
            sub = variant.json()
            sub["properties"] = {self.tag: {"const": kind}, **sub["properties"]}
            sub["required"] = [self.tag, *sub.get("required", [])]
            options.append(sub)
        return {"type": "object", "oneOf": options}

    def type_text(self) -> str:
        return f"mapping ({self.name}, by `{self.tag}`)" if self.name else "mapping"


@dataclass(frozen=True)
class Raw(Node):
    """Any YAML value, checked later by its user (a stage template, validated once its
    placeholders are filled)."""

    description: str = ""
    unit: str = ""
    kind: str = "mapping"

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> Any:
        return value

    def yaml_kind(self) -> str:
        return self.kind

    def json(self) -> dict[str, Any]:
        return {}

    def type_text(self) -> str:
        return "stage (with placeholders)"


@dataclass(frozen=True, eq=False)
class Lazy(Node):
    """A node defined later (a recursive schema: a container stage's children are stages).
    ``name`` is its entry in the JSON Schema's ``$defs``."""

    name: str
    resolve: Callable[[], Node]
    description: str = ""
    unit: str = ""

    def check(self, value: Any, ctx: _Context, key_path: str, line: int) -> Any:
        return self.resolve().check(value, ctx, key_path, line)

    def yaml_kind(self) -> str:
        return self.resolve().yaml_kind()

    def json(self) -> dict[str, Any]:
        return {"$ref": f"#/$defs/{self.name}"}

    def type_text(self) -> str:
        return f"{self.name} (see above)"


_PLAIN_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")


def _join(key_path: str, key: Any) -> str:
    """``key_path.key``; a key that is not a plain name (``1``, ``"a b"``, a newline) is
    written ``key_path['a b']`` so the location stays one readable line."""
    if isinstance(key, str) and _PLAIN_KEY.fullmatch(key):
        return f"{key_path}.{key}" if key_path else key
    return f"{key_path or '$'}[{key!r}]"


def validate(node: Node, data: Any, path: str | Path, *, key_path: str = "") -> Any:
    """Check ``data`` (read from the YAML file ``path`` with line numbers) against ``node``;
    returns it with defaults filled in. Raises InputError naming file, line and key path
    (``key_path`` is where ``data`` sits in the file)."""
    return node.check(data, _Context(Path(path)), key_path, getattr(data, "line", 0))


def json_schema(
    node: Node, *, title: str, schema_id: str, defs: Mapping[str, Node] | None = None
) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of ``node``, for editors (yaml-language-server);
    ``defs`` are the nodes that :class:`Lazy` references name."""
    out = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": schema_id,
        "title": title,
        **node.json(),
    }
    if defs:
        out["$defs"] = {name: d.json() for name, d in defs.items()}
    return out


def _default_text(f: Field) -> str:
    if f.required:
        return "required"
    if f.default is None:
        return "-"
    if isinstance(f.default, bool):
        return f"`{str(f.default).lower()}`"
    if isinstance(f.default, list | dict) and not f.default:
        return "empty"
    return f"`{f.default}`"


def _tables(node: Node, path: str, out: list[str], seen: set[int], suffix: str = "") -> None:
    """Append one reference table per mapping below ``node``, depth first."""
    if isinstance(node, ListOf):
        _tables(node.item, f"{path}[]", out, seen)
        return
    if isinstance(node, MapOf):
        _tables(node.value, f"{path}.NAME", out, seen)
        return
    if isinstance(node, OneOf):
        for option in node.options:
            _tables(option, path, out, seen)
        return
    if isinstance(node, Tagged):
        for kind, variant in node.variants.items():
            _tables(variant, path, out, seen, f" (`{node.tag}: {kind}`)")
        return
    if not isinstance(node, Fields) or id(node) in seen:
        return
    seen.add(id(node))
    title = f"`{path}`" if path else "top level"
    out.append(f"### {title}{suffix}\n")
    if node.description:
        out.append(node.description + "\n")
    out.append("| key | type | unit | default | meaning |")
    out.append("|---|---|---|---|---|")
    for key, f in node.fields.items():
        unit = f.unit or getattr(f.node, "unit", "") or ""
        out.append(
            f"| `{key}` | {f.node.type_text()} | {unit} | {_default_text(f)} | {f.description} |"
        )
    out.append("")
    for key, f in node.fields.items():
        _tables(f.node, _join(path, key), out, seen)


def markdown_reference(node: Node) -> str:
    """Reference tables of every mapping of the schema, every key with its type, unit,
    default and meaning (the body of ``docs/task_spec.md``)."""
    out: list[str] = []
    _tables(node, "", out, set())
    return "\n".join(out)


def nearest(name: str, known: Sequence[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest of ``known``, or the list of them."""
    near = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    if near:
        return f"; did you mean {near[0]!r}?"
    return f"; known: {', '.join(known)}" if known else ""
