"""The solution file: one JSON document with everything a planning run produced.

``"format": "tamp-solution/1"``; the layout is documented in docs/solution_file.md. The viewer,
the physics replay and any outside checker read only this file.

- :func:`solution_document` turns a planned :class:`~stages.task.Task` (with the robot and the
  initial state) into the plain-data document; :func:`write_solution_file` writes it.
- :func:`read_solution_file` (or :func:`parse_solution_document`) reads it back as typed,
  validated values (:class:`SolutionFile`); a bad document raises
  :class:`~tamp.errors.InputError` naming the file, the JSON path of the bad key (such as
  ``$.solutions[2].segments[0].trajectory.times``) and what was expected.

The file is lean: every distinct scene is stored once (``scenes``), and each interface state
is a joint vector plus the index of its scene. Robot states must look like the kernel's
:class:`~tamp.core.state.RobotState` (a ``q`` and a ``scene``).

Units and frames as everywhere (docs/conventions.md): seconds, metres, radians; poses of scene
objects are ``{"xyz", "wxyz"}`` in the world frame, attached objects in their link's frame.
"""

from __future__ import annotations

import json
import logging
import math
import os
import secrets
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from stages._json import finite_or_none, jsonable
from stages.compute import Propagator
from stages.connector import Connector
from stages.controller import Controller
from stages.flags import Direction
from stages.interface import InterfaceState
from stages.introspection import stage_dict, statistics_dict
from stages.physics_record import PhysicsRecord
from stages.solution import Solution, SubTrajectory
from stages.trajectory import JointTrajectory, Marker, SceneChange
from tamp.core.scene import Scene
from tamp.errors import InputError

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

#: Version tag of the solution file layout.
FORMAT = "tamp-solution/1"

#: Segment kinds: a timed joint trajectory, a scene change, or a single state.
SEGMENT_KINDS = ("trajectory", "scene_change", "state")


# ============================================================================ typed values


@dataclass(frozen=True)
class TaskInfo:
    """What was asked and how planning ended.

    ``seed`` and ``timeout`` (the wall-clock planning budget, s; None: none) are as given to
    ``Task.plan``; ``stop_reason`` is the :class:`~stages.stage.StopReason` value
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


# ============================================================================ writing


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
        seed = getattr(task, "_seed", None)  # what the last plan() was given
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
    fd, tmp = _create_beside(out)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    log.info(
        "wrote solution file %s (%d bytes, %d solutions)", out, len(text), len(doc["solutions"])
    )
    return out


def _create_beside(out: Path) -> tuple[int, str]:
    """A new, empty, uniquely named file in ``out``'s folder, opened for writing: ``(fd,
    path)``. Unlike ``tempfile.mkstemp`` (always ``0o600``, private) it is created with
    ``0o666`` and the kernel applies the umask, as for any new file; setting the mode
    afterwards from ``os.umask`` would need to change the process-wide umask to read it."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = out.parent / f".{out.name}.{secrets.token_hex(4)}"  # as long as mkstemp's
        try:
            return os.open(tmp, flags, 0o666), str(tmp)
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {out}")


def add_physics(
    path: str | os.PathLike[str], physics: Mapping[int, PhysicsRecord | Mapping[str, Any]]
) -> Path:
    """Store physics replay results in the solution file at ``path``: ``physics`` maps a
    solution's ``id`` to its :class:`~stages.physics_record.PhysicsRecord` (or the same as
    plain data), kept under that solution record's ``physics`` key (replacing an earlier one).
    The file is validated before and after and rewritten atomically; raises InputError for an
    unreadable file, an unknown solution id or a malformed record."""
    out = Path(path)
    read_solution_file(out)  # a valid file to begin with, with clear errors otherwise
    data = json.loads(out.read_text(encoding="utf-8"))
    by_id = {s["id"]: s for s in data["solutions"]}
    for solution_id, record in physics.items():
        if solution_id not in by_id:
            raise InputError(f"no solution with id {solution_id}", where=str(out))
        if not isinstance(record, PhysicsRecord):
            record = PhysicsRecord.from_dict(record, f"solution {solution_id}: physics")
        by_id[solution_id]["physics"] = record.to_dict()
    parse_solution_document(data, str(out))  # what is written reads back
    text = json.dumps(data, allow_nan=False)
    fd, tmp = _create_beside(out)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    log.info("stored the physics replay of %d solution(s) in %s", len(physics), out)
    return out


