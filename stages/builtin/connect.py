"""Connect: plan between the end of the stage before and the start of the stage after."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import (
    declare_robot_properties,
    resolve_group,
    resolve_robot,
    robot_state_of,
)
from stages.connector import Connector, default_compatibility
from stages.controller import Controller
from stages.interface import InterfaceState
from stages.solution import SubTrajectory
from stages.solvers import JointGoal, SamplingPlanner, Solver
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError
from tamp.motion.trajectory import concatenate_trajectories

__all__ = ["Connect"]


class Connect(Connector):
    """A connector that plans from each state of the stage before to each compatible state of
    the stage after.

    ``planners`` is a sequence of ``(group, solver)`` pairs, planned one after the other: each
    group moves to its joint values in the later state while the others hold (e.g.
    ``[("arm", SamplingPlanner()), ("hand", JointInterpolationPlanner())]``); the solution is
    one trajectory of all their joints. A single ``solver`` with ``group`` (default: the end
    effector's arm) is the common case; the default solver is a
    :class:`~stages.solvers.SamplingPlanner`.

    Two states are compatible when their scenes are (the same objects where they were, the
    same attachments and allowed collisions; the reason otherwise, see
    :func:`~stages.connector.default_compatibility`) and every joint that no group plans for
    has the same value in both (within ``joint_tolerance`` rad: "joint panda_finger_joint1
    differs (0.04 vs 0.035) and no group plans it"). Cost: the duration (s).
    """

    plans_motion = True  # its solver calls go through plan_motion (workers run them)

    def motion_robot(self) -> RobotModel | None:
        """The robot it plans for (set when planning starts)."""
        return getattr(self, "_robot", None)

    def __init__(
        self,
        name: str,
        solver: Solver | None = None,
        *,
        group: str | None = None,
        planners: Sequence[tuple[str, Solver]] | None = None,
        joint_tolerance: float = 1e-4,
        robot: RobotModel | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, compatibility=self._compatibility_of, **options)
        if planners is not None and (solver is not None or group is not None):
            raise InputError(f"Connect {name!r}: give planners, or a solver and a group")
        pairs: list[tuple[str | None, Solver]] = []
        if planners is not None:
            for item in planners:
                if (
                    not isinstance(item, tuple | list)
                    or len(item) != 2
                    or not isinstance(item[0], str)
                    or not isinstance(item[1], Solver)
                ):
                    raise InputError(
                        f"Connect {name!r}: planners must be (group, solver) pairs, got {item!r}"
                    )
                pairs.append((item[0], item[1]))
            if not pairs:
                raise InputError(f"Connect {name!r}: planners is empty")
        else:
            pairs.append((group, SamplingPlanner() if solver is None else solver))
        if not isinstance(joint_tolerance, int | float) or not joint_tolerance > 0:
            raise InputError(f"joint_tolerance must be positive (rad), got {joint_tolerance!r}")
        self.planners = pairs
        self.joint_tolerance = float(joint_tolerance)
        p = self.properties
        declare_robot_properties(p, eef=True, group=True)
        p.declare(
            "planners",
            type=(tuple, list),
            default=tuple((g or "(arm)", repr(s)) for g, s in pairs),
            description="(group, solver) planned in sequence",
        )
        if robot is not None:
            p["robot"] = robot
        self._groups: list[tuple[str, Solver]] = []
        self._planned = np.zeros(0, dtype=bool)

    def init(self) -> None:
        robot = self._robot = resolve_robot(self)
        groups = []
        for group, solver in self.planners:
            name = resolve_group(self, robot) if group is None else group
            robot.group_indices(name)  # raises for an unknown group
            solver.validate(robot)
            groups.append((name, solver))
        self._groups = groups
        planned = np.zeros(robot.nq, dtype=bool)
        for name, _ in groups:
            planned[robot.group_indices(name)] = True
        self._planned = planned

    def _compatibility_of(self, a: Any, b: Any) -> str | None:
        reason = default_compatibility(a, b)
        if reason is not None:
            return reason
        robot = self._robot
        qa, qb = np.asarray(a.q, dtype=float), np.asarray(b.q, dtype=float)
        for i in np.flatnonzero(~self._planned):
            if abs(qa[i] - qb[i]) > self.joint_tolerance:
                return (
                    f"joint {robot.joint_names[i]} differs ({qa[i]:.4g} vs {qb[i]:.4g}) and no "
                    "group plans it"
                )
        return None

    def compute(self, start: InterfaceState[Any], end: InterfaceState[Any]) -> None:
        robot = self._robot
        a = robot_state_of(self, start.state)
        b = robot_state_of(self, end.state)
        state = a
        parts = []
        comments = []
        for group, solver in self._groups:
            idx = robot.group_indices(group)
            target = np.asarray(state.q, dtype=float).copy()
            target[idx] = np.asarray(b.q, dtype=float)[idx]
            if np.abs(target - state.q).max() <= 1e-12:
                continue  # this group is already there
            result = self.plan_motion(solver, state, JointGoal(target), group=group, robot=robot)
            if result.trajectory is not None:
                parts.append(result.trajectory)
            if not result:
                partial = None
                if parts:
                    partial = concatenate_trajectories(parts, robot.joint_names, a.q)
                self.connect(
                    start,
                    end,
                    SubTrajectory(
                        partial,
                        cost=math.inf,
                        comment=f"{group}: {result.message}",
                    ),
                )
                return
            gap = float(np.abs(result.end_q - target).max())
            if gap > self.joint_tolerance:
                self.connect(
                    start,
                    end,
                    SubTrajectory.failure(
                        f"{group}: the motion ends {gap:.3g} rad from the goal state"
                    ),
                )
                return
            comments.append(f"{group}: {result.message}")
            state = state.with_q(target)
        if parts:
            traj = concatenate_trajectories(parts, robot.joint_names, a.q)
            self.connect(
                start,
                end,
                SubTrajectory(
                    traj,
                    cost=traj.duration,
                    comment="; ".join(comments),
                    controller=Controller.position(),  # free space: track the path stiffly
                ),
            )
        else:
            self.connect(start, end, SubTrajectory(cost=0.0, comment="already there"))
