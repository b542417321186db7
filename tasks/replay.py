"""Replay a solution file in pybullet physics: does the plan work when nothing is teleported?

``tamp simulate FILE [--solution K] [--seed S] [--gui] [--json]`` (and :func:`replay_solution`)
builds a fresh pybullet world from the file alone (docs/replay.md): the robot's URDF with a fixed
base at the origin, every object of the initial scene as a rigid body (containers as open-top
hollow bodies of the same outer size), liquid as spheres packed in every container that holds
it, gravity and a 240 Hz step. It then runs the chosen solution segment by segment:

- ``trajectory`` segments: every joint the trajectory names follows ``trajectory.sample(t)`` at
  each step, by pybullet's POSITION_CONTROL (target position and velocity) capped at the joint's
  URDF effort;
- a ``close gripper`` segment drives the fingers by *force* instead: a velocity motor towards the
  end effector's ``closed`` values capped at its ``max_grasp_force`` (per finger), kept on through
  the later segments (the squeeze) until an ``open gripper`` segment. A grasp closed to a
  position would command no squeeze: the planned close stops where the fingers touch;
- ``scene_change`` segments (attach, detach, ...) add no constraint: a held object is held by
  friction alone;
- the last command is held for ``settle`` seconds so objects come to rest.

While it runs, each movable object's pose is compared with the planned one (held: forward
kinematics of the planned ``q`` at its attachment link times ``X_LO``; free: its ``X_WO`` in the
segment's scene). The report (:class:`ReplayReport`) gives the drift per segment, the final
position and tilt errors against the plan's final scene, where the liquid ended up, and a
verdict. Nothing in the verdict depends on the wall clock; the same file and seed give the same
report (bar ``wall_seconds`` and ``sim_speed``).

Frames and units: ``X_WO`` is the pose of object O in the world W (4x4, metres); quaternions are
``wxyz`` in the project and ``xyzw`` in pybullet, converted only in :func:`_to_pb` and
:func:`_from_pb`. Errors: an unreadable file or solution index raises ``InputError``.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import re
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from stages.record import Segment, SolutionFile, read_solution_file
from tamp.core.kinematics import frame_pose
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.core.transforms import make_pose, quat_wxyz_from_rotation, quat_wxyz_to_xyzw
from tamp.errors import InputError

__all__ = [
    "LiquidReport",
    "ObjectReport",
    "ReplayReport",
    "ReplaySettings",
    "SegmentReport",
    "main",
    "replay_solution",
]

_log = logging.getLogger(__name__)

#: Stage names whose trajectory closes or opens the gripper (tasks.pipeline's pick and place).
CLOSE_STAGE = "close gripper"
OPEN_STAGE = "open gripper"
#: pybullet's createCollisionShapeArray keeps at most this many parts and drops the rest.
_MAX_PARTS = 16


@dataclass(frozen=True)
class ReplaySettings:
    """Physics and verdict settings (SI units: s, m, deg, N, kg/m^3)."""

    time_step: float = 1.0 / 240.0  # s
    solver_iterations: int = 100
    settle: float = 0.5  # s the last command is held at the end
    finger_friction: float = 1.0  # lateral friction of the finger links (multiplies the object's)
    close_speed: float = 0.05  # m/s of the squeezing finger motors until they touch
    wall: float = 0.005  # m, wall and bottom thickness of hollow containers
    # boxes that make a cylindrical container's wall; with the bottom at most 16 parts, the
    # most pybullet's createCollisionShapeArray keeps (it silently drops the rest: a hole)
    wall_segments: int = 15
    drift_limit: float = 0.01  # m; a segment "drifts" an object beyond this
    position_tolerance: float = 0.02  # m, final position error for success
    tilt_tolerance: float = 10.0  # deg, final tilt error for success
    fallen_tilt: float = 45.0  # deg from its planned axis: the object has fallen
    liquid_required: float = 0.9  # fraction of the liquid that must end in the target
    particles: int = 30  # liquid defaults when the spec gives none
    particle_radius: float = 0.006  # m
    particle_density: float = 1000.0  # kg/m^3
    particle_friction: float = 0.05  # low: the spheres should flow, not stack
    # linearDamping of the spheres (speed x (1 - d) per s); None: pybullet's own default
    particle_damping: float | None = None
    particle_rolling_friction: float = 0.0  # rolling and spinning friction of the spheres
    sample_every: int = 2  # steps between drift samples


@dataclass(frozen=True)
class SegmentReport:
    """One segment: its stage, its simulated start time (s) and duration (s), and per movable
    object the largest distance (m) between simulated and planned positions during it."""

    index: int
    stage_name: str
    kind: str
    start_time: float
    duration: float
    max_drift: Mapping[str, float]


@dataclass(frozen=True)
class ObjectReport:
    """A movable object at the end: position error (m) and tilt error (deg, between its
    simulated and planned z axes) against the plan's final scene."""

    name: str
    position_error: float
    tilt_error: float
    upright: bool
    ok: bool
    first_drift_segment: int | None  # first segment where it drifted beyond the limit
    first_drift_stage: str | None


