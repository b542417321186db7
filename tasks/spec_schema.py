"""The task spec's schema (:data:`TASK_SCHEMA`): every key, its type, unit, default and meaning.

The one source of the validation (:func:`tasks.spec.load_task_spec`), of the JSON Schema for
editors (``tamp spec schema``) and of ``docs/task_spec.md`` (``tamp spec docs``). Units are
metres, radians, seconds and kilograms; positions are in the world frame (the robot's base at
the origin).
"""

from __future__ import annotations

import math

from tamp.core.schema import (
    Bool,
    Field,
    Fields,
    Integer,
    Lazy,
    ListOf,
    MapOf,
    Number,
    OneOf,
    Raw,
    String,
    Tagged,
    Vector,
)

__all__ = [
    "COLORS",
    "FACT_PREDICATES",
    "GOAL_PREDICATES",
    "NAME",
    "STAGE",
    "TASK_SCHEMA",
    "TEMPLATE_PLACEHOLDERS",
]

NAME = r"[a-z][a-z0-9_-]*"
# Bounds that keep a typo from reaching the planners (a 1e300 m box, 10**30 samples would hang or
# exhaust memory later): lengths within 100 m, counts up to 1000, times up to 1e6 s.
_MAX_LENGTH = 100.0
_POSITIVE = Number(minimum=0.0, exclusive_minimum=True, maximum=_MAX_LENGTH)
_NON_NEGATIVE = Number(minimum=0.0, maximum=_MAX_LENGTH)
_COORDINATE = Number(minimum=-_MAX_LENGTH, maximum=_MAX_LENGTH)
_COUNT = Integer(minimum=1, maximum=1000)
_UNIT = Number(minimum=0.0, maximum=1.0)

#: Named colours for ``objects[].color`` (RGBA in [0, 1]).
COLORS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.2, 0.2, 1.0),
    "green": (0.25, 0.7, 0.3, 1.0),
    "blue": (0.15, 0.45, 0.85, 1.0),
    "yellow": (0.95, 0.8, 0.2, 1.0),
    "orange": (0.95, 0.55, 0.15, 1.0),
    "purple": (0.6, 0.3, 0.75, 1.0),
    "white": (0.95, 0.95, 0.95, 1.0),
    "grey": (0.6, 0.6, 0.6, 1.0),
    "black": (0.1, 0.1, 0.1, 1.0),
    "brown": (0.62, 0.45, 0.3, 1.0),
    "glass": (0.75, 0.85, 0.95, 0.45),
}

_SHAPE = Tagged(
    name="shape",
    variants={
        "box": Fields(
            {
                "size": Field(
                    Vector(3, _POSITIVE), "full extents along x, y, z", required=True, unit="m"
                )
            },
            name="box",
        ),
        "cylinder": Fields(
            {
                "radius": Field(_POSITIVE, "radius", required=True, unit="m"),
                "length": Field(
                    _POSITIVE, "height along the object's z axis", required=True, unit="m"
                ),
            },
            name="cylinder",
        ),
        "sphere": Fields(
            {"radius": Field(_POSITIVE, "radius", required=True, unit="m")}, name="sphere"
        ),
        "mesh": Fields(
            {
                "path": Field(
                    String(), "mesh file (STL, OBJ, DAE), relative to the spec file", required=True
                ),
                "scale": Field(
                    OneOf((_POSITIVE, Vector(3, _POSITIVE))), "scale factor(s)", default=1.0
                ),
            },
            name="mesh",
        ),
    },
)

_POSE = Fields(
    {
        "xyz": Field(
            Vector(3, _COORDINATE), "position of the object's frame in the world", unit="m"
        ),
        "rpy": Field(
            Vector(3, _COORDINATE),
            "roll, pitch, yaw about the world's x, y, z (applied in that order)",
            default=[0.0, 0.0, 0.0],
            unit="rad",
        ),
        "on": Field(
            String(pattern=NAME),
            "a support (or stackable object) this object stands on, upright: its height is "
            "computed",
        ),
        "xy": Field(
            Vector(2, _COORDINATE), "with `on`: the position in the world's x and y", unit="m"
        ),
        "yaw": Field(
            Number(), "with `on`: the rotation about the world's z axis", default=0.0, unit="rad"
        ),
    },
    name="pose",
    description="Either `xyz` (and `rpy`), or `on` with `xy` (and `yaw`): the object then stands "
    "upright on that support, its lowest point touching the support's top.",
)

