"""One-time work done before any planning budget starts: compiling (or loading) the numba
kernels, building the robot's sphere model.

A planning budget (``timeout``, ``time_limit``) measures planning only. On a fresh machine the
first call of each compiled kernel compiles it (70-150 s in all on two cores, cached on disk by
numba afterwards), the first collision checker of a robot builds its sphere model (about 3 s)
and the first time parameterisation compiles its reachability kernel. Charged
to a budget, that made a cold run find nothing where a warm one succeeds. :func:`warm_up` does
all of it once per process for a robot, on a small problem that runs every kernel the planners
use (single, batch, discrete and continuous motion checks, IK, RRT-Connect and its compiled
shortcutter, Cartesian paths, time parameterisation, signed distances), and says how long it
took. ``Task.plan`` and the
pipeline call it before their clocks start; ``tamp warmup`` runs it at setup.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass

import numpy as np

__all__ = ["WarmUp", "warm_up"]

log = logging.getLogger(__name__)

_lock = threading.RLock()
_done: dict[str, WarmUp] = {}
_running: set[str] = set()


@dataclass(frozen=True)
class WarmUp:
    """What :func:`warm_up` did: ``seconds`` it took in this process (0 when it had been done
    already) and the robot it warmed up for."""

    robot: str
    seconds: float
    fresh: bool


def warm_up(robot=None) -> WarmUp:
    """Compile or load every kernel the planners run for ``robot`` (a RobotModel; default the
    built-in Panda), once per process and robot. Thread-safe; later calls return at once."""
    from tamp.core.robot_model import load_robot

    robot = load_robot("panda") if robot is None else robot
    key = f"{robot.name}:{getattr(robot.config, 'source', '')}"
    with _lock:
        if key in _done or key in _running:  # done, or a call from inside the warm-up itself
            return WarmUp(robot.name, 0.0, False)
        _running.add(key)
        t0 = time.perf_counter()
        try:
            _exercise(robot)
        finally:
            _running.discard(key)
        seconds = time.perf_counter() - t0
        result = WarmUp(robot.name, seconds, True)
        _done[key] = result
    log.info("warm-up for %s: kernels compiled or loaded in %.1f s", robot.name, seconds)
    return result


def _exercise(robot) -> None:
    """A small scene with an obstacle and a held box; every solver runs once in it."""
    from tamp.core.collision import checker_for
    from tamp.core.kinematics import attach_object, frame_pose, solve_ik
    from tamp.core.scene import Scene, WorldObject
    from tamp.core.shapes import Box, Cylinder
    from tamp.core.state import RobotState
    from tamp.core.transforms import translation
    from tamp.motion import PlanningProblem, cartesian_relative, plan, time_parameterize

    q0 = np.asarray(robot.named_pose("ready") if "ready" in _poses(robot) else _middle(robot))
    tool = (
        robot.end_effectors[next(iter(robot.end_effectors))].tool_frame.name
        if robot.end_effectors
        else None
    )
    X_WT = frame_pose(robot, q0, tool) if tool else np.eye(4)
    p = X_WT[:3, 3]
    scene = Scene.from_objects(
        WorldObject("warmup_table", Box((0.4, 0.4, 0.05)), translation((p[0], p[1], p[2] - 0.45))),
        WorldObject(
            "warmup_post", Cylinder(0.03, 0.3), translation((p[0] + 0.25, p[1] + 0.25, p[2]))
        ),
        WorldObject(
            "warmup_box",
            Box((0.03, 0.03, 0.03)),
            translation((p[0], p[1], p[2] - 0.02)),
            movable=True,
            mass=0.1,
        ),
    )
    groups = list(getattr(robot, "groups", {}) or ["arm"])
    group = "arm" if "arm" in groups else groups[0]
    checker = checker_for(robot, scene)
    checker.is_valid(q0)
    checker.is_valid_exact(q0)
    checker.distance(q0)
    rng = np.random.default_rng(0)
    lo, hi = robot.lower, robot.upper
    samples = lo + (hi - lo) * rng.random((8, robot.nq))
    checker.is_valid_batch(samples)
    q1 = q0.copy()
    q1[: min(3, robot.nq)] += 0.2
    q1 = np.clip(q1, lo, hi)
    checker.check_motion(q0, q1)
    checker.check_motion(q0, q1, continuous=True)
    # (the compiled segments: the first segment is checked alone, the others in one call)
    checker.check_path(np.stack([q0, q0, q1]))
    if tool is not None:
        ik = solve_ik(
            robot,
            tool,
            X_WT @ translation((0.0, 0.05, 0.05)),
            q_seed=q0,
            checker=checker,
            max_solutions=2,
            rng=0,
        )
        goals = [s.q for s in ik.solutions] or [q1]
        result = plan(PlanningProblem(checker, q0, goals, group=group, seed=0, time_limit=30.0))
        far = np.clip(q0 + np.where(np.arange(robot.nq) < 4, 1.2, 0.0), lo, hi)
        if checker.is_valid(far):
            plan(PlanningProblem(checker, q0, [far], group=group, seed=0, time_limit=30.0))
        path = result.path if result else np.stack([q0, q1])
        _shortcut(checker, group, q0)
        if len(path) < 3:  # two waypoints are timed without the reachability kernel
            path = np.stack([q0, 0.5 * (q0 + q1), q1])
        time_parameterize(path, robot)
        cartesian_relative(robot, checker, q0, direction=(0.0, 0.0, -1.0), distance=0.03)
        held = RobotState(scene, q0, robot.joint_names)
        link = robot.end_effectors[next(iter(robot.end_effectors))].parent_link
        held_scene = attach_object(robot, held, "warmup_box", link)
        held_checker = checker_for(robot, held_scene)
        held_checker.is_valid(q0)
        held_checker.check_motion(q0, q1, continuous=True)
        _read_only_calls(robot, checker, held_checker, q0, q1, samples)


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only copy of ``a``: numba compiles another specialisation for read-only arrays."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


def _read_only_calls(
    robot, checker, held_checker, q0: np.ndarray, q1: np.ndarray, samples: np.ndarray
) -> None:
    """The checks again with read-only joint vectors, as the stages pass them (a RobotState's
    ``q`` is frozen). Without this the xArm's cold plan compiled ``classify_batch`` (32 s, the
    start state's check), ``motion_begin`` (21-58 s, the gripper's close: a frozen start and a
    fresh goal) and the Cartesian ``_track`` (3 s) inside its budget."""
    from tamp.motion import cartesian_relative

    r0, r1 = _frozen(q0), _frozen(q1)
    checker.is_valid(r0)
    checker.check_motion(r0, r1)
    checker.check_motion(r0, r1, continuous=True)
    checker.check_motion(r0, r1, ordered=True, name_pair=True)
    # one end frozen and the other not (the gripper's interpolation: its goal is a fresh
    # vector): each mix is a specialisation of its own
    checker.check_motion(r0, q1, ordered=True, name_pair=True)
    checker.check_motion(q0, r1, ordered=True, name_pair=True)
    checker.is_valid_batch(_frozen(samples))
    held_checker.check_motion(r0, r1, continuous=True)
    if robot.end_effectors:
        cartesian_relative(robot, checker, r0, direction=(0.0, 0.0, -1.0), distance=0.03)


def _shortcut(checker, group: str, q0: np.ndarray) -> None:
    """Compile (or load) the compiled shortcutter: a plan's path may be a straight line, which
    it does not shorten, so it runs here on a path of three states."""
    from tamp.motion.compiled_shortcut import available, shortcut_path
    from tamp.motion.group_space import GroupSpace
    from tamp.motion.metrics import make_metric
    from tamp.motion.planning import planning_indices

    robot = checker.robot
    indices = planning_indices(robot, group)
    space = GroupSpace(
        checker,
        indices,
        q0.copy(),
        robot.lower[indices].copy(),
        robot.upper[indices].copy(),
        make_metric("l2", len(indices)),
        0.01,
    )
    if available(space):
        x0 = q0[indices]
        shortcut_path(space, np.stack([x0, x0, x0]), np.random.default_rng(0))


def _poses(robot) -> tuple[str, ...]:
    return tuple(getattr(robot, "named_poses", {}))


def _middle(robot) -> np.ndarray:
    return (np.asarray(robot.lower) + np.asarray(robot.upper)) / 2.0
