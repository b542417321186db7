"""The solution file's writer: a planned :class:`~stages.task.Task` as a solution file.

The format itself (the typed values, the validating reader, :func:`add_physics`) lives in
:mod:`tamp.solution_file`, which imports only the kernel, so that the viewer, the physics
replay and any outside checker read a file without loading the stage framework. This module
is its writer, beside the framework it reads:

- :func:`solution_document` turns a planned task (with the robot and the initial state) into
  the plain-data document; :func:`write_solution_file` writes it (atomically).

The format's names (:class:`SolutionFile`, :func:`read_solution_file`, ...) are re-exported
here for existing callers.

The file is lean: every distinct scene is stored once (``scenes``), and each interface state
is a joint vector plus the index of its scene. Robot states must look like the kernel's
:class:`~tamp.core.state.RobotState` (a ``q`` and a ``scene``).
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from stages.compute import Propagator
from stages.connector import Connector
from stages.flags import Direction
from stages.interface import InterfaceState
from stages.introspection import stage_dict, statistics_dict
from stages.solution import Solution, SubTrajectory
from tamp.core.scene import Scene
from tamp.errors import InputError
from tamp.solution_file import (
    FORMAT,
    RobotInfo,
    Segment,
    SolutionFile,
    SolutionRecord,
    StageRecord,
    StateRecord,
    TaskInfo,
    add_physics,
    parse_solution_document,
    read_solution_file,
)
from tamp.solution_file.json_values import finite_or_none, jsonable
from tamp.solution_file.storage import write_text_beside

__all__ = [
    "FORMAT",
    "RobotInfo",
    "Segment",
    "SolutionFile",
    "SolutionRecord",
    "StageRecord",
    "StateRecord",
    "TaskInfo",
    "add_physics",
    "parse_solution_document",
    "read_solution_file",
    "robot_info",
    "solution_document",
    "write_solution_file",
]

log = logging.getLogger(__name__)


def robot_info(robot: Any) -> RobotInfo:
    """The :class:`RobotInfo` of a :class:`~tamp.core.robot_model.RobotModel`."""
    config = robot.config
    return RobotInfo(
        name=str(robot.name),
        urdf=str(config.urdf),
        package_dirs=tuple(str(d) for d in config.package_dirs),
        joint_names=tuple(robot.joint_names),
        config=str(config.source),
    )


class _Tables:
    """Numbers the distinct scenes and the interface states as the writer meets them."""

    def __init__(self, nq: int) -> None:
        self.nq = nq
        self.scenes: list[dict[str, Any]] = []
        self._scene_by_id: dict[int, int] = {}
        self._scene_by_text: dict[str, int] = {}
        self._keep: list[Any] = []  # keeps keyed objects alive so their ids stay unique
        self.states: list[dict[str, Any]] = []
        self._state_by_id: dict[int, int] = {}

    def scene(self, scene: Any, what: str) -> int:
        key = id(scene)
        index = self._scene_by_id.get(key)
        if index is not None:
            return index
        if not isinstance(scene, Scene):
            raise InputError(f"{what}: the robot state's scene is a {type(scene).__name__}")
        data = jsonable(scene.to_dict())
        text = json.dumps(data, sort_keys=True)
        index = self._scene_by_text.get(text)
        if index is None:
            index = len(self.scenes)
            self.scenes.append(data)
            self._scene_by_text[text] = index
        self._scene_by_id[key] = index
        self._keep.append(scene)
        return index

    def robot_state(self, state: Any, what: str) -> tuple[list[float], int]:
        q = getattr(state, "q", None)
        scene = getattr(state, "scene", None)
        if q is None or scene is None:
            raise InputError(
                f"{what}: a robot state needs a joint vector 'q' and a 'scene' "
                f"(tamp.core.state.RobotState), got {type(state).__name__}"
            )
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.nq,) or not np.isfinite(q).all():
            raise InputError(
                f"{what}: joint vector of shape {q.shape}, expected {self.nq} finite values"
            )
        return q.tolist(), self.scene(scene, what)

    def state(self, state: InterfaceState[Any] | None, what: str) -> int | None:
        if state is None:
            return None
        key = id(state)
        index = self._state_by_id.get(key)
        if index is None:
            q, scene = self.robot_state(state.state, what)
            index = len(self.states)
            self.states.append(
                {"id": index, "q": q, "scene": scene, "properties": jsonable(state.properties)}
            )
            self._state_by_id[key] = index
            self._keep.append(state)
        return index


def _failed_state(solution: Solution) -> InterfaceState[Any] | None:
    """Where a failure happened: the state its stage made (see SolutionRecord)."""
    creator = solution.creator
    if isinstance(creator, Connector):
        return solution.start or solution.end
    if isinstance(creator, Propagator) and creator.resolved_direction is Direction.BACKWARD:
        return solution.start or solution.end
    return solution.end or solution.start


def _segment(sub: SubTrajectory, tables: _Tables, what: str) -> dict[str, Any]:
    creator = sub.creator
    start = tables.state(sub.start, f"{what} (start state)")
    end = tables.state(sub.end, f"{what} (end state)")
    if sub.trajectory is not None:
        kind = "trajectory"
    elif sub.scene_change is not None:
        kind = "scene_change"
    else:
        kind = "state"
    # the rules in force: after a scene change, else during the segment
    if kind == "scene_change":
        ref = end if end is not None else start
    else:
        ref = start if start is not None else end
    allowed = (
        [] if ref is None else tables.scenes[tables.states[ref]["scene"]]["allowed_collisions"]
    )
    return {
        "stage": None if creator is None else creator.id,
        "stage_name": "" if creator is None else creator.name,
        "solution": sub.id,
        "kind": kind,
        "start": start,
        "end": end,
        "trajectory": None if sub.trajectory is None else sub.trajectory.to_dict(),
        "scene_change": None if sub.scene_change is None else sub.scene_change.to_dict(),
        "allowed_collisions": allowed,
        "cost": finite_or_none(sub.cost),
        "comment": sub.comment,
        "markers": [m.to_dict() for m in sub.markers],
        "controller": None if sub.controller is None else sub.controller.to_dict(),
    }


def _solution(solution: Solution, tables: _Tables) -> dict[str, Any]:
    what = f"solution {solution.id}"
    failed = solution.is_failure
    d: dict[str, Any] = {
        "id": solution.id,
        "stage": None if solution.creator is None else solution.creator.id,
        "failed": failed,
        "cost": finite_or_none(solution.cost),
        "comment": solution.comment,
        "markers": [m.to_dict() for m in solution.markers],
        "segments": [_segment(s, tables, what) for s in solution.sub_trajectories()],
    }
    if failed:
        d["failed_state"] = tables.state(_failed_state(solution), f"{what} (failed state)")
    return d


def solution_document(
    task: Any,
    result: Any = None,
    robot: Any = None,
    initial_state: Any = None,
    *,
    description: str = "",
    seed: int | None = None,
    timeout: float | None = None,
    max_solutions: int | None = None,
    max_failures: int | None = None,
    pipeline: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The solution-file document (plain JSON-ready data) of ``task``'s last planning run.

    ``result`` is what ``task.plan`` returned (default ``task.last_result``); ``robot`` the
    :class:`~tamp.core.robot_model.RobotModel` (or a :class:`RobotInfo`); ``initial_state``
    the :class:`~tamp.core.state.RobotState` planning started from. ``seed``, ``timeout``
    (s) and ``max_solutions`` are what ``plan`` was given (``seed`` defaults to the task's
    last seed). ``max_failures`` keeps only the first that many failures (None: all); the
    number left out is recorded.

    Raises InputError for a robot state without ``q``/``scene`` or with the wrong length.
    """
    if robot is None or initial_state is None:
        raise InputError("solution_document needs the robot and the initial state")
    info = robot if isinstance(robot, RobotInfo) else robot_info(robot)
    result = task.last_result if result is None else result
    tables = _Tables(len(info.joint_names))
    initial_q, initial_scene = tables.robot_state(initial_state, "initial state")  # scene 0

    stages = list(task.walk())
    stage_entries = []
    for stage in stages:
        entry = stage_dict(stage)
        entry["properties"] = jsonable(entry["properties"])
        entry["statistics"] = statistics_dict(stage)
        stage_entries.append(entry)

    successes = list(result.solutions) if result is not None else list(task.solutions)
    failures = [s for s in task.all_solutions if s.is_failure]
    omitted = 0
    if max_failures is not None:
        if max_failures < 0:
            raise InputError(f"max_failures must be >= 0 or None, got {max_failures!r}")
        omitted = max(0, len(failures) - max_failures)
        failures = failures[:max_failures]
    solutions = [_solution(s, tables) for s in successes]
    solutions += [_solution(s, tables) for s in failures]

    if seed is None:
        run = getattr(task, "run", None)
        seed = None if run is None else run.seed  # what the last plan() was given
    explanation = None
    if result is not None and getattr(result, "explanation", None) is not None:
        explanation = str(result.explanation)
    doc: dict[str, Any] = {
        "format": FORMAT,
        "task": {
            "name": task.name,
            "description": description,
            "seed": seed,
            "timeout": None if timeout is None else finite_or_none(float(timeout)),
            "max_solutions": max_solutions,
            "stop_reason": None if result is None else result.reason.value,
            "elapsed": None if result is None else float(result.elapsed),
            "steps": None if result is None else int(result.steps),
            "explanation": explanation,
        },
        "robot": {
            "name": info.name,
            "urdf": info.urdf,
            "package_dirs": list(info.package_dirs),
            "joint_names": list(info.joint_names),
            "config": info.config,
        },
        "initial": {"q": initial_q, "scene": initial_scene},
        "scenes": tables.scenes,
        "states": tables.states,
        "stages": stage_entries,
        "solutions": solutions,
        "omitted_failures": omitted,
    }
    if pipeline is not None:
        doc["pipeline"] = jsonable(dict(pipeline))
    return doc


def write_solution_file(
    path: str | os.PathLike[str],
    task: Any,
    result: Any,
    robot: Any,
    initial_state: Any,
    *,
    indent: int | None = None,
    **options: Any,
) -> Path:
    """Write the solution file of ``task``'s last run to ``path`` (atomically: a reader never
    sees half a file) and return the path. ``options`` go to :func:`solution_document`
    (``description``, ``seed``, ``timeout``, ``max_solutions``, ``max_failures``).

    The file gets the permissions of any new file (``0o666`` less the umask: ``0o644`` with
    the usual umask), so the viewer or a colleague can read it. If anything fails, ``path`` is
    left as it was and no temporary file is left beside it."""
    doc = solution_document(task, result, robot, initial_state, **options)
    text = json.dumps(doc, allow_nan=False, indent=indent)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text_beside(out, text)
    log.info(
        "wrote solution file %s (%d bytes, %d solutions)", out, len(text), len(doc["solutions"])
    )
    return out
