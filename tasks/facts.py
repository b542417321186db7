"""The symbolic state of a scene: the facts of the manipulation domain derived from geometry.

The user never writes these by hand. From a :class:`~tamp.core.scene.Scene` and the spec's
roles and regions:

- ``(on o s)``: movable ``o`` stands on support (or stackable object) ``s``: its lowest point
  is within :data:`CONTACT_TOLERANCE` of ``s``'s top and its centre is over ``s``'s footprint;
  and ``(on o r)`` for every region ``r`` of ``s`` that contains ``o``'s centre;
- ``(clear o)``: nothing stands on movable ``o``;
- ``(hand-empty)`` / ``(holding o)``: from the scene's attached objects;
- ``(filled c)``: container ``c`` holds liquid;
- ``(stackable o)``: ``o`` may carry another object;
- ``(part-of r s)``: region ``r`` lies on support ``s``;
- ``(exclusive r)``: at most one object stands directly in region ``r`` (the spec says so),
  and ``(full r)`` when one does;
- ``(fits-on o u)``: movable ``o``'s footprint is no larger than stackable ``u``'s top (the
  radius of the smallest vertical cylinder about each centre that holds its footprint, with
  :data:`FIT_TOLERANCE`): ``o`` may be stacked on ``u``, not a larger block on a smaller one;
- ``(washer s)``: support ``s`` washes what stands on it (``washes: true``): its regions
  (the washer's slots) when it has any, else the whole support;
- ``(blocked c)``: a fixed container (it can be poured into, never picked).

:func:`symbolic_problem` writes the PDDL problem of a spec's goal in that state, for the
domain ``symbolic/domains/manipulation.pddl``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from stages.builtin.generate_place_pose import lowest_offset, over_support, support_top
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Sphere

__all__ = [
    "CONTACT_TOLERANCE",
    "FIT_TOLERANCE",
    "SymbolicState",
    "footprint_radius",
    "scene_facts",
    "symbolic_problem",
]

#: How far (m) an object's lowest point may be from a support's top to stand on it.
CONTACT_TOLERANCE = 0.01
#: How much (m) larger an object's footprint may be than the top it is stacked on.
FIT_TOLERANCE = 0.002


def footprint_radius(obj: WorldObject) -> float:
    """Radius (m) of the smallest vertical cylinder about the object's origin that holds its
    horizontal footprint (world xy) as it stands."""
    shape, R = obj.shape, obj.X_WO[:3, :3]
    if isinstance(shape, Box):
        half = np.asarray(shape.size, dtype=float) / 2.0
        corners = np.array(list(itertools.product(*[(-h, h) for h in half]))) @ R.T
        return float(np.hypot(corners[:, 0], corners[:, 1]).max())
    if isinstance(shape, Cylinder):
        a = abs(float(R[2, 2]))
        if a > 1.0 - 1e-6:  # upright: a disc of its radius
            return float(shape.radius)
        return float(math.hypot(shape.radius, shape.length / 2.0))
    if isinstance(shape, Sphere):
        return float(shape.radius)
    return float(shape.bounding_radius())


@dataclass(frozen=True)
class SymbolicState:
    """Typed objects (``name -> type``: ``movable``, ``container`` or ``surface``) and the true
    facts, each ``(predicate, args)``, sorted (the order never depends on hashing)."""

    objects: tuple[tuple[str, str], ...]
    facts: tuple[tuple[str, tuple[str, ...]], ...]

    def holds(self, predicate: str, *args: str) -> bool:
        return (predicate, tuple(args)) in self.facts

    def pddl_facts(self) -> list[str]:
        return ["(" + " ".join((p, *a)) + ")" for p, a in self.facts]


def _bottom(obj: WorldObject) -> float:
    """Height (m, world z) of the object's lowest point."""
    return float(obj.X_WO[2, 3] - lowest_offset(obj.shape, obj.X_WO[:3, :3]))


