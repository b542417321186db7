"""Stage properties: declared with a type, a default and a description.

A property's value comes from the first source that defines it:

1. a value set by hand (``stage.properties["name"] = value`` or ``set``);
2. the incoming interface state's properties, if the property is declared to initialise from
   the interface (read again for every state a propagator or connector processes);
3. the parent container's property of the same (or a configured other) name, if the property
   is declared to inherit from the parent (read when planning starts);
4. the declared default.

A property with none of these is undefined, and reading it raises an InputError that names the
stage and the property and says where it could have come from. A parent's or an interface
state's value of None counts as no value (nothing is inherited from it).
"""

from __future__ import annotations

import enum
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from stages._json import jsonable
from tamp.errors import InputError

__all__ = ["UNSET", "Property", "PropertyMap", "Source"]


class _Unset:
    __slots__ = ()

    def __repr__(self) -> str:
        return "UNSET"

    def __bool__(self) -> bool:
        return False


#: Marker for "no value".
UNSET: Any = _Unset()


class Source(enum.Flag):
    """Where a property may be initialised from, besides a value set by hand."""

    NONE = 0
    PARENT = enum.auto()
    INTERFACE = enum.auto()


def _type_name(t: type | tuple[type, ...]) -> str:
    if isinstance(t, tuple):
        return " | ".join(x.__name__ for x in t)
    return t.__name__


def _type_ok(value: Any, t: type | tuple[type, ...]) -> bool:
    if t is object:
        return True
    if isinstance(value, bool) and t in (int, float):
        return False  # True is not a number of seconds
    if t is float and isinstance(value, int):
        return True
    return isinstance(value, t)


@dataclass(eq=False)
class Property:
    """One declared property. Read ``value`` (raises if undefined) or ``defined``."""

    name: str
    type: type | tuple[type, ...]
    default: Any
    description: str
    init_from: Source
    source_name: str
    owner: str = ""  # the stage path, for messages
    manual: Any = UNSET
    from_interface: Any = UNSET
    from_parent: Any = UNSET

    @property
    def defined(self) -> bool:
        """Whether any source gives a value."""
        return self.value_or(UNSET) is not UNSET

    @property
    def source(self) -> str:
        """Which source the current value comes from: manual, interface, parent, default, or
        undefined."""
        if self.manual is not UNSET:
            return "manual"
        if self.from_interface is not UNSET:
            return "interface"
        if self.from_parent is not UNSET:
            return "parent"
        if self.default is not UNSET:
            return "default"
        return "undefined"

    def value_or(self, fallback: Any) -> Any:
        """The value from the best source, or ``fallback`` when no source gives one (one pass:
        :meth:`PropertyMap.get` reads thousands of values a run)."""
        if self.manual is not UNSET:
            return self.manual
        if self.from_interface is not UNSET:
            return self.from_interface
        if self.from_parent is not UNSET:
            return self.from_parent
        if self.default is not UNSET:
            return self.default
        return fallback

    @property
    def value(self) -> Any:
        """The value from the best source; raises InputError if undefined."""
        found = self.value_or(UNSET)
        if found is not UNSET:
            return found
        hints = []
        if Source.INTERFACE in self.init_from:
            hints.append(f"the incoming state has no property {self.source_name!r}")
        if Source.PARENT in self.init_from:
            hints.append(f"the parent does not define {self.source_name!r}")
        why = "; ".join(hints) if hints else "it has no default and was not set"
        raise InputError(f"property {self.name!r} of stage {self.owner!r} is undefined ({why})")

    def check(self, value: Any, where: str) -> Any:
        """``value`` if it fits the declared type, else an InputError naming ``where`` it came
        from."""
        if value is None or value is UNSET or _type_ok(value, self.type):
            return value
        raise InputError(
            f"property {self.name!r} of stage {self.owner!r} expects {_type_name(self.type)}, "
            f"got {type(value).__name__} {value!r} ({where})"
        )


