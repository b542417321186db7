"""Sampling-based planners: every planner on small fixed scenes with fixed seeds.

Each planner must succeed, return a path that is collision-free under an independent dense
exact check (coal only, no robot point moving more than 5 mm between checked states), start and
end exactly at the start and goal, and give the same path for the same seed.
"""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import solve_ik
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose
from tamp.errors import InputError
from tamp.motion.planning import NONDETERMINISTIC, PLANNERS, MotionStatus, PlanningProblem, plan
from tamp.motion.roadmap import Roadmap

#: tool z axis pointing along world +x (reaching forwards)
R_FORWARD = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def window_scene(gap: float) -> Scene:
    """A wall at x = 0.45 m with a window of height ``gap`` (m) centred at z = 0.45 m."""
    t = 0.04
    low = 0.45 - gap / 2
    return Scene(
        [
            WorldObject("table", Box((0.8, 1.6, 0.04)), make_pose((0.7, 0.0, -0.02))),
            WorldObject("wall_low", Box((t, 1.6, low)), make_pose((0.45, 0.0, low / 2))),
            WorldObject(
                "wall_high", Box((t, 1.6, 1.0)), make_pose((0.45, 0.0, 0.45 + gap / 2 + 0.5))
            ),
        ]
    )


@pytest.fixture(scope="module")
def blocked(helpers, panda: RobotModel):
    """A box between two hand positions over a table: the straight line is blocked."""
    scene = Scene(
        [
            WorldObject("table", Box((0.8, 1.6, 0.04)), make_pose((0.7, 0.0, -0.02))),
            WorldObject("block", Box((0.3, 0.1, 0.5)), make_pose((0.5, 0.0, 0.25))),
        ]
    )
    checker = CollisionChecker(panda, scene)
    down = np.diag([1.0, -1.0, -1.0])
    start = helpers.ik(panda, checker, (0.5, -0.3, 0.2), down)
    goal = helpers.ik(panda, checker, (0.5, 0.3, 0.2), down)
    assert not checker.check_motion(start, goal)
    return checker, start, goal


@pytest.fixture(scope="module")
def narrow(helpers, panda: RobotModel):
    """Through an 18 cm window in a wall: a narrow passage."""
    checker = CollisionChecker(panda, window_scene(0.18))
    start = helpers.ik(panda, checker, (0.32, 0.0, 0.5), R_FORWARD)
    goal = helpers.ik(panda, checker, (0.60, 0.0, 0.45), R_FORWARD)
    assert not checker.check_motion(start, goal)
    return checker, start, goal


@pytest.mark.parametrize("planner", PLANNERS)
def test_every_planner_solves_and_returns_a_valid_path(helpers, planner: str, blocked) -> None:
    """Each planner solves the blocked scene; the path is valid, exact at both ends, and the
    same seed gives the same path."""
    checker, start, goal = blocked
    problem = PlanningProblem(checker, start, [goal], planner=planner, time_limit=20.0, seed=3)
    result = plan(problem)
    assert MotionStatus.SUCCESS == result.status, result.message
    assert np.array_equal(start, result.path[0])
    assert np.array_equal(goal, result.path[-1])
    assert helpers.dense_exact_valid(checker, result.path)
    assert result.stats.length_after <= result.stats.length_before + 1e-9
    if planner in NONDETERMINISTIC:
        pytest.skip(f"{planner}: OMPL checks for a solution in a second thread (see docs)")
    again = plan(problem)
    assert np.array_equal(result.path, again.path)


@pytest.mark.parametrize("planner", ["est", "biest"])
def test_est_and_biest_solve_a_narrow_passage(helpers, planner: str, narrow) -> None:
    """EST and BiEST get the hand through an 18 cm window."""
    checker, start, goal = narrow
    result = plan(PlanningProblem(checker, start, [goal], planner=planner, time_limit=60.0, seed=1))
    assert MotionStatus.SUCCESS == result.status, result.message
    assert helpers.dense_exact_valid(checker, result.path)


def test_multi_goal_reports_the_goal_it_reached(helpers, panda: RobotModel, blocked) -> None:
    """With goals in collision and one free, the planner reaches the free one and says so."""
    checker, start, goal = blocked
    inside_block = helpers.ik(
        panda, CollisionChecker(panda, Scene()), (0.5, 0.0, 0.25), np.diag([1.0, -1.0, -1.0])
    )
    result = plan(PlanningProblem(checker, start, [inside_block, goal, inside_block], seed=0))
    assert MotionStatus.SUCCESS == result.status
    assert 1 == result.goal_index
    assert np.array_equal(goal, result.path[-1])