_LIQUID = Fields(
    {
        "particles": Field(
            Integer(minimum=1, maximum=10_000),
            "number of liquid spheres (physics replay)",
            default=30,
        ),
        "radius": Field(_POSITIVE, "radius of each sphere", default=0.006, unit="m"),
        "density": Field(
            Number(minimum=0.0, exclusive_minimum=True, maximum=1e5),
            "density of the liquid",
            default=1000.0,
            unit="kg/m^3",
        ),
    },
    name="liquid",
)

_OBJECT = Fields(
    {
        "name": Field(
            String(pattern=NAME), "unique name, used by the goal and the regions", required=True
        ),
        "shape": Field(_SHAPE, "the geometry, in the object's frame (centred)", required=True),
        "pose": Field(_POSE, "where the object is at the start", required=True),
        "color": Field(
            OneOf((String(enum=tuple(COLORS)), Vector((3, 4), _UNIT))),
            "a colour name or RGB(A) in [0, 1]",
            default="grey",
        ),
        "movable": Field(Bool(), "the robot may pick it", default=False),
        "mass": Field(_POSITIVE, "mass (needed for a movable object)", unit="kg"),
        "friction": Field(_NON_NEGATIVE, "Coulomb friction coefficient", default=0.8),
        "role": Field(
            String(enum=("support", "container", "obstacle")),
            "what the object is for: things stand on a support, are poured into a container, "
            "an obstacle is only in the way",
        ),
        "holds": Field(String(enum=("liquid",)), "what a container holds at the start"),
        "liquid": Field(_LIQUID, "the liquid of a container that holds liquid (physics replay)"),
        "stackable": Field(
            Bool(), "other objects may be stacked on it (default: true for a movable box)"
        ),
        "washes": Field(
            Bool(),
            "a support that washes what stands on it (a dishwasher's rack): the symbolic "
            "action wash(o, s) makes clean(o) true there",
            default=False,
        ),
    },
    name="object",
)

_REGION = Fields(
    {
        "name": Field(String(pattern=NAME), "unique name, used by the goal", required=True),
        "support": Field(
            String(pattern=NAME), "the support object the region lies on", required=True
        ),
        "center": Field(
            Vector(2, _COORDINATE),
            "centre of the region in the world's x, y",
            required=True,
            unit="m",
        ),
        "size": Field(
            Vector(2, _POSITIVE), "extent along the world's x and y", required=True, unit="m"
        ),
        "yaw": Field(
            Vector(2, _COORDINATE),
            "allowed yaw range [min, max] of a placed object about the world's z",
            unit="rad",
        ),
        "samples": Field(_COUNT, "place positions drawn in the region", default=4),
        "exclusive": Field(
            Bool(),
            "at most one object stands directly in the region (a peg, a slot, a coaster): "
            "the symbolic planner clears it before placing there",
            default=False,
        ),
    },
    name="region",
)

_GRASP_FRAME = Fields(
    {
        "xyz": Field(
            Vector(3, _COORDINATE),
            "the tool frame's origin in the object's frame",
            required=True,
            unit="m",
        ),
        "rpy": Field(
            Vector(3, _COORDINATE),
            "the tool frame's orientation in the object's frame",
            default=[0.0, 0.0, 0.0],
            unit="rad",
        ),
        "width": Field(
            _POSITIVE, "the object's width between the fingers (default: from the shape)", unit="m"
        ),
    },
    name="grasp frame",
)

_GRASPS = Fields(
    {
        "use": Field(
            String(enum=("before", "instead")),
            "try these before the database's grasps, or use only these",
            default="before",
        ),
        "frames": Field(ListOf(_GRASP_FRAME, min_items=1), "annotated grasp frames", required=True),
    },
    name="grasps",
)

