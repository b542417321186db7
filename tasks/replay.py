"""Replay a solution file in pybullet physics: does the plan work when nothing is teleported?

``tamp simulate FILE [--solution K] [--seed S] [--gui] [--write] [--json]`` (and
:func:`replay_solution`) builds a fresh pybullet world from the file alone (docs/replay.md): the
robot's URDF with a fixed base at the origin, every object of the initial scene as a rigid body
(containers as open-top hollow bodies of the same outer size), liquid as spheres packed in
every container that holds it, gravity and a 240 Hz step. It then runs the chosen solution
segment by segment, each trajectory with the controller the segment declares
(:class:`~stages.controller.Controller`; :class:`_Drive`):

- ``position``: the joints the trajectory names follow ``trajectory.sample(t)`` by pybullet's
  POSITION_CONTROL (target position and velocity) capped at the joint's URDF effort;
- ``effort`` (the gripper's close): a velocity motor in the direction the segment moves each
  joint, capped at the controller's force, kept on through the later segments (the squeeze)
  until a segment drives those joints again. A grasp closed to a position would command no
  squeeze: the planned close stops where the fingers touch the model;
- ``compliant`` (lowering onto a support): a joint-space impedance by torque, as a stable PD
  with inverse dynamics and the planned payload's weight as feedforward; the joints' own URDF
  damping is applied in it, implicitly, instead of by pybullet's explicit torque (which
  blows up on a light wrist such as the xArm6's: :meth:`_Drive._native_damping`);
- a segment without a controller (older files) as before: position, the close by force;
- ``scene_change`` segments (attach, detach, ...) add no constraint: a held object is held by
  friction alone;
- the last command is held for ``settle`` seconds so objects come to rest.

:func:`simulate_solutions` replays every solution of a file and stores each verdict and the
track of simulated poses (24 Hz) in it (``tamp plan --simulate``); :func:`physics_order` ranks
them, those that pass first.

While it runs, each movable object's pose is compared with the planned one (held: forward
kinematics of the planned ``q`` at its attachment link times ``X_LO``; free: its ``X_WO`` in the
segment's scene). The report (:class:`ReplayReport`) gives the drift per segment, the final
position and tilt errors against the plan's final scene, where the liquid ended up, and a
verdict. Nothing in the verdict depends on the wall clock; the same file and seed give the same
report (bar ``wall_seconds``, ``sim_speed`` and ``cpu_seconds``).

Frames and units: ``X_WO`` is the pose of object O in the world W (4x4, metres); quaternions are
``wxyz`` in the project and ``xyzw`` in pybullet, converted only in :func:`_to_pb`,
:func:`_from_pb` and the track recorder (``quat_xyzw_to_wxyz``). Errors: an unreadable file or
solution index raises ``InputError``.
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
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from stages.controller import Controller
from stages.physics_record import PhysicsRecord, PhysicsTrack
from stages.record import Segment, SolutionFile, add_physics, read_solution_file
from tamp.core.kinematics import frame_jacobian, frame_pose, frame_poses_batch
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.core.transforms import (
    make_pose,
    quat_wxyz_from_rotation,
    quat_wxyz_to_xyzw,
    quat_xyzw_to_wxyz,
)
from tamp.errors import InputError

__all__ = [
    "LiquidReport",
    "ObjectReport",
    "ReplayReport",
    "ReplaySettings",
    "SegmentReport",
    "main",
    "physics_order",
    "replay_solution",
    "simulate_solutions",
]

_log = logging.getLogger(__name__)

#: The stage name whose trajectory closes the gripper (the built-in Pick's), for files whose
#: segments declare no controller.
CLOSE_STAGE = "close gripper"
#: pybullet's createCollisionShapeArray keeps at most this many parts and drops the rest.
_MAX_PARTS = 16


@dataclass(frozen=True)
class ReplaySettings:
    """Physics and verdict settings (SI units: s, m, deg, N, kg/m^3)."""

    time_step: float = 1.0 / 240.0  # s
    # solver iterations per step (docs/replay.md, "Speed": 100 cost 3x the time and judged
    # the 40 solutions of the four demo tasks alike)
    solver_iterations: int = 30
    # the solver stops early once an iteration changes no velocity by more than this (m/s;
    # about 20% faster, the same verdicts on 40 solutions); None: pybullet's own (1e-7)
    solver_residual: float | None = 1e-3
    # the robot links' inertia tensors from the URDF; pybullet_data's Panda gives every link
    # 0.1 kg m^2 (a 0.1 kg finger like a 1 m ring), so its wrist saturates at 12 N m when the
    # arm swings and lags up to 10 deg. False (default): pybullet computes them from the
    # links' collision shapes and masses
    urdf_inertia: bool = False
    settle: float = 0.5  # s the last command is held at the end
    finger_friction: float = 1.0  # lateral friction of the finger links (multiplies the object's)
    # least speed (m/s or rad/s) of an effort-driven joint until it meets resistance; it moves
    # at its planned peak speed when that is faster
    close_speed: float = 0.05
    # physics sub-steps per step when the hand is a linkage of mimic joints (the xArm6's): its
    # light knuckles carry the squeeze, and at one step pybullet's solver lets the two sides
    # drift 0.02-0.04 rad apart and walk the held object out (as in the grasp trials)
    linkage_sub_steps: int = 4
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
    # the spheres as plain rigid bodies (pybullet's maximal coordinates) rather than one-body
    # multibodies: their contacts then take Bullet's rigid-body solver path
    particle_rigid_bodies: bool = True
    object_rigid_bodies: bool = True  # the same for the scene's objects and the floor
    sample_every: int = 4  # steps between drift samples (60 Hz at 240 Hz)
    track_rate: float = 24.0  # Hz of the recorded track (poses over time); 0: none


@dataclass(frozen=True)
class SegmentReport:
    """One segment: its stage, its simulated start time (s) and duration (s), the controller
    that drove it (``position``, ``effort``, ``compliant``; None for a segment without
    motion), and per movable object the largest distance (m) between simulated and planned
    positions during it."""

    index: int
    stage_name: str
    kind: str
    start_time: float
    duration: float
    max_drift: Mapping[str, float]
    controller: str | None = None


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
    # the first segment after which a sphere was outside every container, and its stage
    first_spill_segment: int | None = None
    first_spill_stage: str | None = None


@dataclass(frozen=True)
class ReplayReport:
    """The outcome of one replay; ``success`` is truthy only when every check held; ``reasons``
    says which did not, naming the object, the numbers and the segment."""

    source: str
    solution: int  # index among the file's successful solutions (0: the cheapest)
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
    solution_id: int = 0  # the solution record's id in the file
    # CPU s the replay's thread spent stepping (a figure less noisy than the wall clock on a
    # shared machine; like wall_seconds, it is not part of the verdict)
    cpu_seconds: float = 0.0
    #: poses over time (``ReplaySettings.track_rate``); not in :meth:`to_dict`
    track: PhysicsTrack | None = field(default=None, repr=False, compare=False)

    def __bool__(self) -> bool:
        return self.success

    @property
    def first_drift_segment(self) -> int | None:
        """The first segment in which any movable object drifted beyond the limit."""
        firsts = [o.first_drift_segment for o in self.objects if o.first_drift_segment is not None]
        return min(firsts) if firsts else None

    def physics_record(self) -> PhysicsRecord:
        """The ``physics`` entry of the solution record (stages.physics_record)."""
        return PhysicsRecord(
            verdict="success" if self.success else "failure",
            reasons=self.reasons,
            first_drift_segment=self.first_drift_segment,
            sim_speed=self.sim_speed,
            track=self.track if self.track is not None else PhysicsTrack(np.zeros(0)),
        )

    def object(self, name: str) -> ObjectReport:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-ready), without the track."""
        data = asdict(replace(self, track=None))  # the track is large and not plain data
        del data["track"]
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
                    "half": [wall / 2.0, width / 2.0, (L - wall) / 2.0],
                    "xyz": [r * math.cos(a), r * math.sin(a), wall / 2.0],
                    "yaw": a,
                }
            )
        return parts
    a, b, c = shape.size
    parts.append(
        {"type": "box", "half": [a / 2, b / 2, wall / 2], "xyz": [0, 0, -c / 2 + wall / 2]}
    )
    h = (c - wall) / 2  # the walls stand on the bottom
    for sign in (-1.0, 1.0):
        parts.append(
            {
                "type": "box",
                "half": [wall / 2, b / 2, h],
                "xyz": [sign * (a - wall) / 2, 0, wall / 2],
            }
        )
        parts.append(
            {
                "type": "box",
                "half": [a / 2, wall / 2, h],
                "xyz": [0, sign * (b - wall) / 2, wall / 2],
            }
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
        from grasping._bullet import apply_finger_contact, connect_direct, gear_fingers, pybullet

        pb = self.pb = pybullet
        self.settings = settings
        if gui:
            self.client = pb.connect(pb.GUI)
        else:
            self.client = connect_direct()
        cid = self.client
        self.ee = robot.end_effector()
        # the joints that follow another (URDF <mimic>, which pybullet ignores) and are not
        # gripper joints themselves (the Panda's second finger is both: it is geared below)
        followers = {n: m for n, m in robot.mimics.items() if n not in self.ee.gripper_joints}
        linkage = any(m.joint in self.ee.gripper_joints for m in followers.values())
        pb.setPhysicsEngineParameter(
            fixedTimeStep=settings.time_step,
            numSolverIterations=settings.solver_iterations,
            numSubSteps=settings.linkage_sub_steps if linkage else 0,
            physicsClientId=cid,
        )
        if settings.solver_residual is not None:
            pb.setPhysicsEngineParameter(
                solverResidualThreshold=settings.solver_residual, physicsClientId=cid
            )
        pb.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        floor = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        self.floor = pb.createMultiBody(
            0.0, floor, useMaximalCoordinates=settings.object_rigid_bodies, physicsClientId=cid
        )

        # The robot, fixed at the origin, in its initial configuration.
        self.robot = pb.loadURDF(
            str(file.robot.urdf),
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE if settings.urdf_inertia else 0,
            physicsClientId=cid,
        )
        self.joint: dict[str, int] = {}
        self.link: dict[str, int] = {}
        self.effort: dict[str, float] = {}
        #: each joint's viscous damping from the URDF (``<dynamics damping>``, N m s/rad or
        #: N s/m): pybullet applies it as an explicit torque ``-c qd`` before each step, which
        #: the compliant controller takes over while it drives the joint (:class:`_Drive`)
        self.damping: dict[str, float] = {}
        for j in range(pb.getNumJoints(self.robot, physicsClientId=cid)):
            info = pb.getJointInfo(self.robot, j, physicsClientId=cid)
            self.joint[info[1].decode()] = j
            self.link[info[12].decode()] = j
            self.effort[info[1].decode()] = float(info[10]) if info[10] > 0 else 87.0
            self.damping[info[1].decode()] = float(info[6])
        for name, value in zip(file.robot.joint_names, file.initial_q, strict=True):
            pb.resetJointState(self.robot, self.joint[name], float(value), physicsClientId=cid)
        self.model = robot  # the planning model, for the compliant controller's payload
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
        # the pads' contact as the config gives it (compliance, friction), friction anchored
        apply_finger_contact(
            self.robot,
            [self.link[name] for name in self.ee.links],
            dict(self.ee.finger_contact),
            client=cid,
        )
        #: ``(joint id, leader id, multiplier, offset)`` of every mimic joint: each follows its
        #: leader with a position motor set every step (:meth:`_Drive.apply`)
        self.mimics = [
            (self.joint[name], self.joint[m.joint], m.multiplier, m.offset)
            for name, m in followers.items()
            if name in self.joint and m.joint in self.joint
        ]
        # the squeeze of a revolute gripper is a torque: the gripper model converts
        self.gripper = None
        if linkage or self.ee.width_table:
            from grasping.gripper import load_gripper

            self.gripper = load_gripper(robot.config, self.ee.name)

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
        self.liquid_mass: dict[str, float] = {}  # kg, all the spheres of a container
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
                    mass,
                    sphere,
                    visual,
                    basePosition=p_W.tolist(),
                    useMaximalCoordinates=settings.particle_rigid_bodies,
                    physicsClientId=cid,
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
            self.liquid_mass[obj.name] = mass * len(ids)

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
            useMaximalCoordinates=s.object_rigid_bodies,
            physicsClientId=cid,
        )
        pb.changeDynamics(body, -1, lateralFriction=obj.friction, physicsClientId=cid)
        if mass > 0.0:
            # with the mass given again: a rigid body (maximal coordinates) otherwise takes the
            # new inertia with mass 0 and its pose turns to NaN on the first step
            pb.changeDynamics(
                body,
                -1,
                mass=mass,
                localInertiaDiagonal=_solid_inertia(obj),
                physicsClientId=cid,
            )
        return body

    def pose(self, name: str) -> np.ndarray:
        """``X_WO`` of an object now."""
        pb = self.pb
        return _from_pb(
            pb, *pb.getBasePositionAndOrientation(self.bodies[name], physicsClientId=self.client)
        )

    def position(self, name: str) -> np.ndarray:
        """``p_WO`` of an object now (m): the hot path of the drift measure."""
        p = self.pb.getBasePositionAndOrientation(self.bodies[name], physicsClientId=self.client)
        return np.asarray(p[0])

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