def scene_facts(spec, scene: Scene | None = None) -> SymbolicState:
    """The facts of ``scene`` (default: the spec's start scene) under ``spec``'s roles,
    stackable flags and regions (a :class:`~tasks.spec.TaskSpec`)."""
    scene = spec.scene() if scene is None else scene
    info = {o.name: o for o in spec.objects}
    objects: list[tuple[str, str]] = []
    facts: set[tuple[str, tuple[str, ...]]] = set()
    for o in spec.objects:
        if o.role == "container":
            objects.append((o.name, "container"))
            if not o.movable:
                facts.add(("blocked", (o.name,)))
        elif o.movable:
            objects.append((o.name, "movable"))
        elif o.role == "support":
            objects.append((o.name, "surface"))
            if o.washes and not any(r.support == o.name for r in spec.regions):
                facts.add(("washer", (o.name,)))
        if o.stackable and (o.movable or o.role == "container"):
            facts.add(("stackable", (o.name,)))
    for r in spec.regions:
        objects.append((r.name, "surface"))
        facts.add(("part-of", (r.name, r.support)))
        if r.exclusive:
            facts.add(("exclusive", (r.name,)))
        if info[r.support].washes:
            facts.add(("washer", (r.name,)))

    in_world = {name: scene.object(name) for name in scene.objects}
    places = [n for n in in_world if n in info and (info[n].role == "support" or info[n].stackable)]
    under: dict[str, str] = {}
    for name, obj in in_world.items():
        if name not in info or not (info[name].movable or info[name].role == "container"):
            continue
        bottom, p = _bottom(obj), obj.X_WO[:3, 3]
        best = None
        for s in places:
            if s == name:
                continue
            gap = abs(bottom - support_top(in_world[s]))
            if (
                gap <= CONTACT_TOLERANCE
                and over_support(in_world[s], p)
                and (best is None or gap < best[0])
            ):
                best = (gap, s)
        if best is None:
            continue
        support = best[1]
        under[name] = support
        facts.add(("on", (name, support)))
        for r in spec.regions:
            if r.support == support and r.contains(p):
                facts.add(("on", (name, r.name)))
                if r.exclusive:
                    facts.add(("full", (r.name,)))
    for name, _ in objects:
        kind = dict(objects)[name]
        if kind in ("movable", "container") and name not in set(under.values()):
            facts.add(("clear", (name,)))
    held = sorted(scene.attached)
    if held:
        facts.update(("holding", (h,)) for h in held)
    else:
        facts.add(("hand-empty", ()))
    for o in spec.objects:
        if o.holds == "liquid":
            facts.add(("filled", (o.name,)))
    radius = {
        n: footprint_radius(in_world[n])
        for n in in_world
        if n in info and (info[n].movable or info[n].role == "container")
    }
    stackable = [n for n in radius if ("stackable", (n,)) in facts]
    for o_name in radius:
        for u_name in stackable:
            if o_name != u_name and radius[o_name] <= radius[u_name] + FIT_TOLERANCE:
                facts.add(("fits-on", (o_name, u_name)))
    return SymbolicState(tuple(sorted(objects)), tuple(sorted(facts)))


def symbolic_problem(spec, state: SymbolicState, extra_facts: tuple[str, ...] = ()) -> str:
    """The PDDL problem text of ``spec``'s goal from ``state`` (plus ``extra_facts``, PDDL
    atoms learned from geometry), for the manipulation domain."""
    by_type: dict[str, list[str]] = {}
    for name, kind in state.objects:
        by_type.setdefault(kind, []).append(name)
    objects = " ".join(f"{' '.join(names)} - {kind}" for kind, names in sorted(by_type.items()))
    init = " ".join([*state.pddl_facts(), *extra_facts])
    goal = " ".join(literal.pddl() for literal in spec.goal)
    return (
        f"(define (problem {_pddl_name(spec.name)}) (:domain manipulation)\n"
        f"  (:objects {objects})\n"
        f"  (:init {init})\n"
        f"  (:goal (and {goal})))\n"
    )


def _pddl_name(name: str) -> str:
    out = "".join(c if c.isalnum() or c in "-_" else "-" for c in name.lower())
    return out if out and out[0].isalpha() else f"task-{out}"
