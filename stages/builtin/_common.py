"""What the built-in stages share: the robot and end effector they work with, collision
checkers, markers, and small pose helpers.

Every built-in stage declares the properties ``robot`` (a
:class:`~tamp.core.robot_model.RobotModel`) and, where it needs them, ``eef`` (an end-effector
name) and ``group`` (a joint group), all inherited from the parent. A value set by hand wins;
otherwise the nearest ancestor that defines the property gives it (also across containers that
do not declare it, such as ``Alternatives``); :func:`set_robot` declares them on a task. The
defaults: the robot's only end effector, and the group that moves the end effector's parent
link (the Panda's ``arm``).
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from stages.properties import PropertyMap, Source
from stages.stage import Stage
from stages.trajectory import Marker
from tamp.core.collision import CollisionChecker, checker_for
from tamp.core.robot_config import EndEffectorConfig
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.errors import InputError

__all__ = [
    "arm_group",
    "arrow_marker",
    "as_names",
    "checker",
    "declare_robot_properties",
    "forward_properties",
    "frame_marker",
    "ik_pose_goal",
    "lookup",
    "pair_of",
    "point_marker",
    "pose_data",
    "resolve_eef",
    "resolve_group",
    "resolve_robot",
    "robot_state_of",
    "set_robot",
    "unit_vector",
]


def declare_robot_properties(props: PropertyMap, *, eef: bool = False, group: bool = False) -> None:
    """Declare ``robot`` (and ``eef`` / ``group``) as inherited from the parent."""
    props.declare(
        "robot",
        type=RobotModel,
        init_from=Source.PARENT,
        description="the robot model (inherited; see stages.builtin.set_robot)",
    )
    if eef:
        props.declare(
            "eef",
            type=str,
            init_from=Source.PARENT,
            description="end-effector name (default: the robot's only one)",
        )
    if group:
        props.declare(
            "group",
            type=str,
            init_from=Source.PARENT,
            description="joint group that moves (default: the end effector's arm)",
        )


def declare_object_properties(
    stage: Stage,
    what: str,
    object: str,
    robot: RobotModel | None,
    eef: str | None,
) -> None:
    """Declare and set the properties of a manipulation container (Pick, Place): the robot,
    ``eef`` and ``group`` inherited, and ``object`` (a non-empty name, checked); ``robot`` and
    ``eef`` are set when given. ``what`` is the verb for messages ("pick", "place")."""
    if not isinstance(object, str) or not object:
        raise InputError(
            f"{what.capitalize()} {stage.name!r}: object must be a name, got {object!r}"
        )
    p = stage.properties
    declare_robot_properties(p, eef=True, group=True)
    p.declare("object", type=str, init_from=Source.PARENT, description=f"object to {what}")
    p["object"] = object
    if robot is not None:
        p["robot"] = robot
    if eef is not None:
        p["eef"] = eef


def set_robot(
    container: Stage, robot: RobotModel, *, eef: str | None = None, group: str | None = None
) -> None:
    """Give ``container`` (a task or any container) the properties ``robot``, ``eef`` and
    ``group`` that the built-in stages inside it inherit."""
    if not isinstance(robot, RobotModel):
        raise InputError(f"set_robot needs a RobotModel, got {type(robot).__name__}")
    props = container.properties
    for name, kind, what in (
        ("robot", RobotModel, "the robot model the built-in stages use"),
        ("eef", str, "end-effector name"),
        ("group", str, "joint group that moves"),
    ):
        if name not in props:
            props.declare(name, type=kind, description=what)
    props["robot"] = robot
    if eef is not None:
        robot.end_effector(eef)  # raises for an unknown name
        props["eef"] = eef
    if group is not None:
        robot.group_indices(group)
        props["group"] = group


def lookup(stage: Stage, name: str) -> Any:
    """The value of property ``name`` for ``stage``: its own (set by hand, from the interface,
    inherited or default), else that of the nearest ancestor that defines it; None when none
    does."""
    s: Stage | None = stage
    while s is not None:
        props = s.properties
        if name in props:
            value = props.get(name)
            if value is not None:
                return value
        s = s.parent
    return None


def resolve_robot(stage: Stage) -> RobotModel:
    """The stage's robot; InputError naming the stage when none is set."""
    robot = lookup(stage, "robot")
    if robot is None:
        raise InputError(
            f"stage {stage.path!r} has no robot: pass robot= to it or call "
            "stages.builtin.set_robot(task, robot)"
        )
    if isinstance(robot, RobotModel):
        # init() runs before the task's clock starts: compile the kernels now, not in a budget
        from tamp.warmup import warm_up

        warm_up(robot)
    return robot


def resolve_eef(stage: Stage, robot: RobotModel) -> EndEffectorConfig:
    """The stage's end effector (the robot's only one by default)."""
    return robot.end_effector(lookup(stage, "eef"))


def arm_group(robot: RobotModel, eef: EndEffectorConfig) -> str:
    """The group that moves ``eef``'s parent link (not the end effector's own group).

    Remembered per robot model and end effector (the answer depends on nothing else): the
    stages ask for it in every compute call."""
    known = _ARM_GROUPS.get(robot)
    if known is None:
        known = _ARM_GROUPS[robot] = {}
    key = (eef.name, eef.parent_link, eef.group)
    group = known.get(key)
    if group is None:
        group = known[key] = _arm_group(robot, eef)
    return group