_MOTION = Fields(
    {
        "planner": Field(
            String(), "motion planner (tamp.motion.planning.PLANNERS)", default="rrt_connect"
        ),
        "time_limit": Field(_POSITIVE, "budget of one planning query", default=3.0, unit="s"),
        "simplify_time": Field(_POSITIVE, "path simplification budget", default=0.5, unit="s"),
        "velocity_scale": Field(
            Number(minimum=0.0, maximum=1.0, exclusive_minimum=True),
            "fraction of the joint velocity limits",
            default=1.0,
        ),
        "acceleration_scale": Field(
            Number(minimum=0.0, maximum=1.0, exclusive_minimum=True),
            "fraction of the joint acceleration limits",
            default=1.0,
        ),
    },
    name="motion",
)


def _distance_range(description: str, default: tuple[float, float]) -> Field:
    """A ``[min, max]`` distance option of a straight-line motion (m)."""
    return Field(Vector(2, _NON_NEGATIVE), description, default=list(default), unit="m")


_PICK = Fields(
    {
        "grasps": Field(_COUNT, "grasps taken from the database per object, best first", default=8),
        "ik_solutions": Field(_COUNT, "IK solutions per grasp", default=2),
        "approach": _distance_range(
            "[min, max] approach distance along the tool axis", (0.05, 0.1)
        ),
        "lift": _distance_range("[min, max] lift distance, straight up", (0.05, 0.1)),
        "from_above": Field(
            Bool(),
            "only grasps that approach within 30 deg of straight down (small objects placed low)",
            default=False,
        ),
        "trials": Field(_COUNT, "pybullet trials per grasp candidate (database)", default=3),
    },
    name="pick",
)

_PLACE = Fields(
    {
        "ik_solutions": Field(_COUNT, "IK solutions per place pose", default=2),
        "yaws": Field(_COUNT, "yaws tried per place position (default: by shape)"),
        "samples": Field(_COUNT, "place positions drawn on a support without a region", default=4),
        "area": Field(
            Vector(4, _COORDINATE),
            "[x_min, x_max, y_min, y_max] (world) that places on a support without a region are "
            "drawn in, with the support's top (default: the whole top, 5 cm from its edges)",
            unit="m",
        ),
        "lower": _distance_range("[min, max] lowering distance, straight down", (0.03, 0.1)),
        "retreat": _distance_range("[min, max] retreat distance along the tool axis", (0.05, 0.1)),
        "clearance": Field(
            _NON_NEGATIVE, "gap between the placed object and its support", default=0.001, unit="m"
        ),
    },
    name="place",
)

_POUR = Fields(
    {
        "tilt": Field(
            Number(minimum=0.0, maximum=math.pi, exclusive_minimum=True),
            "tilt angle",
            default=round(math.radians(100.0), 6),
            unit="rad",
        ),
        "hold": Field(_NON_NEGATIVE, "time held tilted", default=1.0, unit="s"),
        "clearance": Field(
            _NON_NEGATIVE,
            "gap between the held container and the target beside it (and between their "
            "bottoms) at the pour pose",
            default=0.03,
            unit="m",
        ),
        "yaws": Field(
            _COUNT,
            "yaws of the held container about the vertical tried at the pour pose",
            default=8,
        ),
        "ik_solutions": Field(_COUNT, "IK solutions per pour pose", default=2),
    },
    name="pour",
)

_WASH = Fields(
    {
        "wait": Field(
            String(pattern=NAME),
            "named pose of the robot the arm moves to, clear of the washer, while it runs",
            default="ready",
        ),
    },
    name="wash",
)

_ACTIONS = Fields(
    {
        "transit": Field(_MOTION, "free motion with an empty hand (before a pick)", default={}),
        "transfer": Field(
            _MOTION, "free motion holding an object (before a place or a pour)", default={}
        ),
        "pick": Field(_PICK, "pick and unstack", default={}),
        "place": Field(_PLACE, "place and stack", default={}),
        "pour": Field(_POUR, "pour", default={}),
        "wash": Field(_WASH, "wash (the washer runs; the arm waits clear of it)", default={}),
    },
    name="actions",
)

