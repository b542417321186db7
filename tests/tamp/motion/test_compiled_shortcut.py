"""The compiled shortcutter (``tamp.motion.compiled_shortcut``), the fast planner's simplifier:
its paths pass an independent dense exact check, are never longer than their input in the
problem's metric, keep the input's ends, are the same for the same seed, and say truthfully
which edges are proven; ``plan()`` uses it for ``rrt_connect`` unless told otherwise."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError
from tamp.motion import compiled_shortcut
from tamp.motion.compiled_shortcut import shortcut_path
from tamp.motion.group_space import GroupSpace
from tamp.motion.metrics import make_metric
from tamp.motion.planning import MotionStatus, PlanningProblem, plan

ARM = np.arange(7)


def _space(checker: CollisionChecker, start: np.ndarray, metric: str = "l2", weights=None):
    robot = checker.robot
    return GroupSpace(
        checker,
        ARM,
        start.copy(),
        robot.lower[ARM].copy(),
        robot.upper[ARM].copy(),
        make_metric(metric, 7, weights),
        0.01,
    )


def _raw_path(checker: CollisionChecker, start, goal, seed: int) -> np.ndarray:
    """The planner's own path (no simplification, no certification), as group vectors."""
    result = plan(
        PlanningProblem(
            checker, start, [goal], seed=seed, time_limit=20.0, simplify=False, certify=False
        )
    )
    assert MotionStatus.SUCCESS == result.status, result.message
    assert len(result.path) > 3
    return result.path[:, ARM]


def _full(start: np.ndarray, path: np.ndarray) -> np.ndarray:
    full = np.tile(start, (len(path), 1))
    full[:, ARM] = path
    return full


@pytest.mark.parametrize("seed", range(4))
def test_shortened_paths_pass_the_dense_exact_check(helpers, seed: int, blocked) -> None:
    """Every shortened path is certified, each of its edges free continuously, and free under
    coal every 5 mm; it is no longer than the planner's path and has the same ends."""
    checker, start, goal = blocked
    raw = _raw_path(checker, start, goal, seed)
    space = _space(checker, start)
    result = shortcut_path(space, raw, np.random.default_rng(seed))

    assert result.certified and result.proven.all()
    assert len(result.proven) == len(result.path) - 1
    assert np.array_equal(raw[0], result.path[0]) and np.array_equal(raw[-1], result.path[-1])
    assert space.metric.path_length(result.path) <= space.metric.path_length(raw)
    full = _full(start, result.path)
    for a, b in itertools.pairwise(full):
        assert checker.check_motion(a, b, continuous=True)
    assert helpers.dense_exact_valid(checker, full)
    assert result.motion_checks > 0 and result.state_checks >= result.motion_checks


@pytest.mark.parametrize(
    ("metric", "weights"), [("l2", None), ("weighted_l2", [3, 2, 2, 1, 1, 0.5, 0.5]), ("l1", None)]
)
def test_never_longer_in_the_problems_metric(metric: str, weights, blocked) -> None:
    """Each change replaces a stretch by a straight motion between two of its points, so the
    path never gets longer in whichever metric the problem measures, and it does get shorter
    on a planner's path."""
    checker, start, goal = blocked
    raw = _raw_path(checker, start, goal, seed=1)
    space = _space(checker, start, metric, weights)
    result = shortcut_path(space, raw, np.random.default_rng(0))

    assert space.metric.path_length(result.path) < space.metric.path_length(raw)
    assert result.certified


def test_the_same_seed_gives_the_same_path(blocked) -> None:
    """The candidates come from the generator given: the same seed, the same path, bit for
    bit, and the same checks."""
    checker, start, goal = blocked
    raw = _raw_path(checker, start, goal, seed=2)
    first = shortcut_path(_space(checker, start), raw, np.random.default_rng(7))
    second = shortcut_path(_space(checker, start), raw, np.random.default_rng(7))

    assert np.array_equal(first.path, second.path)
    assert (first.motion_checks, first.state_checks) == (second.motion_checks, second.state_checks)


def test_proven_edges_are_recorded_for_certification(blocked) -> None:
    """Every edge the shortcutter proves is in the space's record, so certifying the result
    checks nothing again."""
    checker, start, goal = blocked
    raw = _raw_path(checker, start, goal, seed=3)
    space = _space(checker, start)
    result = shortcut_path(space, raw, np.random.default_rng(0))
    checks = checker.stats.motion_checks

    assert space.certify(result.path)
    assert checks == checker.stats.motion_checks