def default_controller(segment: Segment, world_ee: Any) -> Controller:
    """The controller of a segment that declares none (files written before controllers
    existed): a ``close gripper`` trajectory that moves the fingers towards ``closed`` is
    driven by force at the end effector's ``max_grasp_force``; everything else by position."""
    traj = segment.trajectory
    if segment.stage_name == CLOSE_STAGE and traj is not None:
        cols = [traj.joint_names.index(n) for n in world_ee.gripper_joints if n in traj.joint_names]
        if cols:
            closing = np.sign(np.asarray(world_ee.closed) - np.asarray(world_ee.open))
            towards = (traj.positions[-1, cols] - traj.positions[0, cols]) * closing[: len(cols)]
            if bool((towards > 1e-4).all()):
                return Controller.effort(float(world_ee.max_grasp_force))
    return Controller.position()


def _peak_speeds(traj: Any) -> np.ndarray:
    """The largest planned speed of each joint of ``traj`` (rad/s or m/s): from its
    velocities, else from its positions' finite differences."""
    if traj.velocities is not None and len(traj.velocities):
        return np.abs(np.asarray(traj.velocities)).max(axis=0)
    t, Q = np.asarray(traj.times), np.asarray(traj.positions)
    if len(t) < 2:
        return np.zeros(Q.shape[1])
    return (np.abs(np.diff(Q, axis=0)) / np.maximum(np.diff(t), 1e-9)[:, None]).max(axis=0)