_SYMBOLIC = Fields(
    {
        "search": Field(
            String(enum=("astar", "wastar", "gbfs", "lazy-gbfs", "bidirectional", "optimal")),
            "symbolic search",
            default="astar",
        ),
        "time_limit": Field(_POSITIVE, "budget of the symbolic search", default=10.0, unit="s"),
        "htn": Field(
            Bool(),
            "decompose with the manipulation domain's HTN methods "
            "(symbolic/domains/manipulation_methods.yaml) before searching; the search runs "
            "when they find no decomposition",
            default=False,
        ),
        "alternatives": Field(
            Integer(minimum=1, maximum=10),
            "symbolic plans expanded at once, as alternatives in one stage tree: the k "
            "cheapest (a top-k search); the first that geometry solves wins, so a geometric "
            "failure of one plan does not cost a round of feedback",
            default=1,
        ),
        "facts": Field(
            ListOf(String()),
            "facts the scene cannot show, added to the start state derived from it: "
            "cannot-place(o, s) (o may not be put on s), blocked(o), obstructs(b, o), "
            "occupies(b, s), exclusive(r)",
            default=[],
        ),
    },
    name="symbolic",
)

_PLANNING = Fields(
    {
        "solutions": Field(_COUNT, "complete solutions to find", default=1),
        "timeout": Field(
            Number(minimum=0.0, exclusive_minimum=True, maximum=1e6),
            "planning budget (compiling and grasp trials are not counted)",
            default=60.0,
            unit="s",
        ),
        "feedback_rounds": Field(
            Integer(minimum=1, maximum=100),
            "symbolic plans tried at most: a plan whose stages fail teaches facts (obstructs, "
            "blocked, cannot-place) and the goal is planned again",
            default=5,
        ),
        "feedback_early": Field(
            Integer(minimum=0),
            "failures of a plan's first unsolved action after which the plan is given up when "
            "they show a movable object in the way (obstructs, occupies: a plan that moves it "
            "is tried next); 0: every plan explores its whole stage tree",
            default=32,
        ),
        "seed": Field(
            Integer(minimum=0),
            "random seed: the same spec and seed give the same solutions",
            default=0,
        ),
        "grasp_database": Field(String(), "grasp database folder (default: the user's cache)"),
        "symbolic": Field(_SYMBOLIC, "the symbolic planner", default={}),
        "actions": Field(_ACTIONS, "options of the stages of each kind of action", default={}),
    },
    name="planning",
)


def _overrides(fields: Fields, kind: str) -> dict[str, Field]:
    """``fields`` with no defaults of their own: a stage's option falls back to
    ``planning.actions.<kind>``."""
    return {
        k: Field(f.node, f"{f.description} (default: planning.actions.{kind}.{k})", unit=f.unit)
        for k, f in fields.fields.items()
    }


def _stage_name(default: str | None) -> Field:
    if default is None:
        return Field(
            String(), "the stage's name (unique among its siblings, no '/')", required=True
        )
    return Field(String(), "the stage's name (unique among its siblings, no '/')", default=default)


_CHILDREN = Field(
    ListOf(Lazy("stage", lambda: STAGE), min_items=1), "the child stages", required=True
)
_MONITORED = Field(
    String(),
    "the stage whose solutions give the scene to work in (default: the stage that last "
    "changed the scene, or the pick that holds the object)",
)

