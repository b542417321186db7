"""Shared fixtures of the kernel tests: the built-in Panda and a few scenes."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose, rotation_about


@pytest.fixture(scope="session")
def panda() -> RobotModel:
    return load_robot("panda")


@pytest.fixture(scope="session", params=["panda", "xarm6"])
def builtin_robot(request) -> RobotModel:
    """Every built-in robot in turn (the Panda; the xArm 6 with its mimic-joint gripper)."""
    return load_robot(request.param)


def cluttered_scene(seed: int = 0, count: int = 10) -> Scene:
    """``count`` boxes around the robot at 0.35-0.85 m, 0-0.9 m high, random yaw."""
    rng = np.random.default_rng(seed)
    objects = []
    for i in range(count):
        angle, radius = rng.uniform(0, 2 * np.pi), rng.uniform(0.35, 0.85)
        objects.append(
            WorldObject(
                f"box{i}",
                Box(tuple(rng.uniform(0.05, 0.3, 3))),
                make_pose(
                    [radius * np.cos(angle), radius * np.sin(angle), rng.uniform(0.0, 0.9)],
                    R=rotation_about([0, 0, 1], rng.uniform(-3, 3)),
                ),
            )
        )
    return Scene(objects)


@pytest.fixture(scope="session")
def clutter() -> Scene:
    return cluttered_scene()