#: arm_group's answers, per robot model (dropped with the model)
_ARM_GROUPS: weakref.WeakKeyDictionary[RobotModel, dict[tuple[str, str, str | None], str]] = (
    weakref.WeakKeyDictionary()
)


def _arm_group(robot: RobotModel, eef: EndEffectorConfig) -> str:
    chain = robot.chain_mask(eef.parent_link)
    best, moving = None, 0
    for name in robot.groups:
        if name == eef.group:
            continue
        n = int(chain[robot.group_indices(name)].sum())
        if n > moving:
            best, moving = name, n
    if best is None:
        raise InputError(
            f"robot {robot.name!r}: no joint group moves the end effector {eef.name!r}; "
            "set the stage's group"
        )
    return best


def resolve_group(stage: Stage, robot: RobotModel) -> str:
    """The stage's group: set or inherited, else the arm of its end effector."""
    group = lookup(stage, "group")
    if group is None:
        group = arm_group(robot, resolve_eef(stage, robot))
    robot.group_indices(group)  # raises for an unknown group
    return group


def robot_state_of(stage: Stage, state: Any) -> RobotState:
    """``state`` (an interface state's robot state), checked to be a kernel RobotState."""
    if not isinstance(state, RobotState):
        raise InputError(
            f"stage {stage.path!r} needs tamp.core.state.RobotState states, got "
            f"{type(state).__name__}"
        )
    return state


def checker(robot: RobotModel, state: RobotState) -> CollisionChecker:
    """The (cached) collision checker of the scene of ``state``."""
    return checker_for(robot, state.scene)


def pose_data(X: np.ndarray) -> list[list[float]]:
    """A pose as nested lists (for markers and scene-change details)."""
    return np.asarray(X, dtype=float).tolist()


def frame_marker(name: str, X_WF: np.ndarray) -> Marker:
    """A frame marker at the world pose ``X_WF``."""
    return Marker("frame", name, {"X_WF": pose_data(X_WF)})


def point_marker(name: str, p_W: Sequence[float] | np.ndarray) -> Marker:
    """A point marker at ``p_W`` (m, world)."""
    return Marker("point", name, {"xyz": [float(v) for v in p_W]})


def arrow_marker(
    name: str, start: Sequence[float] | np.ndarray, end: Sequence[float] | np.ndarray
) -> Marker:
    """An arrow from ``start`` to ``end`` (m, world)."""
    return Marker(
        "arrow", name, {"start": [float(v) for v in start], "end": [float(v) for v in end]}
    )


def as_names(value: str | Iterable[str], what: str) -> tuple[str, ...]:
    """One name or several, as a tuple; InputError for anything else."""
    if isinstance(value, str):
        names: tuple[str, ...] = (value,)
    else:
        try:
            names = tuple(value)
        except TypeError:
            raise InputError(f"{what}: expected a name or a list of names, got {value!r}") from None
    if not names or not all(isinstance(n, str) and n for n in names):
        raise InputError(f"{what}: expected non-empty names, got {value!r}")
    return names


def unit_vector(values: Sequence[float], what: str) -> np.ndarray:
    """``values`` as a unit 3-vector; InputError for a zero or malformed one."""
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.isfinite(v).all():
        raise InputError(f"{what}: expected 3 finite numbers, got {values!r}")
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        raise InputError(f"{what}: the direction has zero length")
    return v / n


def forward_properties(stage: Stage, source: dict[str, Any], dest: dict[str, Any]) -> None:
    """Copy ``stage``'s forwarded properties from ``source`` to ``dest`` (unless set there)."""
    for name in stage.properties["forwarded_properties"]:
        if name in source and name not in dest:
            dest[name] = source[name]


def pair_of(checker: CollisionChecker, q: np.ndarray) -> str:
    """``"a - b"``: the first colliding pair at ``q`` (or the closest, within contact)."""
    pair = checker.first_colliding_pair(q)
    if pair is None:
        closest = checker.distance(q)
        pair = (closest.name_a, closest.name_b)
    return f"{pair[0]} - {pair[1]}"


def ik_pose_goal(
    robot: RobotModel, state: RobotState, ik_frame: Any, X_WI: np.ndarray, *, default: str
):
    """The :class:`~stages.solvers.PoseGoal` that puts ``ik_frame`` at the world pose
    ``X_WI``: a robot frame name, the name of an object attached in ``state``'s scene (its
    link goes to ``X_WI @ inv(X_LO)``), or a pair ``(frame or object, X_FI)`` whose offset
    ``X_FI`` (4x4, in that frame) is the point to place. ``None`` is ``default`` (a tool
    frame). Raises InputError for an unknown name."""
    from stages.solvers import PoseGoal
    from tamp.core.transforms import as_pose, invert

    offset = np.eye(4)
    name = default if ik_frame is None else ik_frame
    if isinstance(name, tuple | list):
        if len(name) != 2 or not isinstance(name[0], str):
            raise InputError(f"ik_frame must be a name or (name, X_FI), got {ik_frame!r}")
        name, offset = name[0], as_pose(name[1], "ik_frame offset X_FI")
    if not isinstance(name, str):
        raise InputError(f"ik_frame must be a frame or object name, got {ik_frame!r}")
    X_WF = np.asarray(X_WI, dtype=float) @ invert(offset)
    if name in state.scene.attached:
        a = state.scene.attachment(name)
        return PoseGoal(X_WF @ invert(a.X_LO), a.link)
    robot.frame_id(name)  # raises, listing the frames
    return PoseGoal(X_WF, name)
