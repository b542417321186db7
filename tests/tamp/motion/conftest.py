"""Shared fixtures of the motion tests: the Panda, a table scene, the blocked problem (a tall
block between two hand positions over a table, under a shelf board) and the independent dense
exact check that every returned path must pass."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import solve_ik
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose

#: tool z axis pointing down (world -z)
DOWN = np.diag([1.0, -1.0, -1.0])


def blocked_scene() -> Scene:
    """A table with a tall block between two hand positions, and a shelf board above."""
    return Scene(
        [
            WorldObject("table", Box((0.8, 1.6, 0.04)), make_pose((0.7, 0.0, -0.02))),
            WorldObject("block", Box((0.3, 0.1, 0.5)), make_pose((0.5, 0.0, 0.25))),
            WorldObject("board", Box((0.4, 0.8, 0.02)), make_pose((0.55, 0.0, 0.75))),
        ]
    )


def ik(
    robot: RobotModel, checker: CollisionChecker, xyz, R: np.ndarray = DOWN, seed: int = 0
) -> np.ndarray:
    """A collision-free joint vector that puts the robot's tool frame (``panda_tool`` on the
    Panda) at ``xyz`` (m, world) with orientation ``R``, from the ready pose; the test fails
    when IK finds none."""
    result = solve_ik(
        robot,
        robot.end_effector().tool_frame.name,
        make_pose(xyz, R=R),
        q_seed=robot.named_pose("ready"),
        checker=checker,
        rng=seed,
        max_attempts=300,
    )
    assert result, result.reason
    return result.q


def dense_exact_valid(checker: CollisionChecker, path: np.ndarray) -> bool:
    """The independent check: coal only, no robot point moving more than 5 mm between checked
    states."""
    for a, b in itertools.pairwise(path):
        for q in checker.motion_states(a, b, resolution=0.005):
            if not checker.is_valid_exact(q):
                return False
    return True


@pytest.fixture(scope="session")
def panda() -> RobotModel:
    return load_robot("panda")


@pytest.fixture(scope="module")
def table_checker(panda: RobotModel) -> CollisionChecker:
    """The Panda over a 5 cm table top, 10 cm up, in front of it."""
    table = WorldObject("table", Box((0.8, 1.2, 0.05)), make_pose([0.55, 0.0, 0.1]))
    return CollisionChecker(panda, Scene([table]))


@pytest.fixture(scope="module")
def blocked(panda: RobotModel):
    """``(checker, start, goal)`` in :func:`blocked_scene`: the hand down on either side of the
    block, the straight line between them colliding."""
    checker = CollisionChecker(panda, blocked_scene())
    start = ik(panda, checker, (0.5, -0.3, 0.2))
    goal = ik(panda, checker, (0.5, 0.3, 0.2))
    assert not checker.check_motion(start, goal)
    return checker, start, goal


@pytest.fixture(scope="session")
def helpers():
    """This module's helper functions, for the test modules (conftest is not importable under
    --import-mode=importlib)."""

    class _Helpers:
        DOWN = DOWN
        blocked_scene = staticmethod(blocked_scene)
        ik = staticmethod(ik)
        dense_exact_valid = staticmethod(dense_exact_valid)

    return _Helpers
