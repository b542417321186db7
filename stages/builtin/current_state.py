"""CurrentState: a generator that spawns the robot's current state, checked."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from stages.builtin._common import declare_robot_properties, pair_of, resolve_robot
from stages.compute import Generator
from stages.interface import InterfaceState
from stages.solution import SubTrajectory
from tamp.core.collision import checker_for
from tamp.core.state import RobotState
from tamp.errors import InputError

__all__ = ["CurrentState"]


class CurrentState(Generator):
    """Spawns the current robot state once per planning run.

    ``source`` is a :class:`~tamp.core.state.RobotState`, or a function of no arguments that
    returns one (read when planning starts, e.g. from a robot driver). The state is checked:
    joints within limits (``panda_joint4 = -3.2 is outside [-3.0718, -0.0698]``) and no
    collision (``current state in collision: panda_hand - table``); a state that fails is a
    failure of this stage with that comment, and nothing is planned from it.
    """

    def __init__(
        self,
        name: str,
        source: RobotState | Callable[[], RobotState],
        *,
        robot: Any = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        declare_robot_properties(self.properties)
        if robot is not None:
            self.properties["robot"] = robot
        if not isinstance(source, RobotState) and not callable(source):
            raise InputError(
                f"CurrentState {name!r}: source must be a RobotState or a function returning "
                f"one, got {type(source).__name__}"
            )
        self.source = source
        self._done = False

    def reset(self) -> None:
        super().reset()
        self._done = False

    def init(self) -> None:
        self._robot = resolve_robot(self)

    def can_compute(self) -> bool:
        return not self._done

    def compute(self) -> None:
        self._done = True
        state = self.source if isinstance(self.source, RobotState) else self.source()
        if not isinstance(state, RobotState):
            self.spawn(
                InterfaceState(state),
                SubTrajectory.failure(
                    f"the state source returned {type(state).__name__}, not a RobotState"
                ),
            )
            return
        robot = self._robot
        q = robot.check_q(state.q, "current state")
        bad = [
            f"{robot.joint_names[i]} = {q[i]:.4g} is outside "
            f"[{robot.lower[i]:.4g}, {robot.upper[i]:.4g}]"
            for i in range(robot.nq)
            if not robot.lower[i] - 1e-9 <= q[i] <= robot.upper[i] + 1e-9
        ]
        if bad:
            self.spawn(state, SubTrajectory.failure("current state: " + "; ".join(bad)))
            return
        checker = checker_for(robot, state.scene)
        if not checker.is_valid(q):
            pair = pair_of(checker, q)
            self.spawn(state, SubTrajectory.failure(f"current state in collision: {pair}"))
            return
        self.spawn(state, SubTrajectory(comment="current state"))
