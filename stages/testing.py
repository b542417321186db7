"""Scripted mock stages for testing containers and stage trees, after MTC's own test mocks.

Each mock takes a list of costs, one per solution it makes; ``INF`` makes that solution a
failure. :class:`ScriptedCosts` says what happens when the list runs out: a *finite* script is
exhausted (a generator stops); a *constant* one repeats its last cost forever. Every mock
counts its compute calls in ``calls`` (MTC's ``runs_``).

The mocks use :class:`MockState` robot states: a scene label and named joint positions.
"""

from __future__ import annotations

import math
import os
import time
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.compute import Generator, MonitoringGenerator, Propagator
from stages.connector import Connector
from stages.container import ContainerBase
from stages.flags import READS_END, READS_START, WRITES_NEXT_START, WRITES_PREV_END
from stages.interface import Interface, InterfaceState
from stages.solution import Solution, SubTrajectory
from stages.solvers import JointGoal, Solver
from stages.stage import InitProblem, Stage
from stages.task import Task
from stages.trajectory import JointTrajectory
from stages.wrappers import Wrapper
from tamp.errors import InputError, InternalError

__all__ = [
    "INF",
    "BackwardMock",
    "ConnectMock",
    "DelayingWrapper",
    "FaultySolver",
    "ForwardMock",
    "GeneratorMock",
    "MockState",
    "MonitoringGeneratorMock",
    "PropagatorMock",
    "ScriptedCosts",
    "SleepingForward",
    "TrajectoryForward",
    "check_interface",
    "costs_of",
]

INF = math.inf


@dataclass(frozen=True)
class MockState:
    """A robot state for tests: a ``scene`` label (connectors compare it) and joints."""

    scene: str = "scene"
    joints: tuple[tuple[str, float], ...] = ()

    def with_joint_positions(self, names: Sequence[str], values: Any) -> MockState:
        """A copy with the named joints set (what the Merger's default needs)."""
        d = dict(self.joints)
        for n, v in zip(names, np.asarray(values, dtype=float).tolist(), strict=True):
            d[n] = v
        return MockState(self.scene, tuple(sorted(d.items())))

    def position(self, name: str) -> float:
        """The position of joint ``name`` (0 if not set)."""
        return dict(self.joints).get(name, 0.0)


class ScriptedCosts:
    """Costs handed out one per call of :meth:`next`.

    ``finite=True``: each cost is used once, then the script is exhausted. ``finite=False``:
    the last cost repeats forever.
    """

    def __init__(self, costs: Iterable[float], *, finite: bool = True) -> None:
        self.costs = deque(float(c) for c in costs)
        self.finite = finite

    @classmethod
    def constant(cls, cost: float) -> ScriptedCosts:
        """``cost`` forever."""
        return cls([cost], finite=False)

    @classmethod
    def single(cls, cost: float) -> ScriptedCosts:
        """``cost`` once."""
        return cls([cost], finite=True)

    @property
    def exhausted(self) -> bool:
        """Whether no cost is left."""
        return not self.costs

    def next(self) -> float:
        """The next cost; raises InternalError when exhausted (a broken test script)."""
        costs = self.costs
        if not costs:
            raise InternalError("scripted costs are exhausted")
        if self.finite or len(costs) > 1:
            return costs.popleft()
        return costs[0]


def _script(costs: ScriptedCosts | Iterable[float]) -> ScriptedCosts:
    return costs if isinstance(costs, ScriptedCosts) else ScriptedCosts(costs)


def check_interface(stage: Stage, *, writes_start: bool, writes_end: bool) -> list[InitProblem]:
    """Check ``stage`` (and its subtree) as if it sat where the neighbours expect it to write
    (True) or read (False) its start and its end; returns the problems found (empty: fits).

    This is what a Task does for its whole tree, for one stage on its own (MTC's InitTest).
    """
    if stage.parent is not None:
        raise InputError(f"check_interface needs a stage without parent, {stage.path!r} has one")
    host = Task("check")
    problems: list[InitProblem] = []
    stage.reset()
    walk = stage.walk() if isinstance(stage, ContainerBase) else iter([stage])
    for i, s in enumerate(walk):
        s._setup(host, i, problems)
    stage.prev_ends = Interface() if writes_start else None
    stage.next_starts = Interface() if writes_end else None
    expected = (WRITES_PREV_END if writes_start else READS_START) | (
        WRITES_NEXT_START if writes_end else READS_END
    )
    n = len(problems)
    stage._resolve_interface(expected, problems)
    if len(problems) == n:
        stage._validate(problems)
    return problems


