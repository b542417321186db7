"""Merger: children that plan disjoint joint groups from the same state, run at the same time.

Every child (a propagator, or a container that acts as one) gets each incoming state. Once
every child has a solution for a state, each new child solution is combined with every known
solution of the other children: their joint trajectories are merged into one (union of the
joints, common time grid: see :func:`stages.trajectory.merge_trajectories`), the merged
trajectory is checked by the ``validity`` callback (the kernel's collision check, later), and
the Merger sends it on as its own solution, at the sum of the children's costs. A combination
that cannot be merged (overlapping joints, a child without a joint trajectory) or that the check
rejects is a failure of the Merger, with the reason.

The state the merged trajectory leads to is made by ``apply_positions(robot_state, joint_names,
positions)`` from the incoming robot state and the merged trajectory's last waypoint (first, when
propagating backward). By default it calls ``robot_state.with_joint_positions(names, positions)``.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from stages.flags import CONNECT, GENERATE, PROPAGATE_BACKWARD, PROPAGATE_FORWARD, describe
from stages.interface import InterfaceState
from stages.parallel import ParallelContainer
from stages.solution import INF, Solution, SubTrajectory
from stages.stage import InitProblem, Stage
from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory, merge_trajectories

__all__ = ["Merger", "Validity"]

#: ``validity(merged, start_state) -> None | True`` (valid), ``False`` or a reason (invalid).
Validity = Callable[[JointTrajectory, InterfaceState[Any]], "str | bool | None"]
ApplyPositions = Callable[[Any, tuple[str, ...], np.ndarray], Any]


def _default_apply(state: Any, names: tuple[str, ...], positions: np.ndarray) -> Any:
    fn = getattr(state, "with_joint_positions", None)
    if not callable(fn):
        raise InputError(
            f"Merger: the robot state ({type(state).__name__}) has no with_joint_positions(); "
            "pass apply_positions=... to the Merger"
        )
    return fn(names, positions)


class Merger(ParallelContainer):
    """Runs children on disjoint joint groups at the same time; see the module docstring."""

    kind = "merger"
    _failures_prune = False

    def __init__(
        self,
        name: str,
        *children: Stage,
        validity: Validity | None = None,
        apply_positions: ApplyPositions | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        self.validity = validity
        self.apply_positions: ApplyPositions = (
            _default_apply if apply_positions is None else apply_positions
        )
        for c in children:
            self.add(c)
        self._by_source: dict[InterfaceState[Any], dict[Stage, list[Solution]]] = {}

    def reset(self) -> None:
        super().reset()
        self._by_source = {}

    def _init_external_interfaces(self, problems: list[InitProblem]) -> None:
        req = self._required_resolved
        if req in (PROPAGATE_FORWARD, PROPAGATE_BACKWARD):
            super()._init_external_interfaces(problems)
            return
        why = {
            GENERATE: "merging generators is not supported",
            CONNECT: "connectors cannot be merged (merge after connecting instead)",
        }.get(req, "the children's interface is not a propagator's")
        problems.append(
            InitProblem(self.path, f"a Merger needs propagator children ({describe(req)}): {why}")
        )

    def _can_compute(self) -> bool:
        if self._budget is not None and self.compute_time >= self._budget:
            return False
        return any(c._can_compute() for c in self._children)

    def _compute(self) -> None:
        for child in self._children:
            if child._can_compute():
                child._run_compute()

    def _on_child_solution(self, solution: Solution) -> None:
        forward = self._required_resolved == PROPAGATE_FORWARD
        internal = solution.start if forward else solution.end
        source = self._int2ext.get(internal)  # type: ignore[arg-type]
        if source is None:
            raise InputError(
                f"Merger {self.path!r}: a child solution does not start from a state the Merger "
                "passed on (a child must propagate, not generate)"
            )
        per_child = self._by_source.setdefault(source, {})
        creator = solution.creator
        assert creator is not None
        per_child.setdefault(creator, []).append(solution)
        if len(per_child) < len(self._children):
            return
        lists = [[solution] if c is creator else per_child[c] for c in self._children]
        for combo in itertools.product(*lists):
            self._merge(combo, source, forward)

    def _merge(self, combo: Sequence[Solution], source: InterfaceState[Any], forward: bool):
        missing = [
            s.creator.name  # type: ignore[union-attr]
            for s in combo
            if not isinstance(s, SubTrajectory) or s.trajectory is None
        ]
        if missing:
            self._send(
                source,
                source.state,
                SubTrajectory.failure(
                    "cannot merge: no joint trajectory from " + ", ".join(repr(m) for m in missing)
                ),
                forward,
                combo,
            )
            return
        trajs = [s.trajectory for s in combo]  # type: ignore[attr-defined]
        try:
            merged = merge_trajectories(trajs)
        except InputError as e:  # overlapping joints: a planning outcome, not misuse
            self._send(source, source.state, SubTrajectory.failure(str(e)), forward, combo)
            return
        reason: str | None = None
        if self.validity is not None:
            verdict = self.validity(merged, source)
            if verdict is False:
                reason = "the merged trajectory is invalid"
            elif isinstance(verdict, str):
                reason = f"the merged trajectory is invalid: {verdict}"
        markers = [m for s in combo for m in s.markers]
        if reason is not None:
            sol = SubTrajectory(merged, cost=INF, comment=reason, markers=markers)
            self._send(source, source.state, sol, forward, combo)
            return
        comments = "; ".join(s.comment for s in combo if s.comment)
        sol = SubTrajectory(
            merged, cost=sum(s.cost for s in combo), comment=comments, markers=markers
        )
        positions = merged.last() if forward else merged.first()
        new_state = self.apply_positions(source.state, merged.joint_names, positions)
        self._send(source, new_state, sol, forward, combo)

    def _send(
        self,
        source: InterfaceState[Any],
        robot_state: Any,
        sol: SubTrajectory,
        forward: bool,
        combo: Sequence[Solution],
    ) -> None:
        props: dict[str, Any] = {}
        for s in combo:  # what the children's new states carry, the first child winning
            far = s.end if forward else s.start
            if far is not None:
                for k, v in far.properties.items():
                    props.setdefault(k, v)
        new = InterfaceState(robot_state, props)
        if forward:
            self._send_forward(source, new, sol)
        else:
            self._send_backward(new, source, sol)
