"""The OMPL adapter's own promises: nothing leaked at exit, nothing valid after the deadline."""

from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene
from tamp.motion.group_space import GroupSpace
from tamp.motion.metrics import make_metric
from tamp.motion.ompl_adapter import OmplSpace
from tamp.motion.planning import planning_indices

_BIT_STAR_PLAN = """
import numpy as np
from tamp.core.collision import CollisionChecker
from tamp.core.robot_model import load_robot
from tamp.core.scene import Scene
from tamp.motion.planning import PlanningProblem, plan

robot = load_robot("panda")
checker = CollisionChecker(robot, Scene())
q0 = robot.named_pose("ready")
q1 = q0.copy()
q1[0] += 1.0
result = plan(PlanningProblem(checker, q0, [q1], planner="bit_star", time_limit=0.5, seed=0,
                              direct_connection=False))
print(result.status.value, result.stats.tree_size)
"""


@pytest.fixture(scope="module")
def panda() -> RobotModel:
    return load_robot("panda")


def test_a_bit_star_plan_leaves_nothing_leaked_at_exit() -> None:
    """BIT*'s planner data used to keep the space information and our motion validator alive
    in C++ until exit, where nanobind listed them as leaked; a BIT* plan in a fresh process
    ends without any such line."""
    done = subprocess.run(
        [sys.executable, "-c", _BIT_STAR_PLAN], capture_output=True, text=True, timeout=600
    )

    assert 0 == done.returncode, done.stderr
    assert done.stdout.split()[0] == "success"
    assert int(done.stdout.split()[1]) > 0  # the states BIT*'s graph was built from
    assert "leaked" not in done.stderr, done.stderr


def _space(panda: RobotModel) -> GroupSpace:
    checker = CollisionChecker(panda, Scene())
    indices = planning_indices(panda, "arm")
    return GroupSpace(
        checker=checker,
        indices=indices,
        base=panda.named_pose("ready").copy(),
        lower=panda.lower[indices].copy(),
        upper=panda.upper[indices].copy(),
        metric=make_metric("l2", len(indices)),
        resolution=0.01,
    )


@pytest.mark.parametrize("deadline", [math.inf, -math.inf])
def test_nothing_is_valid_after_the_deadline(panda, deadline) -> None:
    """Before the deadline a free state and motion are valid; after it, none is (so that a
    planner's iteration in progress ends at once)."""
    space = _space(panda)
    osp = OmplSpace(space, deadline=deadline if deadline < 0 else time.perf_counter() + 600.0)
    x = space.base[space.indices]
    a, b = osp.state(x), osp.state(x + 0.05)
    expected = deadline > 0

    assert expected == osp.si.isValid(a)
    assert expected == osp.si.checkMotion(a, b)
    assert np.isfinite(x).all()