@dataclass(frozen=True)
class LiquidReport:
    """Where the spheres of one container's liquid ended: fractions by place (container names,
    the supports they rest on, ``elsewhere``), and the fraction in the target (None without
    a pour)."""

    source: str
    particles: int
    radius: float
    fractions: Mapping[str, float]
    target: str | None
    in_target: float | None


@dataclass(frozen=True)
class ReplayReport:
    """The outcome of one replay; ``success`` is truthy only when every check held; ``reasons``
    says which did not, naming the object, the numbers and the segment."""

    source: str
    solution: int
    seed: int
    success: bool
    reasons: tuple[str, ...]
    segments: tuple[SegmentReport, ...]
    objects: tuple[ObjectReport, ...]
    liquid: tuple[LiquidReport, ...]
    steps: int
    sim_seconds: float
    wall_seconds: float
    sim_speed: float  # simulated s per wall s

    def __bool__(self) -> bool:
        return self.success

    def object(self, name: str) -> ObjectReport:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-ready)."""
        data = asdict(self)
        for seg in data["segments"]:
            seg["max_drift"] = dict(seg["max_drift"])
        for liquid in data["liquid"]:
            liquid["fractions"] = dict(liquid["fractions"])
        return json.loads(json.dumps(data))  # tuples as lists, as a reader of the JSON sees


# --- pybullet conversions: the one place where wxyz meets xyzw ------------------------------


def _to_pb(X: np.ndarray) -> tuple[list[float], list[float]]:
    """A pybullet ``(position, quat_xyzw)`` pair from a 4x4 pose."""
    quat_xyzw = quat_wxyz_to_xyzw(quat_wxyz_from_rotation(X[:3, :3]).tolist())
    return [float(v) for v in X[:3, 3]], [float(v) for v in quat_xyzw]


def _from_pb(pb: Any, position: Sequence[float], quat_xyzw: Sequence[float]) -> np.ndarray:
    """4x4 pose from a pybullet ``(position, quat_xyzw)`` pair."""
    R = np.asarray(pb.getMatrixFromQuaternion(quat_xyzw)).reshape(3, 3)
    return make_pose([float(v) for v in position], R=R)


def _tilt_deg(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle (deg) between the z axes of two rotations."""
    c = float(np.clip(R_a[:, 2] @ R_b[:, 2], -1.0, 1.0))
    return math.degrees(math.acos(c))


# --- the world ---------------------------------------------------------------------------


def _is_container(obj: WorldObject) -> bool:
    return obj.role == "container" and isinstance(obj.shape, Cylinder | Box)


def _holds_liquid(obj: WorldObject) -> bool:
    return obj.properties.get("holds") == "liquid" and _is_container(obj)


def _solid_inertia(obj: WorldObject) -> list[float]:
    """Principal moments (kg m^2) of the solid shape about O; the planner's model of the body."""
    m, shape = obj.mass, obj.shape
    if isinstance(shape, Cylinder):
        r, h = shape.radius, shape.length
        side = m * (3 * r * r + h * h) / 12.0
        return [side, side, m * r * r / 2.0]
    if isinstance(shape, Box):
        a, b, c = shape.size
        return [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0]
    if isinstance(shape, Sphere):
        return [0.4 * m * shape.radius**2] * 3
    r = shape.bounding_radius()
    return [0.4 * m * r * r] * 3