def test_multi_goal_picks_any_reachable_goal(panda: RobotModel, blocked) -> None:
    """All IK solutions of one gripper pose as goals: the path ends at one of them."""
    checker, start, goal = blocked
    from tamp.core.kinematics import frame_pose

    X = frame_pose(panda, goal, "panda_tool")
    solutions = solve_ik(
        panda, "panda_tool", X, checker=checker, max_solutions=5, rng=2, q_seed=goal
    )
    goals = [s.q for s in solutions.solutions]
    result = plan(PlanningProblem(checker, start, goals, seed=0))
    assert result
    assert np.array_equal(goals[result.goal_index], result.path[-1])


def test_start_or_goal_in_collision_is_a_status_naming_the_pair(
    helpers, panda: RobotModel, blocked
) -> None:
    """A colliding start or goal gives INVALID_START / INVALID_GOAL and names the pair."""
    checker, start, goal = blocked
    inside = helpers.ik(
        panda, CollisionChecker(panda, Scene()), (0.5, 0.0, 0.25), np.diag([1.0, -1.0, -1.0])
    )
    result = plan(PlanningProblem(checker, inside, [goal]))
    assert MotionStatus.INVALID_START == result.status
    assert "block" in result.message and "panda_" in result.message
    result = plan(PlanningProblem(checker, start, [inside]))
    assert MotionStatus.INVALID_GOAL == result.status
    assert "block" in result.message
    assert not result


def test_bad_requests_raise(blocked) -> None:
    """Unknown planners and options, wrong sizes and bad budgets raise InputError."""
    checker, start, goal = blocked
    with pytest.raises(InputError, match="unknown planner"):
        plan(PlanningProblem(checker, start, [goal], planner="a_star"))
    with pytest.raises(InputError, match="no option"):
        plan(PlanningProblem(checker, start, [goal], options={"rnage": 0.3}))
    with pytest.raises(InputError, match="9 joints"):
        plan(PlanningProblem(checker, start[:5], [goal]))
    with pytest.raises(InputError, match="time_limit"):
        plan(PlanningProblem(checker, start, [goal], time_limit=0.0))
    with pytest.raises(InputError, match="L2"):
        plan(PlanningProblem(checker, start, [goal], planner="ompl_rrt_connect", metric="l1"))
    with pytest.raises(InputError, match="not in group"):
        moved = goal.copy()
        moved[7] = 0.01
        plan(PlanningProblem(checker, start, [moved]))


def test_weighted_and_l1_metrics(helpers, blocked) -> None:
    """A weighted L2 metric works with OMPL's planners and ours, L1 with EST and RRT-Connect."""
    checker, start, goal = blocked
    weights = [2.0, 2.0, 1.5, 1.5, 1.0, 1.0, 0.5]
    for planner in ("rrt_connect", "ompl_rrt_connect"):
        result = plan(
            PlanningProblem(
                checker, start, [goal], planner=planner, metric="weighted_l2", weights=weights
            )
        )
        assert result and helpers.dense_exact_valid(checker, result.path)
    result = plan(PlanningProblem(checker, start, [goal], metric="l1", seed=2))
    assert result and helpers.dense_exact_valid(checker, result.path)
    result = plan(PlanningProblem(checker, start, [goal], planner="biest", metric="l1", seed=2))
    assert result and helpers.dense_exact_valid(checker, result.path)


def test_anytime_mode_improves_or_keeps_the_first_solution(blocked) -> None:
    """RRT* in anytime mode returns a path no longer than its first solution."""
    checker, start, goal = blocked
    first = plan(
        PlanningProblem(checker, start, [goal], planner="rrt_star", seed=4, simplify=False)
    )
    assert first
    budget = max(1.0, 3.0 * first.stats.planning_time)  # time to find the first one, and more
    anytime = plan(
        PlanningProblem(
            checker,
            start,
            [goal],
            planner="rrt_star",
            seed=4,
            simplify=False,
            mode="anytime",
            time_limit=budget,
        )
    )
    assert MotionStatus.SUCCESS == anytime.status, anytime.message
    assert anytime.stats.length_before <= first.stats.length_before + 1e-9


def test_roadmap_is_reused_across_queries(helpers, panda: RobotModel, blocked) -> None:
    """A roadmap answers several queries in one scene and keeps its milestones between them."""
    checker, start, goal = blocked
    roadmap = Roadmap(checker, start, seed=0)
    roadmap.grow(0.5)
    grown = roadmap.milestones
    assert grown > 10
    first = roadmap.query(start, [goal])
    assert first and helpers.dense_exact_valid(checker, first.path)
    assert roadmap.milestones >= grown
    back = roadmap.query(goal, [start])
    assert back and helpers.dense_exact_valid(checker, back.path)
    assert np.array_equal(start, back.path[-1])
    assert 2 == roadmap.queries
