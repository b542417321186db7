"""Solutions: sub-trajectories made by compute stages, sequences and wrapped solutions made by
containers.

A solution connects a start and an end :class:`~stages.interface.InterfaceState`. A failure is a
solution with infinite cost and a comment saying why; it is kept (in the stage's ``failures``)
and shown, never dropped.

Stage code creates :class:`SubTrajectory` objects and hands them to ``spawn``, ``send_forward``,
``send_backward`` or ``connect``; the framework then sets ``creator``, ``start``, ``end`` and
``id`` exactly once. After that, treat a solution as read-only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

from stages._json import finite_or_none
from stages.controller import Controller
from stages.trajectory import JointTrajectory, Marker, SceneChange
from tamp.errors import InputError

if TYPE_CHECKING:
    from stages.interface import InterfaceState
    from stages.stage import Stage

__all__ = ["INF", "Solution", "SolutionSequence", "SubTrajectory", "WrappedSolution"]

INF = math.inf


class Solution:
    """Base of all solutions: cost, comment, markers, the creating stage and the end states."""

    __slots__ = ("comment", "cost", "creator", "end", "id", "markers", "start")

    kind = "solution"

    def __init__(self, cost: float = 0.0, comment: str = "", markers: Iterable[Marker] = ()):
        self.cost: float = float(cost)
        self.comment: str = comment
        self.markers: tuple[Marker, ...] = tuple(markers)
        self.creator: Stage | None = None
        self.start: InterfaceState[Any] | None = None
        self.end: InterfaceState[Any] | None = None
        #: unique within a task's planning run, from 1, in order of creation; 0 = unregistered
        self.id: int = 0

    @property
    def is_failure(self) -> bool:
        """Whether the cost is infinite (or NaN): the attempt failed."""
        return not math.isfinite(self.cost)

    def mark_as_failure(self, comment: str = "") -> None:
        """Set the cost to infinity and prepend ``comment`` to the existing one."""
        self.cost = INF
        if comment:
            self.comment = f"{comment}\n{self.comment}" if self.comment else comment

    def sub_trajectories(self) -> Iterator[SubTrajectory]:
        """The sub-trajectories in time order (what would be executed)."""
        raise NotImplementedError

    def _content_dict(self) -> dict[str, Any]:
        return {}

    def to_dict(
        self, state_id: Callable[[InterfaceState[Any]], int] | None = None
    ) -> dict[str, Any]:
        """Plain data: ids of the creator stage and of the end states, cost (None for a failure),
        comment, markers and the kind-specific content (see docs/stages.md).

        ``state_id`` numbers the interface states (default: Python's ``id``).
        """
        sid = id if state_id is None else state_id
        d: dict[str, Any] = {
            "id": self.id,
            "type": self.kind,
            "stage": None if self.creator is None else self.creator.id,
            "start": None if self.start is None else sid(self.start),
            "end": None if self.end is None else sid(self.end),
            "cost": finite_or_none(self.cost),
            "failed": self.is_failure,
            "comment": self.comment,
            "markers": [m.to_dict() for m in self.markers],
        }
        d.update(self._content_dict())
        return d

    def __repr__(self) -> str:
        who = self.creator.name if self.creator is not None else "?"
        return f"<{type(self).__name__} #{self.id} of {who!r} cost={self.cost:g}>"


class SubTrajectory(Solution):
    """The solution of a compute stage: a timed joint trajectory, a scene change, or neither
    (a generator's single state), with cost, comment and markers.

    ``controller`` (trajectories only) says how the trajectory is to be driven: a
    :class:`~stages.controller.Controller` (position, effort or compliant); None leaves it to
    the executor's defaults (docs/replay.md)."""

    __slots__ = ("controller", "scene_change", "trajectory")

    kind = "sub_trajectory"

    def __init__(
        self,
        trajectory: JointTrajectory | None = None,
        *,
        scene_change: SceneChange | None = None,
        cost: float = 0.0,
        comment: str = "",
        markers: Iterable[Marker] = (),
        controller: Controller | None = None,
    ) -> None:
        if trajectory is not None and not isinstance(trajectory, JointTrajectory):
            raise InputError(
                "SubTrajectory.trajectory must be a JointTrajectory, "
                f"got {type(trajectory).__name__}"
            )
        if scene_change is not None and not isinstance(scene_change, SceneChange):
            raise InputError(
                "SubTrajectory.scene_change must be a SceneChange, "
                f"got {type(scene_change).__name__}"
            )
        if trajectory is not None and scene_change is not None:
            raise InputError("a SubTrajectory holds a trajectory or a scene change, not both")
        if controller is not None:
            if not isinstance(controller, Controller):
                raise InputError(
                    "SubTrajectory.controller must be a stages.controller.Controller, "
                    f"got {type(controller).__name__}"
                )
            if trajectory is None:
                raise InputError("a controller drives a trajectory; this SubTrajectory has none")
            controller.check_joints(len(trajectory.joint_names), "SubTrajectory.controller")
        # (Solution.__init__, inlined: every compute call makes one)
        self.cost = float(cost)
        self.comment = comment
        self.markers = markers if type(markers) is tuple else tuple(markers)
        self.creator = None
        self.start = None
        self.end = None
        self.id = 0
        self.trajectory = trajectory
        self.scene_change = scene_change
        self.controller = controller

    @classmethod
    def failure(cls, comment: str, *, markers: Iterable[Marker] = ()) -> SubTrajectory:
        """A failed attempt: infinite cost and the reason."""
        return cls(cost=INF, comment=comment, markers=markers)

    def sub_trajectories(self) -> Iterator[SubTrajectory]:
        yield self

    def _content_dict(self) -> dict[str, Any]:
        return {
            "trajectory": None if self.trajectory is None else self.trajectory.to_dict(),
            "scene_change": None if self.scene_change is None else self.scene_change.to_dict(),
            "controller": None if self.controller is None else self.controller.to_dict(),
        }


class SolutionSequence(Solution):
    """A chain of solutions of consecutive children of a serial container."""

    __slots__ = ("children",)

    kind = "sequence"

    def __init__(self, children: Sequence[Solution], cost: float = 0.0, comment: str = "") -> None:
        super().__init__(cost, comment)
        self.children: tuple[Solution, ...] = tuple(children)

    def sub_trajectories(self) -> Iterator[SubTrajectory]:
        for child in self.children:
            yield from child.sub_trajectories()

    def _content_dict(self) -> dict[str, Any]:
        return {"children": [c.id for c in self.children]}


class WrappedSolution(Solution):
    """A child's solution as seen by a parallel container or wrapper, possibly re-costed."""

    __slots__ = ("wrapped",)

    kind = "wrapped"

    def __init__(self, wrapped: Solution, cost: float | None = None, comment: str | None = None):
        # (Solution.__init__, inlined: a parallel container wraps every solution of its
        # children)
        c = wrapped.cost if cost is None else cost
        self.cost = c if type(c) is float else float(c)
        self.comment = wrapped.comment if comment is None else comment
        self.markers = ()
        self.creator = None
        self.start = None
        self.end = None
        self.id = 0
        self.wrapped = wrapped

    def sub_trajectories(self) -> Iterator[SubTrajectory]:
        yield from self.wrapped.sub_trajectories()

    def _content_dict(self) -> dict[str, Any]:
        return {"wrapped": self.wrapped.id}