def _hollow_parts(shape: Cylinder | Box, wall: float, segments: int) -> list[dict[str, Any]]:
    """An open-top container as parts in its frame O (centred, z up): a bottom and walls, with
    the outer size of ``shape``."""
    parts: list[dict[str, Any]] = []
    if isinstance(shape, Cylinder):
        R, L = shape.radius, shape.length
        parts.append(
            {"type": "cylinder", "radius": R, "length": wall, "xyz": [0, 0, -L / 2 + wall / 2]}
        )
        width = 2.0 * R * math.tan(math.pi / segments) * 1.05  # overlap: no gaps between boxes
        for k in range(segments):
            a = 2.0 * math.pi * k / segments
            r = R - wall / 2.0
            parts.append(
                {
                    "type": "box",
                    "half": [wall / 2.0, width / 2.0, L / 2.0],
                    "xyz": [r * math.cos(a), r * math.sin(a), 0.0],
                    "yaw": a,
                }
            )
        return parts
    a, b, c = shape.size
    parts.append(
        {"type": "box", "half": [a / 2, b / 2, wall / 2], "xyz": [0, 0, -c / 2 + wall / 2]}
    )
    for sign in (-1.0, 1.0):
        parts.append(
            {"type": "box", "half": [wall / 2, b / 2, c / 2], "xyz": [sign * (a - wall) / 2, 0, 0]}
        )
        parts.append(
            {"type": "box", "half": [a / 2, wall / 2, c / 2], "xyz": [0, sign * (b - wall) / 2, 0]}
        )
    return parts


def _liquid_params(
    file: SolutionFile, name: str, settings: ReplaySettings
) -> tuple[int, float, float]:
    """(particles, radius m, density kg/m^3) of the liquid in ``name``, from the pipeline spec."""
    spec = (file.pipeline or {}).get("spec") or {}
    for o in spec.get("objects", ()):
        if o.get("name") == name and isinstance(o.get("liquid"), Mapping):
            liquid = o["liquid"]
            return (
                int(liquid.get("particles", settings.particles)),
                float(liquid.get("radius", settings.particle_radius)),
                float(liquid.get("density", settings.particle_density)),
            )
    return settings.particles, settings.particle_radius, settings.particle_density


