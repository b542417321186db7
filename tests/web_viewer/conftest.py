"""Shared fixtures of the viewer tests: the Panda and the demo's solution file (planned once)."""

from __future__ import annotations

from pathlib import Path

import pytest

from stages.record import SolutionFile, read_solution_file
from tamp.core.robot_model import RobotModel, load_robot
from tasks.demo_motion import demo_problem, plan_demo_solution


@pytest.fixture(scope="session")
def panda() -> RobotModel:
    return load_robot("panda")


@pytest.fixture(scope="session")
def demo_path(panda, tmp_path_factory) -> Path:
    """The solution file of the demo pick (seed 0)."""
    out = tmp_path_factory.mktemp("demo") / "demo.json"
    return plan_demo_solution(out, seed=0, problem=demo_problem(panda))


@pytest.fixture(scope="session")
def demo(demo_path) -> SolutionFile:
    return read_solution_file(demo_path)


#: the hand-made physics verdict of the demo's best solution (see physics_path)
DRIFT = 0.05


@pytest.fixture(scope="session")
def physics_path(demo_path, panda, tmp_path_factory) -> Path:
    """The demo's file with a hand-made ``physics`` block on its best solution, laid out as
    ``tamp simulate --write`` writes it: the bottle follows the plan until the lift, then
    slides ``DRIFT`` m along +y while the plan lifts it; three liquid spheres ride in it."""
    import json

    import numpy as np

    from tamp.core.transforms import pose_to_xyz_wxyz
    from web_viewer.playback import RobotPoser, Timeline, object_poses

    doc = json.loads(Path(demo_path).read_text(encoding="utf-8"))
    file = read_solution_file(demo_path)
    timeline = Timeline(file, 0)
    poser = RobotPoser(panda)
    lift = len(timeline.segments) - 1
    t_lift = float(timeline.starts[lift])
    times = np.linspace(0.0, timeline.duration, 41)
    rows, liquid = [], []
    for t in times:
        frame = timeline.frame_at(t)
        X = object_poses(poser, frame.q, frame.scene)["bottle"].copy()
        if t > t_lift:
            X[1, 3] += DRIFT * (t - t_lift) / (timeline.duration - t_lift)
        xyz, wxyz = pose_to_xyz_wxyz(X)
        rows.append([*map(float, xyz), *map(float, wxyz)])
        liquid.append(
            [[float(X[0, 3]), float(X[1, 3]), float(X[2, 3]) + dz] for dz in (-0.05, 0.0, 0.05)]
        )
    doc["solutions"][0]["physics"] = {
        "verdict": "failure",
        "reasons": [
            f"bottle drifted {DRIFT * 100:.1f} cm from the plan in segment {lift + 1} (lift)"
        ],
        "first_drift_segment": lift,
        "sim_speed": 12.5,
        "track": {
            "t": [float(t) for t in times],
            "objects": {"bottle": rows},
            "liquid": {"bottle": liquid},
        },
    }
    out = tmp_path_factory.mktemp("physics") / "demo_physics.json"
    out.write_text(json.dumps(doc), encoding="utf-8")
    return out
