"""The compiled RRT-Connect (``rrt_connect``, the default planner): its own edges, unsimplified
and uncertified, are collision-free under an independent dense exact check; it reaches any of
several goals; it stops at the time budget; and without compiled exact geometry it hands the
problem to OMPL's RRT-Connect."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose
from tamp.errors import InputError
from tamp.motion import rrt_connect
from tamp.motion.group_space import GroupSpace
from tamp.motion.metrics import make_metric
from tamp.motion.planning import MotionStatus, PlanningProblem, plan


@pytest.mark.parametrize("seed", range(4))
def test_raw_paths_are_free_under_a_dense_exact_check(helpers, seed: int, blocked) -> None:
    """The planner's own edges (no simplification, no certification) pass coal every 5 mm."""
    checker, start, goal = blocked
    result = plan(
        PlanningProblem(
            checker, start, [goal], seed=seed, time_limit=20.0, simplify=False, certify=False
        )
    )
    assert MotionStatus.SUCCESS == result.status, result.message
    assert len(result.path) > 2  # planned around the block, not the straight line
    assert helpers.dense_exact_valid(checker, result.path)
    assert result.stats.motion_checks > 0 and result.stats.state_checks > 0


def test_continuous_paths_are_certified_without_a_second_check(helpers, blocked) -> None:
    """Planned with continuous checks, every edge is proven already: the path is certified."""
    checker, start, goal = blocked
    checker.continuous = True
    try:
        result = plan(PlanningProblem(checker, start, [goal], seed=1, simplify=False))
    finally:
        checker.continuous = False
    assert MotionStatus.SUCCESS == result.status, result.message
    assert result.stats.certified
    assert helpers.dense_exact_valid(checker, result.path)


def test_reaches_one_of_several_goals_and_says_which(helpers, panda: RobotModel, blocked) -> None:
    """With several goals the path ends exactly at the one reported."""
    checker, start, goal = blocked
    other = helpers.ik(panda, checker, (0.45, 0.35, 0.25), seed=1)
    goals = [other, goal]
    result = plan(PlanningProblem(checker, start, goals, seed=2, direct_connection=False))
    assert MotionStatus.SUCCESS == result.status, result.message
    assert np.array_equal(goals[result.goal_index], result.path[-1])


def test_a_free_straight_line_is_the_path_certified(helpers, panda: RobotModel, blocked) -> None:
    """When the straight line to a goal is free (checked continuously in the compiled call),
    it is the path: two states, certified with no second check, free under coal every 5 mm."""
    checker, start, _ = blocked
    near = helpers.ik(panda, checker, (0.45, -0.3, 0.25), seed=3)
    assert checker.check_motion(start, near, continuous=True)
    checks = checker.stats.motion_checks
    result = plan(PlanningProblem(checker, start, [near], seed=0))
    assert MotionStatus.SUCCESS == result.status, result.message
    assert 2 == len(result.path)
    assert np.array_equal(start, result.path[0]) and np.array_equal(near, result.path[-1])
    assert result.stats.certified
    assert 1 == checker.stats.motion_checks - checks  # the line, and certification looked it up
    assert helpers.dense_exact_valid(checker, result.path)


def test_the_line_goes_to_the_nearest_goal_it_reaches(helpers, panda: RobotModel, blocked) -> None:
    """Of several goals, the lines are tried nearest first, and one that collides is passed
    over for a farther goal whose line is free; without the straight line the trees plan."""
    checker, start, goal = blocked  # the line to ``goal`` crosses the block
    far = start.copy()  # the hand turned in place, farther in joint space than ``goal``
    far[6] += 1.9 if far[6] < 0.0 else -1.9
    assert checker.is_valid(far) and checker.check_motion(start, far, continuous=True)
    goals = [goal, far]
    assert np.linalg.norm(goal - start) < np.linalg.norm(far - start)
    result = plan(PlanningProblem(checker, start, goals, seed=0, simplify=False))
    assert MotionStatus.SUCCESS == result.status, result.message
    assert 1 == result.goal_index
    assert 2 == len(result.path)
    near = helpers.ik(panda, checker, (0.45, -0.3, 0.25), seed=3)  # nearer still, its line free too
    assert np.linalg.norm(near - start) < np.linalg.norm(goal - start)
    result = plan(PlanningProblem(checker, start, [far, goal, near], seed=0, simplify=False))
    assert 2 == result.goal_index
    assert 2 == len(result.path)
    planned = plan(
        PlanningProblem(checker, start, [goal], seed=0, simplify=False, direct_connection=False)
    )
    assert MotionStatus.SUCCESS == planned.status, planned.message
    assert len(planned.path) > 2