def costs_of(solutions: Iterable[Solution]) -> list[float]:
    """The costs of ``solutions`` (for asserts)."""
    return [s.cost for s in solutions]


class GeneratorMock(Generator):
    """Spawns ``per_call`` states per compute call, at the scripted costs, while any are left.

    The robot state is ``state`` (default: a MockState), or the next of ``states`` in turn; the
    spawned states carry ``properties``.
    """

    def __init__(
        self,
        name: str,
        costs: ScriptedCosts | Iterable[float] = (0.0,),
        *,
        per_call: int = 1,
        state: Any = None,
        states: Sequence[Any] | None = None,
        properties: dict[str, Any] | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        self.script = _script(costs)
        self.per_call = per_call
        self.states = [MockState() if state is None else state] if not states else list(states)
        self.state_properties = dict(properties or {})
        self.calls = 0
        self._spawned = 0

    def can_compute(self) -> bool:
        return not self.script.exhausted

    def compute(self) -> None:
        self.calls += 1
        for _ in range(self.per_call):
            if self.script.exhausted:
                break
            cost = self.script.next()
            sol = SubTrajectory(cost=cost, comment="scripted failure" if cost == INF else "")
            robot_state = self.states[self._spawned % len(self.states)]
            self._spawned += 1
            self.spawn(InterfaceState(robot_state, self.state_properties), sol)


class MonitoringGeneratorMock(MonitoringGenerator):
    """Spawns a copy of the end state of every solution of the monitored stage."""

    def __init__(self, name: str, monitored: Stage | None = None, **options: Any) -> None:
        super().__init__(name, monitored, **options)
        self.calls = 0

    def on_monitored_solution(self, solution: Solution) -> None:
        self.calls += 1
        assert solution.end is not None
        self.spawn(InterfaceState(solution.end.state), SubTrajectory())


class PropagatorMock(Propagator):
    """Sends ``per_call`` new states per input state, at the scripted costs (a constant 0 by
    default); the new state keeps the input's robot state unless ``scene`` is given."""

    def __init__(
        self,
        name: str,
        costs: ScriptedCosts | Iterable[float] | None = None,
        *,
        per_call: int = 1,
        scene: str | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        self.script = ScriptedCosts.constant(0.0) if costs is None else _script(costs)
        self.per_call = per_call
        self.scene = scene
        self.calls = 0

    def _new_state(self, state: Any) -> Any:
        if self.scene is not None and isinstance(state, MockState):
            return MockState(self.scene, state.joints)
        return state

    def _solution(self) -> SubTrajectory:
        cost = self.script.next()
        return SubTrajectory(cost=cost, comment="scripted failure" if cost == INF else "")

    def compute_forward(self, start: InterfaceState[Any]) -> None:
        self.calls += 1
        for _ in range(self.per_call):
            self.send_forward(start, self._new_state(start.state), self._solution())

    def compute_backward(self, end: InterfaceState[Any]) -> None:
        self.calls += 1
        for _ in range(self.per_call):
            self.send_backward(self._new_state(end.state), end, self._solution())


class ForwardMock(PropagatorMock):
    """A PropagatorMock that propagates forward only."""

    def __init__(self, name: str, costs: Any = None, **options: Any) -> None:
        super().__init__(name, costs, direction="forward", **options)


class BackwardMock(PropagatorMock):
    """A PropagatorMock that propagates backward only."""

    def __init__(self, name: str, costs: Any = None, **options: Any) -> None:
        super().__init__(name, costs, direction="backward", **options)


class ConnectMock(Connector):
    """Connects every pair it is given at the scripted cost (a constant 0 by default)."""

    def __init__(
        self, name: str, costs: ScriptedCosts | Iterable[float] | None = None, **options: Any
    ) -> None:
        super().__init__(name, **options)
        self.script = ScriptedCosts.constant(0.0) if costs is None else _script(costs)
        self.calls = 0

    def compute(self, start: InterfaceState[Any], end: InterfaceState[Any]) -> None:
        self.calls += 1
        cost = self.script.next()
        comment = f"{start.cost:g} -> {end.cost:g}"
        self.connect(start, end, SubTrajectory(cost=cost, comment=comment))


class DelayingWrapper(Wrapper):
    """Delays its child: ``delays[i]`` compute calls pass before the child's i-th compute."""

    def __init__(self, name: str, delays: Iterable[int], child: Stage, **options: Any) -> None:
        super().__init__(name, child, **options)
        self.delays = list(delays)

    def compute(self) -> None:
        if self.delays:
            if self.delays[0] == 0:
                self.delays.pop(0)
            else:
                self.delays[0] -= 1
                return
        self.compute_child()


class SleepingForward(Propagator):
    """Forward propagator that works for ``duration`` seconds per state, in slices of ``step``
    seconds, and returns early (without a solution) once :meth:`should_stop` says so."""

    def __init__(self, name: str, duration: float, *, step: float = 0.002, **options: Any):
        super().__init__(name, direction="forward", **options)
        if duration < 0 or step <= 0:
            raise InputError("duration must be >= 0 s and step > 0 s")
        self.duration = duration
        self.step = step
        self.calls = 0
        self.stopped_early = 0

    def compute_forward(self, start: InterfaceState[Any]) -> None:
        self.calls += 1
        end = time.perf_counter() + self.duration
        while time.perf_counter() < end:
            if self.should_stop():
                self.stopped_early += 1
                return
            time.sleep(self.step)
        self.send_forward(start, start.state, SubTrajectory(cost=1.0))


class TrajectoryForward(Propagator):
    """Forward propagator that moves the named joints of a MockState by ``delta`` (rad) in
    ``duration`` seconds over ``n`` waypoints, ``per_call`` times per input state (the k-th time
    by ``(k + 1) * delta``); ``costs`` as for the other mocks."""

    def __init__(
        self,
        name: str,
        joints: Sequence[str],
        *,
        delta: float = 1.0,
        duration: float = 1.0,
        n: int = 5,
        per_call: int = 1,
        costs: ScriptedCosts | Iterable[float] | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, direction="forward", **options)
        self.per_call = per_call
        self.joints = tuple(joints)
        self.delta = delta
        self.duration = duration
        self.n = n
        self.script = ScriptedCosts.constant(0.0) if costs is None else _script(costs)
        self.calls = 0

    def compute_forward(self, start: InterfaceState[Any]) -> None:
        self.calls += 1
        s = start.state
        q0 = np.array([s.position(j) for j in self.joints])
        t = np.linspace(0.0, self.duration, self.n)
        frac = t / self.duration if self.duration > 0 else np.ones_like(t)
        for k in range(self.per_call):
            q = q0[None, :] + frac[:, None] * (k + 1) * self.delta
            traj = JointTrajectory(times=t, positions=q, joint_names=tuple(self.joints))
            sol = SubTrajectory(traj, cost=self.script.next())
            self.send_forward(start, s.with_joint_positions(self.joints, traj.last()), sol)


@dataclass(frozen=True)
class FaultySolver(Solver):
    """A solver that fails as a broken one does: ``fault="raise"`` raises RuntimeError
    ("scripted fault"), ``fault="exit"`` ends its process at once with ``exit_code`` (a crash
    in a binding, as a worker process sees it). For the tests of stages.stage_jobs."""

    fault: str = "raise"
    exit_code: int = 7

    goal_types = (JointGoal,)

    def plan(
        self,
        start: Any,
        goal: Any,
        *,
        group: str,
        checker: Any,
        budget: float,
        rng: np.random.Generator,
    ) -> Any:
        """Fail (see the class docstring); ``exit`` ends the calling process: use it only in
        a worker (``Task.plan(workers > 1)``)."""
        if self.fault == "exit":
            os._exit(self.exit_code)
        raise RuntimeError("scripted fault")
