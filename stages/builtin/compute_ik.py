"""ComputeIK: a wrapper that turns the target poses its child generates into robot states."""

from __future__ import annotations

import itertools
import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.builtin._common import (
    declare_robot_properties,
    forward_properties,
    frame_marker,
    ik_pose_goal,
    pair_of,
    resolve_eef,
    resolve_group,
    resolve_robot,
    robot_state_of,
)
from stages.interface import InterfaceState
from stages.properties import PropertyMap, Source
from stages.solution import Solution, SubTrajectory
from stages.solvers.base import checked_ik
from stages.stage import Stage
from stages.wrappers import Wrapper
from tamp.core.collision import checker_for
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.errors import InputError

__all__ = ["ComputeIK"]


@dataclass(frozen=True)
class IKOutcome:
    """What an IK job gives back: the solutions (full joint vectors, best first), and when
    there is none, why (``reason``) and, when every solution found collided, those solutions
    found again without the collision check (``collided``, to name the pairs)."""

    solutions: tuple[np.ndarray, ...]
    reason: str = ""
    collided: tuple[np.ndarray, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.solutions)


@dataclass(frozen=True)
class IKSolve:
    """:func:`~tamp.core.kinematics.solve_ik` for a :class:`~stages.solvers.PoseGoal` as a
    stage job (:meth:`stages.stage.Stage.plan_motion`, the solver interface): a value, so that
    a worker process can run it, and its random draws come from the job's generator, seeded
    from the stage's inputs, so the same target gives the same solutions wherever it runs.
    ``check`` turns the collision check of the solutions on; ``time_cap`` (s) bounds the call
    below its budget (at least 0.05 s of it)."""

    max_solutions: int
    min_distance: float
    time_cap: float
    check: bool = True

    def plan(
        self, state: RobotState, goal: Any, *, group: str, checker: Any, budget: float, rng: Any
    ) -> IKOutcome:
        time_limit = self.time_cap if math.isinf(budget) else max(0.05, min(self.time_cap, budget))
        ik, collided = checked_ik(
            checker.robot, goal, np.asarray(state.q, dtype=float), group,
            checker if self.check else None, rng, max_solutions=self.max_solutions,
            min_distance=self.min_distance, time_limit=time_limit,
        )  # fmt: skip
        if ik:
            return IKOutcome(tuple(s.q for s in ik.solutions))
        return IKOutcome((), ik.reason, tuple(collided or ()))

    def failure(self, why: str) -> IKOutcome:
        """The outcome of a job that could not run (it raised in a worker, or the worker died)."""
        return IKOutcome((), why)