def test_an_unreachable_goal_times_out(panda: RobotModel) -> None:
    """Only the first joint free to move (the others held within 0.01 rad) and a wall in its
    swing between start and goal: the planner ends in TIMEOUT at the budget, with its trees
    grown past their first capacity."""
    scene = Scene([WorldObject("wall", Box((0.6, 0.05, 1.2)), make_pose((0.5, 0.0, 0.6)))])
    checker = CollisionChecker(panda, scene)
    start = panda.named_pose("ready").copy()
    start[0] = -1.0
    goal = start.copy()
    goal[0] = 1.0
    assert checker.is_valid(start) and checker.is_valid(goal)
    lower, upper = start[:7] - 0.01, start[:7] + 0.01
    lower[0], upper[0] = panda.lower[0], panda.upper[0]
    metric = make_metric("l2", 7)
    space = GroupSpace(checker, np.arange(7), start.copy(), lower, upper, metric, 0.01)
    result = rrt_connect.solve(
        space,
        start[:7].copy(),
        [goal[:7].copy()],
        name="rrt_connect",
        time_limit=0.5,
        seed=0,
        rng=np.random.default_rng(0),
        options={},
        mode="first",
    )
    assert MotionStatus.TIMEOUT == result.status
    assert result.tree_size > 256


def test_without_compiled_geometry_omp_plans_instead(helpers, panda: RobotModel) -> None:
    """A checker without compiled exact geometry still gets a valid path (OMPL's RRT-Connect)."""
    checker = CollisionChecker(panda, helpers.blocked_scene(), use_gjk=False)
    start = helpers.ik(panda, checker, (0.5, -0.3, 0.2))
    goal = helpers.ik(panda, checker, (0.5, 0.3, 0.2))
    space = GroupSpace(
        checker, np.arange(7), start.copy(), panda.lower[:7], panda.upper[:7],
        make_metric("l2", 7), 0.01,
    )  # fmt: skip
    assert not rrt_connect.available(space)
    result = plan(PlanningProblem(checker, start, [goal], seed=0, time_limit=20.0))
    assert MotionStatus.SUCCESS == result.status, result.message
    assert helpers.dense_exact_valid(checker, result.path)


def test_bad_range_is_refused(blocked) -> None:
    """A range that is not a positive length is an input error naming the option."""
    checker, start, goal = blocked
    with pytest.raises(InputError, match="range"):
        plan(
            PlanningProblem(
                checker, start, [goal], options={"range": -1.0}, direct_connection=False
            )
        )


def test_bad_dynamic_domain_is_refused(blocked) -> None:
    """A dynamic-domain radius that is not a length >= 0 is an input error naming the option."""
    checker, start, goal = blocked
    for bad in (-1.0, float("inf"), "wide"):
        with pytest.raises(InputError, match="dynamic_domain"):
            plan(
                PlanningProblem(
                    checker, start, [goal], options={"dynamic_domain": bad}, direct_connection=False
                )
            )


@pytest.mark.parametrize("domain", [0.0, 0.5])
def test_with_or_without_dynamic_domains_the_paths_are_free(
    helpers, domain: float, blocked
) -> None:
    """With the domains off (0: every sample taken) or small, the planner still plans around
    the block, and its raw edges pass coal every 5 mm."""
    checker, start, goal = blocked
    result = plan(
        PlanningProblem(
            checker,
            start,
            [goal],
            seed=5,
            time_limit=20.0,
            simplify=False,
            certify=False,
            options={"dynamic_domain": domain},
            direct_connection=False,
        )
    )
    assert MotionStatus.SUCCESS == result.status, result.message
    assert len(result.path) > 2
    assert helpers.dense_exact_valid(checker, result.path)


def test_bad_line_share_is_refused(blocked) -> None:
    """A share of the line's samples that is not a number in [0, 1] is an input error naming
    the option."""
    checker, start, goal = blocked
    for bad in (-0.1, 1.5, float("nan"), "half", True):
        with pytest.raises(InputError, match="line_share"):
            plan(
                PlanningProblem(
                    checker, start, [goal], options={"line_share": bad}, direct_connection=False
                )
            )