class _Drive:
    """The motor commands of every joint of the file's robot, each joint in one mode:

    - ``position``: POSITION_CONTROL to the planned position and velocity, capped at the
      joint's URDF effort (set every step: the targets move). A joint that the squeeze held
      (``effort``) starts from where it stopped: its target is the plan's plus the gap between
      its measured position and the plan's start, the gap fading to zero over the segment;
    - ``effort``: a VELOCITY_CONTROL motor in the direction its segment moved it, at the
      plan's peak speed of that joint (at least ``close_speed``), capped at the controller's
      force; a joint its segment did not move holds its
      position with that cap. Set when the segment starts and left on (pybullet keeps motor
      commands) until a later segment drives the joint;
    - ``compliant``: TORQUE_CONTROL (the joint's motor switched off), a joint-space impedance
      with stiffness K and damping D around the plan computed as a stable PD
      (:meth:`_torques`), with pybullet's inverse dynamics of the robot and the weight of the
      load the plan says it holds as feedforward; clipped to the URDF effort and set every
      step (pybullet resets torques after each step). The joint's own URDF damping is then
      applied here, implicitly, instead of by pybullet (:meth:`_native_damping`).

    A segment's controller sets the mode of the joints its trajectory names; the others keep
    theirs.
    """

    def __init__(self, world: _World, file: SolutionFile) -> None:
        self.world = world
        pb, cid = world.pb, world.client
        self.names = list(file.robot.joint_names)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.ids = [world.joint[n] for n in self.names]
        self.limit = np.asarray([world.effort[n] for n in self.names], dtype=float)
        self.target = np.asarray(file.initial_q, dtype=float).copy()
        self.velocity = np.zeros_like(self.target)
        self.accel = np.zeros_like(self.target)
        self.mode = ["position"] * len(self.names)
        self.force = self.limit.copy()  # the cap of effort joints (N or N·m)
        self.direction = np.zeros_like(self.target)  # effort: the motor's velocity target
        self.K = np.zeros_like(self.target)
        self.D = np.zeros_like(self.target)
        # each joint's URDF viscous damping (N m s/rad or N s/m; 0 for the Panda's)
        self.joint_damping = np.asarray([world.damping[n] for n in self.names], dtype=float)
        # position joints taken over from the squeeze: the gap (rad or m) between where they
        # stopped and the plan's start, faded out over ``fade`` s of their segment
        self.gap = np.zeros_like(self.target)
        self.fade = np.ones_like(self.target)
        # pybullet's inverse dynamics takes every non-fixed joint in index order
        self.dofs = [
            j
            for j in range(pb.getNumJoints(world.robot, physicsClientId=cid))
            if pb.getJointInfo(world.robot, j, physicsClientId=cid)[2] != pb.JOINT_FIXED
        ]
        self.dof_of = {j: k for k, j in enumerate(self.dofs)}
        self.payload: list[tuple[str, np.ndarray, float]] = []
        mimic_ids = {m[0] for m in world.mimics}
        self.mimic_index = {i for i, j in enumerate(self.ids) if j in mimic_ids}
        # a mimic joint is held to its leader as stiffly as the mechanism: far above the squeeze
        self.mimic_force = 100.0 * max([float(self.limit.max()), 1.0])
        self._groups()

    def _groups(self) -> None:
        """Index lists per mode, rebuilt when a segment changes modes."""
        skip = self.mimic_index
        self.position = [i for i, m in enumerate(self.mode) if m == "position" and i not in skip]
        self.compliant = [i for i, m in enumerate(self.mode) if m == "compliant" and i not in skip]

    def start_segment(self, segment: Segment, controller: Controller, scene: Scene) -> None:
        """Switch the joints of the segment's trajectory to its controller; ``scene`` (the
        segment's planned scene) says what the robot holds, for the compliant controller's
        gravity model."""
        traj = segment.trajectory
        assert traj is not None
        pb, w = self.world.pb, self.world
        # mimic joints follow their leaders (apply), whatever drives the leaders
        cols = [k for k, n in enumerate(traj.joint_names) if self.index[n] not in self.mimic_index]
        joints = [self.index[traj.joint_names[k]] for k in cols]
        was_compliant = [i for i in joints if self.mode[i] == "compliant"]
        self.gap[joints] = 0.0
        if controller.type == "position":
            self._take_over_from_the_squeeze(traj, cols, joints)
        for i in joints:
            self.mode[i] = controller.type
        if controller.type != "compliant":
            self._native_damping(was_compliant, on=True)
        if controller.type == "effort":
            assert controller.force is not None
            motion = (traj.positions[-1] - traj.positions[0])[cols]
            moving = [i for i, m in zip(joints, motion, strict=True) if abs(m) > 1e-6]
            still = [i for i, m in zip(joints, motion, strict=True) if abs(m) <= 1e-6]
            # each joint closes at the plan's own peak speed (at least close_speed) until it
            # meets resistance, then pushes with the force (per finger, N: a revolute
            # gripper's joints get the torque that makes it, by the gripper model)
            speed = np.maximum(_peak_speeds(traj)[cols], w.settings.close_speed)
            efforts = self._efforts(float(controller.force), traj, cols)
            for k, (i, m) in enumerate(zip(joints, motion, strict=True)):
                self.direction[i] = float(np.sign(m) * speed[k]) if abs(m) > 1e-6 else 0.0
                self.force[i] = min(
                    efforts.get(self.names[i], float(controller.force)), self.limit[i]
                )
            if moving:
                pb.setJointMotorControlArray(
                    w.robot,
                    [self.ids[i] for i in moving],
                    pb.VELOCITY_CONTROL,
                    targetVelocities=[float(self.direction[i]) for i in moving],
                    forces=[float(self.force[i]) for i in moving],
                    physicsClientId=w.client,
                )
            if still:
                pb.setJointMotorControlArray(
                    w.robot,
                    [self.ids[i] for i in still],
                    pb.POSITION_CONTROL,
                    targetPositions=[
                        float(traj.positions[-1][cols[joints.index(i)]]) for i in still
                    ],
                    forces=[float(self.force[i]) for i in still],
                    physicsClientId=w.client,
                )
        elif controller.type == "compliant":
            K, D = controller.gains(len(joints))
            for i, kk, dd in zip(joints, K, D, strict=True):
                self.K[i], self.D[i] = kk, dd
            # the load the plan says the robot holds, as a robot's controller is told its
            # payload: (link, the object's origin in the link frame, mass with its liquid)
            self.payload = [
                (a.link, a.X_LO[:3, 3].copy(), a.source.mass + w.liquid_mass.get(name, 0.0))
                for name, a in scene.attached.items()
            ]
            pb.setJointMotorControlArray(  # a joint motor would fight the torques
                w.robot,
                [self.ids[i] for i in joints],
                pb.VELOCITY_CONTROL,
                targetVelocities=[0.0] * len(joints),
                forces=[0.0] * len(joints),
                physicsClientId=w.client,
            )
            self._native_damping(joints, on=False)
        self._groups()

    def _take_over_from_the_squeeze(
        self, traj: Any, cols: Sequence[int], joints: Sequence[int]
    ) -> None:
        """Set the gap of the position segment's joints that were squeezing (``effort``).

        The plan's open starts where the planned close ended, at the model's contact; the
        squeezed fingers stopped elsewhere (the xArm6's drive joint 0.024-0.027 rad short of
        its planned 0.208 rad on the bottle, the pads' compliance). Sent at once, that target
        is a step the joint's motor takes with its whole URDF effort (50 N m on the xArm6's
        drive, against the squeeze's 2.7 N m): the pads pressed the bottle harder (34 N, up
        from 23 N) before they opened, then let go of it unevenly, and it slid 0.7 to 1.7 cm
        across the hand onto one finger, which dragged it on the retreat. Starting from where
        the joint is (the best of ten xArm6 pick-pour-place solutions): 0.18 cm of drift in
        the open and 0.16 cm on the retreat, where it was 0.72 and 9.8 cm."""
        pb, w = self.world.pb, self.world
        squeezing = [(k, i) for k, i in zip(cols, joints, strict=True) if self.mode[i] == "effort"]
        if not squeezing or traj.duration <= 0.0:
            return
        states = pb.getJointStates(
            w.robot, [self.ids[i] for _, i in squeezing], physicsClientId=w.client
        )
        for (k, i), state in zip(squeezing, states, strict=True):
            self.gap[i] = float(state[0]) - float(traj.positions[0][k])
            self.fade[i] = float(traj.duration)

    def _native_damping(self, joints: Sequence[int], *, on: bool) -> None:
        """Switch pybullet's own joint damping of the joints at file indices ``joints`` on
        (the URDF's ``c``) or off (0; :meth:`_torques` applies ``c`` itself).

        pybullet applies a URDF's ``<dynamics damping="c">`` as an explicit torque ``-c qd``
        once before each step. On a light distal joint that is unstable: the xArm6's wrist
        (joint6, c = 1 N m s/rad) has an inertia of 0.0016 kg m^2 about its axis, so
        ``c dt / I`` = 2.6 > 2 at 240 Hz and, with its motor off, its speed flips sign and
        doubles every step until pybullet's 100 rad/s cap (under a position motor, an
        implicit constraint, it stays stable). Joints without damping (all the Panda's) are
        left alone.
        """
        w = self.world
        for i in joints:
            c = float(self.joint_damping[i])
            if c > 0.0:
                w.pb.changeDynamics(
                    w.robot, self.ids[i], jointDamping=c if on else 0.0, physicsClientId=w.client
                )

    def _efforts(self, force: float, traj: Any, cols: Sequence[int]) -> dict[str, float]:
        """The cap (N or N m) of each gripper joint of an effort segment for ``force`` N per
        finger, at the joint values the segment starts from."""
        gripper = self.world.gripper
        names = self.world.ee.gripper_joints
        if gripper is None or not all(n in traj.joint_names for n in names):
            return {}
        start = [float(traj.positions[0][traj.joint_names.index(n)]) for n in names]
        return dict(zip(names, gripper.joint_efforts(force, start), strict=True))

    def follow(
        self, cols: Sequence[int], q: np.ndarray, v: np.ndarray, a: np.ndarray, t: float
    ) -> None:
        """New planned targets (q rad or m, v, a) for the joints at indices ``cols``, ``t`` s
        into their segment; a joint taken over from the squeeze gets its fading gap
        (:meth:`_take_over_from_the_squeeze`) added."""
        gap, fade = self.gap[cols], self.fade[cols]
        left = np.clip(1.0 - t / fade, 0.0, 1.0)
        self.target[cols] = q + gap * left
        self.velocity[cols] = v - np.where(left > 0.0, gap / fade, 0.0)
        self.accel[cols] = a

    def settle(self) -> None:
        """Hold the last targets: zero planned velocity and acceleration."""
        self.velocity[:] = 0.0
        self.accel[:] = 0.0

    def apply(self) -> None:
        """Send this step's commands (position targets; compliant torques)."""
        pb, w = self.world.pb, self.world
        pos = self.position
        if pos:
            pb.setJointMotorControlArray(
                w.robot,
                [self.ids[i] for i in pos],
                pb.POSITION_CONTROL,
                targetPositions=self.target[pos].tolist(),
                targetVelocities=self.velocity[pos].tolist(),
                forces=self.limit[pos].tolist(),
                physicsClientId=w.client,
            )
        if self.compliant:
            self._torques()
        mimics = w.mimics
        if mimics:  # pybullet ignores <mimic>: each mimic joint follows its leader
            leaders = pb.getJointStates(w.robot, [m[1] for m in mimics], physicsClientId=w.client)
            pb.setJointMotorControlArray(
                w.robot,
                [m[0] for m in mimics],
                pb.POSITION_CONTROL,
                targetPositions=[m[2] * s[0] + m[3] for m, s in zip(mimics, leaders, strict=True)],
                targetVelocities=[m[2] * s[1] for m, s in zip(mimics, leaders, strict=True)],
                forces=[self.mimic_force] * len(mimics),
                # full gains (pybullet's default position gain 0.1 lets the knuckles lag)
                positionGains=[1.0] * len(mimics),
                velocityGains=[1.0] * len(mimics),
                physicsClientId=w.client,
            )

    def _torques(self) -> None:
        """The compliant joints' torques, as a stable PD (Tan, Liu and Turk, "Stable
        proportional-derivative controllers", IEEE CG&A 2011): the spring acts on the
        position predicted one step ahead and the damping on the velocity after this step's
        acceleration, so gains that an explicit PD would blow up at 240 Hz (the Panda's wrist
        has 0.01 kg m^2) stay stable. With ``q_d, qd_d`` the plan at the end of this step
        (:meth:`follow`), ``qdd_d`` its acceleration, ``M`` the mass matrix of the compliant
        joints, ``g_load`` the planned payload's weight (:meth:`_payload_torques`) and ``c``
        the joints' own URDF damping (pybullet's switched off: :meth:`_native_damping`)::

            P = K (q_d - q - dt qd),  V = D (qd_d - qd)
            (M + (D + c) dt) e = P + V - c (qd + dt qdd_d)   (e: the acceleration beyond the plan's)
            tau = clip(ID(q, qd, qdd_d) + g_load + P + V - D dt e) - c (qd + dt (qdd_d + e))

        so that ``M e = P + D (qd_d - qd_end) - c qd_end`` with ``qd_end = qd + dt (qdd_d +
        e)``: the controller's damping and the joint's own act on the velocity the step ends
        with. The clip is the motor's URDF effort; the joint's damping is not the motor's, and
        is added after it. The other joints are taken to follow their own motors (planned
        acceleration 0 in ``ID``).
        """
        pb, w = self.world.pb, self.world
        dt = w.settings.time_step
        states = pb.getJointStates(w.robot, self.dofs, physicsClientId=w.client)
        q = [s[0] for s in states]
        qd = [s[1] for s in states]
        cols = self.compliant
        dof = [self.dof_of[self.ids[i]] for i in cols]
        qdd = [0.0] * len(self.dofs)
        for i, d in zip(cols, dof, strict=True):
            qdd[d] = float(self.accel[i])
        tau_id = (
            np.asarray(pb.calculateInverseDynamics(w.robot, q, qd, qdd, physicsClientId=w.client))[
                dof
            ]
            + self._payload_torques(q)[cols]
        )
        M = np.asarray(pb.calculateMassMatrix(w.robot, q, physicsClientId=w.client))[
            np.ix_(dof, dof)
        ]
        q_c, qd_c = np.asarray(q)[dof], np.asarray(qd)[dof]
        K, D, c = self.K[cols], self.D[cols], self.joint_damping[cols]
        qdd_c = self.accel[cols]
        P = K * (self.target[cols] - q_c - dt * qd_c)
        V = D * (self.velocity[cols] - qd_c)
        e = np.linalg.solve(M + np.diag((D + c) * dt), P + V - c * (qd_c + dt * qdd_c))
        tau = tau_id + P + V - D * dt * e
        limit = self.limit[cols]
        tau = np.clip(tau, -limit, limit) - c * (qd_c + dt * (qdd_c + e))
        pb.setJointMotorControlArray(
            w.robot,
            [self.ids[i] for i in cols],
            pb.TORQUE_CONTROL,
            forces=tau.tolist(),
            physicsClientId=w.client,
        )

    def _payload_torques(self, q_dofs: Sequence[float]) -> np.ndarray:
        """Joint torques (file order) that hold the planned payload against gravity:
        ``J_p(q)^T (0, 0, m g)`` at each held object's origin."""
        tau = np.zeros(len(self.names))
        if not self.payload:
            return tau
        robot = self.world.model
        q = np.asarray([q_dofs[self.dof_of[j]] for j in self.ids])
        for link, p_LO, mass in self.payload:
            X_WL = frame_pose(robot, q, link)
            J = frame_jacobian(robot, q, link)  # at L's origin, world axes
            x, y, z = X_WL[:3, :3] @ p_LO  # r: from L's origin to the object's, world axes
            r_x = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
            J_p = J[:3] - r_x @ J[3:]  # v_p = v + omega x r = v - r x omega
            tau += J_p.T @ np.array([0.0, 0.0, mass * 9.81])
        return tau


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


