"""The task spec: one YAML file that says everything a task needs, validated before anything
plans.

A spec names a robot and its start, lists the objects (shape, pose, colour, mass, friction,
movable or fixed, role: support, container, obstacle; what a container holds), the regions on
supports, optional annotated grasps, the goal as symbolic literals and the planning options.
:data:`TASK_SCHEMA` is the one source of the validation, of the JSON Schema for editors
(``tamp spec schema``) and of ``docs/task_spec.md`` (``tamp spec docs``).

```python
from tasks.spec import load_task_spec

spec = load_task_spec("tasks/specs/pick_pour_place.yaml")
spec.scene()           # the kernel's Scene (world frame, metres)
spec.start_state()     # the robot at its start in that scene
spec.goal              # (Literal("poured", ("bottle", "glass")), ...)
```

Every error is an :class:`~tamp.errors.InputError` naming the file, the line and the key path
(``pick_place.yaml:14 (objects[1].frictoin): unknown key 'frictoin'; did you mean
'friction'?``). The file is read with a safe loader: a ``!!python/...`` tag is refused with its
line. Units are metres, radians, seconds and kilograms; poses are in the world frame (the
robot's base at the origin) unless ``pose.on`` names a support.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from tamp.core.scene import Scene, WorldObject
from tamp.core.schema import json_schema, markdown_reference, nearest, validate
from tamp.core.shapes import Box, Cylinder, Mesh, Shape, Sphere
from tamp.core.transforms import make_pose, rotation_about, rotation_from_rpy
from tamp.core.yaml_io import LineDict, load_yaml
from tamp.core.yaml_io import where as yaml_where
from tamp.errors import InputError
from tasks.spec_schema import (
    COLORS,
    FACT_PREDICATES,
    GOAL_PREDICATES,
    NAME,
    STAGE,
    TASK_SCHEMA,
    TEMPLATE_PLACEHOLDERS,
)

__all__ = [
    "GOAL_PREDICATES",
    "TASK_SCHEMA",
    "GraspSpec",
    "Literal",
    "ObjectSpec",
    "RegionSpec",
    "TaskSpec",
    "load_task_spec",
    "parse_literal",
    "spec_json_schema",
    "spec_reference",
]

# ================================================================================ values


@dataclass(frozen=True)
class Literal:
    """A goal literal: ``predicate(args...)``, negated when ``positive`` is false."""

    predicate: str
    args: tuple[str, ...]
    positive: bool = True

    def __str__(self) -> str:
        text = f"{self.predicate}({', '.join(self.args)})"
        return text if self.positive else f"not {text}"

    def pddl(self) -> str:
        """The literal as a PDDL formula, ``(on bottle right_region)``."""
        atom = "(" + " ".join((self.predicate, *self.args)) + ")"
        return atom if self.positive else f"(not {atom})"


_LITERAL = re.compile(rf"^\s*(not\s+)?({NAME})\s*(?:\(\s*((?:{NAME}\s*,\s*)*{NAME})?\s*\))?\s*$")
_PDDL_LITERAL = re.compile(rf"^\s*\(\s*({NAME})((?:\s+{NAME})*)\s*\)\s*$")


def parse_literal(text: str) -> Literal:
    """``"on(bottle, right_region)"``, ``"not on(a, b)"`` or ``"(on a b)"`` -> a Literal.
    Raises InputError (without a location; the caller adds it)."""
    m = _PDDL_LITERAL.match(text)
    if m:
        return Literal(m.group(1).lower(), tuple(a.lower() for a in m.group(2).split()))
    neg = re.match(r"^\s*\(\s*not\s+(\(.*\))\s*\)\s*$", text)
    if neg:
        inner = parse_literal(neg.group(1))
        return Literal(inner.predicate, inner.args, False)
    m = _LITERAL.match(text)
    if not m and text.count("(") != text.count(")"):
        raise InputError(
            f"cannot read the literal {text!r}: its parentheses do not match. In a YAML flow "
            "list [a, b] a comma splits items: write the goal as a block list (- on(a, b)) or "
            "quote each literal ('on(a, b)')"
        )
    if not m:
        raise InputError(
            f"cannot read the literal {text!r}; write predicate(arg, ...) such as "
            "on(bottle, right_region), or (on bottle right_region)"
        )
    args = tuple(a.strip().lower() for a in (m.group(3) or "").split(",") if a.strip())
    return Literal(m.group(2).lower(), args, m.group(1) is None)


@dataclass(frozen=True)
class LiquidSpec:
    """The liquid a container holds: ``particles`` spheres of ``radius`` m, ``density``
    kg/m^3 (used by the physics replay)."""

    particles: int = 30
    radius: float = 0.006
    density: float = 1000.0


@dataclass(frozen=True)
class ObjectSpec:
    """One object of the scene, as the spec says it (``X_WO`` resolved to the world)."""

    name: str
    shape: Shape
    X_WO: np.ndarray
    color: tuple[float, float, float, float]
    movable: bool
    mass: float
    friction: float
    role: str | None
    holds: str | None
    liquid: LiquidSpec | None
    stackable: bool
    line: int = 0
    washes: bool = False

    def world_object(self) -> WorldObject:
        """The kernel's :class:`~tamp.core.scene.WorldObject`."""
        props: dict[str, Any] = {}
        if self.holds is not None:
            props["holds"] = self.holds
        return WorldObject(
            self.name,
            self.shape,
            self.X_WO,
            color=self.color,
            movable=self.movable,
            mass=self.mass,
            friction=self.friction,
            role=self.role,
            properties=props,
        )