def test_the_line_share_changes_the_samples_and_the_paths_stay_free(helpers, blocked) -> None:
    """With no samples around the straight line (share 0) and with 40 % of them there from the
    first sample, the planner plans around the block and its raw edges pass coal every 5 mm;
    the share is used (the same seed gives another raw path), and the same seed and options
    give the same path. ``line_after`` holds the share back for that many uniform samples: past
    every sample the plan draws, the path is the uniform one; the default is the share of
    :data:`LINE_SHARE` after :data:`LINE_AFTER` samples."""
    checker, start, goal = blocked

    def raw(options: dict) -> np.ndarray:
        result = plan(
            PlanningProblem(
                checker, start, [goal], seed=3, time_limit=20.0, simplify=False, certify=False,
                options=options, direct_connection=False,
            )
        )  # fmt: skip
        assert MotionStatus.SUCCESS == result.status, result.message
        assert helpers.dense_exact_valid(checker, result.path)
        return result.path

    uniform = raw({"line_share": 0.0})
    line = raw({"line_share": 0.4, "line_after": 0})

    assert not (uniform.shape == line.shape and np.allclose(uniform, line))
    assert np.array_equal(line, raw({"line_share": 0.4, "line_after": 0}))
    assert np.array_equal(uniform, raw({"line_share": 0.4, "line_after": 1e9}))
    default = raw({"line_share": rrt_connect.LINE_SHARE, "line_after": rrt_connect.LINE_AFTER})
    assert np.array_equal(default, raw({}))
    assert rrt_connect.LINE_SHARE == 0.4 and rrt_connect.LINE_AFTER == 0


def test_bad_line_after_is_refused(blocked) -> None:
    """A number of uniform samples before the line's share that is not a finite number >= 0 is
    an input error naming the option."""
    checker, start, goal = blocked
    for bad in (-1, float("inf"), float("nan"), "soon", True):
        with pytest.raises(InputError, match="line_after"):
            plan(
                PlanningProblem(
                    checker, start, [goal], options={"line_after": bad}, direct_connection=False
                )
            )


@pytest.mark.parametrize("goals", [1, 3])
def test_the_compiled_samples_are_numpys_bit_for_bit(goals: int) -> None:
    """``_place_samples`` gives the values of the NumPy expressions it replaced (uniform rows in
    the bounds; the line's rows around start-to-goal segments, clipped), bit for bit, from the
    same draws; with no line rows every row is uniform."""
    rng = np.random.default_rng(goals)
    dim, batch = 7, 300
    lower = -rng.uniform(1.0, 3.0, dim)
    upper = rng.uniform(0.05, 3.0, dim)
    span = upper - lower
    x_start = rng.uniform(lower, upper)
    ends = rng.uniform(lower, upper, (goals, dim))
    sigma = rng.uniform(0.1, 2.0, dim)  # wide enough that many points are clipped
    uniform = rng.random((batch, dim))
    near = rng.random(batch) < 0.4
    m = int(np.count_nonzero(near))
    goal = rng.integers(goals, size=m)
    along = rng.random(m)
    noise = rng.standard_normal((m, dim))
    got = rrt_connect._place_samples(
        uniform, lower, span, upper, near, goal, along, noise, x_start, ends, sigma
    )
    want = lower + span * uniform
    points = x_start + along[:, None] * (ends[goal] - x_start) + sigma * noise
    want[near] = np.clip(points, lower, upper)
    assert np.array_equal(got.view(np.int64), want.view(np.int64))
    assert 0 < np.count_nonzero((points < lower) | (points > upper))  # the clip was exercised
    none = rrt_connect._place_samples(
        uniform, lower, span, upper, np.empty(0, dtype=np.bool_), np.empty(0, dtype=np.int64),
        np.empty(0), np.empty((0, dim)), x_start, np.empty((0, dim)), np.zeros(dim),
    )  # fmt: skip
    assert np.array_equal(none.view(np.int64), (lower + span * uniform).view(np.int64))


@pytest.mark.parametrize("l1", [False, True])
def test_the_nearest_node_is_numpys_first_smallest(l1: bool) -> None:
    """The compiled nearest-node search stops a node's sum once it reaches the best so far;
    it still picks the node of the smallest whole sum, the first of equals (rows repeated)."""
    rng = np.random.default_rng(3)
    for n in (1, 2, 7, 300):
        X = rng.uniform(-3.0, 3.0, size=(n + 5, 7))
        X[n // 2 + 1 : n] = X[n // 2] if n > 2 else X[n // 2 + 1 : n]  # exact ties
        weights = rng.uniform(0.0, 2.0, size=7)
        weights[3] = 0.0
        for _ in range(20):
            x = rng.uniform(-3.0, 3.0, size=7)
            if n > 2 and _ < 5:
                x = X[n // 2] + 1e-3 * rng.standard_normal(7)
            terms = np.abs(X[:n] - x) * weights if l1 else ((X[:n] - x) * weights) ** 2
            sums = np.zeros(n)
            for i in range(7):  # (in the kernel's order, so the sums are the same bits)
                sums += terms[:, i]
            assert rrt_connect._nearest(X, n, x, weights, l1) == int(np.argmin(sums))