def _planned_positions(
    robot: RobotModel, scene: Scene, Q: np.ndarray, names: Sequence[str]
) -> dict[str, np.ndarray]:
    """The planned ``p_WO`` (S, 3) of each named object in ``scene`` at each row of ``Q``
    (S, nq): held ones by forward kinematics of their link (one compiled batch), free ones
    where the scene has them."""
    out = {}
    for name in names:
        if name in scene.attached:
            a = scene.attachment(name)
            out[name] = (frame_poses_batch(robot, Q, a.link) @ a.X_LO)[:, :3, 3]
        elif name in scene.objects:
            out[name] = np.tile(scene.object(name).X_WO[:3, 3], (len(Q), 1))
    return out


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


class _Recorder:
    """Samples the movable objects' poses and the liquid's sphere centres at ``rate`` Hz on
    the plan's clock (``t`` s from the solution's start); ``rate`` 0 records nothing."""

    def __init__(self, world: _World, names: Sequence[str], rate: float) -> None:
        self.world, self.names = world, list(names)
        self.period = 1.0 / rate if rate > 0 else math.inf
        self.next = 0.0
        self.t: list[float] = []
        self.objects: dict[str, list[list[float]]] = {n: [] for n in self.names}
        self.liquid: dict[str, list[np.ndarray]] = {c: [] for c in world.liquid}

    def sample(self, t: float, *, force: bool = False) -> None:
        """Record now if the next sample time has come (``force``: a last sample, unless
        ``t`` was just recorded)."""
        if math.isinf(self.period):
            return
        if force:
            if self.t and self.t[-1] >= t - 1e-9:
                return
        elif t < self.next - 1e-9:
            return
        pb, cid = self.world.pb, self.world.client
        self.t.append(float(t))
        while self.next <= t + 1e-9:
            self.next += self.period
        for name in self.names:
            position, quat_xyzw = pb.getBasePositionAndOrientation(
                self.world.bodies[name], physicsClientId=cid
            )
            self.objects[name].append([*position, *quat_xyzw_to_wxyz(quat_xyzw).tolist()])
        for container in self.liquid:
            self.liquid[container].append(self.world.particle_positions(container))

    def result(self) -> PhysicsTrack | None:
        if math.isinf(self.period):
            return None
        T = len(self.t)
        return PhysicsTrack(
            t=np.asarray(self.t),
            objects={n: np.asarray(rows).reshape(T, 7) for n, rows in self.objects.items()},
            liquid={c: np.asarray(rows).reshape(T, -1, 3) for c, rows in self.liquid.items()},
        )