class ComputeIK(Wrapper):
    """Wraps a generator whose states carry a target pose; spawns collision-free IK solutions
    for it (MTC's ComputeIK). To the stages around it, it is a generator.

    Properties, read from each child state (``Source.INTERFACE``) unless set by hand:

    - ``target_pose``: 4x4 world pose ``X_WI`` (m) of the IK frame;
    - ``ik_frame``: what goes there: a robot frame (default: the end effector's tool frame),
      an attached object's name (its link is placed so that the object is at the target), or
      ``(name, X_FI)`` for an offset frame.

    Options: ``max_ik_solutions`` (distinct solutions per target), ``min_solution_distance``
    (rad, Euclidean over the group's joints, between them), ``ignore_collisions``,
    ``ik_timeout`` (s per target, default 1),
    ``group`` (default: the end effector's arm), ``default_pose`` (a named pose) with
    ``joint_distance_cost`` (cost per rad of joint distance to it, default 0), and
    ``forwarded_properties`` (copied from the child's state to every IK state: this is how a
    grasp travels on). The IK state keeps the child state's other joints (e.g. the pre-grasp
    opening of the fingers); its cost is the child solution's plus the joint-distance term.

    A target without a collision-free solution is a failure of this stage with the reason:
    ``no IK solution: ... out of reach`` or ``eef in collision: panda_leftfinger - table (all 4
    IK solutions)`` when every solution collides at the end effector (or the held object), or
    ``all 4 IK solutions in collision: panda_link5 - wall`` otherwise.

    Each target's IK is a stage job (:class:`IKSolve` through :meth:`plan_motion`): its random
    draws are seeded from the task's seed, this stage and the target with its start state,
    not from the order of the calls, and with ``Task.plan(workers=N)`` the targets waiting in
    this stage's queue (a grasp generator spawns several at once) are solved ahead in the
    worker processes.
    """

    kind = "compute_ik"
    plans_motion = True  # its IK goes through plan_motion (workers run it)

    def __init__(
        self,
        name: str,
        child: Stage | None = None,
        *,
        max_ik_solutions: int = 1,
        min_solution_distance: float = 0.1,
        ignore_collisions: bool = False,
        robot: RobotModel | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, child, **options)
        p = self.properties
        declare_robot_properties(p, eef=True, group=True)
        p.declare("max_ik_solutions", type=int, default=1, description="IK solutions per target")
        p.declare(
            "min_solution_distance",
            type=float,
            default=0.1,
            description="least joint distance between IK solutions (rad)",
        )
        p.declare("ignore_collisions", type=bool, default=False, description="skip the check")
        p.declare(
            "ik_timeout",
            type=float,
            default=1.0,
            description="most time spent on IK per target (s), less when time runs out",
        )
        p.declare("default_pose", type=str, description="named pose that defines the IK cost")
        p.declare(
            "joint_distance_cost",
            type=float,
            default=0.0,
            description="cost per rad of joint distance to default_pose (or the seed)",
        )
        p.declare(
            "target_pose",
            type=(np.ndarray, list, tuple),
            init_from=Source.INTERFACE,
            description="world pose X_WI of the IK frame (4x4, m)",
        )
        p.declare(
            "ik_frame",
            type=(str, tuple, list),
            init_from=Source.INTERFACE,
            description="frame or attached object placed at target_pose (default: tool frame)",
        )
        p["max_ik_solutions"] = max_ik_solutions
        p["min_solution_distance"] = float(min_solution_distance)
        p["ignore_collisions"] = ignore_collisions
        if robot is not None:
            p["robot"] = robot
        self._queue: deque[Solution] = deque()

    def reset(self) -> None:
        super().reset()
        self._queue = deque()

    def init(self) -> None:
        self._robot = resolve_robot(self)
        p = self.properties
        if p["max_ik_solutions"] < 1:
            raise InputError(f"max_ik_solutions must be >= 1, got {p['max_ik_solutions']}")
        if not p["ik_timeout"] > 0:
            raise InputError(f"ik_timeout must be > 0 s, got {p['ik_timeout']}")
        if not p["min_solution_distance"] >= 0:
            raise InputError(
                f"min_solution_distance must be >= 0 rad, got {p['min_solution_distance']}"
            )
        if p.get("default_pose") is not None:
            self._robot.named_pose(p["default_pose"])
        resolve_group(self, self._robot)

    def motion_robot(self) -> RobotModel | None:
        return getattr(self, "_robot", None)

    def waiting_inputs(self, n: int) -> list[Solution]:
        """The first ``n`` child solutions waiting for their IK, in the order :meth:`compute`
        takes them (the jobs the task's workers may start ahead; see stages.stage_jobs)."""
        return list(itertools.islice(self._queue, n))

    def compute_waiting(self, child_solution: Solution) -> None:
        """What :meth:`compute` does for the waiting ``child_solution`` (a look ahead)."""
        self._solve(child_solution)

    # ------------------------------------------------------------------ wrapper hooks
    def on_child_solution(self, solution: Solution) -> None:
        self._queue.append(solution)

    def can_compute(self) -> bool:
        return bool(self._queue) or self._children[0]._can_compute()

    def compute(self) -> None:
        if self._children[0]._can_compute():
            self.compute_child()
        if self._queue:
            self._solve(self._queue.popleft())

    # ------------------------------------------------------------------ IK
    def spawn(self, state: InterfaceState[Any], solution: SubTrajectory) -> None:
        """Announce an IK state (both ends of a solution without motion), as a generator."""
        start = InterfaceState(state.state, state.properties)
        self._spawn(start, state, solution)

    def _solve(self, child_solution: Solution) -> None:
        source = child_solution.end
        assert source is not None
        p = self.properties
        PropertyMap.init_from_interface(p.interface_props(), source.properties)
        robot = self._robot
        base = robot_state_of(self, source.state)
        try:
            target = p.get("target_pose")
            if target is None:
                raise InputError("the child's state has no target_pose")
            default = resolve_eef(self, robot).tool_frame.name
            goal = ik_pose_goal(robot, base, p.get("ik_frame"), target, default=default)
            group = resolve_group(self, robot)
        except InputError as error:
            self._fail(base, source, str(error), [])
            return
        markers = [frame_marker(f"{self.name} target", np.asarray(target, dtype=float))]
        solver = IKSolve(
            int(p["max_ik_solutions"]),
            float(p["min_solution_distance"]),
            float(p["ik_timeout"]),
            not p["ignore_collisions"],
        )
        ik = self.plan_motion(solver, base, goal, group=group, robot=robot)
        if not ik and ik.collided:
            comment = self._collision_comment(checker_for(robot, base.scene), list(ik.collided))
            self._fail(base, source, comment, markers)
            return
        if not ik and solver.check and "collision" in ik.reason:
            self._fail(base, source, f"no collision-free IK solution: {ik.reason}", markers)
            return
        if not ik:
            self._fail(base, source, f"no IK solution: {ik.reason}", markers)
            return
        valid = list(ik.solutions)
        reference = self._reference(base, group)
        idx = robot.group_indices(group)
        weight = float(p["joint_distance_cost"])
        for q in valid:
            new = InterfaceState(base.with_q(q))
            forward_properties(self, source.properties, new.properties)
            cost = child_solution.cost + weight * float(np.linalg.norm((q - reference)[idx]))
            self.spawn(
                new, SubTrajectory(cost=cost, comment=child_solution.comment, markers=markers)
            )

    def _reference(self, base: RobotState, group: str) -> np.ndarray:
        name = self.properties.get("default_pose")
        return self._robot.named_pose(name) if name is not None else np.asarray(base.q)

    def _collision_comment(self, check, collided: list[np.ndarray]) -> str:
        robot = self._robot
        eef = set(resolve_eef(self, robot).links)
        pairs: list[str] = []
        at_eef = True
        for q in collided:
            text = pair_of(check, q)
            if text not in pairs:
                pairs.append(text)
            names = {n.strip() for n in text.split(" - ")}
            held = set(check.scene.attached)
            if not names & (eef | held):
                at_eef = False
        n = len(collided)
        if at_eef:
            return f"eef in collision: {', '.join(pairs)} (all {n} IK solution(s))"
        return f"all {n} IK solution(s) in collision: {', '.join(pairs)}"

    def _fail(
        self, base: RobotState, source: InterfaceState[Any], comment: str, markers: list
    ) -> None:
        new = InterfaceState(base)
        forward_properties(self, source.properties, new.properties)
        self.spawn(new, SubTrajectory.failure(comment, markers=markers))
