"""Shared fixtures of the built-in stage tests: the Panda, a table scene with a can, a small
grasp database (real pybullet trials, few of them) and one planned pick-and-place."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from grasping import CandidateSettings, TrialSettings
from stages import Task, TaskResult
from stages.builtin import Connect, CurrentState, Pick, Place, set_robot
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder
from tamp.core.state import RobotState
from tamp.core.transforms import translation

TABLE_TOP = 0.2  # m
CAN_RADIUS = 0.03  # m
CAN_LENGTH = 0.12  # m
CAN_MASS = 0.3  # kg
PICK_XY = (0.5, -0.2)  # m
PLACE_XY = (0.5, 0.2)  # m


@pytest.fixture(scope="session")
def panda() -> RobotModel:
    return load_robot("panda")


def table_scene(can_xy: tuple[float, float] = PICK_XY, *, table_x: float = 0.5) -> Scene:
    """A table (top at 0.2 m) and a can standing on it (touching it) at ``can_xy``."""
    return Scene.from_objects(
        WorldObject(
            "table",
            Box((0.6, 1.0, TABLE_TOP)),
            translation((table_x, 0.0, TABLE_TOP / 2)),
            role="support",
        ),
        WorldObject(
            "can",
            Cylinder(CAN_RADIUS, CAN_LENGTH),
            translation((*can_xy, TABLE_TOP + CAN_LENGTH / 2)),
            movable=True,
            mass=CAN_MASS,
            friction=0.8,
        ),
    )


def ready_state(panda: RobotModel, scene: Scene) -> RobotState:
    return RobotState(scene, panda.named_pose("ready"), panda.joint_names)


@pytest.fixture(scope="session")
def grasp_db(tmp_path_factory) -> Path:
    """A fresh grasp database folder for the session (filled by the first stage that asks)."""
    return tmp_path_factory.mktemp("grasps")


@pytest.fixture(scope="session")
def grasp_options(grasp_db) -> dict:
    """Options of GenerateGraspPose that keep the pybullet trials few: 4 side grasps at one
    height and 2 top grasps, one trial each, in this process."""
    return {
        "database": grasp_db,
        "trial_settings": TrialSettings(trials=1),
        "candidate_settings": CandidateSettings(
            side_yaws=4, side_heights=1, side_elevations=(0.0,), top_yaws=2
        ),
        "workers": 1,
        "k": 6,
    }


def pick_place_task(panda: RobotModel, scene: Scene, grasp_options: dict) -> tuple[Task, dict]:
    """current -> move to pick -> pick (can off the table) -> move to place -> place (on the
    table at PLACE_XY)."""
    task = Task("pick and place")
    set_robot(task, panda)
    current = CurrentState("current", ready_state(panda, scene))
    pick = Pick(
        object="can",
        monitored=current,
        support="table",
        grasp_options=grasp_options,
        max_ik_solutions=2,
    )
    place = Place(
        object="can",
        monitored=pick,
        support="table",
        pose=translation((*PLACE_XY, 0.0)),
        z_rotations=4,
    )
    task.add(current, Connect("move to pick"), pick, Connect("move to place"), place)
    return task, {"current": current, "pick": pick, "place": place}


@dataclass
class Planned:
    task: Task
    result: TaskResult
    stages: dict
    start: RobotState


@pytest.fixture(scope="session")
def planned(panda, grasp_options) -> Planned:
    """The pick-and-place, planned once (seed 0) for two solutions. The grasp database is
    filled first (pybullet trials are setup, not planning), and the budget is a safety stop
    only: the run ends when its two solutions are found, however busy the machine is."""
    from grasping import GraspObject, best_grasps

    scene = table_scene()
    can = scene.object("can")
    options = {k: v for k, v in grasp_options.items() if k != "k"}
    best_grasps(GraspObject(can.shape, mass=can.mass, friction=can.friction), grasp_options["k"],
                name="can", progress=False, **options)  # fmt: skip
    task, stages = pick_place_task(panda, scene, grasp_options)
    result = task.plan(max_solutions=2, timeout=900.0, seed=0)
    return Planned(task, result, stages, ready_state(panda, scene))


def trajectory_states(checker, traj, resolution: float = 0.005) -> np.ndarray:
    """Positions of ``traj`` (its joints only) at times so close that, by the checker's lever
    arms, no robot point moves more than ``resolution`` m between neighbours."""
    times = [0.0]
    for k in range(traj.num_samples - 1):
        t0, t1 = traj.times[k], traj.times[k + 1]
        q0, q1 = traj.positions[k], traj.positions[k + 1]
        full0 = np.zeros(checker.robot.nq)
        full1 = np.zeros(checker.robot.nq)
        idx = [checker.robot.joint_index(j) for j in traj.joint_names]
        full0[idx], full1[idx] = q0, q1
        # 2x the chord's bound: the Hermite interpolant bends between samples
        n = max(1, int(np.ceil(2.0 * checker.max_displacement(full0, full1) / resolution)))
        times.extend(np.linspace(t0, t1, n + 1)[1:])
    return traj.position(np.asarray(times))


@pytest.fixture(scope="session")
def helpers():
    """The module's helper functions, for the test modules (conftest is not importable under
    --import-mode=importlib)."""

    class _Helpers:
        table_scene = staticmethod(table_scene)
        ready_state = staticmethod(ready_state)
        pick_place_task = staticmethod(pick_place_task)
        trajectory_states = staticmethod(trajectory_states)
        TABLE_TOP = TABLE_TOP
        CAN_LENGTH = CAN_LENGTH
        PICK_XY = PICK_XY
        PLACE_XY = PLACE_XY

    return _Helpers