def _in_containers(world: _World, P_W: np.ndarray) -> np.ndarray:
    """Which points (N, 3) lie inside some container at its simulated pose."""
    inside = np.zeros(len(P_W), dtype=bool)
    for name, obj in world.objects.items():
        if _is_container(obj):
            X = world.pose(name) if obj.movable else obj.X_WO
            inside |= _inside(obj, X, P_W)
    return inside


def _inside(obj: WorldObject, X_WO: np.ndarray, P_W: np.ndarray) -> np.ndarray:
    """Which points (N, 3) lie within the object's outer shape at ``X_WO``."""
    P_O = (P_W - X_WO[:3, 3]) @ X_WO[:3, :3]
    shape = obj.shape
    if isinstance(shape, Cylinder):
        return (np.hypot(P_O[:, 0], P_O[:, 1]) <= shape.radius) & (
            np.abs(P_O[:, 2]) <= shape.length / 2.0
        )
    if isinstance(shape, Box):
        return np.asarray((np.abs(P_O) <= np.asarray(shape.size) / 2.0).all(axis=1))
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
    wall_start, cpu_start = time.perf_counter(), time.thread_time()
    try:
        report = _run(file, record.segments, robot, world, settings)
    finally:
        world.close()
    wall = time.perf_counter() - wall_start
    cpu = time.thread_time() - cpu_start
    return ReplayReport(
        source=str(path),
        solution=solution,
        solution_id=record.id,
        seed=seed,
        wall_seconds=wall,
        cpu_seconds=cpu,
        sim_speed=report["sim_seconds"] / wall if wall > 0 else math.inf,
        **report,
    )


