"""Multi-query roadmaps: a PRM built once for a scene and reused for later queries there.

:class:`Roadmap` keeps one OMPL PRM (Kavraki, Svestka, Latombe and Overmars, "Probabilistic
roadmaps for path planning in high-dimensional configuration spaces", IEEE T-RA 1996) alive
for a (checker, group, held joints) triple. :meth:`Roadmap.grow` adds milestones for a time
budget; :meth:`Roadmap.query` connects a start and goals to the roadmap (growing it further if it
must) and returns a :class:`~tamp.motion.planning.PlanResult`; what a query adds stays for the
next one. A scene change makes a new checker and so needs a new roadmap: the roadmap refuses a
query whose held joints differ from its own.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.errors import InputError
from tamp.motion.group_space import GroupSpace, MotionStatus, positive_number
from tamp.motion.metrics import make_metric
from tamp.motion.ompl_adapter import _OMPL_LOCK, OmplSpace, _ompl, simplify_path
from tamp.motion.planning import PlanResult, PlanStats, planning_indices

__all__ = ["Roadmap"]


class Roadmap:
    """A reusable PRM over ``group`` with the other joints held at ``base``'s values.

    ``resolution`` (m) is the motion-check resolution; ``seed`` makes growth reproducible.
    """

    def __init__(
        self,
        checker: CollisionChecker,
        base: np.ndarray,
        *,
        group: str | None = None,
        resolution: float = DEFAULT_RESOLUTION,
        seed: int = 0,
        max_nearest_neighbors: int = 10,
    ) -> None:
        ob, og, ou = _ompl()
        robot = checker.robot
        group = robot.default_group if group is None else group
        indices = planning_indices(robot, group)
        base = robot.check_q(base, "roadmap base")
        if not positive_number(resolution):
            raise InputError(
                f"roadmap resolution must be a positive length (m), got {resolution!r}"
            )
        self.checker = checker
        self.group = group
        self.space = GroupSpace(
            checker=checker,
            indices=indices,
            base=base.copy(),
            lower=robot.lower[indices].copy(),
            upper=robot.upper[indices].copy(),
            metric=make_metric("l2", len(indices)),
            resolution=float(resolution),
        )
        self.seed = seed
        with _OMPL_LOCK:
            ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
            self._osp = OmplSpace(self.space)
            self._planner = og.PRM(self._osp.si)
            self._planner.setMaxNearestNeighbors(int(max_nearest_neighbors))
            pdef = ob.ProblemDefinition(self._osp.si)
            self._planner.setProblemDefinition(pdef)
            self._planner.setup()
        self.queries = 0

    @property
    def milestones(self) -> int:
        """Number of roadmap vertices."""
        return int(self._planner.milestoneCount())

    @property
    def edges(self) -> int:
        """Number of roadmap edges."""
        return int(self._planner.edgeCount())

    def grow(self, seconds: float) -> int:
        """Add milestones for ``seconds``; returns the milestone count."""
        if not isinstance(seconds, int | float) or not math.isfinite(seconds) or seconds <= 0:
            raise InputError(f"grow time must be positive seconds, got {seconds!r}")
        _ob, _, _ = _ompl()
        with _OMPL_LOCK:
            self._planner.growRoadmap(float(seconds))
        return self.milestones

    def query(
        self,
        start: np.ndarray,
        goals: Sequence[np.ndarray],
        *,
        time_limit: float = 5.0,
        simplify: bool = True,
    ) -> PlanResult:
        """Plan from ``start`` to any of ``goals`` (full joint vectors) on the roadmap."""
        ob, _, _ = _ompl()
        if not positive_number(time_limit):
            raise InputError(f"query time_limit must be positive seconds, got {time_limit!r}")
        robot = self.checker.robot
        space = self.space
        start = robot.check_q(start, "start")
        held = np.setdiff1d(np.arange(robot.nq), space.indices)
        goal_qs = [robot.check_q(g, f"goal {k}") for k, g in enumerate(goals)]
        for name, q in [("start", start)] + [(f"goal {k}", g) for k, g in enumerate(goal_qs)]:
            if np.abs(q[held] - space.base[held]).max(initial=0.0) > 1e-9:
                raise InputError(
                    f"{name} changes joints outside group {self.group!r}; this roadmap holds "
                    "them fixed (make a new roadmap)"
                )
        if not goal_qs:
            raise InputError("a query needs at least one goal")
        t0 = time.perf_counter()
        before = (self.checker.stats.state_checks, self.checker.stats.motion_checks)

        def stats(**kw) -> PlanStats:
            return PlanStats(
                planner="prm_roadmap",
                state_checks=self.checker.stats.state_checks - before[0],
                motion_checks=self.checker.stats.motion_checks - before[1],
                tree_size=self.milestones,
                **kw,
            )

        x_start = start[space.indices]
        if not space.is_valid(x_start):
            pair = self.checker.first_colliding_pair(start)
            reason = f"in collision: {pair[0]} - {pair[1]}" if pair else "outside the limits"
            return PlanResult(MotionStatus.INVALID_START, None, None, stats(), f"start {reason}")
        x_goals = [g[space.indices] for g in goal_qs]
        valid = [k for k, x in enumerate(x_goals) if space.is_valid(x)]
        if not valid:
            return PlanResult(
                MotionStatus.INVALID_GOAL, None, None, stats(), "every goal is in collision"
            )
        with _OMPL_LOCK:
            pdef = ob.ProblemDefinition(self._osp.si)
            pdef.addStartState(self._osp.state(x_start))
            goal = ob.GoalStates(self._osp.si)
            for k in valid:
                goal.addState(self._osp.state(x_goals[k]))
            goal.setThreshold(1e-9)
            pdef.setGoal(goal)
            objective = ob.PathLengthOptimizationObjective(self._osp.si)
            objective.setCostThreshold(ob.Cost(math.inf))
            pdef.setOptimizationObjective(objective)
            self._planner.clearQuery()  # keeps the roadmap, forgets the last start and goals
            self._planner.setProblemDefinition(pdef)
            condition = ob.plannerOrTerminationCondition(
                ob.timedPlannerTerminationCondition(float(time_limit)),
                ob.exactSolnPlannerTerminationCondition(pdef),
            )
            self._planner.solve(condition)
            exact = pdef.hasExactSolution()
            path = self._osp.path_to_array(pdef.getSolutionPath()) if exact else None
        self.queries += 1
        planning_time = time.perf_counter() - t0
        if path is None:
            return PlanResult(
                MotionStatus.TIMEOUT,
                None,
                None,
                stats(planning_time=planning_time),
                f"the roadmap ({self.milestones} milestones) found no path in {time_limit:g} s",
            )
        length_before = space.metric.path_length(path)
        t1 = time.perf_counter()
        if simplify and len(path) > 2:
            path = simplify_path(space, path, 0.1, self.seed + self.queries)
        k = int(np.argmin([space.metric.distance(path[-1], x_goals[i]) for i in valid]))
        path[0], path[-1] = x_start, x_goals[valid[k]]
        full = np.tile(start, (len(path), 1))
        full[:, space.indices] = path
        return PlanResult(
            MotionStatus.SUCCESS,
            full,
            valid[k],
            stats(
                planning_time=planning_time,
                simplify_time=time.perf_counter() - t1,
                length_before=length_before,
                length_after=space.metric.path_length(path),
            ),
        )