@dataclass(frozen=True)
class RegionSpec:
    """A named place on a support: ``center`` and ``size`` (m, world x and y), the allowed
    ``yaw`` range (rad) of what is placed there, how many positions to draw, and whether at
    most one object may stand directly in it (``exclusive``)."""

    name: str
    support: str
    center: tuple[float, float]
    size: tuple[float, float]
    yaw: tuple[float, float] | None
    samples: int
    line: int = 0
    exclusive: bool = False

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` in m, world."""
        (cx, cy), (sx, sy) = self.center, self.size
        return (cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2)

    def contains(self, p_W: np.ndarray) -> bool:
        x0, x1, y0, y1 = self.bounds
        return bool(x0 <= p_W[0] <= x1 and y0 <= p_W[1] <= y1)


@dataclass(frozen=True)
class GraspSpec:
    """Annotated grasps of one object: tool frames ``X_OG`` (4x4 in the object's frame), the
    object's width between the fingers at each (m, None: from the shape), and whether they
    come ``before`` the database's grasps or ``instead`` of them."""

    object: str
    use: str
    X_OG: tuple[np.ndarray, ...]
    widths: tuple[float | None, ...]


@dataclass(frozen=True)
class TaskSpec:
    """A validated task spec. ``data`` is the validated document (defaults filled in), kept
    for the solution file; ``path`` the file it came from."""

    path: Path
    name: str
    description: str
    robot_source: str
    start: Any
    objects: tuple[ObjectSpec, ...]
    regions: tuple[RegionSpec, ...]
    grasps: Mapping[str, GraspSpec]
    goal: tuple[Literal, ...]
    planning: Mapping[str, Any]
    data: Mapping[str, Any] = field(repr=False)
    #: the explicit stage tree (validated plain data), or None: the goal's actions are planned
    stages: Mapping[str, Any] | None = None
    #: per-action stage templates (action kind -> raw stage data with placeholders)
    templates: Mapping[str, Any] = field(default_factory=dict)
    #: facts added to the start state derived from the scene (``planning.symbolic.facts``)
    facts: tuple[Literal, ...] = ()

    def template(self, kind: str, args: tuple[str, ...], index: int) -> Mapping[str, Any] | None:
        """The stage tree of action ``kind(args)`` (number ``index`` in the plan) from the
        spec's template for that kind, placeholders filled and every key and reference
        checked (InputError with the template's line); None without a template."""
        raw = self.templates.get(kind)
        if raw is None:
            return None
        names = TEMPLATE_PLACEHOLDERS[kind]
        values = {"k": str(index), **dict(zip(names, args, strict=True))}
        key_path = f"templates.{kind}"
        filled = _fill(raw, values, _Loc(self.path), self.data["templates"], kind, key_path)
        node = validate(STAGE, filled, self.path, key_path=key_path)
        kinds = _kinds(self.objects, list(self.regions))
        _check_stage_tree(_Loc(self.path), node, key_path, kinds, _stage_names(node))
        return node

    def object(self, name: str) -> ObjectSpec:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise InputError(f"no object {name!r}; objects: {', '.join(o.name for o in self.objects)}")

    def region(self, name: str) -> RegionSpec | None:
        return next((r for r in self.regions if r.name == name), None)

    @cached_property
    def robot(self):
        """The :class:`~tamp.core.robot_model.RobotModel` (loaded once)."""
        from tamp.core.robot_model import load_robot

        line = self.data.lines.get("robot", 0) if hasattr(self.data, "lines") else 0
        where = f"{self.path.name}:{line} (robot)" if line else f"{self.path.name} (robot)"
        return load_robot(self.robot_source, where=where)

    def scene(self) -> Scene:
        """The start scene: every object in the world frame."""
        return Scene.from_objects(*(o.world_object() for o in self.objects))

    def start_q(self) -> np.ndarray:
        """The robot's full joint vector at the start (rad, m). Raises InputError naming the
        spec's ``start`` key for an unknown pose or joint, a wrong length or a value outside
        the joint limits."""
        robot = self.robot
        where = f"{self.path.name}:{self.data.lines.get('start', 0)} (start)"
        start = self.start
        if isinstance(start, str):
            names = list(robot.config.named_poses) if hasattr(robot.config, "named_poses") else []
            try:
                q = np.asarray(robot.named_pose(start), dtype=float)
            except (InputError, KeyError):
                raise InputError(
                    f"unknown named pose {start!r}{nearest(start, names)}", where=where
                ) from None
        elif isinstance(start, list):
            if len(start) != robot.nq:
                raise InputError(
                    f"expected {robot.nq} joint values ({', '.join(robot.joint_names)}), "
                    f"got {len(start)}",
                    where=where,
                )
            q = np.asarray(start, dtype=float)
        else:
            q = np.asarray(robot.named_pose("ready"), dtype=float).copy()
            for joint, value in start.items():
                if joint not in robot.joint_names:
                    raise InputError(
                        f"unknown joint {joint!r}{nearest(joint, list(robot.joint_names))}",
                        where=where,
                    )
                q[robot.joint_index(joint)] = value
        bad = [
            f"{j} = {v:.4g} is outside [{lo:.4g}, {hi:.4g}]"
            for j, v, lo, hi in zip(robot.joint_names, q, robot.lower, robot.upper, strict=True)
            if not lo - 1e-9 <= v <= hi + 1e-9
        ]
        if bad:
            raise InputError("; ".join(bad), where=where)
        return q

    def start_state(self):
        """The robot at :meth:`start_q` in :meth:`scene` (a
        :class:`~tamp.core.state.RobotState`)."""
        from tamp.core.state import RobotState

        return RobotState(self.scene(), self.start_q(), self.robot.joint_names)


# ================================================================================ loading


class _Loc:
    """Error locations inside the validated document."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def error(self, message: str, mapping: Any, key: str, key_path: str) -> InputError:
        where = yaml_where(self.path, mapping, key, key_path)
        return InputError(message, where=where)


def _file(text: str, base: Path) -> Path:
    """``text`` (a path relative to ``base``) as an absolute path; InputError (without a
    location, the caller adds it) for a text no file can be named by."""
    if "\x00" in text:
        raise InputError(f"{text!r} is not a file path (it contains a NUL character)")
    try:
        return (base / text).resolve()
    except (OSError, RuntimeError, ValueError) as error:  # a symlink loop, an unusable name
        raise InputError(f"{text!r} is not a usable file path: {error}") from None


def _shape(d: Mapping[str, Any], base: Path) -> Shape:
    kind = d["type"]
    if kind == "box":
        return Box(tuple(d["size"]))
    if kind == "cylinder":
        return Cylinder(d["radius"], d["length"])
    if kind == "sphere":
        return Sphere(d["radius"])
    scale = d["scale"]
    scale = tuple(scale) if isinstance(scale, list) else (scale, scale, scale)
    return Mesh(str(_file(d["path"], base)), scale)


def _rpy(rpy: Any) -> np.ndarray:
    """URDF roll-pitch-yaw (rad) as a rotation: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    return rotation_from_rpy(rpy)


def load_task_spec(path: str | Path, *, text: str | None = None) -> TaskSpec:
    """Read and check the task spec at ``path`` (or ``text``, reported as that file).

    Checks, in order: YAML syntax (safe loader: tags such as ``!!python/object`` are refused),
    the schema (types, bounds, unknown keys with the nearest known one, required keys), then
    every reference: object and region names unique, ``pose.on`` and region supports naming
    supports, a movable object with a mass, ``holds`` only on containers, annotated grasps of
    existing movable objects, goal literals of known predicates over objects of the right
    kind. Raises InputError with ``file:line (key.path)``.
    """
    path = Path(path)
    raw = load_yaml(path, text=text, yaml12_booleans=True)
    if raw is None:
        raise InputError(
            f"{path.name}: the file is empty; a task needs at least 'objects' and 'goal'"
        )
    data = validate(TASK_SCHEMA, raw, path)
    loc = _Loc(path)
    base = path.parent

    # ---- objects
    raw_objects = data["objects"]
    by_name: dict[str, Mapping[str, Any]] = {}
    for i, d in enumerate(raw_objects):
        if d["name"] in by_name:
            raise loc.error(f"duplicate object name {d['name']!r}", d, "name", f"objects[{i}].name")
        by_name[d["name"]] = d
    shapes: dict[str, Shape] = {}
    for i, d in enumerate(raw_objects):
        try:
            shapes[d["name"]] = _shape(d["shape"], base)
        except InputError as error:
            raise loc.error(str(error), d, "shape", f"objects[{i}].shape") from None
        kp = f"objects[{i}]"
        if d["movable"] and d["mass"] is None:
            raise loc.error("a movable object needs a mass (kg)", d, "movable", f"{kp}.movable")
        if d["holds"] is not None and d["role"] != "container":
            raise loc.error(
                f"only a container can hold {d['holds']}; set role: container",
                d,
                "holds",
                f"{kp}.holds",
            )
        if d["liquid"] is not None and d["holds"] != "liquid":
            raise loc.error(
                "liquid is given, but the object does not hold liquid (holds: liquid)",
                d,
                "liquid",
                f"{kp}.liquid",
            )
        pose = d["pose"]
        if pose["xyz"] is None and pose["on"] is None:
            raise loc.error("give xyz, or on with xy", d, "pose", f"{kp}.pose")
        if pose["xyz"] is not None and (pose["on"] is not None or pose["xy"] is not None):
            raise loc.error(
                "give either xyz or on with xy, not both", pose, "xyz", f"{kp}.pose.xyz"
            )
        if pose["on"] is not None and pose["xy"] is None:
            raise loc.error(
                "with on, give xy (the position in the world's x and y)",
                pose,
                "on",
                f"{kp}.pose.on",
            )

    # poses: objects standing on others resolve after their support (no cycles)
    poses: dict[str, np.ndarray] = {}

    def resolve(name: str, chain: tuple[str, ...]) -> np.ndarray:
        if name in poses:
            return poses[name]
        d = by_name[name]
        i = raw_objects.index(d)
        pose = d["pose"]
        if pose["xyz"] is not None:
            X = make_pose(tuple(pose["xyz"]), R=_rpy(pose["rpy"]))
        else:
            below = pose["on"]
            kp = f"objects[{i}].pose.on"
            if below not in by_name:
                raise loc.error(
                    f"no object {below!r} to stand on{nearest(below, list(by_name))}",
                    pose,
                    "on",
                    kp,
                )
            if below in chain or below == name:
                raise loc.error(
                    f"objects stand on each other in a cycle: {' -> '.join((*chain, name, below))}",
                    pose,
                    "on",
                    kp,
                )
            from stages.builtin.generate_place_pose import lowest_offset, support_top

            X_below = resolve(below, (*chain, name))
            support = WorldObject(below, shapes[below], X_below)
            R = rotation_about((0.0, 0.0, 1.0), float(pose["yaw"]))
            z = support_top(support) + lowest_offset(shapes[name], R)
            X = make_pose((pose["xy"][0], pose["xy"][1], z), R=R)
        poses[name] = X
        return X

    objects = []
    for d in raw_objects:
        X = resolve(d["name"], ())
        color = d["color"]
        rgba = (
            COLORS[color]
            if isinstance(color, str)
            else tuple(color) + ((1.0,) if len(color) == 3 else ())
        )
        liquid = None
        if d["holds"] == "liquid":
            ld = d["liquid"] or {}
            liquid = LiquidSpec(
                ld.get("particles", 30), ld.get("radius", 0.006), ld.get("density", 1000.0)
            )
        shape = shapes[d["name"]]
        stackable = (
            d["stackable"]
            if d["stackable"] is not None
            else bool(d["movable"] and isinstance(shape, Box))
        )
        objects.append(
            ObjectSpec(
                name=d["name"],
                shape=shape,
                X_WO=X,
                color=rgba,  # type: ignore[arg-type]
                movable=bool(d["movable"]),
                mass=float(d["mass"] or 0.0),
                friction=float(d["friction"]),
                role=d["role"],
                holds=d["holds"],
                liquid=liquid,
                stackable=stackable,
                line=d.line,
                washes=bool(d["washes"]),
            )
        )
        if d["washes"] and d["role"] != "support":
            raise loc.error(
                f"object {d['name']!r} washes what stands on it, so it must be a support "
                "(role: support)",
                d,
                "washes",
                f"objects[{len(objects) - 1}].washes",
            )
    movable = {o.name for o in objects if o.movable}

    # ---- regions
    regions = []
    seen_regions: set[str] = set()
    for i, d in enumerate(data["regions"]):
        kp = f"regions[{i}]"
        if d["name"] in seen_regions or d["name"] in by_name:
            raise loc.error(
                f"duplicate name {d['name']!r} (regions and objects share names)",
                d,
                "name",
                f"{kp}.name",
            )
        seen_regions.add(d["name"])
        support = d["support"]
        if support not in by_name:
            raise loc.error(
                f"no object {support!r}{nearest(support, list(by_name))}",
                d,
                "support",
                f"{kp}.support",
            )
        if by_name[support]["role"] != "support":
            raise loc.error(
                f"object {support!r} is not a support (role: support)",
                d,
                "support",
                f"{kp}.support",
            )
        yaw = d["yaw"]
        if yaw is not None and yaw[0] > yaw[1]:
            raise loc.error(
                f"yaw range must be [min, max] with min <= max, got {yaw}", d, "yaw", f"{kp}.yaw"
            )
        regions.append(
            RegionSpec(
                d["name"],
                support,
                (d["center"][0], d["center"][1]),
                (d["size"][0], d["size"][1]),
                None if yaw is None else (yaw[0], yaw[1]),
                d["samples"],
                d.line,
                bool(d["exclusive"]),
            )
        )

    # ---- annotated grasps
    grasps: dict[str, GraspSpec] = {}
    for name, d in data["grasps"].items():
        kp = f"grasps.{name}"
        if name not in by_name:
            raise loc.error(
                f"no object {name!r}{nearest(name, list(by_name))}", data["grasps"], name, kp
            )
        if name not in movable:
            raise loc.error(
                f"object {name!r} is not movable; only movable objects are grasped",
                data["grasps"],
                name,
                kp,
            )
        frames = tuple(make_pose(tuple(f["xyz"]), R=_rpy(f["rpy"])) for f in d["frames"])
        grasps[name] = GraspSpec(name, d["use"], frames, tuple(f["width"] for f in d["frames"]))

    # ---- goal
    if data["goal"] is None and data["stages"] is None:
        raise InputError(
            "missing key 'goal': give the goal (symbolic literals), or an explicit stage tree "
            "(stages)",
            where=f"{path.name}:{data.line or 1} ($)",
        )
    goal_items = [] if data["goal"] is None else data["goal"]
    if isinstance(goal_items, str):
        goal_items = [goal_items]
    kinds = _kinds(objects, regions)
    goal = []
    for i, text in enumerate(goal_items):
        kp = f"goal[{i}]" if isinstance(data["goal"], list) else "goal"
        goal.append(_literal(text, GOAL_PREDICATES, kinds, loc, data, "goal", kp))
    facts = []
    symbolic_options = data["planning"]["symbolic"]
    for i, text in enumerate(symbolic_options["facts"]):
        kp = f"planning.symbolic.facts[{i}]"
        facts.append(_literal(text, FACT_PREDICATES, kinds, loc, symbolic_options, "facts", kp))

    if data["stages"] is not None:
        _check_stage_tree(loc, data["stages"], "stages", kinds, _stage_names(data["stages"]))
    for kind, raw_template in data["templates"].items():
        # the keys and types now, with sample names; the references once the plan fills them
        sample = {"k": "1", **{n: "x" for n in TEMPLATE_PLACEHOLDERS[kind]}}
        filled = _fill(raw_template, sample, loc, data["templates"], kind, f"templates.{kind}")
        validate(STAGE, filled, path, key_path=f"templates.{kind}")
    planning = data["planning"]
    from tamp.motion.planning import PLANNERS

    for action in ("transit", "transfer"):
        planner = planning["actions"][action]["planner"]
        if planner not in PLANNERS:
            raise loc.error(
                f"unknown planner {planner!r}{nearest(planner, list(PLANNERS))}",
                planning["actions"][action], "planner", f"planning.actions.{action}.planner",
            )  # fmt: skip

    robot = data["robot"]
    robot_source = robot if isinstance(robot, str) else robot["config"]
    robot_where = data if isinstance(robot, str) else robot
    robot_key = "robot" if isinstance(robot, str) else "config"
    robot_path = "robot" if isinstance(robot, str) else "robot.config"
    if "\x00" in robot_source:
        raise loc.error(
            f"{robot_source!r} is neither a robot's name nor a file path (it contains a NUL "
            "character)",
            robot_where, robot_key, robot_path,
        )  # fmt: skip
    if robot_source.endswith((".yaml", ".yml")):
        try:
            robot_source = str(_file(robot_source, base))
        except InputError as error:
            raise loc.error(str(error), robot_where, robot_key, robot_path) from None
    return TaskSpec(
        path=path,
        name=data["name"] or path.stem,
        description=data["description"],
        robot_source=robot_source,
        start=data["start"],
        objects=tuple(objects),
        regions=tuple(regions),
        grasps=grasps,
        goal=tuple(goal),
        facts=tuple(facts),
        planning=planning,
        data=data,
        stages=data["stages"],
        templates=data["templates"],
    )


_KIND_TEXT = {
    "movable": "movable object",
    "container": "container",
    "place": "support, region or stackable object",
    "region": "region",
}


def _literal(
    text: Any,
    table: dict[str, tuple[str, ...]],
    kinds: dict[str, set[str]],
    loc: Any,
    node: Any,
    key: Any,
    kp: str,
) -> Literal:
    """``text`` read as a literal of a predicate in ``table`` over names of the right kinds;
    an error points at ``node[key]`` (key path ``kp``)."""
    try:
        literal = parse_literal(text)
    except InputError as error:
        raise loc.error(str(error), node, key, kp) from None
    expected = table.get(literal.predicate)
    if expected is None:
        raise loc.error(
            f"unknown predicate {literal.predicate!r}{nearest(literal.predicate, list(table))}",
            node, key, kp,
        )  # fmt: skip
    if len(literal.args) != len(expected):
        raise loc.error(
            f"{literal.predicate} takes {len(expected)} argument(s) "
            f"({', '.join(expected) or 'none'}), got {len(literal.args)}",
            node, key, kp,
        )  # fmt: skip
    for arg, kind in zip(literal.args, expected, strict=True):
        if arg not in kinds:
            raise loc.error(
                f"{literal}: no object or region {arg!r}{nearest(arg, list(kinds))}",
                node, key, kp,
            )  # fmt: skip
        if kind not in kinds[arg]:
            raise loc.error(
                f"{literal}: {arg!r} is not a {_KIND_TEXT[kind]} "
                f"(it is {', '.join(sorted(kinds[arg])) or 'fixed'})",
                node, key, kp,
            )  # fmt: skip
    return literal


_CONTAINERS = ("serial", "alternatives", "fallbacks")
_PLACEHOLDER = re.compile(r"\{([a-z_]+)\}")


def _fill(
    value: Any, values: Mapping[str, str], loc: _Loc, parent: Any, key: Any, key_path: str
) -> Any:
    """``value`` with every ``{name}`` in its strings replaced by ``values[name]``; mappings
    keep their lines. An unknown placeholder is an InputError at its key."""
    if isinstance(value, str):

        def sub(m: re.Match[str]) -> str:
            if m.group(1) not in values:
                known = ", ".join(f"{{{n}}}" for n in values)
                raise loc.error(
                    f"unknown placeholder {m.group(0)}; known: {known}", parent, key, key_path
                )
            return values[m.group(1)]

        return _PLACEHOLDER.sub(sub, value)
    if isinstance(value, dict):
        out = LineDict()
        out.line = getattr(value, "line", 0)
        out.lines = dict(getattr(value, "lines", {}))
        for k, v in value.items():
            out[k] = _fill(v, values, loc, value, k, f"{key_path}.{k}")
        return out
    if isinstance(value, list):
        return [_fill(v, values, loc, parent, key, f"{key_path}[{i}]") for i, v in enumerate(value)]
    return value


def _stage_names(node: Mapping[str, Any]) -> list[str]:
    names = [node["name"]]
    for child in node.get("children") or ():
        names.extend(_stage_names(child))
    return names


def _check_stage_tree(
    loc: _Loc, node: Any, key_path: str, kinds: Mapping[str, set[str]], names: list[str]
) -> None:
    """Every reference of an explicit stage tree: objects, places, containers, monitored."""

    def need(key: str, kind: str) -> None:
        value = node[key]
        if value not in kinds:
            raise loc.error(
                f"no object or region {value!r}{nearest(value, list(kinds))}",
                node, key, f"{key_path}.{key}",
            )  # fmt: skip
        if kind not in kinds[value]:
            raise loc.error(
                f"{value!r} is not a {_KIND_TEXT[kind]}", node, key, f"{key_path}.{key}"
            )

    kind = node["type"]
    if "/" in node["name"] or not node["name"]:
        raise loc.error(
            "a stage name must be non-empty, without '/'", node, "name", f"{key_path}.name"
        )
    if kind in _CONTAINERS:
        seen: set[str] = set()
        for i, child in enumerate(node["children"]):
            if child["name"] in seen:
                raise loc.error(
                    f"two children named {child['name']!r}", child, "name",
                    f"{key_path}.children[{i}].name",
                )  # fmt: skip
            seen.add(child["name"])
            _check_stage_tree(loc, child, f"{key_path}.children[{i}]", kinds, names)
        return
    if kind in ("pick", "place", "pour"):
        need("object", "container" if kind == "pour" else "movable")
    if kind == "pick" and node["support"] is not None:
        need("support", "place")
    if kind == "place":
        need("on", "place")
    if kind == "pour":
        need("into", "container")
    monitored = node.get("monitored")
    if monitored is not None:
        if monitored not in names:
            raise loc.error(
                f"no stage named {monitored!r}{nearest(monitored, names)}",
                node, "monitored", f"{key_path}.monitored",
            )  # fmt: skip
        if names.count(monitored) > 1:
            raise loc.error(
                f"several stages are named {monitored!r}; monitored needs a unique name",
                node, "monitored", f"{key_path}.monitored",
            )  # fmt: skip


def _kinds(
    objects: tuple[ObjectSpec, ...] | list[ObjectSpec], regions: list[RegionSpec]
) -> dict[str, set[str]]:
    """What each name can stand for in a literal."""
    kinds: dict[str, set[str]] = {}
    for o in objects:
        k = kinds.setdefault(o.name, set())
        if o.movable:
            k.add("movable")
            if o.role == "container":
                k.add("container")
        elif o.role == "container":
            k.add("container")
        if o.role == "support" or o.stackable:
            k.add("place")
    for r in regions:
        kinds.setdefault(r.name, set()).update(("place", "region"))
    return kinds


def spec_json_schema() -> dict[str, Any]:
    """The JSON Schema of a task spec (for yaml-language-server and other editors)."""
    return json_schema(
        TASK_SCHEMA,
        title="tamp task spec",
        schema_id="https://tamp.dev/schema/task-spec.json",
        defs={"stage": STAGE},
    )


def spec_reference() -> str:
    """The key-by-key reference of a task spec (markdown), generated from :data:`TASK_SCHEMA`."""
    return markdown_reference(TASK_SCHEMA)