def simulate_solutions(
    path: str | Path,
    *,
    seed: int = 0,
    settings: ReplaySettings | None = None,
    write: bool = True,
) -> list[ReplayReport]:
    """Replay every successful solution of the file at ``path`` (cheapest first) and, with
    ``write``, store each one's :class:`~stages.physics_record.PhysicsRecord` under its
    solution record's ``physics`` key (``stages.record.add_physics``). Returns the reports in
    the file's order; :func:`physics_order` ranks them."""
    count = len(read_solution_file(path).successes)
    reports = [
        replay_solution(path, solution=k, seed=seed, settings=settings) for k in range(count)
    ]
    if write and reports:
        add_physics(path, {r.solution_id: r.physics_record() for r in reports})
    return reports


def physics_order(reports: Sequence[ReplayReport], costs: Sequence[float]) -> list[int]:
    """Indices of ``reports`` ranked by physics: those that succeed first, then by cost
    (``costs[k]`` of report k), then by index."""
    return sorted(range(len(reports)), key=lambda k: (not reports[k].success, costs[k], k))


def _run(
    file: SolutionFile,
    segments: Sequence[Segment],
    robot: RobotModel,
    world: _World,
    settings: ReplaySettings,
) -> dict[str, Any]:
    pb, cid, dt = world.pb, world.client, settings.time_step
    drive = _Drive(world, file)
    movable = [o.name for o in file.initial_scene if o.movable]
    steps = 0
    sim_time = 0.0
    segment_reports: list[SegmentReport] = []
    last_q = np.asarray(file.initial_q, dtype=float)
    last_scene = file.initial_scene
    track = _Recorder(world, movable, settings.track_rate)
    # The track runs on the plan's clock (where the viewer plays the plan): each segment
    # starts at its planned start time, however many whole steps the replay took before it.
    plan_start = np.concatenate([[0.0], np.cumsum([s.duration for s in segments])])
    spill: dict[str, int | None] = {source: None for source in world.liquid}

    def measure(planned: Mapping[str, np.ndarray], j: int, drift: dict[str, float]) -> None:
        for name, P in planned.items():
            d = float(np.linalg.norm(world.position(name) - P[j]))
            drift[name] = max(drift.get(name, 0.0), d)

    def check_spill(k: int) -> None:
        for source, first in spill.items():
            if first is None and not _in_containers(world, world.particle_positions(source)).all():
                spill[source] = k

    track.sample(0.0)
    for k, seg in enumerate(segments):
        if seg.start is None or seg.end is None:
            raise InputError(
                f"{file.source}: segment {k} ({seg.stage_name!r}) of the solution has no start "
                "or end state to replay"
            )
        scene = file.scene_of(seg.start)
        q_start = file.state(seg.start).q.copy()
        drift: dict[str, float] = {}
        traj = seg.trajectory
        start_time = sim_time
        kind = None
        if seg.kind == "trajectory" and traj is not None and traj.duration > 0.0:
            controller = seg.controller or default_controller(seg, world.ee)
            kind = controller.type
            drive.start_segment(seg, controller, scene)
            n = max(1, math.ceil(traj.duration / dt - 1e-9))
            times = np.minimum(np.arange(1, n + 1) * dt, traj.duration)
            Q, V, A = traj.sample(times)
            cols = [robot.joint_index(name) for name in traj.joint_names]
            # the planned positions at the steps where the drift is measured, in one batch
            at = [i for i in range(n) if i % settings.sample_every == 0 or i == n - 1]
            Q_plan = np.tile(q_start, (len(at), 1))
            Q_plan[:, cols] = Q[at]
            planned = _planned_positions(robot, scene, Q_plan, movable)
            j = 0
            for i in range(n):
                drive.follow(cols, Q[i], V[i], A[i], float(times[i]))
                drive.apply()
                pb.stepSimulation(physicsClientId=cid)
                steps += 1
                sim_time += dt
                track.sample(plan_start[k] + times[i])
                if j < len(at) and i == at[j]:
                    measure(planned, j, drift)
                    j += 1
            drive.settle()
            last_q = Q_plan[-1]
        else:
            last_q = file.state(seg.end).q.copy()
            measure(
                _planned_positions(robot, file.scene_of(seg.end), last_q[None], movable), 0, drift
            )
        check_spill(k)
        last_scene = file.scene_of(seg.end)
        segment_reports.append(
            SegmentReport(
                index=k,
                stage_name=seg.stage_name,
                kind=seg.kind,
                start_time=round(start_time, 6),
                duration=round(sim_time - start_time, 6),
                max_drift={n: round(d, 6) for n, d in drift.items()},
                controller=kind,
            )
        )

    # Hold the last command so objects settle.
    settle_drift: dict[str, float] = {}
    start_time = sim_time
    n_settle = math.ceil(settings.settle / dt)
    settled = _planned_positions(robot, last_scene, last_q[None], movable)
    for i in range(n_settle):
        drive.apply()
        pb.stepSimulation(physicsClientId=cid)
        steps += 1
        sim_time += dt
        track.sample(plan_start[-1] + (i + 1) * dt)
        if i % settings.sample_every == 0 or i == n_settle - 1:
            measure(settled, 0, settle_drift)
    track.sample(plan_start[-1] + n_settle * dt, force=True)
    check_spill(len(segments))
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
        first_spill = spill[source]
        spill_stage = (
            None
            if first_spill is None
            else ("settle" if first_spill == len(segments) else segments[first_spill].stage_name)
        )
        liquids.append(
            LiquidReport(
                source=source,
                particles=len(ids),
                radius=radius,
                fractions=fractions,
                target=target,
                in_target=in_target,
                first_spill_segment=first_spill,
                first_spill_stage=spill_stage,
            )
        )
        if in_target is not None and in_target < settings.liquid_required:
            where = (
                f"; first outside every container after segment {first_spill} ({spill_stage!r})"
                if first_spill is not None
                else ""
            )
            reasons.append(
                f"liquid of {source}: {in_target:.0%} in {target} (needs "
                f"{settings.liquid_required:.0%}); "
                + ", ".join(f"{k} {v:.0%}" for k, v in fractions.items() if v > 0)
                + where
            )
    return {
        "track": track.result(),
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
                f"segment {seg.index:>2} {seg.stage_name!r:<26} ({seg.controller or '-'}) "
                f"t={seg.start_time:6.2f} s  drift: {text}"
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
    """``tamp simulate FILE [--solution K] [--seed S] [--gui] [--write] [--json]``; exit 0 on
    success. ``--write`` stores the result (verdict, reasons, the track of simulated poses)
    under the solution record's ``physics`` key in FILE."""
    parser = argparse.ArgumentParser(
        prog="tamp simulate", description="Replay a solution file in pybullet physics."
    )
    parser.add_argument("file", help="a solution file (tamp-solution/1)")
    parser.add_argument("--solution", type=int, default=0, help="successful solution (0: best)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the liquid's packing jitter")
    parser.add_argument("--gui", action="store_true", help="show pybullet's GUI")
    parser.add_argument(
        "--write", action="store_true", help="store the result in FILE (the solution's physics)"
    )
    parser.add_argument("--json", action="store_true", help="end with the report as JSON")
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    settings = ReplaySettings()
    report = replay_solution(
        args.file, solution=args.solution, seed=args.seed, gui=args.gui, settings=settings
    )
    _print_report(report, settings.drift_limit)
    if args.write:
        add_physics(args.file, {report.solution_id: report.physics_record()})
        print(f"stored the replay in {args.file} (solution {args.solution}'s physics)")
    if args.json:
        print(json.dumps(report.to_dict()))
    return 0 if report.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
