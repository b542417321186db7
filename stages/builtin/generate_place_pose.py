"""GeneratePlacePose: poses that put a held object on a support surface."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import forward_properties, frame_marker, robot_state_of
from stages.compute import MonitoringGenerator
from stages.interface import InterfaceState
from stages.properties import Source
from stages.solution import Solution, SubTrajectory
from stages.stage import Stage
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Shape, Sphere
from tamp.core.transforms import as_pose, rotation_about
from tamp.errors import InputError

__all__ = ["GeneratePlacePose", "lowest_offset", "over_support", "support_top"]


def lowest_offset(shape: Shape, R_WO: np.ndarray) -> float:
    """How far (m) the lowest point of ``shape`` lies below its frame's origin when the shape
    is turned by ``R_WO`` (world z up)."""
    R = np.asarray(R_WO, dtype=float)
    if isinstance(shape, Box):
        return float(np.abs(R[2, :]) @ (np.asarray(shape.size) / 2.0))
    if isinstance(shape, Cylinder):
        a = abs(float(R[2, 2]))
        return a * shape.length / 2.0 + shape.radius * math.sqrt(max(0.0, 1.0 - a * a))
    if isinstance(shape, Sphere):
        return float(shape.radius)
    if isinstance(shape, Mesh):
        v = shape.vertices() * np.asarray(shape.scale)
        return float((-(v @ R.T)[:, 2]).max())
    raise InputError(f"cannot place a {type(shape).__name__}")


def support_top(obj: WorldObject) -> float:
    """Height (m, world z) of the highest point of a support object."""
    R = obj.X_WO[:3, :3]
    flipped = np.diag([1.0, 1.0, -1.0]) @ R  # the highest point: the lowest, world z flipped
    return float(obj.X_WO[2, 3] + lowest_offset(obj.shape, flipped))


def over_support(obj: WorldObject, p_W: np.ndarray) -> bool:
    """Whether the vertical through ``p_W`` meets the support's footprint (box or cylinder
    about its z axis; other shapes: its bounding radius)."""
    p_S = obj.X_WO[:3, :3].T @ (p_W - obj.X_WO[:3, 3])
    shape = obj.shape
    if isinstance(shape, Box):
        return bool(abs(p_S[0]) <= shape.size[0] / 2 and abs(p_S[1]) <= shape.size[1] / 2)
    if isinstance(shape, Cylinder):
        return bool(math.hypot(p_S[0], p_S[1]) <= shape.radius)
    return bool(math.hypot(p_S[0], p_S[1]) <= shape.bounding_radius())


class GeneratePlacePose(MonitoringGenerator):
    """Target poses for the held ``object`` that set it on ``support`` (MTC's
    GeneratePlacePose), for every solution of the ``monitored`` stage (usually the pick).

    Where: ``pose`` (a 4x4 world pose of the object; its rotation is the object's orientation,
    e.g. the identity for a bottle standing as its frame says), or ``region`` (``(x_min,
    x_max, y_min, y_max)``, m, world) with ``samples`` positions drawn from the stage's random
    generator and the rotation of ``pose`` if given (else upright). With ``support`` (a world
    object's name) the height is computed: the object's lowest point ``clearance`` (m, default
    1 mm, just above the 0.1 mm contact tolerance of the motion checks) above the support's top,
    and a position whose vertical misses the support is skipped (a failure when none is left).
    Without ``pose`` and ``region`` the object goes over the support's centre as it is in the
    monitored state (stacking on an object that moved). Each position is tried at
    ``z_rotations`` yaws about the world z axis through the object, spread over ``yaw_range``
    (``(min, max)`` rad, the middles of equal parts) if given, else over a full turn (default
    by shape: 8 for cylinders and spheres, 4 for square boxes, 2 for other boxes, 1
    for meshes).

    Each pose spawns the monitored end state with the properties ``target_pose`` (the object's
    world pose), ``ik_frame`` (the object's name, so :class:`~stages.builtin.ComputeIK` places
    the hand that holds it) and ``object``, plus the ``forwarded_properties`` of that state
    (such as ``grasp``). Cost 0. An object that is not held is a failure.
    """

    def __init__(
        self,
        name: str,
        monitored: Stage | None = None,
        *,
        object: str | None = None,
        support: str | None = None,
        pose: np.ndarray | None = None,
        region: Sequence[float] | None = None,
        samples: int = 4,
        z_rotations: int | None = None,
        clearance: float = 0.001,
        yaw_range: Sequence[float] | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, monitored, **options)
        p = self.properties
        p.declare("object", type=str, init_from=Source.PARENT, description="held object")
        p.declare("support", type=str, init_from=Source.PARENT, description="support object")
        p.declare("pose", type=np.ndarray, description="object pose X_WO (4x4, m)")
        p.declare("region", type=(tuple, list), description="(x_min, x_max, y_min, y_max), m")
        p.declare("samples", type=int, default=4, description="positions drawn in the region")
        p.declare("z_rotations", type=int, description="yaws tried per position")
        p.declare("clearance", type=float, default=0.001, description="gap above the support, m")
        p.declare("yaw_range", type=(tuple, list), description="(min, max) yaw about world z, rad")
        if object is not None:
            p["object"] = object
        if support is not None:
            p["support"] = support
        if pose is not None:
            p["pose"] = as_pose(pose, f"pose of stage {name!r}")
        if region is not None:
            p["region"] = tuple(float(v) for v in region)
        p["samples"] = samples
        if z_rotations is not None:
            p["z_rotations"] = z_rotations
        p["clearance"] = float(clearance)
        if yaw_range is not None:
            p["yaw_range"] = tuple(float(v) for v in yaw_range)
        self._queue: deque[Solution] = deque()

    def reset(self) -> None:
        super().reset()
        self._queue = deque()

    def init(self) -> None:
        p = self.properties
        if p.get("object") is None:
            raise InputError("no object is set (the name of the held object)")
        pose, region = p.get("pose"), p.get("region")
        if pose is None and region is None and p.get("support") is None:
            raise InputError("set a pose, a region or a support to place the object at")
        yaw_range = p.get("yaw_range")
        if yaw_range is not None:
            y = np.asarray(yaw_range, dtype=float)
            if y.shape != (2,) or not np.isfinite(y).all() or y[0] > y[1]:
                raise InputError(f"yaw_range must be (min, max) rad, got {yaw_range!r}")
        if pose is not None:
            as_pose(pose, f"pose of stage {self.path!r}")
        if region is not None:
            r = np.asarray(region, dtype=float)
            if r.shape != (4,) or not np.isfinite(r).all() or r[0] > r[1] or r[2] > r[3]:
                raise InputError(f"region must be (x_min, x_max, y_min, y_max), got {region!r}")
            if p["samples"] < 1:
                raise InputError(f"samples must be >= 1, got {p['samples']}")
        if p.get("z_rotations") is not None and p["z_rotations"] < 1:
            raise InputError(f"z_rotations must be >= 1, got {p['z_rotations']}")
        if not p["clearance"] >= 0:
            raise InputError(f"clearance must be >= 0 m, got {p['clearance']}")

    def on_monitored_solution(self, solution: Solution) -> None:
        self._queue.append(solution)

    def can_compute(self) -> bool:
        return bool(self._queue)

    def _yaws(self, shape: Shape) -> int:
        n = self.properties.get("z_rotations")
        if n is not None:
            return int(n)
        if isinstance(shape, Cylinder | Sphere):
            return 8
        if isinstance(shape, Box):
            return 4 if abs(shape.size[0] - shape.size[1]) < 1e-6 else 2
        return 1

    def _positions(self, scene: Scene) -> np.ndarray:
        p = self.properties
        if p.get("region") is None and p.get("pose") is None:
            return scene.object(p["support"]).X_WO[None, :3, 3].copy()  # over its centre
        if p.get("region") is None:
            return np.asarray(p["pose"], dtype=float)[None, :3, 3].copy()
        x0, x1, y0, y1 = (float(v) for v in p["region"])
        n = int(p["samples"])
        xy = np.column_stack([self.rng.uniform(x0, x1, n), self.rng.uniform(y0, y1, n)])
        z = float(np.asarray(p["pose"])[2, 3]) if p.get("pose") is not None else 0.0
        return np.column_stack([xy, np.full(n, z)])

    def compute(self) -> None:
        if not self._queue:
            return
        source = self._queue.popleft().end
        assert source is not None
        state = robot_state_of(self, source.state)
        p = self.properties
        name = p["object"]
        scene: Scene = state.scene
        if name not in scene.attached:
            self._fail(state, source, f"object {name!r} is not held (attach it first)")
            return
        shape = scene.attachment(name).shape
        R_nominal = np.eye(3) if p.get("pose") is None else np.asarray(p["pose"])[:3, :3]
        support = p.get("support")
        top = None
        if support is not None:
            if support not in scene.objects:
                self._fail(state, source, f"support {support!r} is not in the scene")
                return
            top = support_top(scene.object(support))
        spawned = 0
        skipped = []
        n_yaw = self._yaws(shape)
        for position in self._positions(scene):
            if support is not None and not over_support(scene.object(support), position):
                skipped.append(f"({position[0]:.3f}, {position[1]:.3f})")
                continue
            for k in range(n_yaw):
                if p.get("yaw_range") is None:
                    yaw = 2.0 * math.pi * k / n_yaw
                else:
                    lo, hi = (float(v) for v in p["yaw_range"])
                    yaw = lo + (hi - lo) * (k + 0.5) / n_yaw
                R = rotation_about((0.0, 0.0, 1.0), yaw) @ R_nominal
                X = np.eye(4)
                X[:3, :3] = R
                X[:3, 3] = position
                if top is not None:
                    X[2, 3] = top + lowest_offset(shape, R) + p["clearance"]
                new = InterfaceState(state)
                forward_properties(self, source.properties, new.properties)
                new.properties.update(target_pose=X, ik_frame=name, object=name)
                comment = (
                    f"place at ({X[0, 3]:.3f}, {X[1, 3]:.3f}, {X[2, 3]:.3f}), "
                    f"yaw {math.degrees(yaw):.0f} deg"
                )
                marker = frame_marker(f"{self.name} {spawned}", X)
                self.spawn(new, SubTrajectory(cost=0.0, comment=comment, markers=[marker]))
                spawned += 1
        if not spawned:
            self._fail(
                state,
                source,
                f"no place position is over support {support!r}: {', '.join(skipped)}",
            )

    def _fail(self, state: Any, source: InterfaceState[Any], comment: str) -> None:
        new = InterfaceState(state)
        forward_properties(self, source.properties, new.properties)
        self.spawn(new, SubTrajectory.failure(comment))