class PropertyMap:
    """The declared properties of one stage, by name.

    ``props["name"]`` reads a value, ``props["name"] = v`` sets it by hand (type-checked);
    setting an undeclared name raises an InputError listing the declared ones.
    """

    __slots__ = ("_owner", "_props")

    def __init__(self, owner: str = "") -> None:
        self._props: dict[str, Property] = {}
        self._owner = owner

    def _rename(self, owner: str) -> None:
        self._owner = owner
        for p in self._props.values():
            p.owner = owner

    def declare(
        self,
        name: str,
        *,
        type: type | tuple[type, ...] = object,
        default: Any = UNSET,
        description: str = "",
        init_from: Source = Source.NONE,
        source_name: str | None = None,
    ) -> Property:
        """Declare a property; ``init_from`` says whether it inherits from the parent and/or
        reads the incoming state's property ``source_name`` (default: the same name).

        Re-declaring with the same type updates the declaration and keeps a manual value.
        """
        if not isinstance(name, str) or not name:
            raise InputError(f"a property name must be a non-empty string, got {name!r}")
        old = self._props.get(name)
        if old is not None and old.type != type and old.type is not object:
            raise InputError(
                f"property {name!r} of stage {self._owner!r} is declared as "
                f"{_type_name(old.type)}, cannot re-declare it as {_type_name(type)}"
            )
        prop = Property(
            name,
            type,
            default,
            description,
            init_from,
            source_name or name,
            self._owner,
        )
        prop.check(default, "declared default")
        if old is not None:
            prop.manual = old.manual
        self._props[name] = prop
        return prop

    def property(self, name: str) -> Property:
        """The declared property ``name``; raises InputError listing the declared names."""
        try:
            return self._props[name]
        except KeyError:
            raise InputError(
                f"stage {self._owner!r} has no property {name!r}; declared: "
                f"{', '.join(sorted(self._props)) or '(none)'}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._props

    def __iter__(self) -> Iterator[str]:
        return iter(self._props)

    def items(self) -> Iterator[tuple[str, Property]]:
        """(name, Property) pairs in declaration order."""
        return iter(self._props.items())

    def __getitem__(self, name: str) -> Any:
        return self.property(name).value

    def get(self, name: str, fallback: Any = None) -> Any:
        """The value of ``name``, or ``fallback`` when it is undeclared or undefined."""
        p = self._props.get(name)
        return fallback if p is None else p.value_or(fallback)

    def __setitem__(self, name: str, value: Any) -> None:
        self.set(name, value)

    def set(self, name: str, value: Any) -> None:
        """Set a value by hand; it wins over every other source."""
        p = self.property(name)
        p.manual = p.check(value, "set by hand")

    def unset(self, name: str) -> None:
        """Forget a value set by hand."""
        self.property(name).manual = UNSET

    def reset(self) -> None:
        """Forget inherited and interface values (keep values set by hand)."""
        for p in self._props.values():
            p.from_parent = UNSET
            p.from_interface = UNSET

    def init_from_parent(self, parent: PropertyMap) -> None:
        """Copy values for properties that inherit from the parent (undefined ones stay unset)."""
        for p in self._props.values():
            if Source.PARENT not in p.init_from:
                continue
            other = parent._props.get(p.source_name)
            value = UNSET if other is None or not other.defined else other.value
            if value is None:
                value = UNSET  # None is "no value": nothing to inherit
            p.from_parent = p.check(value, f"inherited from stage {parent._owner!r}")

    def interface_props(self) -> tuple[Property, ...]:
        """The properties that read the incoming interface state."""
        return tuple(p for p in self._props.values() if Source.INTERFACE in p.init_from)

    @staticmethod
    def init_from_interface(props: tuple[Property, ...], state_props: Mapping[str, Any]) -> None:
        """Set the interface values of ``props`` from an incoming state's properties."""
        for p in props:
            v = state_props.get(p.source_name, UNSET)
            if v is None:
                v = UNSET  # None is "no value"
            p.from_interface = p.check(v, "from the incoming interface state")

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain data: per property its value (None when undefined), type, source and
        description."""
        out: dict[str, dict[str, Any]] = {}
        for name, p in self._props.items():
            out[name] = {
                "value": jsonable(p.value) if p.defined else None,
                "type": _type_name(p.type),
                "source": p.source,
                "description": p.description,
            }
        return out