def _pack(obj: WorldObject, n: int, radius: float, wall: float, rng: np.random.Generator):
    """``n`` sphere centres (in O) packed in layers from the container's inner bottom, with a
    little jitter from ``rng``; raises InputError when they do not fit."""
    shape = obj.shape
    gap = 2.0 * radius + 0.001
    if isinstance(shape, Cylinder):
        reach = shape.radius - wall - radius - 0.001
        height = shape.length
    else:
        assert isinstance(shape, Box)
        reach = min(shape.size[0], shape.size[1]) / 2.0 - wall - radius - 0.001
        height = shape.size[2]
    layer: list[tuple[float, float]] = []
    rows = int(reach // (gap * math.sqrt(3) / 2))
    for i in range(-rows, rows + 1):
        y = i * gap * math.sqrt(3) / 2
        offset = 0.5 * gap * (i % 2)
        for j in range(-int(reach // gap) - 1, int(reach // gap) + 2):
            x = j * gap + offset
            inside = (
                x * x + y * y <= reach * reach
                if isinstance(shape, Cylinder)
                else (abs(x) <= reach and abs(y) <= reach)
            )
            if inside:
                layer.append((x, y))
    if not layer:
        raise InputError(f"liquid in {obj.name!r}: spheres of radius {radius} m do not fit")
    points = []
    z = -height / 2.0 + wall + radius + 0.001
    while len(points) < n:
        if z + radius > height / 2.0:
            raise InputError(
                f"liquid in {obj.name!r}: {n} spheres of radius {radius} m do not fit "
                f"({len(points)} do)"
            )
        for x, y in layer[: n - len(points)]:
            points.append([x, y, z])
        z += gap
    P = np.asarray(points) + rng.uniform(-0.0004, 0.0004, (n, 3))
    return P


class _World:
    """One pybullet client: the robot, the objects, the liquid; closed by :meth:`close`."""

    def __init__(
        self,
        file: SolutionFile,
        robot: RobotModel,
        settings: ReplaySettings,
        rng: np.random.Generator,
        gui: bool,
    ) -> None:
        from grasping._bullet import connect_direct, gear_fingers, pybullet

        pb = self.pb = pybullet
        self.settings = settings
        if gui:
            self.client = pb.connect(pb.GUI)
        else:
            self.client = connect_direct()
        cid = self.client
        pb.setPhysicsEngineParameter(
            fixedTimeStep=settings.time_step,
            numSolverIterations=settings.solver_iterations,
            physicsClientId=cid,
        )
        pb.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        floor = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        self.floor = pb.createMultiBody(0.0, floor, physicsClientId=cid)

        # The robot, fixed at the origin, in its initial configuration.
        self.robot = pb.loadURDF(
            str(file.robot.urdf),
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=cid,
        )
        self.joint: dict[str, int] = {}
        self.link: dict[str, int] = {}
        self.effort: dict[str, float] = {}
        for j in range(pb.getNumJoints(self.robot, physicsClientId=cid)):
            info = pb.getJointInfo(self.robot, j, physicsClientId=cid)
            self.joint[info[1].decode()] = j
            self.link[info[12].decode()] = j
            self.effort[info[1].decode()] = float(info[10]) if info[10] > 0 else 87.0
        for name, value in zip(file.robot.joint_names, file.initial_q, strict=True):
            pb.resetJointState(self.robot, self.joint[name], float(value), physicsClientId=cid)
        self.ee = robot.end_effector()
        # pybullet ignores <mimic>: couple each finger to the first with a gear constraint, as
        # the hand's mechanism does. Without it two equal squeezing motors leave the pair free
        # to slide sideways together, and the held object walks to one finger's limit.
        fingers = [self.joint[n] for n in self.ee.gripper_joints]
        gear_fingers(
            self.robot,
            fingers,
            self.ee.open,
            self.ee.closed,
            max_force=10.0 * float(self.ee.max_grasp_force),
            client=cid,
        )
        for name in self.ee.links:
            pb.changeDynamics(
                self.robot,
                self.link[name],
                lateralFriction=settings.finger_friction,
                physicsClientId=cid,
            )

        # The objects of the initial scene.
        scene = file.initial_scene
        self.bodies: dict[str, int] = {}
        self.objects: dict[str, WorldObject] = {}
        for obj in scene:
            self.objects[obj.name] = obj
            self.bodies[obj.name] = self._create(obj, gui)

        # The liquid.
        self.liquid: dict[str, list[int]] = {}
        self.liquid_radius: dict[str, float] = {}
        for obj in scene:
            if not _holds_liquid(obj):
                continue
            n, radius, density = _liquid_params(file, obj.name, settings)
            mass = density * 4.0 / 3.0 * math.pi * radius**3
            sphere = pb.createCollisionShape(pb.GEOM_SPHERE, radius=radius, physicsClientId=cid)
            visual = (
                pb.createVisualShape(
                    pb.GEOM_SPHERE,
                    radius=radius,
                    rgbaColor=[0.2, 0.5, 1.0, 1.0],
                    physicsClientId=cid,
                )
                if gui
                else -1
            )
            ids = []
            for p_O in _pack(obj, n, radius, settings.wall, rng):
                p_W = obj.X_WO[:3, :3] @ p_O + obj.X_WO[:3, 3]
                body = pb.createMultiBody(
                    mass, sphere, visual, basePosition=p_W.tolist(), physicsClientId=cid
                )
                pb.changeDynamics(
                    body,
                    -1,
                    lateralFriction=settings.particle_friction,
                    rollingFriction=settings.particle_rolling_friction,
                    spinningFriction=settings.particle_rolling_friction,
                    restitution=0.0,
                    ccdSweptSphereRadius=radius * 0.9,
                    physicsClientId=cid,
                )
                if settings.particle_damping is not None:
                    pb.changeDynamics(
                        body, -1, linearDamping=settings.particle_damping, physicsClientId=cid
                    )
                ids.append(body)
            self.liquid[obj.name] = ids
            self.liquid_radius[obj.name] = radius

    def _create(self, obj: WorldObject, gui: bool) -> int:
        pb, cid, s = self.pb, self.client, self.settings
        shape = obj.shape
        mass = obj.mass if obj.movable else 0.0
        color = list(obj.color)
        visual = -1
        if _is_container(obj):
            assert isinstance(shape, Cylinder | Box)
            parts = _hollow_parts(shape, s.wall, s.wall_segments)
            if len(parts) > _MAX_PARTS:
                raise InputError(
                    f"container {obj.name!r}: {len(parts)} parts, pybullet keeps {_MAX_PARTS} "
                    f"(wall_segments must be <= {_MAX_PARTS - 1})"
                )
            kwargs: dict[str, Any] = {
                "shapeTypes": [
                    pb.GEOM_CYLINDER if p["type"] == "cylinder" else pb.GEOM_BOX for p in parts
                ],
                "radii": [p.get("radius", 0.0) for p in parts],
                "lengths": [p.get("length", 0.0) for p in parts],
                "halfExtents": [p.get("half", [0.0, 0.0, 0.0]) for p in parts],
                "collisionFramePositions": [p["xyz"] for p in parts],
                "collisionFrameOrientations": [
                    pb.getQuaternionFromEuler([0.0, 0.0, p.get("yaw", 0.0)]) for p in parts
                ],
            }
            collision = pb.createCollisionShapeArray(physicsClientId=cid, **kwargs)
            if gui:
                visual = pb.createVisualShapeArray(
                    shapeTypes=kwargs["shapeTypes"],
                    radii=kwargs["radii"],
                    lengths=kwargs["lengths"],
                    halfExtents=kwargs["halfExtents"],
                    visualFramePositions=kwargs["collisionFramePositions"],
                    visualFrameOrientations=kwargs["collisionFrameOrientations"],
                    rgbaColors=[color] * len(parts),
                    physicsClientId=cid,
                )
        else:
            if isinstance(shape, Box):
                args: dict[str, Any] = {"halfExtents": [v / 2.0 for v in shape.size]}
                kind = pb.GEOM_BOX
            elif isinstance(shape, Cylinder):
                args = {"radius": shape.radius, "height": shape.length}
                kind = pb.GEOM_CYLINDER
            elif isinstance(shape, Sphere):
                args = {"radius": shape.radius}
                kind = pb.GEOM_SPHERE
            else:
                assert isinstance(shape, Mesh)
                args = {"vertices": shape.vertices().tolist()}  # pybullet takes the convex hull
                kind = pb.GEOM_MESH
            collision = pb.createCollisionShape(kind, physicsClientId=cid, **args)
            if gui:
                if isinstance(shape, Cylinder):  # visuals take "length", collisions "height"
                    args = {"radius": shape.radius, "length": shape.length}
                visual = pb.createVisualShape(kind, rgbaColor=color, physicsClientId=cid, **args)
        position, quat_xyzw = _to_pb(obj.X_WO)
        # The inertial frame is O itself, so the base pose pybullet reports is X_WO.
        body = pb.createMultiBody(
            baseMass=mass,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            basePosition=position,
            baseOrientation=quat_xyzw,
            physicsClientId=cid,
        )
        pb.changeDynamics(body, -1, lateralFriction=obj.friction, physicsClientId=cid)
        if mass > 0.0:
            pb.changeDynamics(
                body, -1, localInertiaDiagonal=_solid_inertia(obj), physicsClientId=cid
            )
        return body

    def pose(self, name: str) -> np.ndarray:
        """``X_WO`` of an object now."""
        pb = self.pb
        return _from_pb(
            pb, *pb.getBasePositionAndOrientation(self.bodies[name], physicsClientId=self.client)
        )

    def particle_positions(self, container: str) -> np.ndarray:
        pb, cid = self.pb, self.client
        return np.asarray(
            [
                pb.getBasePositionAndOrientation(b, physicsClientId=cid)[0]
                for b in self.liquid[container]
            ]
        )

    def close(self) -> None:
        self.pb.disconnect(physicsClientId=self.client)


# --- the controllers ---------------------------------------------------------------------


class _Controller:
    """The commands sent every step: position targets for the joints that follow the plan, and
    the squeeze (a force-capped velocity motor) for the fingers while they hold."""

    def __init__(self, world: _World, file: SolutionFile) -> None:
        self.world = world
        pb = world.pb
        self.fingers = [world.joint[n] for n in world.ee.gripper_joints]
        self.finger_names = tuple(world.ee.gripper_joints)
        self.open = np.asarray(world.ee.open, dtype=float)
        self.closed = np.asarray(world.ee.closed, dtype=float)
        self.squeezing = False
        # Position targets (rad or m) and velocities of every driven joint, from the start.
        self.names = list(file.robot.joint_names)
        self.ids = [world.joint[n] for n in self.names]
        self.forces = [world.effort[n] for n in self.names]
        self.target = np.asarray(file.initial_q, dtype=float).copy()
        self.velocity = np.zeros_like(self.target)
        self.index = {n: i for i, n in enumerate(self.names)}
        # Switch off the default velocity motors' friction on the fingers: every step sets its
        # own command (pybullet resets nothing between steps, but commands must be complete).
        self._pb = pb

    def follow(self, joint_names: Sequence[str], q: np.ndarray, v: np.ndarray) -> None:
        for k, name in enumerate(joint_names):
            i = self.index[name]
            self.target[i] = q[k]
            self.velocity[i] = v[k]

    def apply(self) -> None:
        pb, w = self._pb, self.world
        if self.squeezing:
            arm = [i for i, n in enumerate(self.names) if n not in self.finger_names]
        else:
            arm = list(range(len(self.names)))
        pb.setJointMotorControlArray(
            w.robot,
            [self.ids[i] for i in arm],
            pb.POSITION_CONTROL,
            targetPositions=[float(self.target[i]) for i in arm],
            targetVelocities=[float(self.velocity[i]) for i in arm],
            forces=[self.forces[i] for i in arm],
            physicsClientId=w.client,
        )
        if self.squeezing:
            direction = np.sign(self.closed - self.open)
            pb.setJointMotorControlArray(
                w.robot,
                self.fingers,
                pb.VELOCITY_CONTROL,
                targetVelocities=[float(d * w.settings.close_speed) for d in direction],
                forces=[float(w.ee.max_grasp_force)] * len(self.fingers),
                physicsClientId=w.client,
            )


def _closes(segment: Segment, controller: _Controller) -> bool:
    """Whether a close-gripper segment's targets move the fingers towards ``closed``."""
    traj = segment.trajectory
    if traj is None:
        return False
    cols = [traj.joint_names.index(n) for n in controller.finger_names if n in traj.joint_names]
    if not cols:
        return False
    start, end = traj.positions[0, cols], traj.positions[-1, cols]
    towards = (end - start) * np.sign(controller.closed - controller.open)[: len(cols)]
    return bool((towards > 1e-4).all())


# --- the replay --------------------------------------------------------------------------


def _planned_poses(
    robot: RobotModel, scene: Scene, q: np.ndarray, names: Sequence[str]
) -> dict[str, np.ndarray]:
    """The planned ``X_WO`` of each named object at ``q`` in ``scene``."""
    poses = {}
    for name in names:
        if name in scene.attached:
            a = scene.attachment(name)
            poses[name] = frame_pose(robot, q, a.link) @ a.X_LO
        elif name in scene.objects:
            poses[name] = scene.object(name).X_WO
    return poses


def _pour_target(file: SolutionFile, segments: Sequence[Segment]) -> str | None:
    """The container poured into: the pipeline plan's pour action, or a pour segment's comment
    ("tilted 100 deg over glass")."""
    plan = ((file.pipeline or {}).get("symbolic") or {}).get("plan") or ()
    for step in plan:
        if step.get("action") == "pour" and len(step.get("args", ())) >= 2:
            return str(step["args"][1])
    for seg in segments:
        if seg.stage_name == "pour":
            match = re.search(r"over (\S+)", seg.comment or "")
            if match:
                return match.group(1).rstrip(",")
    return None


def _inside(obj: WorldObject, X_WO: np.ndarray, P_W: np.ndarray) -> np.ndarray:
    """Which points (N, 3) lie within the object's outer shape at ``X_WO``."""
    P_O = (P_W - X_WO[:3, 3]) @ X_WO[:3, :3]
    shape = obj.shape
    if isinstance(shape, Cylinder):
        return (np.hypot(P_O[:, 0], P_O[:, 1]) <= shape.radius) & (
            np.abs(P_O[:, 2]) <= shape.length / 2.0
        )
    if isinstance(shape, Box):
        return (np.abs(P_O) <= np.asarray(shape.size) / 2.0).all(axis=1)
    return np.zeros(len(P_W), dtype=bool)


def _supported_by(obj: WorldObject, P_W: np.ndarray, radius: float) -> np.ndarray:
    """Which points rest on top of a box support (within its footprint, just above its top)."""
    if not isinstance(obj.shape, Box):
        return np.zeros(len(P_W), dtype=bool)
    P_O = (P_W - obj.X_WO[:3, 3]) @ obj.X_WO[:3, :3]
    half = np.asarray(obj.shape.size) / 2.0
    return (
        (np.abs(P_O[:, 0]) <= half[0])
        & (np.abs(P_O[:, 1]) <= half[1])
        & (P_O[:, 2] >= half[2] - radius)
        & (P_O[:, 2] <= half[2] + 4.0 * radius)
    )


def replay_solution(
    path: str | Path,
    *,
    solution: int = 0,
    seed: int = 0,
    gui: bool = False,
    settings: ReplaySettings | None = None,
) -> ReplayReport:
    """Replay successful solution ``solution`` (0: the cheapest) of the solution file at
    ``path`` in pybullet physics and judge it (see the module docstring and docs/replay.md).

    ``seed`` jitters the liquid's initial packing (by less than 0.5 mm); nothing else is random.
    Raises ``InputError`` for an unreadable file or a solution index it does not have.
    """
    settings = settings or ReplaySettings()
    file = read_solution_file(path)
    if not 0 <= solution < len(file.successes):
        raise InputError(
            f"{path}: no successful solution {solution} (the file has {len(file.successes)})"
        )
    record = file.successes[solution]
    robot = file.robot.load()
    rng = np.random.default_rng(seed)
    world = _World(file, robot, settings, rng, gui)
    wall_start = time.perf_counter()
    try:
        report = _run(file, record.segments, robot, world, settings)
    finally:
        world.close()
    wall = time.perf_counter() - wall_start
    return ReplayReport(
        source=str(path),
        solution=solution,
        seed=seed,
        wall_seconds=wall,
        sim_speed=report["sim_seconds"] / wall if wall > 0 else math.inf,
        **report,
    )


def _run(
    file: SolutionFile,
    segments: Sequence[Segment],
    robot: RobotModel,
    world: _World,
    settings: ReplaySettings,
) -> dict[str, Any]:
    pb, cid, dt = world.pb, world.client, settings.time_step
    control = _Controller(world, file)
    movable = [o.name for o in file.initial_scene if o.movable]
    steps = 0
    sim_time = 0.0
    segment_reports: list[SegmentReport] = []
    last_q = np.asarray(file.initial_q, dtype=float)
    last_scene = file.initial_scene

    def measure(scene: Scene, q: np.ndarray, drift: dict[str, float]) -> None:
        planned = _planned_poses(robot, scene, q, movable)
        for name, X_plan in planned.items():
            d = float(np.linalg.norm(world.pose(name)[:3, 3] - X_plan[:3, 3]))
            drift[name] = max(drift.get(name, 0.0), d)

    for k, seg in enumerate(segments):
        scene = file.scene_of(seg.start)
        q_start = file.state(seg.start).q.copy()
        drift: dict[str, float] = {}
        traj = seg.trajectory
        start_time = sim_time
        if seg.kind == "trajectory" and traj is not None and traj.duration > 0.0:
            if seg.stage_name == CLOSE_STAGE and _closes(seg, control):
                control.squeezing = True
            elif seg.stage_name == OPEN_STAGE:
                control.squeezing = False
            n = max(1, math.ceil(traj.duration / dt - 1e-9))
            times = np.minimum(np.arange(1, n + 1) * dt, traj.duration)
            Q, V, _ = traj.sample(times)
            cols = [robot.joint_index(name) for name in traj.joint_names]
            q_plan = q_start.copy()
            for i in range(n):
                control.follow(traj.joint_names, Q[i], V[i])
                control.apply()
                pb.stepSimulation(physicsClientId=cid)
                steps += 1
                sim_time += dt
                if i % settings.sample_every == 0 or i == n - 1:
                    q_plan[cols] = Q[i]
                    measure(scene, q_plan, drift)
            control.velocity[:] = 0.0
            last_q = q_plan
        else:
            last_q = file.state(seg.end).q.copy()
            measure(file.scene_of(seg.end), last_q, drift)
        last_scene = file.scene_of(seg.end)
        segment_reports.append(
            SegmentReport(
                index=k,
                stage_name=seg.stage_name,
                kind=seg.kind,
                start_time=round(start_time, 6),
                duration=round(sim_time - start_time, 6),
                max_drift={n: round(d, 6) for n, d in drift.items()},
            )
        )

    # Hold the last command so objects settle.
    settle_drift: dict[str, float] = {}
    start_time = sim_time
    n_settle = math.ceil(settings.settle / dt)
    for i in range(n_settle):
        control.apply()
        pb.stepSimulation(physicsClientId=cid)
        steps += 1
        sim_time += dt
        if i % settings.sample_every == 0 or i == n_settle - 1:
            measure(last_scene, last_q, settle_drift)
    segment_reports.append(
        SegmentReport(
            index=len(segments),
            stage_name="settle",
            kind="settle",
            start_time=round(start_time, 6),
            duration=round(sim_time - start_time, 6),
            max_drift={n: round(d, 6) for n, d in settle_drift.items()},
        )
    )

    # The objects against the plan's final scene.
    reasons: list[str] = []
    final = _planned_poses(robot, last_scene, last_q, movable)
    objects = []
    for name in movable:
        X_sim, X_plan = world.pose(name), final[name]
        error = float(np.linalg.norm(X_sim[:3, 3] - X_plan[:3, 3]))
        tilt = _tilt_deg(X_sim[:3, :3], X_plan[:3, :3])
        upright = tilt <= settings.fallen_tilt
        first = next(
            (s for s in segment_reports if s.max_drift.get(name, 0.0) > settings.drift_limit),
            None,
        )
        ok = error <= settings.position_tolerance and tilt <= settings.tilt_tolerance and upright
        objects.append(
            ObjectReport(
                name=name,
                position_error=round(error, 6),
                tilt_error=round(tilt, 4),
                upright=upright,
                ok=ok,
                first_drift_segment=first.index if first else None,
                first_drift_stage=first.stage_name if first else None,
            )
        )
        if not ok:
            where = (
                f"; first drifted > {settings.drift_limit * 100:.0f} cm in segment "
                f"{first.index} ({first.stage_name!r}, {first.max_drift[name] * 100:.1f} cm)"
                if first
                else ""
            )
            reasons.append(
                f"{name}: {error * 100:.1f} cm and {tilt:.1f} deg from its planned final pose"
                f"{' (fallen)' if not upright else ''}{where}"
            )

    # The liquid.
    target = _pour_target(file, segments)
    liquids = []
    for source, ids in world.liquid.items():
        radius = world.liquid_radius[source]
        P = world.particle_positions(source)
        left = np.ones(len(P), dtype=bool)
        counts: dict[str, int] = {}
        for name, obj in world.objects.items():
            if not _is_container(obj):
                continue
            X = world.pose(name) if obj.movable else obj.X_WO
            hit = left & _inside(obj, X, P)
            counts[name] = int(hit.sum())
            left &= ~hit
        for name, obj in world.objects.items():
            if obj.role == "support":
                hit = left & _supported_by(obj, P, radius)
                counts[name] = int(hit.sum())
                left &= ~hit
        counts["elsewhere"] = int(left.sum())
        fractions = {name: round(c / len(ids), 6) for name, c in counts.items()}
        in_target = fractions.get(target) if target is not None else None
        liquids.append(
            LiquidReport(
                source=source,
                particles=len(ids),
                radius=radius,
                fractions=fractions,
                target=target,
                in_target=in_target,
            )
        )
        if in_target is not None and in_target < settings.liquid_required:
            reasons.append(
                f"liquid of {source}: {in_target:.0%} in {target} (needs "
                f"{settings.liquid_required:.0%}); "
                + ", ".join(f"{k} {v:.0%}" for k, v in fractions.items() if v > 0)
            )
    return {
        "success": not reasons,
        "reasons": tuple(reasons),
        "segments": tuple(segment_reports),
        "objects": tuple(objects),
        "liquid": tuple(liquids),
        "steps": steps,
        "sim_seconds": round(sim_time, 6),
    }


# --- the command -------------------------------------------------------------------------


def _print_report(report: ReplayReport, limit: float) -> None:
    for seg in report.segments:
        drifted = {n: d for n, d in seg.max_drift.items() if d > limit}
        if drifted:
            text = ", ".join(f"{n} {d * 100:.1f} cm" for n, d in drifted.items())
            print(
                f"segment {seg.index:>2} {seg.stage_name!r:<26} t={seg.start_time:6.2f} s  "
                f"drift: {text}"
            )
    print(f"{'object':<12} {'error (cm)':>10} {'tilt (deg)':>10}  upright  first drift > 1 cm")
    for o in report.objects:
        first = f"{o.first_drift_segment} {o.first_drift_stage!r}" if o.first_drift_stage else "-"
        print(
            f"{o.name:<12} {o.position_error * 100:>10.2f} {o.tilt_error:>10.2f}  "
            f"{'yes' if o.upright else 'NO':<7}  {first}"
        )
    for liquid in report.liquid:
        parts = ", ".join(f"{k} {v:.0%}" for k, v in liquid.fractions.items())
        print(f"liquid of {liquid.source} ({liquid.particles} spheres): {parts}")
    print(
        f"simulated {report.sim_seconds:.2f} s in {report.wall_seconds:.2f} s "
        f"({report.sim_speed:.1f}x real time, {report.steps} steps)"
    )
    if report.success:
        print("verdict: SUCCESS")
    else:
        print("verdict: FAILURE: " + "; ".join(report.reasons))


def main(argv: Sequence[str] | None = None) -> int:
    """``tamp simulate FILE [--solution K] [--seed S] [--gui] [--json]``; exit 0 on success."""
    parser = argparse.ArgumentParser(
        prog="tamp simulate", description="Replay a solution file in pybullet physics."
    )
    parser.add_argument("file", help="a solution file (tamp-solution/1)")
    parser.add_argument("--solution", type=int, default=0, help="successful solution (0: best)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the liquid's packing jitter")
    parser.add_argument("--gui", action="store_true", help="show pybullet's GUI")
    parser.add_argument("--json", action="store_true", help="end with the report as JSON")
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    settings = ReplaySettings()
    report = replay_solution(
        args.file, solution=args.solution, seed=args.seed, gui=args.gui, settings=settings
    )
    _print_report(report, settings.drift_limit)
    if args.json:
        print(json.dumps(report.to_dict()))
    return 0 if report.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
