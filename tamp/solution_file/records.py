"""The solution file's typed values: what :func:`~tamp.solution_file.read_solution_file` returns.

``"format": "tamp-solution/1"`` (:data:`FORMAT`); the layout is documented in
docs/solution_file.md. Every value is frozen; arrays are numpy arrays. Units and frames as
everywhere (docs/conventions.md): seconds, metres, radians; poses of scene objects are
``{"xyz", "wxyz"}`` in the world frame, attached objects in their link's frame.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tamp.core.scene import Scene
from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory
from tamp.solution_file.controller import Controller
from tamp.solution_file.physics import PhysicsRecord
from tamp.solution_file.values import Marker, SceneChange

__all__ = [
    "FORMAT",
    "SEGMENT_KINDS",
    "RobotInfo",
    "Segment",
    "SolutionFile",
    "SolutionRecord",
    "StageRecord",
    "StateRecord",
    "TaskInfo",
]

#: Version tag of the solution file layout.
FORMAT = "tamp-solution/1"

#: Segment kinds: a timed joint trajectory, a scene change, or a single state.
SEGMENT_KINDS = ("trajectory", "scene_change", "state")


@dataclass(frozen=True)
class TaskInfo:
    """What was asked and how planning ended.

    ``seed`` and ``timeout`` (the wall-clock planning budget, s; None: none) are as given to
    ``Task.plan``; ``stop_reason`` is the :class:`~stages.stage.TaskStatus` value
    (``"enough_solutions"``, ``"timeout"``, ``"exhausted"``, ``"preempted"``); ``elapsed`` (s)
    and ``steps`` as measured; ``explanation`` says why there is no solution (None otherwise).
    """

    name: str
    description: str = ""
    seed: int | None = None
    timeout: float | None = None
    max_solutions: int | None = None
    stop_reason: str | None = None
    elapsed: float | None = None
    steps: int | None = None
    explanation: str | None = None


@dataclass(frozen=True)
class RobotInfo:
    """The robot: its name, the URDF and the folders its meshes resolve against, the joint
    names in ``q`` order, and the robot config YAML it was loaded from (paths as written)."""

    name: str
    urdf: str
    package_dirs: tuple[str, ...]
    joint_names: tuple[str, ...]
    config: str

    def load(self):
        """The :class:`~tamp.core.robot_model.RobotModel`: from ``config`` when that file
        exists, else the built-in robot of the same name. Raises InputError when its joints
        differ from ``joint_names``."""
        from tamp.core.robot_model import load_robot

        source = self.config if self.config and Path(self.config).is_file() else self.name
        robot = load_robot(source)
        if tuple(robot.joint_names) != self.joint_names:
            raise InputError(
                f"robot {source!r} has joints {list(robot.joint_names)}, but the solution file "
                f"names {list(self.joint_names)}"
            )
        return robot


@dataclass(frozen=True, eq=False)
class StateRecord:
    """An interface state: the full joint vector ``q`` (rad or m, in ``joint_names`` order),
    the index of its scene in :attr:`SolutionFile.scenes`, and its properties."""

    id: int
    q: np.ndarray
    scene: int
    properties: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StageRecord:
    """One stage of the tree (pre-order ids, the task is 0) and its statistics.

    ``compute_time`` in seconds; ``solution_ids`` / ``failure_ids`` are the framework's
    solution ids (those of task solutions and recorded failures appear in
    :attr:`SolutionFile.solutions`); ``pending_pairs`` / ``dropped_pairs`` are set for
    connectors only.
    """

    id: int
    parent: int | None
    name: str
    path: str
    kind: str
    class_name: str
    children: tuple[int, ...]
    interface: str
    direction: str | None
    properties: Mapping[str, Any]
    solved: int
    failed: int
    runs: int
    compute_time: float
    solution_ids: tuple[int, ...] = ()
    failure_ids: tuple[int, ...] = ()
    pending_pairs: int | None = None
    dropped_pairs: int | None = None


@dataclass(frozen=True, eq=False)
class Segment:
    """One executable part of a solution, made by stage ``stage`` (``stage_name``).

    ``kind`` is ``"trajectory"`` (a timed :class:`JointTrajectory` of some joints; the other
    joints keep their values), ``"scene_change"`` (instantaneous) or ``"state"`` (a single
    state, e.g. a generator's). ``start`` / ``end`` are state ids. ``allowed_collisions`` are
    the pairs allowed while the segment runs (for a scene change: after it). ``cost`` is
    infinite for a failed segment. ``controller`` (trajectories only) says how the segment is
    to be driven (:class:`~stages.controller.Controller`); None in files written before
    controllers existed, and for stages that set none.
    """

    stage: int
    stage_name: str
    solution: int
    kind: str
    start: int | None
    end: int | None
    trajectory: JointTrajectory | None = None
    scene_change: SceneChange | None = None
    allowed_collisions: tuple[tuple[str, str], ...] = ()
    cost: float = 0.0
    comment: str = ""
    markers: tuple[Marker, ...] = ()
    controller: Controller | None = None

    @property
    def duration(self) -> float:
        """Seconds the segment takes (0 for scene changes and single states)."""
        return 0.0 if self.trajectory is None else self.trajectory.duration


@dataclass(frozen=True, eq=False)
class SolutionRecord:
    """A complete solution, or a failure.

    ``id`` is the framework's solution id; ``stage`` the stage that made it (the task for a
    complete solution, the failing stage for a failure); ``cost`` is infinite for a failure;
    ``failed_state`` the id of the state where a failure happened (a propagator's new state, a
    generator's state, a connector's start), when there is one. ``physics`` is what a physics
    replay found (:class:`~stages.physics_record.PhysicsRecord`; None when it was not
    replayed; see :func:`add_physics`).
    """

    id: int
    stage: int
    failed: bool
    cost: float
    comment: str
    segments: tuple[Segment, ...]
    markers: tuple[Marker, ...] = ()
    failed_state: int | None = None
    physics: PhysicsRecord | None = None

    @property
    def duration(self) -> float:
        """Total time of the segments played one after the other (s)."""
        return float(sum(s.duration for s in self.segments))

    def start_times(self) -> np.ndarray:
        """When each segment starts, in seconds from the solution's start, shape (S,)."""
        durations = np.array([s.duration for s in self.segments], dtype=float)
        return np.concatenate([[0.0], np.cumsum(durations)[:-1]]) if len(durations) else durations


