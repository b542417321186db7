"""Pour: tilt a held container about an axis through a point above a target container, hold,
and turn back."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import (
    arrow_marker,
    declare_robot_properties,
    point_marker,
    resolve_eef,
    resolve_group,
    resolve_robot,
    robot_state_of,
    unit_vector,
)
from stages.builtin.generate_place_pose import support_top
from stages.compute import Propagator
from stages.controller import Controller
from stages.flags import Direction
from stages.interface import InterfaceState
from stages.properties import Source
from stages.solution import SubTrajectory
from stages.solvers import (
    CartesianPlanner,
    WaypointsGoal,
    concatenate_trajectories,
    hold_trajectory,
    reverse_trajectory,
)
from tamp.core.kinematics import frame_pose
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.core.transforms import rotations_about
from tamp.errors import InputError

__all__ = ["Pour", "pour_axis"]


def pour_axis(p_WHeld: np.ndarray, p_WTarget: np.ndarray) -> np.ndarray:
    """The horizontal axis about which a positive rotation tips the held container's top (its
    z axis) towards the target: ``z x u``, ``u`` the horizontal direction from the held
    container to the target; world ``y`` when the two are vertically aligned."""
    u = np.asarray(p_WTarget, dtype=float) - np.asarray(p_WHeld, dtype=float)
    u[2] = 0.0
    n = float(np.linalg.norm(u))
    if n < 1e-6:
        return np.array([0.0, 1.0, 0.0])
    return np.cross([0.0, 0.0, 1.0], u / n)


class Pour(Propagator):
    """Tilts the held ``object`` by ``tilt`` rad about a horizontal axis through a point above
    the ``target`` container, holds it there for ``hold`` s, and turns it back (a Cartesian
    rotation of the tool frame with a :class:`~stages.solvers.CartesianPlanner`, on waypoints
    every ``step`` rad along the arc). Propagates either way: the motion ends where it starts.

    The point is ``point`` (m, world) if given, else ``height`` m above the middle of the
    target's top. The axis is ``axis_W`` if given, else horizontal and across the line from
    the held object to the target, turned so the container's top tips towards the target
    (:func:`pour_axis`). The robot should already hold the container near that point (with a
    MoveTo or Connect before): every point fixed to the hand at the pivot stays there.

    The tilt is collision-checked like any motion; a tilt that stops early is a failure with
    the part achieved ("tilt stopped after 40 of 100 deg: ... collision bottle - glass ...").
    The end state carries the property ``poured_into`` (the target's name). Cost: the
    duration (s).
    """

    plans_motion = True  # its solver calls go through plan_motion (workers run them)

    def motion_robot(self) -> RobotModel | None:
        """The robot it plans for (set when planning starts)."""
        return getattr(self, "_robot", None)

    def __init__(
        self,
        name: str,
        *,
        object: str | None = None,
        target: str | None = None,
        tilt: float = math.radians(100.0),
        hold: float = 1.0,
        height: float = 0.1,
        point: Sequence[float] | None = None,
        axis_W: Sequence[float] | None = None,
        step: float = math.radians(5.0),
        solver: CartesianPlanner | None = None,
        robot: RobotModel | None = None,
        direction: Direction | str = Direction.EITHER,
        **options: Any,
    ) -> None:
        super().__init__(name, direction=direction, **options)
        p = self.properties
        declare_robot_properties(p, eef=True, group=True)
        p.declare(
            "object", type=str, init_from=Source.PARENT | Source.INTERFACE, description="held"
        )
        p.declare("target", type=str, init_from=Source.PARENT, description="target container")
        p.declare("tilt", type=float, default=tilt, description="tilt angle (rad)")
        p.declare("hold", type=float, default=hold, description="time held tilted (s)")
        p.declare("height", type=float, default=height, description="pivot above target top (m)")
        p.declare("point", type=(tuple, list), description="pivot point (m, world)")
        p.declare("axis_W", type=(tuple, list), description="tilt axis (world)")
        p.declare("step", type=float, default=step, description="arc step (rad)")
        self.solver = CartesianPlanner() if solver is None else solver
        if not isinstance(self.solver, CartesianPlanner):
            raise InputError(f"Pour {name!r} needs a CartesianPlanner")
        if object is not None:
            p["object"] = object
        if target is not None:
            p["target"] = target
        if point is not None:
            p["point"] = tuple(float(v) for v in point)
        if axis_W is not None:
            p["axis_W"] = tuple(unit_vector(axis_W, "axis_W"))
        if robot is not None:
            p["robot"] = robot

    def init(self) -> None:
        self._robot = resolve_robot(self)
        p = self.properties
        for what in ("object", "target"):
            if p.get(what) is None:
                raise InputError(f"no {what} is set")
        if not 0 < p["tilt"] <= math.pi:
            raise InputError(f"tilt must be in (0, pi] rad, got {p['tilt']}")
        if not p["hold"] >= 0:
            raise InputError(f"hold must be >= 0 s, got {p['hold']}")
        if not p["step"] > 0:
            raise InputError(f"step must be > 0 rad, got {p['step']}")
        if p.get("point") is not None and len(p["point"]) != 3:
            raise InputError(f"point must be 3 numbers (m), got {p['point']!r}")

    def compute_forward(self, start: InterfaceState[Any]) -> None:
        self._pour(start, forward=True)

    def compute_backward(self, end: InterfaceState[Any]) -> None:
        self._pour(end, forward=False)

    def _pour(self, source: InterfaceState[Any], *, forward: bool) -> None:
        state = robot_state_of(self, source.state)
        try:
            sol = self._motion(state)
        except InputError as error:
            sol = SubTrajectory.failure(str(error))
        new = InterfaceState(state)
        if not sol.is_failure:
            new.properties["poured_into"] = self.properties["target"]
        if forward:
            self.send_forward(source, new, sol)
        else:
            self.send_backward(new, source, sol)

    def _motion(self, state: RobotState) -> SubTrajectory:
        robot = self._robot
        p = self.properties
        scene = state.scene
        held, target = p["object"], p["target"]
        if held not in scene.attached:
            raise InputError(f"object {held!r} is not held")
        if target not in scene.objects:
            raise InputError(
                f"target {target!r} is not in the scene; objects: {', '.join(scene.objects)}"
            )
        tool = resolve_eef(self, robot).tool_frame.name
        group = resolve_group(self, robot)
        target_obj = scene.object(target)
        if p.get("point") is not None:
            P = np.asarray(p["point"], dtype=float)
        else:
            P = target_obj.X_WO[:3, 3].copy()
            P[2] = support_top(target_obj) + float(p["height"])
        a = scene.attachment(held)
        p_WHeld = (frame_pose(robot, state.q, a.link) @ a.X_LO)[:3, 3]
        axis = (
            np.asarray(p["axis_W"], dtype=float)
            if p.get("axis_W") is not None
            else pour_axis(p_WHeld, target_obj.X_WO[:3, 3])
        )
        tilt = float(p["tilt"])
        n = max(1, math.ceil(tilt / float(p["step"]) - 1e-9))
        X_WT0 = frame_pose(robot, state.q, tool)
        # the tool's poses along the arc: rotated by tilt k / n about the axis through P
        R = rotations_about(axis, tilt * np.arange(1, n + 1) / n)  # (n, 3, 3)
        poses = np.zeros((n, 4, 4))
        poses[:, :3, :3] = R @ X_WT0[:3, :3]
        poses[:, :3, 3] = P + R @ (X_WT0[:3, 3] - P)
        poses[:, 3, 3] = 1.0
        markers = [
            point_marker(f"{self.name} pivot", P),
            arrow_marker(f"{self.name} axis", P - 0.05 * axis, P + 0.05 * axis),
        ]
        result = self.plan_motion(
            self.solver, state, WaypointsGoal(poses, tool), group=group, robot=robot
        )
        if not result:
            done = math.degrees(tilt * result.fraction)
            return SubTrajectory(
                result.trajectory,
                cost=math.inf,
                comment=f"tilt stopped after {done:.0f} of {math.degrees(tilt):.0f} deg: "
                f"{result.message}",
                markers=markers,
            )
        tilted = result.trajectory
        assert tilted is not None
        parts = [tilted]
        if p["hold"] > 0:
            parts.append(hold_trajectory(tilted.joint_names, tilted.positions[-1], p["hold"]))
        parts.append(reverse_trajectory(tilted))
        traj = concatenate_trajectories(parts, robot.joint_names, state.q)
        comment = f"tilted {math.degrees(tilt):.0f} deg over {target}, held {p['hold']:g} s"
        return SubTrajectory(
            traj,
            cost=traj.duration,
            comment=comment,
            markers=markers,
            controller=Controller.position(),  # the tilt follows the planned pivot
        )
