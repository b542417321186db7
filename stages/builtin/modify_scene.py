"""ModifyScene: attach or detach objects, allow or forbid collisions, add, remove or move
objects, without moving the robot."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.builtin._common import (
    as_names,
    checker,
    declare_robot_properties,
    pair_of,
    pose_data,
    resolve_eef,
    resolve_robot,
    robot_state_of,
)
from stages.compute import Propagator
from stages.interface import InterfaceState
from stages.properties import Source
from stages.solution import SubTrajectory
from stages.trajectory import SceneChange
from tamp.core.kinematics import attach_object, frame_pose
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.state import RobotState
from tamp.core.transforms import as_pose
from tamp.errors import InputError

__all__ = ["ModifyScene"]

_INVERSE = {
    "attach": "detach",
    "detach": "attach",
    "allow_collision": "forbid_collision",
    "forbid_collision": "allow_collision",
    "add": "remove",
}


@dataclass(frozen=True, eq=False)
class _Operation:
    """One change: ``action`` on ``objects`` (None: the stage's ``object`` property), with
    the link, the other side of a collision rule, a new object or a pose."""

    action: str
    objects: tuple[str, ...] | None
    link: str | None = None
    touch_links: tuple[str, ...] | None = None
    others: tuple[str, ...] | None = None  # the second side of a collision rule (None: eef)
    world_object: WorldObject | None = None
    X_WO: np.ndarray | None = None


class ModifyScene(Propagator):
    """Changes the scene, not the robot; propagates either way (cost 0).

    Configure with the methods below (each returns the stage). All operations of one stage
    are of one kind, so that its solution is one :class:`~stages.trajectory.SceneChange`;
    use one stage per kind (MTC's pick does the same: "allow collision", then "attach").
    Where an object name is left out, the stage's ``object`` property is used (set by hand,
    from the incoming state or from the parent).

    After the change the robot must be free of collisions in the new scene; otherwise the
    change is a failure ("in collision after the change: panda_hand - bottle"). A change that
    cannot be made (the object is not in the scene, not attached) is a failure that says why.
    Backwards (when a generator comes after it) the inverse change is applied to the later
    state: attach and detach, allow and forbid swap, an added object is removed; removing and
    moving objects cannot be undone and are failures there.
    """

    def __init__(self, name: str, *, robot: RobotModel | None = None, **options: Any) -> None:
        super().__init__(name, **options)
        p = self.properties
        declare_robot_properties(p, eef=True)
        p.declare(
            "object",
            type=str,
            init_from=Source.PARENT | Source.INTERFACE,
            description="object the operations without a name apply to",
        )
        if robot is not None:
            p["robot"] = robot
        self.operations: list[_Operation] = []

    # ------------------------------------------------------------------ configuration
    def _add(self, op: _Operation) -> ModifyScene:
        if self.operations and self.operations[0].action != op.action:
            raise InputError(
                f"ModifyScene {self.name!r} already does {self.operations[0].action}; a stage "
                f"makes one kind of change (add another ModifyScene for {op.action})"
            )
        self.operations.append(op)
        return self

    def attach(
        self,
        objects: str | Iterable[str] | None = None,
        *,
        link: str | None = None,
        touch_links: Iterable[str] | None = None,
    ) -> ModifyScene:
        """Attach world object(s) to ``link`` (default: the end effector's parent link) where
        they are now; ``touch_links`` may touch them (default: the end effector's links)."""
        names = None if objects is None else as_names(objects, "attach")
        touch = None if touch_links is None else tuple(touch_links)
        return self._add(_Operation("attach", names, link=link, touch_links=touch))

    def detach(self, objects: str | Iterable[str] | None = None) -> ModifyScene:
        """Put attached object(s) back into the world where they are now."""
        names = None if objects is None else as_names(objects, "detach")
        return self._add(_Operation("detach", names))

    def allow_collisions(
        self, first: str | Iterable[str] | None = None, second: str | Iterable[str] | None = None
    ) -> ModifyScene:
        """Allow collisions between every name of ``first`` (default: the ``object``
        property) and every name of ``second`` (default: the end effector's links)."""
        names = None if first is None else as_names(first, "allow_collisions")
        others = None if second is None else as_names(second, "allow_collisions")
        return self._add(_Operation("allow_collision", names, others=others))

    def forbid_collisions(
        self, first: str | Iterable[str] | None = None, second: str | Iterable[str] | None = None
    ) -> ModifyScene:
        """Make collisions between ``first`` and ``second`` count again (defaults as for
        :meth:`allow_collisions`)."""
        names = None if first is None else as_names(first, "forbid_collisions")
        others = None if second is None else as_names(second, "forbid_collisions")
        return self._add(_Operation("forbid_collision", names, others=others))

    def add_object(self, obj: WorldObject) -> ModifyScene:
        """Add a world object (or replace the one of the same name)."""
        if not isinstance(obj, WorldObject):
            raise InputError(f"add_object needs a WorldObject, got {type(obj).__name__}")
        return self._add(_Operation("add", (obj.name,), world_object=obj))

    def remove_object(self, names: str | Iterable[str] | None = None) -> ModifyScene:
        """Remove world or attached object(s)."""
        objs = None if names is None else as_names(names, "remove_object")
        return self._add(_Operation("remove", objs))

    def move_object(self, name: str | None, X_WO: np.ndarray) -> ModifyScene:
        """Move a world object to the world pose ``X_WO`` (4x4, m)."""
        names = None if name is None else as_names(name, "move_object")
        X = as_pose(X_WO, f"move_object {name!r}")
        return self._add(_Operation("move", names, X_WO=X))

    # ------------------------------------------------------------------ planning
    def init(self) -> None:
        if not self.operations:
            raise InputError("no scene change is configured (call attach, allow_collisions, ...)")
        self._robot = resolve_robot(self)

    def compute_forward(self, start: InterfaceState[Any]) -> None:
        state = robot_state_of(self, start.state)
        end, sol = self._apply(state, backward=False)
        self.send_forward(start, self._state(end, start), sol)

    def compute_backward(self, end: InterfaceState[Any]) -> None:
        state = robot_state_of(self, end.state)
        before, sol = self._apply(state, backward=True)
        self.send_backward(self._state(before, end), end, sol)

    def _state(self, state: RobotState, source: InterfaceState[Any]) -> InterfaceState[Any]:
        return InterfaceState(state)  # forwarded properties are copied by the framework

    def _objects(self, op: _Operation) -> tuple[str, ...]:
        if op.objects is not None:
            return op.objects
        name = self.properties.get("object")
        if name is None:
            raise InputError("no object is named and the stage's 'object' property is unset")
        return (name,)

    def _apply(self, state: RobotState, *, backward: bool) -> tuple[RobotState, SubTrajectory]:
        """The state after (forward) or before (backward) the change, and the solution."""
        robot = self._robot
        ops = list(reversed(self.operations)) if backward else list(self.operations)
        action = self.operations[0].action
        scene = state.scene
        try:
            # each object once, in order (two operations on one object name it once)
            objects = list(dict.fromkeys(n for op in self.operations for n in self._objects(op)))
            for op in ops:
                kind = op.action
                if backward:
                    if kind not in _INVERSE:
                        raise InputError(
                            f"cannot apply {kind} backwards (the object's earlier state is "
                            "unknown); put this stage after the generator"
                        )
                    kind = _INVERSE[kind]
                scene = self._do(robot, state.with_scene(scene), op, kind)
        except InputError as error:
            return state, SubTrajectory.failure(f"{action} failed: {error}")
        changed = state.with_scene(scene)
        before, after = (changed, state) if backward else (state, changed)
        change = SceneChange(action, tuple(objects), self._details(action, objects, before, after))
        check = checker(robot, changed)
        if not check.is_valid(changed.q):
            return changed, SubTrajectory.failure(
                f"in collision after the change: {pair_of(check, changed.q)}"
            )
        return changed, SubTrajectory(scene_change=change, comment=action.replace("_", " "))

    def _eef_links(self, robot: RobotModel) -> tuple[str, ...]:
        return tuple(resolve_eef(self, robot).links)

    def _do(self, robot: RobotModel, state: RobotState, op: _Operation, kind: str) -> Scene:
        scene = state.scene
        names = self._objects(op)
        if kind == "attach":
            link = op.link or resolve_eef(self, robot).parent_link
            touch = op.touch_links
            if touch is None:
                touch = self._eef_links(robot)
            for name in names:
                scene = attach_object(robot, state.with_scene(scene), name, link, touch)
            return scene
        if kind == "detach":
            for name in names:
                a = scene.attachment(name)
                X_WO = frame_pose(robot, state.q, a.link) @ a.X_LO
                scene = scene.detached(name, X_WO)
            return scene
        if kind in ("allow_collision", "forbid_collision"):
            others = op.others if op.others is not None else self._eef_links(robot)
            for a in names:
                for b in others:
                    if a == b:
                        continue
                    scene = (
                        scene.allowing(a, b)
                        if kind == "allow_collision"
                        else scene.forbidding(a, b)
                    )
            return scene
        if kind == "add":
            assert op.world_object is not None
            return scene.with_object(op.world_object)
        if kind == "remove":
            for name in names:
                scene = scene.without_object(name)
            return scene
        if kind == "move":
            assert op.X_WO is not None
            for name in names:
                scene = scene.moved(name, op.X_WO)
            return scene
        raise InputError(f"unknown scene change {kind!r}")

    def _details(
        self, action: str, objects: list[str], before: RobotState, after: RobotState
    ) -> dict[str, Any]:
        """Plain data about the forward change (in time order), for the solution file."""
        if action in ("allow_collision", "forbid_collision"):
            pairs = sorted(sorted(p) for p in before.scene.allowed ^ after.scene.allowed)
            return {"pairs": pairs}
        per: dict[str, dict[str, Any]] = {}
        for name in objects:
            if action == "attach":
                a = after.scene.attachment(name)
                per[name] = {
                    "link": a.link,
                    "X_LO": pose_data(a.X_LO),
                    "touch_links": list(a.touch_links),
                }
            elif action in ("detach", "move"):
                per[name] = {"X_WO": pose_data(after.scene.object(name).X_WO)}
            elif action == "add":
                per[name] = {"object": after.scene.object(name).to_dict()}
            else:
                per[name] = {}
        if len(per) == 1:
            return next(iter(per.values()))
        return {"objects": per}