# ============================================================================ reading

_MISSING = object()


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, int | float):
        if isinstance(value, int) and value.bit_length() > 128:  # repr refuses > 4300 digits
            return f"an integer of {value.bit_length()} bits"
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value[:40]!r}"
    if isinstance(value, list):
        return f"an array of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


class _Reader:
    """Typed access to the JSON tree; every error names the file and the JSON path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> InputError:
        return InputError(f"{path}: {message}", where=self.source)

    def expected(self, path: str, what: str, value: Any = _MISSING) -> InputError:
        got = "it is missing" if value is _MISSING else f"got {_describe(value)}"
        return self.fail(path, f"expected {what}, {got}")

    def obj(self, value: Any, path: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.expected(path, "an object", value)
        return value

    def array(self, value: Any, path: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.expected(path, "an array", value)
        return value

    def req(
        self, d: Mapping[str, Any], name: str, path: str, check: Callable[[Any, str], Any]
    ) -> Any:
        """``check(d[name])``; a missing key is an error saying what was expected."""
        sub = f"{path}.{name}"
        if name not in d:
            raise self.expected(sub, _WHAT.get(getattr(check, "__name__", ""), "a value"))
        return check(d[name], sub)

    def opt(
        self,
        d: Mapping[str, Any],
        name: str,
        path: str,
        check: Callable[[Any, str], Any],
        default: Any = None,
    ) -> Any:
        """``check(d[name])``, or ``default`` when the key is missing or null."""
        value = d.get(name)
        return default if value is None else check(value, f"{path}.{name}")

    def string(self, value: Any, path: str) -> str:
        if not isinstance(value, str):
            raise self.expected(path, "a string", value)
        return value

    def number(self, value: Any, path: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.expected(path, "a finite number", value)
        try:
            number = float(value)  # an integer beyond 1.8e308 overflows
        except OverflowError:
            raise self.expected(path, "a finite number", value) from None
        if not math.isfinite(number):
            raise self.expected(path, "a finite number", value)
        return number

    def integer(self, value: Any, path: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.expected(path, "an integer", value)
        return value

    def boolean(self, value: Any, path: str) -> bool:
        if not isinstance(value, bool):
            raise self.expected(path, "true or false", value)
        return value

    def strings(self, value: Any, path: str) -> tuple[str, ...]:
        return tuple(self.string(v, f"{path}[{i}]") for i, v in enumerate(self.array(value, path)))

    def integers(self, value: Any, path: str) -> tuple[int, ...]:
        return tuple(self.integer(v, f"{path}[{i}]") for i, v in enumerate(self.array(value, path)))

    def vector(self, value: Any, path: str, size: int) -> np.ndarray:
        items = self.array(value, path)
        if len(items) != size:
            raise self.expected(path, f"an array of {size} numbers", value)
        return np.array([self.number(v, f"{path}[{i}]") for i, v in enumerate(items)])

    def index(self, value: Any, path: str, size: int, what: str) -> int:
        i = self.integer(value, path)
        if not 0 <= i < size:
            raise self.fail(path, f"{what} {i} does not exist (there are {size})")
        return i


#: what each check expects, for the error about a missing key
_WHAT = {
    "obj": "an object",
    "array": "an array",
    "string": "a string",
    "number": "a finite number",
    "integer": "an integer",
    "boolean": "true or false",
    "strings": "an array of strings",
    "integers": "an array of integers",
}


class _Parser:
    def __init__(self, data: Any, source: str) -> None:
        self.r = _Reader(source)
        self.data = data
        self.source = source

    def key(
        self, d: Mapping[str, Any], name: str, path: str, check: Callable[[Any, str], Any]
    ) -> Any:
        return self.r.req(d, name, path, check)

    def parse(self) -> SolutionFile:
        r = self.r
        root = r.obj(self.data, "$")
        fmt = self.key(root, "format", "$", r.string)
        if fmt != FORMAT:
            raise r.fail("$.format", f"unsupported format {fmt!r}; this reader reads {FORMAT!r}")
        task = self.task(self.key(root, "task", "$", r.obj))
        robot = self.robot(self.key(root, "robot", "$", r.obj))
        nq = len(robot.joint_names)
        scenes = self.scenes(self.key(root, "scenes", "$", r.array))
        initial = self.key(root, "initial", "$", r.obj)
        initial_q = r.vector(self.key(initial, "q", "$.initial", r.array), "$.initial.q", nq)
        r.index(
            self.key(initial, "scene", "$.initial", r.integer),
            "$.initial.scene",
            len(scenes),
            "scene",
        )
        states = self.states(self.key(root, "states", "$", r.array), nq, len(scenes))
        stages = self.stages(self.key(root, "stages", "$", r.array))
        solutions = tuple(
            self.solution(s, f"$.solutions[{i}]", robot, states, scenes, stages)
            for i, s in enumerate(self.key(root, "solutions", "$", r.array))
        )
        omitted = r.opt(root, "omitted_failures", "$", r.integer, 0)
        pipeline = r.opt(root, "pipeline", "$", r.obj)
        initial_q.setflags(write=False)
        return SolutionFile(
            task=task,
            robot=robot,
            initial_q=initial_q,
            scenes=scenes,
            states=states,
            stages=stages,
            solutions=solutions,
            omitted_failures=omitted,
            pipeline=pipeline,
            source=self.source,
            format=fmt,
        )

    def task(self, d: dict[str, Any]) -> TaskInfo:
        r, p = self.r, "$.task"
        return TaskInfo(
            name=self.key(d, "name", p, r.string),
            description=r.opt(d, "description", p, r.string, ""),
            seed=r.opt(d, "seed", p, r.integer),
            timeout=r.opt(d, "timeout", p, r.number),
            max_solutions=r.opt(d, "max_solutions", p, r.integer),
            stop_reason=r.opt(d, "stop_reason", p, r.string),
            elapsed=r.opt(d, "elapsed", p, r.number),
            steps=r.opt(d, "steps", p, r.integer),
            explanation=r.opt(d, "explanation", p, r.string),
        )

    def robot(self, d: dict[str, Any]) -> RobotInfo:
        r, p = self.r, "$.robot"
        names = self.key(d, "joint_names", p, r.strings)
        if not names:
            raise r.fail(f"{p}.joint_names", "expected at least one joint name")
        if len(set(names)) != len(names):
            raise r.fail(f"{p}.joint_names", f"a joint is named twice: {list(names)}")
        return RobotInfo(
            name=self.key(d, "name", p, r.string),
            urdf=r.opt(d, "urdf", p, r.string, ""),
            package_dirs=r.opt(d, "package_dirs", p, r.strings, ()),
            joint_names=names,
            config=r.opt(d, "config", p, r.string, ""),
        )

    def scenes(self, items: list[Any]) -> tuple[Scene, ...]:
        r = self.r
        if not items:
            raise r.fail("$.scenes", "expected at least one scene (the initial scene)")
        out = []
        for i, item in enumerate(items):
            path = f"$.scenes[{i}]"
            d = r.obj(item, path)
            for j, obj in enumerate(r.array(d.get("objects", []), f"{path}.objects")):
                self._world_object(obj, f"{path}.objects[{j}]")
            for j, att in enumerate(r.array(d.get("attached", []), f"{path}.attached")):
                a = r.obj(att, f"{path}.attached[{j}]")
                self._world_object(
                    self.key(a, "object", f"{path}.attached[{j}]", r.obj),
                    f"{path}.attached[{j}].object",
                )
                self.key(a, "link", f"{path}.attached[{j}]", r.string)
                self._pose(
                    self.key(a, "pose_in_link", f"{path}.attached[{j}]", r.obj),
                    f"{path}.attached[{j}].pose_in_link",
                )
            for j, pair in enumerate(
                r.array(d.get("allowed_collisions", []), f"{path}.allowed_collisions")
            ):
                names = r.strings(pair, f"{path}.allowed_collisions[{j}]")
                if len(names) != 2:
                    raise r.expected(f"{path}.allowed_collisions[{j}]", "a pair of names", pair)
            try:
                out.append(Scene.from_dict(d))
            except InputError as error:
                raise r.fail(path, str(error)) from None
            except (KeyError, TypeError, ValueError, ArithmeticError) as error:
                raise r.fail(path, f"not a valid scene: {error!r}") from None
        return tuple(out)

    def _world_object(self, value: Any, path: str) -> None:
        r = self.r
        d = r.obj(value, path)
        self.key(d, "name", path, r.string)
        shape = self.key(d, "shape", path, r.obj)
        self.key(shape, "type", f"{path}.shape", r.string)
        self._pose(self.key(d, "pose", path, r.obj), f"{path}.pose")

    def _pose(self, d: dict[str, Any], path: str) -> None:
        self.r.vector(self.key(d, "xyz", path, self.r.array), f"{path}.xyz", 3)
        if d.get("wxyz") is not None:
            self.r.vector(d["wxyz"], f"{path}.wxyz", 4)

    def states(self, items: list[Any], nq: int, num_scenes: int) -> tuple[StateRecord, ...]:
        r = self.r
        out = []
        for i, item in enumerate(items):
            path = f"$.states[{i}]"
            d = r.obj(item, path)
            sid = self.key(d, "id", path, r.integer)
            if sid != i:
                raise r.fail(
                    f"{path}.id", f"expected {i} (states are numbered in order), got {sid}"
                )
            q = r.vector(self.key(d, "q", path, r.array), f"{path}.q", nq)
            q.setflags(write=False)
            scene = r.index(
                self.key(d, "scene", path, r.integer), f"{path}.scene", num_scenes, "scene"
            )
            props = r.opt(d, "properties", path, r.obj, {})
            out.append(StateRecord(i, q, scene, MappingProxyType(dict(props))))
        return tuple(out)

    def stages(self, items: list[Any]) -> tuple[StageRecord, ...]:
        r = self.r
        if not items:
            raise r.fail("$.stages", "expected at least one stage (the task)")
        out = []
        for i, item in enumerate(items):
            path = f"$.stages[{i}]"
            d = r.obj(item, path)
            sid = self.key(d, "id", path, r.integer)
            if sid != i:
                raise r.fail(
                    f"{path}.id", f"expected {i} (stages are numbered in pre-order), got {sid}"
                )
            parent = r.opt(d, "parent", path, r.integer)
            if parent is not None and not 0 <= parent < len(items):
                raise r.fail(f"{path}.parent", f"stage {parent} does not exist")
            children = r.opt(d, "children", path, r.integers, ())
            for j, c in enumerate(children):
                if not 0 <= c < len(items):
                    raise r.fail(f"{path}.children[{j}]", f"stage {c} does not exist")
            interface = r.opt(d, "interface", path, r.obj, {})
            stats = self.key(d, "statistics", path, r.obj)
            sp = f"{path}.statistics"
            out.append(
                StageRecord(
                    id=i,
                    parent=parent,
                    name=self.key(d, "name", path, r.string),
                    path=self.key(d, "path", path, r.string),
                    kind=self.key(d, "kind", path, r.string),
                    class_name=r.opt(d, "class", path, r.string, ""),
                    children=children,
                    interface=r.opt(interface, "text", f"{path}.interface", r.string, ""),
                    direction=r.opt(d, "direction", path, r.string),
                    properties=MappingProxyType(dict(r.opt(d, "properties", path, r.obj, {}))),
                    solved=self.key(stats, "solved", sp, r.integer),
                    failed=self.key(stats, "failed", sp, r.integer),
                    runs=self.key(stats, "runs", sp, r.integer),
                    compute_time=self.key(stats, "compute_time", sp, r.number),
                    solution_ids=r.opt(stats, "solutions", sp, r.integers, ()),
                    failure_ids=r.opt(stats, "failures", sp, r.integers, ()),
                    pending_pairs=r.opt(stats, "pending_pairs", sp, r.integer),
                    dropped_pairs=r.opt(stats, "dropped_pairs", sp, r.integer),
                )
            )
        return tuple(out)

    def markers(self, value: Any, path: str) -> tuple[Marker, ...]:
        out = []
        for i, m in enumerate(self.r.array(value, path)):
            d = self.r.obj(m, f"{path}[{i}]")
            self.key(d, "kind", f"{path}[{i}]", self.r.string)
            try:
                out.append(Marker.from_dict(d))
            except InputError as error:
                raise self.r.fail(f"{path}[{i}]", str(error)) from None
        return tuple(out)

    def solution(
        self,
        item: Any,
        path: str,
        robot: RobotInfo,
        states: Sequence[StateRecord],
        scenes: Sequence[Scene],
        stages: Sequence[StageRecord],
    ) -> SolutionRecord:
        r = self.r
        d = r.obj(item, path)
        failed = self.key(d, "failed", path, r.boolean)
        cost = math.inf if failed else self.key(d, "cost", path, r.number)
        segments = tuple(
            self.segment(s, f"{path}.segments[{i}]", robot, states, stages)
            for i, s in enumerate(self.key(d, "segments", path, r.array))
        )
        failed_state = r.opt(d, "failed_state", path, r.integer)
        if failed_state is not None:
            r.index(failed_state, f"{path}.failed_state", len(states), "state")
        physics = None
        if d.get("physics") is not None:
            try:
                physics = PhysicsRecord.from_dict(d["physics"], f"{path}.physics")
            except InputError as error:
                raise InputError(str(error), where=self.source) from None
            first = physics.first_drift_segment
            if first is not None and first > len(segments):  # len: the final settle
                raise r.fail(
                    f"{path}.physics.first_drift_segment",
                    f"segment {first} does not exist (there are {len(segments)})",
                )
        return SolutionRecord(
            id=self.key(d, "id", path, r.integer),
            stage=r.index(
                self.key(d, "stage", path, r.integer), f"{path}.stage", len(stages), "stage"
            ),
            failed=failed,
            cost=cost,
            comment=r.opt(d, "comment", path, r.string, ""),
            segments=segments,
            markers=self.markers(d.get("markers", []), f"{path}.markers"),
            failed_state=failed_state,
            physics=physics,
        )

    def segment(
        self,
        item: Any,
        path: str,
        robot: RobotInfo,
        states: Sequence[StateRecord],
        stages: Sequence[StageRecord],
    ) -> Segment:
        r = self.r
        d = r.obj(item, path)
        kind = self.key(d, "kind", path, r.string)
        if kind not in SEGMENT_KINDS:
            raise r.expected(f"{path}.kind", f"one of {', '.join(SEGMENT_KINDS)}", kind)
        start = r.opt(d, "start", path, r.integer)
        end = r.opt(d, "end", path, r.integer)
        for name, value in (("start", start), ("end", end)):
            if value is not None:
                r.index(value, f"{path}.{name}", len(states), "state")
        trajectory = None
        scene_change = None
        if kind == "trajectory":
            trajectory = self.trajectory(
                self.key(d, "trajectory", path, r.obj), f"{path}.trajectory", robot
            )
        elif kind == "scene_change":
            sc = self.key(d, "scene_change", path, r.obj)
            self.key(sc, "action", f"{path}.scene_change", r.string)
            r.opt(sc, "objects", f"{path}.scene_change", r.strings)
            r.opt(sc, "details", f"{path}.scene_change", r.obj)
            try:
                scene_change = SceneChange.from_dict(sc)
            except InputError as error:
                raise r.fail(f"{path}.scene_change", str(error)) from None
        allowed = []
        for i, pair in enumerate(r.opt(d, "allowed_collisions", path, r.array, [])):
            names = r.strings(pair, f"{path}.allowed_collisions[{i}]")
            if len(names) != 2:
                raise r.expected(f"{path}.allowed_collisions[{i}]", "a pair of names", pair)
            allowed.append((names[0], names[1]))
        cost = d.get("cost")
        controller = None
        if d.get("controller") is not None:
            where = f"{path}.controller"
            try:
                controller = Controller.from_dict(d["controller"], where)
                if trajectory is None:
                    raise InputError(f"{where}: only a trajectory segment has a controller")
                controller.check_joints(len(trajectory.joint_names), where)
            except InputError as error:
                raise InputError(str(error), where=self.source) from None
        return Segment(
            stage=r.index(
                self.key(d, "stage", path, r.integer), f"{path}.stage", len(stages), "stage"
            ),
            stage_name=r.opt(d, "stage_name", path, r.string, ""),
            solution=r.opt(d, "solution", path, r.integer, 0),
            kind=kind,
            start=start,
            end=end,
            trajectory=trajectory,
            scene_change=scene_change,
            allowed_collisions=tuple(allowed),
            cost=math.inf if cost is None else r.number(cost, f"{path}.cost"),
            comment=r.opt(d, "comment", path, r.string, ""),
            markers=self.markers(d.get("markers", []), f"{path}.markers"),
            controller=controller,
        )

    def trajectory(self, d: dict[str, Any], path: str, robot: RobotInfo) -> JointTrajectory:
        r = self.r
        names = self.key(d, "joint_names", path, r.strings)
        unknown = [n for n in names if n not in robot.joint_names]
        if unknown:
            raise r.fail(
                f"{path}.joint_names",
                f"unknown joint(s) {', '.join(unknown)}; the robot's joints: "
                f"{', '.join(robot.joint_names)}",
            )
        times = self.key(d, "times", path, r.array)
        arrays = {}
        for what in ("times", "positions", "velocities", "accelerations"):
            value = times if what == "times" else d.get(what)
            if value is None:
                if what == "positions":
                    raise r.expected(f"{path}.positions", "an array")
                continue
            try:
                arrays[what] = np.array(value, dtype=float)
            except (TypeError, ValueError, OverflowError):
                raise r.expected(
                    f"{path}.{what}", "an array of numbers (rows of equal length)", value
                ) from None
        try:
            return JointTrajectory(joint_names=names, **arrays)
        except InputError as error:
            raise r.fail(path, str(error)) from None


def parse_solution_document(data: Any, source: str = "<memory>") -> SolutionFile:
    """Validate a parsed JSON document and return it as a :class:`SolutionFile`; raises
    InputError naming ``source``, the JSON path and what was expected."""
    return _Parser(data, source).parse()


def read_solution_file(path: str | os.PathLike[str]) -> SolutionFile:
    """Read and validate the solution file at ``path``; see :func:`parse_solution_document`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"solution file not found: {p}") from None
    except (OSError, UnicodeDecodeError, ValueError) as error:  # ValueError: a NUL in the path
        raise InputError(f"cannot read solution file {p}: {error}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(
            f"not valid JSON: {error.msg} (line {error.lineno}, column {error.colno})",
            where=str(p),
        ) from None
    except ValueError as error:  # an integer of more digits than int() converts
        raise InputError(f"not valid JSON: {error}", where=str(p)) from None
    except RecursionError:
        raise InputError(
            "not valid JSON: arrays and objects nested too deeply to read", where=str(p)
        ) from None
    return parse_solution_document(data, str(p))