#: A stage of an explicit stage tree (``stages:``), by ``type``.
STAGE = Tagged(
    name="stage",
    variants={
        "serial": Fields({"name": _stage_name(None), "children": _CHILDREN}, name="serial"),
        "alternatives": Fields(
            {"name": _stage_name(None), "children": _CHILDREN}, name="alternatives"
        ),
        "fallbacks": Fields({"name": _stage_name(None), "children": _CHILDREN}, name="fallbacks"),
        "current_state": Fields({"name": _stage_name("start")}, name="current_state"),
        "connect": Fields(
            {"name": _stage_name("connect"), **_overrides(_MOTION, "transit")}, name="connect"
        ),
        "move_to": Fields(
            {
                "name": _stage_name("move to"),
                "goal": Field(String(), "a named pose of the robot", required=True),
                **_overrides(_MOTION, "transit"),
            },
            name="move_to",
        ),
        "pick": Fields(
            {
                "name": _stage_name("pick"),
                "object": Field(String(pattern=NAME), "the movable object", required=True),
                "support": Field(
                    String(pattern=NAME), "what it stands on (default: from the scene)"
                ),
                "monitored": _MONITORED,
                **_overrides(_PICK, "pick"),
            },
            name="pick stage",
        ),
        "place": Fields(
            {
                "name": _stage_name("place"),
                "object": Field(String(pattern=NAME), "the held object", required=True),
                "on": Field(
                    String(pattern=NAME),
                    "a region, a support or a stackable object",
                    required=True,
                ),
                "monitored": _MONITORED,
                **_overrides(_PLACE, "place"),
            },
            name="place stage",
        ),
        "pour": Fields(
            {
                "name": _stage_name("pour"),
                "object": Field(String(pattern=NAME), "the held container", required=True),
                "into": Field(String(pattern=NAME), "the target container", required=True),
                "monitored": _MONITORED,
                **_overrides(_POUR, "pour"),
            },
            name="pour stage",
        ),
    },
)


#: Per action kind, its placeholders in a template and the action argument each stands for.
TEMPLATE_PLACEHOLDERS: dict[str, tuple[str, ...]] = {
    "pick": ("object", "support"),
    "unstack": ("object", "support"),
    "place": ("object", "place"),
    "stack": ("object", "place"),
    "pour": ("object", "target"),
}

#: The task spec's schema: the validation, ``docs/task_spec.md`` and the JSON Schema.
TASK_SCHEMA = Fields(
    {
        "name": Field(String(), "task name (default: the file's stem)"),
        "description": Field(String(), "one line for people", default=""),
        "robot": Field(
            OneOf(
                (
                    String(),
                    Fields(
                        {
                            "config": Field(
                                String(),
                                "robot config YAML (names the URDF), relative to the spec",
                                required=True,
                            )
                        },
                        name="robot",
                    ),
                )
            ),
            "a built-in robot's name, or a robot config",
            default="panda",
        ),
        "start": Field(
            OneOf((String(), ListOf(Number()), MapOf(Number()))),
            "the robot's start: a named pose, a full joint vector, or {joint: value}",
            default="ready",
            unit="rad, m",
        ),
        "objects": Field(ListOf(_OBJECT, min_items=1), "the scene", required=True),
        "regions": Field(ListOf(_REGION), "named places on supports", default=[]),
        "grasps": Field(
            MapOf(_GRASPS, key=String(pattern=NAME)), "annotated grasps per object name", default={}
        ),
        "goal": Field(
            OneOf((String(), ListOf(String(), min_items=1))),
            "symbolic literals that must hold at the end: `poured(bottle, glass)`, "
            "`on(bottle, right_region)`, `not on(a, b)` (required without `stages`)",
        ),
        "planning": Field(_PLANNING, "planning options", default={}),
        "templates": Field(
            MapOf(Raw(), key=String(enum=tuple(TEMPLATE_PLACEHOLDERS))),
            "per-action stage templates: the stage tree an action of that kind expands into, "
            "with placeholders such as {object} (see docs/task_spec.md)",
            default={},
        ),
        "stages": Field(
            STAGE,
            "an explicit stage tree (MTC's way) planned instead of the goal's actions; the goal, "
            "if given, is then checked on each solution's final scene",
        ),
    },
    name="task",
)

#: Goal predicates and their argument kinds (``movable``, ``container``, ``place``: a support,
#: a region or a stackable object).
GOAL_PREDICATES: dict[str, tuple[str, ...]] = {
    "on": ("movable", "place"),
    "poured": ("container", "container"),
    "holding": ("movable",),
    "clear": ("movable",),
    "filled": ("container",),
    "hand-empty": (),
    "clean": ("movable",),
}

#: Facts a spec may add to the derived start state (``planning.symbolic.facts``) and their
#: argument kinds (``region``: a region).
FACT_PREDICATES: dict[str, tuple[str, ...]] = {
    "cannot-place": ("movable", "place"),
    "blocked": ("movable",),
    "obstructs": ("movable", "movable"),
    "occupies": ("movable", "place"),
    "exclusive": ("region",),
}
