"""The compute stages that make states: generators and propagators.

- :class:`Generator` creates states from nothing (``spawn``); it writes to both sides.
- :class:`MonitoringGenerator` is a generator fed by another stage's solutions.
- :class:`Propagator` reads a state on one side and sends a new one to the other side, forward
  (start to end), backward, or either way: then the direction is resolved from its neighbours
  when planning starts.

Write a stage by subclassing a kind and overriding its compute method(s); create states with
:class:`~stages.interface.InterfaceState` (or pass a bare robot state) and solutions with
:class:`~stages.solution.SubTrajectory`.
"""

from __future__ import annotations

import math
from typing import Any

from stages.flags import (
    END_MASK,
    GENERATE,
    PROPAGATE_BACKWARD,
    PROPAGATE_FORWARD,
    READS_END,
    READS_START,
    START_MASK,
    UNKNOWN,
    WRITES_NEXT_START,
    WRITES_PREV_END,
    Direction,
    describe,
)
from stages.interface import (
    InterfaceState,
    SortedInterface,
)
from stages.properties import PropertyMap
from stages.solution import Solution
from stages.stage import InitProblem, Stage, _as_solution, _as_state, _TaskLike
from tamp.errors import InputError

__all__ = ["Generator", "MonitoringGenerator", "Propagator"]

_isfinite = math.isfinite
_new = object.__new__
#: the priority of a new InterfaceState (see InterfaceState.__init__)
_NEW_KEY = (0, 0, 0.0, 0)


class Generator(Stage):
    """Creates states from nothing. Override :meth:`can_compute` and :meth:`compute`; in
    ``compute`` call :meth:`spawn` (or :meth:`spawn_pair`) once or more."""

    kind = "generator"
    _required = GENERATE

    def can_compute(self) -> bool:
        """Whether :meth:`compute` has more to give."""
        raise NotImplementedError(f"{type(self).__name__} must implement can_compute()")

    def compute(self) -> None:
        """Create solutions with :meth:`spawn`."""
        raise NotImplementedError(f"{type(self).__name__} must implement compute()")

    def _can_compute(self) -> bool:
        return (self._budget is None or self.compute_time < self._budget) and self.can_compute()

    def _compute(self) -> None:
        self.compute()

    def spawn(self, state: Any, solution: Solution | float = 0.0) -> None:
        """Announce ``state`` (an InterfaceState or a bare robot state) as both start and end of
        a solution; ``solution`` is a SubTrajectory or just its cost (infinite: a failure)."""
        end = _as_state(state, self, "state")
        start = InterfaceState(end.state, end.properties)
        self._spawn(start, end, _as_solution(solution, self))

    def spawn_pair(self, start: Any, end: Any, solution: Solution | float = 0.0) -> None:
        """Announce a solution that leads from ``start`` to ``end`` (e.g. with a motion)."""
        self._spawn(
            _as_state(start, self, "start"),
            _as_state(end, self, "end"),
            _as_solution(solution, self),
        )


class MonitoringGenerator(Generator):
    """A generator fed by the successful solutions of another stage (the *monitored* stage) of
    the same task, e.g. to reuse the state a grasp generator chose.

    Override :meth:`on_monitored_solution` and call :meth:`spawn` from it; by default it never
    computes on its own (override :meth:`can_compute` / :meth:`compute` to buffer work).
    """

    kind = "monitoring_generator"

    def __init__(self, name: str, monitored: Stage | None = None, **options: Any) -> None:
        super().__init__(name, **options)
        self.monitored = monitored
        self._registered_on: Stage | None = None

    def can_compute(self) -> bool:
        return False

    def compute(self) -> None:
        return None

    def on_monitored_solution(self, solution: Solution) -> None:
        """Called for every successful solution of the monitored stage."""
        raise NotImplementedError(f"{type(self).__name__} must implement on_monitored_solution()")

    def _monitor(self, solution: Solution) -> None:
        if _isfinite(solution.cost):
            self.on_monitored_solution(solution)

    def _setup(self, task: _TaskLike, stage_id: int, problems: list[InitProblem]) -> None:
        super()._setup(task, stage_id, problems)
        if self.monitored is None:
            problems.append(InitProblem(self.path, "no monitored stage is set"))
            return
        if self.monitored is self:
            problems.append(InitProblem(self.path, "a monitoring generator cannot monitor itself"))
            return
        if self._registered_on is not self.monitored:
            if self._registered_on is not None:
                self._registered_on.remove_solution_callback(self._monitor)
            self.monitored.add_solution_callback(self._monitor)
            self._registered_on = self.monitored

    def _check_monitored_in(self, task: Any, problems: list[InitProblem]) -> None:
        if self.monitored is not None and self.monitored._task is not task:
            problems.append(
                InitProblem(
                    self.path,
                    f"the monitored stage {self.monitored.path!r} is not part of this task",
                )
            )


