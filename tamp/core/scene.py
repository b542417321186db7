"""The scene: world objects, objects attached to robot links, and allowed collisions.

A :class:`Scene` is a value. Every change (:meth:`Scene.with_object`, :meth:`Scene.moved`,
:meth:`Scene.attached`, :meth:`Scene.allowing`, ...) returns a new scene that shares the
unchanged objects with the old one; nothing is ever mutated, so a stage can hand its input state
on without copying it defensively.

Frames: a world object's pose is ``X_WO`` (object O in world W); an attached object's pose is
``X_LO`` (object in the link L it hangs from). Poses are 4x4 arrays (read-only). Units are
metres, kilograms; colours are RGBA in [0, 1].

Allowed collisions are unordered pairs of names; a name is a world or attached object or a robot
link. :meth:`Scene.collision_signature` is a hashable summary of everything that matters for
collision checking, used to cache checkers.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from tamp.core.shapes import Box, Cylinder, Mesh, Shape, Sphere, shape_from_dict
from tamp.core.transforms import as_pose, make_pose, pose_to_xyz_wxyz
from tamp.errors import InputError

__all__ = ["AttachedObject", "Scene", "WorldObject"]

ROLES = (None, "support", "container", "obstacle")


def _frozen_pose(X: Any, what: str) -> np.ndarray:
    pose = as_pose(X, what)
    pose.setflags(write=False)
    return pose


def _pose_key(X: np.ndarray) -> tuple[float, ...]:
    return tuple(np.round(X[:3, :].reshape(-1), 12).tolist())


def _shape_key(shape: Shape) -> tuple:
    if isinstance(shape, Box):
        return ("box", *shape.size)
    if isinstance(shape, Cylinder):
        return ("cylinder", shape.radius, shape.length)
    if isinstance(shape, Sphere):
        return ("sphere", shape.radius)
    return ("mesh", shape.path, *shape.scale)


def _shape_dict(shape: Shape) -> dict[str, Any]:
    if isinstance(shape, Box):
        return {"type": "box", "size": list(shape.size)}
    if isinstance(shape, Cylinder):
        return {"type": "cylinder", "radius": shape.radius, "length": shape.length}
    if isinstance(shape, Sphere):
        return {"type": "sphere", "radius": shape.radius}
    return {"type": "mesh", "path": shape.path, "scale": list(shape.scale)}


def _pose_dict(X: np.ndarray) -> dict[str, list[float]]:
    xyz, wxyz = pose_to_xyz_wxyz(X)
    return {"xyz": xyz.tolist(), "wxyz": wxyz.tolist()}


def _pose_from_dict(data: Mapping[str, Any], what: str) -> np.ndarray:
    try:
        return make_pose(data["xyz"], data.get("wxyz", (1.0, 0.0, 0.0, 0.0)))
    except (KeyError, TypeError):
        raise InputError(f"{what}: a pose needs 'xyz' and optionally 'wxyz'") from None


@dataclass(frozen=True, eq=False)
class WorldObject:
    """An object in the world.

    ``X_WO`` is its pose in the world; ``movable`` objects can be picked; ``role`` is None,
    ``"support"`` (things can stand on it), ``"container"`` (things can be poured into it) or
    ``"obstacle"``. ``mass`` in kg (movable objects need a positive one), ``friction`` is the
    Coulomb coefficient, ``color`` RGBA in [0, 1]. ``properties`` holds free-form extras.
    """

    name: str
    shape: Shape
    X_WO: np.ndarray
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    movable: bool = False
    mass: float = 0.0
    friction: float = 0.8
    role: str | None = None
    properties: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"object name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.shape, Box | Cylinder | Sphere | Mesh):
            raise InputError(f"object {self.name!r}: not a shape: {self.shape!r}")
        object.__setattr__(self, "X_WO", _frozen_pose(self.X_WO, f"object {self.name!r} pose"))
        for field_name in ("mass", "friction"):
            value = getattr(self, field_name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise InputError(
                    f"object {self.name!r}: {field_name} must be a number, got {value!r}"
                )
            object.__setattr__(self, field_name, float(value))
        try:
            color = tuple(float(c) for c in self.color)
        except (TypeError, ValueError):
            raise InputError(
                f"object {self.name!r}: color must be RGBA numbers in [0, 1], got {self.color!r}"
            ) from None
        if len(color) == 3:
            color = (*color, 1.0)
        if len(color) != 4 or not all(0.0 <= c <= 1.0 for c in color):
            raise InputError(
                f"object {self.name!r}: color must be RGBA in [0, 1], got {self.color!r}"
            )
        object.__setattr__(self, "color", color)
        if not math.isfinite(self.mass) or self.mass < 0:
            raise InputError(f"object {self.name!r}: mass must be >= 0 kg, got {self.mass!r}")
        if self.movable and self.mass <= 0:
            raise InputError(
                f"object {self.name!r}: a movable object needs a positive mass, got {self.mass!r}"
            )
        if not math.isfinite(self.friction) or self.friction < 0:
            raise InputError(f"object {self.name!r}: friction must be >= 0, got {self.friction!r}")
        if self.role not in ROLES:
            raise InputError(
                f"object {self.name!r}: unknown role {self.role!r}; expected one of "
                "support, container, obstacle"
            )
        object.__setattr__(self, "properties", MappingProxyType(dict(self.properties)))

    def key(self) -> tuple:
        """What matters for collision checking: name, shape and pose (computed once: the
        object is frozen)."""
        made = self.__dict__.get("_key")
        if made is None:
            made = (self.name, _shape_key(self.shape), _pose_key(self.X_WO))
            object.__setattr__(self, "_key", made)
        return made

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (for the solution file and the viewer)."""
        return {
            "name": self.name,
            "shape": _shape_dict(self.shape),
            "pose": _pose_dict(self.X_WO),
            "color": list(self.color),
            "movable": self.movable,
            "mass": self.mass,
            "friction": self.friction,
            "role": self.role,
            "properties": dict(self.properties),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> WorldObject:
        """Inverse of :meth:`to_dict`; raises InputError naming a missing or bad key."""
        if not isinstance(data, Mapping):
            raise InputError(f"an object must be a mapping, got {type(data).__name__}")
        name = data.get("name", "?")
        for key in ("name", "shape", "pose"):
            if key not in data:
                raise InputError(f"object {name!r}: missing key {key!r}")
        if not isinstance(data["shape"], Mapping):
            raise InputError(f"object {name!r}: 'shape' must be a mapping with a 'type'")
        if not isinstance(data["pose"], Mapping):
            raise InputError(f"object {name!r}: 'pose' must be a mapping with 'xyz' and 'wxyz'")
        return cls(
            name=name,
            shape=shape_from_dict(data["shape"], where=f"object {name!r}"),
            X_WO=_pose_from_dict(data["pose"], f"object {name!r}"),
            color=tuple(data.get("color", (0.6, 0.6, 0.6, 1.0))),
            movable=bool(data.get("movable", False)),
            mass=float(data.get("mass", 0.0)),
            friction=float(data.get("friction", 0.8)),
            role=data.get("role"),
            properties=dict(data.get("properties", {})),
        )


@dataclass(frozen=True, eq=False)
class AttachedObject:
    """An object carried by a robot link: ``X_LO`` is its pose in ``link``'s frame.

    ``touch_links`` are robot links it may touch without that counting as a collision (the
    fingers that hold it). ``source`` keeps the world object it was, so that detaching restores
    its mass, colour and role.
    """

    source: WorldObject
    link: str
    X_LO: np.ndarray
    touch_links: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "X_LO", _frozen_pose(self.X_LO, f"attached object {self.source.name!r} pose")
        )
        object.__setattr__(self, "touch_links", tuple(sorted(set(self.touch_links))))

    @property
    def name(self) -> str:
        return self.source.name

    @property
    def shape(self) -> Shape:
        return self.source.shape

    def key(self) -> tuple:
        """What matters for collision checking (computed once: the object is frozen)."""
        made = self.__dict__.get("_key")
        if made is None:
            made = (
                self.name,
                _shape_key(self.shape),
                self.link,
                _pose_key(self.X_LO),
                self.touch_links,
            )
            object.__setattr__(self, "_key", made)
        return made

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (for the solution file and the viewer)."""
        return {
            "object": self.source.to_dict(),
            "link": self.link,
            "pose_in_link": _pose_dict(self.X_LO),
            "touch_links": list(self.touch_links),
        }


class Scene:
    """An immutable collection of world objects, attached objects and allowed collision pairs.

    Build one with ``Scene()`` and the ``with_*`` methods, or :meth:`Scene.from_objects`.
    """

    __slots__ = ("_allowed", "_attached", "_objects", "_signature", "_signature_bytes")

    def __init__(
        self,
        objects: Iterable[WorldObject] = (),
        attached: Iterable[AttachedObject] = (),
        allowed: Iterable[tuple[str, str] | frozenset[str]] = (),
    ) -> None:
        objs: dict[str, WorldObject] = {}
        for obj in objects:
            if obj.name in objs:
                raise InputError(f"scene: two objects are named {obj.name!r}")
            objs[obj.name] = obj
        att: dict[str, AttachedObject] = {}
        for a in attached:
            if a.name in objs or a.name in att:
                raise InputError(f"scene: two objects are named {a.name!r}")
            att[a.name] = a
        self._objects: Mapping[str, WorldObject] = MappingProxyType(objs)
        self._attached: Mapping[str, AttachedObject] = MappingProxyType(att)
        self._allowed: frozenset[frozenset[str]] = frozenset(self._pair(*p) for p in allowed)
        self._signature: tuple | None = None
        self._signature_bytes: bytes | None = None

    @staticmethod
    def _pair(a: str, b: str | None = None) -> frozenset[str]:
        pair = frozenset(a) if b is None else frozenset((a, b))  # b is None: a set was given
        if len(pair) != 2:
            raise InputError(
                f"an allowed-collision entry needs two different names, got {sorted(pair)}"
            )
        return pair

    @classmethod
    def from_objects(cls, *objects: WorldObject) -> Scene:
        """A scene with the given world objects."""
        return cls(objects)

    # ----------------------------------------------------------------- reading

    @property
    def objects(self) -> Mapping[str, WorldObject]:
        """World objects by name (read-only)."""
        return self._objects

    @property
    def attached(self) -> Mapping[str, AttachedObject]:
        """Attached objects by name (read-only)."""
        return self._attached

    @property
    def allowed(self) -> frozenset[frozenset[str]]:
        """Allowed-collision pairs."""
        return self._allowed

    def __contains__(self, name: object) -> bool:
        return name in self._objects or name in self._attached

    def __iter__(self) -> Iterator[WorldObject]:
        return iter(self._objects.values())

    def __len__(self) -> int:
        return len(self._objects) + len(self._attached)

    @property
    def names(self) -> tuple[str, ...]:
        """Names of all objects, world and attached."""
        return (*self._objects, *self._attached)

    def object(self, name: str) -> WorldObject:
        """The world object ``name``; raises InputError naming the known objects."""
        try:
            return self._objects[name]
        except KeyError:
            where = " (it is attached)" if name in self._attached else ""
            raise InputError(
                f"scene has no world object {name!r}{where}; objects: "
                f"{', '.join(self._objects) or '(none)'}"
            ) from None

    def attachment(self, name: str) -> AttachedObject:
        """The attached object ``name``; raises InputError when it is not attached."""
        try:
            return self._attached[name]
        except KeyError:
            raise InputError(
                f"object {name!r} is not attached; attached: "
                f"{', '.join(self._attached) or '(none)'}"
            ) from None

    def is_allowed(self, a: str, b: str) -> bool:
        """Whether collisions between ``a`` and ``b`` (objects or links) are allowed."""
        return frozenset((a, b)) in self._allowed

    def collision_signature(self) -> tuple:
        """Hashable summary of everything collision checking depends on."""
        if self._signature is None:
            self._signature = (
                tuple(sorted(o.key() for o in self._objects.values())),
                tuple(sorted(a.key() for a in self._attached.values())),
                tuple(sorted(tuple(sorted(p)) for p in self._allowed)),
            )
        return self._signature

    def collision_signature_bytes(self) -> bytes:
        """:meth:`collision_signature` as bytes (its ``repr``; the same for equal signatures),
        made once per scene: what keys a motion-planning job (stages.stage_jobs)."""
        if self._signature_bytes is None:
            self._signature_bytes = repr(self.collision_signature()).encode()
        return self._signature_bytes

    def compatible_with(self, other: Scene) -> str | None:
        """None when ``other`` is the same scene for collision checking; otherwise what differs,
        naming the objects (for a connector's explanation of a dropped state pair)."""
        if self is other or self.collision_signature() == other.collision_signature():
            return None
        reasons: list[str] = []
        for name in sorted(set(self._objects) | set(other._objects)):
            a, b = self._objects.get(name), other._objects.get(name)
            if a is None or b is None:
                where = "the first" if a is not None else "the second"
                if name not in self._attached and name not in other._attached:
                    reasons.append(f"object {name!r} is only in {where} scene")
                continue
            if a.key()[1] != b.key()[1]:
                reasons.append(f"object {name!r} has another shape")
            elif a.key()[2] != b.key()[2]:
                moved = float(np.linalg.norm(a.X_WO[:3, 3] - b.X_WO[:3, 3]))
                reasons.append(f"object {name!r} is elsewhere ({moved:.3f} m apart)")
        for name in sorted(set(self._attached) | set(other._attached)):
            a, b = self._attached.get(name), other._attached.get(name)
            if a is None or b is None:
                where = "the first" if a is not None else "the second"
                reasons.append(f"object {name!r} is attached only in {where} scene")
            elif a.key() != b.key():
                reasons.append(f"object {name!r} is held differently")
        only = self._allowed ^ other._allowed
        for pair in sorted(sorted(p) for p in only):
            reasons.append(f"collisions {pair[0]} - {pair[1]} are allowed in only one scene")
        return "; ".join(reasons) or "the scenes differ"

    # ----------------------------------------------------------------- changing (new scenes)

    def _new(
        self,
        objects: Mapping[str, WorldObject] | None = None,
        attached: Mapping[str, AttachedObject] | None = None,
        allowed: frozenset[frozenset[str]] | None = None,
    ) -> Scene:
        scene = Scene.__new__(Scene)
        scene._objects = MappingProxyType(dict(self._objects if objects is None else objects))
        scene._attached = MappingProxyType(dict(self._attached if attached is None else attached))
        scene._allowed = self._allowed if allowed is None else allowed
        scene._signature = None
        scene._signature_bytes = None
        return scene

    def with_object(self, obj: WorldObject) -> Scene:
        """A scene with ``obj`` added (or replacing the world object of the same name)."""
        if obj.name in self._attached:
            raise InputError(f"object {obj.name!r} is attached; detach it first")
        objects = dict(self._objects)
        objects[obj.name] = obj
        return self._new(objects=objects)

    def without_object(self, name: str) -> Scene:
        """A scene without the world or attached object ``name``, and its allowed pairs."""
        if name not in self:
            self.object(name)  # raises with the list of names
        objects = {k: v for k, v in self._objects.items() if k != name}
        attached = {k: v for k, v in self._attached.items() if k != name}
        allowed = frozenset(p for p in self._allowed if name not in p)
        return self._new(objects=objects, attached=attached, allowed=allowed)

    def moved(self, name: str, X_WO: np.ndarray) -> Scene:
        """A scene with world object ``name`` at pose ``X_WO``."""
        return self.with_object(replace(self.object(name), X_WO=X_WO))

    def attached_to(
        self, name: str, link: str, X_LO: np.ndarray, touch_links: Iterable[str] = ()
    ) -> Scene:
        """A scene where world object ``name`` hangs from ``link`` at ``X_LO``.

        The caller computes ``X_LO`` from the robot's state (see
        :func:`tamp.core.kinematics.attach_object`).
        """
        obj = self.object(name)
        objects = {k: v for k, v in self._objects.items() if k != name}
        attached = dict(self._attached)
        attached[name] = AttachedObject(obj, link, X_LO, tuple(touch_links))
        return self._new(objects=objects, attached=attached)

    def detached(self, name: str, X_WO: np.ndarray) -> Scene:
        """A scene where attached object ``name`` is back in the world at ``X_WO``."""
        a = self.attachment(name)
        attached = {k: v for k, v in self._attached.items() if k != name}
        objects = dict(self._objects)
        objects[name] = replace(a.source, X_WO=X_WO)
        return self._new(objects=objects, attached=attached)

    def allowing(self, a: str, b: str) -> Scene:
        """A scene where collisions between ``a`` and ``b`` are allowed."""
        return self._new(allowed=self._allowed | {self._pair(a, b)})

    def forbidding(self, a: str, b: str) -> Scene:
        """A scene where collisions between ``a`` and ``b`` count again."""
        return self._new(allowed=self._allowed - {frozenset((a, b))})

    # ----------------------------------------------------------------- plain data

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (JSON-ready)."""
        return {
            "objects": [o.to_dict() for o in self._objects.values()],
            "attached": [a.to_dict() for a in self._attached.values()],
            "allowed_collisions": sorted(sorted(p) for p in self._allowed),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scene:
        """Inverse of :meth:`to_dict`."""
        objects = [WorldObject.from_dict(o) for o in data.get("objects", [])]
        attached = [
            AttachedObject(
                WorldObject.from_dict(a["object"]),
                a["link"],
                _pose_from_dict(a["pose_in_link"], f"attached object {a['object'].get('name')}"),
                tuple(a.get("touch_links", ())),
            )
            for a in data.get("attached", [])
        ]
        allowed = [tuple(p) for p in data.get("allowed_collisions", [])]
        return cls(objects, attached, allowed)  # type: ignore[arg-type]

    def __repr__(self) -> str:
        return (
            f"Scene(objects={list(self._objects)}, attached={list(self._attached)}, "
            f"allowed={len(self._allowed)})"
        )