def test_recorded_edges_are_the_paths_as_given_and_shared_by_replaced_spaces(blocked) -> None:
    """The record keys a path's edges as it was when given (a caller may set its ends in place
    afterwards), and a space made by dataclasses.replace sees what the other recorded."""
    import dataclasses

    from tamp.motion.group_space import edge_key

    checker, start, goal = blocked
    space = _space(checker, start)
    path = np.stack([start[ARM], 0.5 * (start[ARM] + goal[ARM]), goal[ARM]])
    space.record_proven(path, np.array([True, False]))
    full = _full(start, path)
    path[0] += 0.1  # (after recording)
    continuous = dataclasses.replace(space, continuous=True)

    assert edge_key(full[0], full[1]) in continuous.proven
    assert edge_key(full[1], full[2]) not in space.proven
    assert len(space.proven) == 1


def test_an_edge_that_collides_is_never_called_proven(panda: RobotModel, blocked) -> None:
    """Given a path whose first edge goes through the block (and no straight motion from the
    start to any point of the path clears it), the shortcutter cannot certify it and says so:
    the edge from the start stays unproven, and every edge it calls proven is free."""
    checker, start, goal = blocked
    beside = goal.copy()
    beside[6] += 0.3 if beside[6] < 0.0 else -0.3
    assert checker.is_valid(beside) and checker.check_motion(goal, beside, continuous=True)
    path = np.stack([start, goal, beside])[:, ARM]
    space = _space(checker, start)
    result = shortcut_path(space, path, np.random.default_rng(0))

    full = _full(start, result.path)
    for k, (a, b) in enumerate(itertools.pairwise(full)):
        if result.proven[k]:
            assert checker.check_motion(a, b, continuous=True)
    assert not result.certified
    assert not result.proven[0]
    assert np.array_equal(start, full[0])


def test_plan_shortens_rrt_connect_paths_with_it(helpers, blocked, monkeypatch) -> None:
    """``plan()`` shortens the compiled RRT-Connect's path with the compiled shortcutter by
    default (certified as it is made), and with OMPL's simplifier when told to."""
    checker, start, goal = blocked
    calls = []
    original = compiled_shortcut.shortcut_path

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(compiled_shortcut, "shortcut_path", counting)
    result = plan(PlanningProblem(checker, start, [goal], seed=0, direct_connection=False))

    assert MotionStatus.SUCCESS == result.status, result.message
    assert 1 == len(calls)
    assert result.stats.certified
    assert result.stats.length_after < result.stats.length_before
    assert helpers.dense_exact_valid(checker, result.path)

    ompl = plan(
        PlanningProblem(checker, start, [goal], seed=0, direct_connection=False, simplifier="ompl")
    )
    assert MotionStatus.SUCCESS == ompl.status, ompl.message
    assert 1 == len(calls)
    assert ompl.stats.length_after < ompl.stats.length_before


def test_bad_input_is_refused(blocked) -> None:
    """Bad options and paths are input errors naming what is wrong, before the kernel runs."""
    checker, start, goal = blocked
    space = _space(checker, start)
    path = np.stack([start, goal])[:, ARM]
    rng = np.random.default_rng(0)
    with pytest.raises(InputError, match="rounds"):
        shortcut_path(space, path, rng, rounds=-1)
    with pytest.raises(InputError, match="span"):
        shortcut_path(space, path, rng, span=0.0)
    with pytest.raises(InputError, match="min_gain"):
        shortcut_path(space, path, rng, min_gain=float("nan"))
    with pytest.raises(InputError, match="path"):
        shortcut_path(space, path[:, :3], rng)
    with pytest.raises(InputError, match="proven"):
        shortcut_path(space, path, rng, proven=np.zeros(3, dtype=bool))
    with pytest.raises(InputError, match="simplifier"):
        plan(PlanningProblem(checker, start, [goal], simplifier="bspline"))


def test_plan_gives_the_same_shortened_path_for_the_same_seed(blocked) -> None:
    """Planned and shortened twice with one seed (the shortcutter draws from the planner's
    generator after the planner): the same path, bit for bit."""
    checker, start, goal = blocked
    problem = PlanningProblem(checker, start, [goal], seed=11, direct_connection=False)
    first, second = plan(problem), plan(problem)

    assert MotionStatus.SUCCESS == first.status, first.message
    assert np.array_equal(first.path, second.path)
    assert first.stats.length_after == second.stats.length_after