class Propagator(Stage):
    """Reads a state on one side and sends a new state to the other.

    ``direction`` is FORWARD (read the start, write the end: override :meth:`compute_forward`
    and call :meth:`send_forward`), BACKWARD (override :meth:`compute_backward`, call
    :meth:`send_backward`), or EITHER: resolved from the neighbours when planning starts
    (implement both methods, or the one your stage can be used in).
    """

    kind = "propagator"

    def __init__(self, name: str, *, direction: Direction | str = Direction.EITHER, **options: Any):
        super().__init__(name, **options)
        try:
            self.direction = Direction(direction)
        except ValueError:
            raise InputError(
                f"stage {name!r}: direction must be forward, backward or either, got {direction!r}"
            ) from None
        self._resolved: Direction | None = None
        self._unresolvable = False

    @property
    def resolved_direction(self) -> Direction | None:
        """FORWARD or BACKWARD once planning started; None before (or if unresolvable)."""
        return self._resolved

    @property
    def required_interface(self) -> int:
        if self._unresolvable:
            return UNKNOWN  # reported; keeps neighbours from repeating the problem
        d = self._resolved or self.direction
        if d is Direction.FORWARD:
            return PROPAGATE_FORWARD
        if d is Direction.BACKWARD:
            return PROPAGATE_BACKWARD
        return UNKNOWN

    def compute_forward(self, start: InterfaceState[Any]) -> None:
        """Propagate from ``start`` (call :meth:`send_forward`)."""
        raise NotImplementedError(f"{type(self).__name__} does not implement compute_forward()")

    def compute_backward(self, end: InterfaceState[Any]) -> None:
        """Propagate back from ``end`` (call :meth:`send_backward`)."""
        raise NotImplementedError(f"{type(self).__name__} does not implement compute_backward()")

    def send_forward(
        self, start: InterfaceState[Any], end: Any, solution: Solution | float
    ) -> None:
        """Announce a solution from ``start`` (the state given to compute_forward) to the new
        state ``end`` (an InterfaceState or a bare robot state)."""
        # (_as_state and _as_solution, inlined for the common case: a new InterfaceState or a
        # bare robot state, and a SubTrajectory not sent before)
        if type(end) is InterfaceState:
            if end.owner is not None or end.incoming or end.outgoing:
                end = _as_state(end, self, "end")  # (raises)
        elif isinstance(end, InterfaceState):
            end = _as_state(end, self, "end")
        else:  # a bare robot state: InterfaceState(end), inlined
            state = _new(InterfaceState)
            state.state = end
            state.properties = {}
            state.incoming = []
            state.outgoing = []
            state._key = _NEW_KEY
            state.owner = None
            state._in_tail = False
            state._back = None
            end = state
        if not isinstance(solution, Solution) or solution.creator is not None:
            solution = _as_solution(solution, self)
        self._send_forward(start, end, solution)

    def send_backward(self, start: Any, end: InterfaceState[Any], solution: Solution | float):
        """Announce a solution from the new state ``start`` to ``end`` (the state given to
        compute_backward)."""
        self._send_backward(_as_state(start, self, "start"), end, _as_solution(solution, self))

    def reset(self) -> None:
        super().reset()
        self._resolved = None
        self._unresolvable = False
        if self.direction is Direction.FORWARD:
            self.starts = SortedInterface()
        elif self.direction is Direction.BACKWARD:
            self.ends = SortedInterface()

    def _resolve_interface(self, expected: int, problems: list[InitProblem]) -> None:
        if expected == UNKNOWN:
            problems.append(
                InitProblem(
                    self.path,
                    "cannot resolve the propagation direction: no neighbour says which way "
                    "states flow (is there a generator in this chain?)",
                )
            )
            self._unresolvable = True
            return
        if (expected & START_MASK) == READS_START or (expected & END_MASK) == WRITES_NEXT_START:
            d = Direction.FORWARD
        elif (expected & START_MASK) == WRITES_PREV_END or (expected & END_MASK) == READS_END:
            d = Direction.BACKWARD
        else:
            problems.append(
                InitProblem(
                    self.path, f"a propagator cannot provide the interface {describe(expected)}"
                )
            )
            self._unresolvable = True
            return
        if self.direction is not Direction.EITHER and d is not self.direction:
            problems.append(
                InitProblem(
                    self.path,
                    f"it propagates {self.direction.value}, but its place needs "
                    f"{d.value} ({describe(expected)})",
                )
            )
            self._unresolvable = True
            return
        method = "compute_forward" if d is Direction.FORWARD else "compute_backward"
        if getattr(type(self), method) is getattr(Propagator, method):
            problems.append(
                InitProblem(
                    self.path,
                    f"its place needs it to propagate {d.value}, but {type(self).__name__} "
                    f"does not implement {method}()",
                )
            )
            self._unresolvable = True
            return
        self._resolved = d
        if d is Direction.FORWARD:
            self.starts = self.starts if self.starts is not None else SortedInterface()
            self.ends = None
        else:
            self.ends = self.ends if self.ends is not None else SortedInterface()
            self.starts = None

    def _can_compute(self) -> bool:
        if self._budget is not None and self.compute_time >= self._budget:
            return False
        s = self.starts
        if s is not None and s.has_enabled():
            return True
        e = self.ends
        return e is not None and e.has_enabled()

    def _compute(self) -> None:
        s = self.starts
        if s is not None:
            state = s._pop_enabled()
            if state is not None:
                if self._interface_props:
                    PropertyMap.init_from_interface(self._interface_props, state.properties)
                self.compute_forward(state)
        e = self.ends
        if e is not None:
            state = e._pop_enabled()
            if state is not None:
                if self._interface_props:
                    PropertyMap.init_from_interface(self._interface_props, state.properties)
                self.compute_backward(state)