@dataclass(frozen=True, eq=False)
class SolutionFile:
    """A solution file, read and validated. ``scenes[0]`` is the initial scene."""

    task: TaskInfo
    robot: RobotInfo
    initial_q: np.ndarray
    scenes: tuple[Scene, ...]
    states: tuple[StateRecord, ...]
    stages: tuple[StageRecord, ...]
    solutions: tuple[SolutionRecord, ...]
    omitted_failures: int = 0
    source: str = "<memory>"
    format: str = FORMAT
    #: The task pipeline's record (the spec, the symbolic plan and the stage of each action,
    #: setup times), plain data; None for a stage tree planned without the pipeline.
    pipeline: Mapping[str, Any] | None = None

    @property
    def initial_scene(self) -> Scene:
        """The scene before anything happened."""
        return self.scenes[0]

    @property
    def successes(self) -> tuple[SolutionRecord, ...]:
        """The complete solutions, cheapest first."""
        return tuple(s for s in self.solutions if not s.failed)

    @property
    def failures(self) -> tuple[SolutionRecord, ...]:
        """The recorded failures, in order of creation."""
        return tuple(s for s in self.solutions if s.failed)

    def state(self, state_id: int) -> StateRecord:
        """The state with id ``state_id``."""
        return self.states[state_id]

    def scene_of(self, state_id: int) -> Scene:
        """The scene of state ``state_id``."""
        return self.scenes[self.states[state_id].scene]

    def stage(self, stage_id: int) -> StageRecord:
        """The stage with id ``stage_id``."""
        return self.stages[stage_id]
