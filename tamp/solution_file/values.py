"""The plain values a solution segment carries besides its trajectory: scene changes and markers.

Both are frozen values that convert to and from plain JSON-ready dicts.

- :class:`SceneChange`: a discrete change of the scene (attach, detach, allow or forbid a
  collision, add, remove or move an object), with the objects involved and plain-data details
  such as the link and the pose ``X_LO`` (4x4, as nested lists, metres).
- :class:`Marker`: something to draw with a solution (a frame, a point, an arrow, a text), as
  plain data for the viewer.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from tamp.errors import InputError
from tamp.solution_file.json_values import jsonable

__all__ = ["SCENE_ACTIONS", "Marker", "SceneChange"]

#: The scene changes a :class:`SceneChange` can describe.
SCENE_ACTIONS = frozenset(
    {"attach", "detach", "allow_collision", "forbid_collision", "add", "remove", "move"}
)


def _freeze_details(details: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(details))


@dataclass(frozen=True, eq=False)
class SceneChange:
    """A discrete change of the scene.

    ``action`` is one of :data:`SCENE_ACTIONS`; ``objects`` names the objects (or links, for
    collision rules) involved; ``details`` holds plain data such as ``{"link": "panda_hand",
    "X_LO": [[...4x4...]]}`` for an attach, or ``{"X_WO": ...}`` for a detach or move (poses as
    nested lists, metres).
    """

    action: str
    objects: tuple[str, ...] = ()
    details: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.action not in SCENE_ACTIONS:
            raise InputError(
                f"unknown scene change {self.action!r}; expected one of {sorted(SCENE_ACTIONS)}"
            )
        object.__setattr__(self, "objects", tuple(self.objects))
        object.__setattr__(self, "details", _freeze_details(self.details))

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (JSON-ready)."""
        return {
            "action": self.action,
            "objects": list(self.objects),
            "details": jsonable(dict(self.details)),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SceneChange:
        """Inverse of :meth:`to_dict`."""
        if "action" not in data:
            raise InputError("scene change data lacks the key 'action'")
        return cls(data["action"], tuple(data.get("objects", ())), data.get("details", {}))


@dataclass(frozen=True, eq=False)
class Marker:
    """A visual hint shown with a solution: ``kind`` such as ``"frame"``, ``"point"``,
    ``"arrow"`` or ``"text"``, a ``name``, and plain ``data`` (poses as nested lists, metres)."""

    kind: str
    name: str = ""
    data: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or not self.kind:
            raise InputError("a marker needs a non-empty kind such as 'frame'")
        object.__setattr__(self, "data", _freeze_details(self.data))

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (JSON-ready)."""
        return {"kind": self.kind, "name": self.name, "data": jsonable(dict(self.data))}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Marker:
        """Inverse of :meth:`to_dict`."""
        if "kind" not in data:
            raise InputError("marker data lacks the key 'kind'")
        return cls(data["kind"], data.get("name", ""), data.get("data", {}))
