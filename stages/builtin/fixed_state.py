"""FixedState: a generator that spawns one given robot state, as it is."""

from __future__ import annotations

from typing import Any

from stages.compute import Generator
from stages.solution import SubTrajectory
from tamp.core.state import RobotState
from tamp.errors import InputError

__all__ = ["FixedState"]


class FixedState(Generator):
    """Spawns ``state`` (a :class:`~tamp.core.state.RobotState`) once per planning run, with
    ``properties`` (a dict) on the interface state; cost 0. Nothing is checked: use
    :class:`~stages.builtin.CurrentState` for a start state that should be validated.
    """

    def __init__(
        self,
        name: str,
        state: RobotState,
        *,
        properties: dict[str, Any] | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        if not isinstance(state, RobotState):
            raise InputError(
                f"FixedState {name!r} needs a tamp.core.state.RobotState, got "
                f"{type(state).__name__}"
            )
        self.state = state
        self.state_properties = dict(properties or {})
        self._done = False

    def reset(self) -> None:
        super().reset()
        self._done = False

    def can_compute(self) -> bool:
        return not self._done

    def compute(self) -> None:
        from stages.interface import InterfaceState

        self._done = True
        self.spawn(
            InterfaceState(self.state, self.state_properties),
            SubTrajectory(comment="fixed state"),
        )
