"""Reading a solution file: :func:`read_solution_file` and :func:`parse_solution_document`.

Every value is validated as it is read; a bad document raises
:class:`~tamp.errors.InputError` naming the file, the JSON path of the bad key (such as
``$.solutions[2].segments[0].trajectory.times``) and what was expected. This module imports
only the kernel (``tamp``): reading a file loads neither the stage framework nor a planner.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from tamp.core.scene import Scene
from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory
from tamp.solution_file.controller import Controller
from tamp.solution_file.physics import PhysicsRecord
from tamp.solution_file.records import (
    FORMAT,
    SEGMENT_KINDS,
    RobotInfo,
    Segment,
    SolutionFile,
    SolutionRecord,
    StageRecord,
    StateRecord,
    TaskInfo,
)
from tamp.solution_file.values import Marker, SceneChange

__all__ = ["parse_solution_document", "read_solution_file"]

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
