"""Connectors: stages that read states on both sides and connect compatible pairs.

A :class:`Connector` keeps every compatible (start, end) pair pending, best pair first, and
records the pairs it never tried because the states are incompatible, with the reason
(:class:`DroppedPair`); those explain a task without solutions when no stage failed.
"""

from __future__ import annotations

from bisect import insort_right
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from stages.flags import (
    CONNECT,
)
from stages.interface import (
    ARMED,
    ENABLED,
    PRUNED,
    STATUS_CHANGED,
    Interface,
    InterfaceState,
    SortedInterface,
)
from stages.properties import PropertyMap
from stages.solution import Solution
from stages.stage import Stage, _as_solution, _attach

__all__ = ["Connector", "DroppedPair", "default_compatibility"]


@dataclass(frozen=True, eq=False)
class DroppedPair:
    """A (start, end) state pair a connector never tried because the states are incompatible."""

    start: InterfaceState[Any]
    end: InterfaceState[Any]
    reason: str


def default_compatibility(a: Any, b: Any) -> str | None:
    """Whether robot states ``a`` (start side) and ``b`` (end side) can be connected: None when
    they can, else the reason.

    States without a ``scene`` attribute are always compatible. Scenes are compatible when they
    are the same object; else, when the scene has ``compatible_with(other) -> str | None``, its
    answer; else, when it has ``collision_signature()``, equal signatures; else ``==``.
    """
    sa = getattr(a, "scene", None)
    sb = getattr(b, "scene", None)
    if sa is None or sb is None or sa is sb:
        return None
    check = getattr(sa, "compatible_with", None)
    if callable(check):
        reason = check(sb)
        return None if reason is None else str(reason)
    sig_a = getattr(sa, "collision_signature", None)
    sig_b = getattr(sb, "collision_signature", None)
    if callable(sig_a) and callable(sig_b):
        return None if sig_a() == sig_b() else "the scenes differ"
    try:
        equal = bool(sa == sb)
    except (TypeError, ValueError):  # e.g. a value holding numpy arrays
        equal = False
    return None if equal else f"the scenes differ ({sa!r} vs {sb!r})"


def _pair_key(pair: tuple[InterfaceState[Any], InterfaceState[Any]]) -> tuple[int, int, int, float]:
    a = pair[0]._key
    b = pair[1]._key
    sa, sb = a[0], b[0]
    return (0 if sa == 0 and sb == 0 else 1, sa if sa < sb else sb, a[1] + b[1], a[2] + b[2])


class Connector(Stage):
    """Connects states of its start side with compatible states of its end side.

    Override :meth:`compute` and call :meth:`connect`. The framework keeps every compatible
    (start, end) pair pending, best pair first (both enabled, then deeper, then cheaper), and
    calls ``compute`` for the best one. Incompatible pairs are never tried; they are recorded
    in :attr:`dropped_pairs` with the reason (the first 1000; :attr:`num_dropped` counts all).

    ``compatibility(start_robot_state, end_robot_state) -> str | None`` decides (default:
    :func:`default_compatibility`); override :meth:`compatible` for checks on the interface
    states themselves.
    """

    kind = "connector"
    _required = CONNECT
    max_recorded_drops = 1000

    def __init__(
        self,
        name: str,
        *,
        compatibility: Callable[[Any, Any], str | bool | None] | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        self._compatibility = default_compatibility if compatibility is None else compatibility
        self.pending: list[tuple[InterfaceState[Any], InterfaceState[Any]]] = []
        self.dropped_pairs: list[DroppedPair] = []
        self.num_dropped = 0

    def compatible(self, start: InterfaceState[Any], end: InterfaceState[Any]) -> str | None:
        """None when ``start`` and ``end`` may be connected, else the reason."""
        r = self._compatibility(start.state, end.state)
        if r is True or r is None:
            return None
        if r is False:
            return "incompatible states"
        return str(r)

    def compute(self, start: InterfaceState[Any], end: InterfaceState[Any]) -> None:
        """Try to connect ``start`` to ``end``; call :meth:`connect` with the solution (or a
        failure)."""
        raise NotImplementedError(f"{type(self).__name__} must implement compute()")

    def connect(
        self, start: InterfaceState[Any], end: InterfaceState[Any], solution: Solution | float
    ) -> None:
        """Announce a solution (or a failure) that connects ``start`` to ``end``."""
        sol = _as_solution(solution, self)
        self._compute_cost(sol, start, end)
        self._store(sol, start, end)
        _attach(sol, start, end, self.parent)
        self._new_solution(sol)

    def reset(self) -> None:
        super().reset()
        self.starts = SortedInterface(self._on_new_start)
        self.ends = SortedInterface(self._on_new_end)
        self.pending = []
        self.dropped_pairs = []
        self.num_dropped = 0

    def _can_compute(self) -> bool:
        if self._budget is not None and self.compute_time >= self._budget:
            return False
        pending = self.pending
        if not pending:
            return False
        a, b = pending[0]
        return a._key[0] == 0 and b._key[0] == 0

    def _compute(self) -> None:
        start, end = self.pending.pop(0)
        if self._interface_props:
            PropertyMap.init_from_interface(self._interface_props, start.properties)
        self.compute(start, end)

    def _on_new_start(self, state: InterfaceState[Any], updated: int) -> None:
        self._new_state(True, state, updated)

    def _on_new_end(self, state: InterfaceState[Any], updated: int) -> None:
        self._new_state(False, state, updated)

    def _new_state(self, is_start: bool, state: InterfaceState[Any], updated: int) -> None:
        own = self.starts if is_start else self.ends
        other = self.ends if is_start else self.starts
        assert own is not None and other is not None
        parent = self.parent
        saved = own.notify
        own.notify = None  # do not bounce between both sides
        try:
            if updated:
                if updated & STATUS_CHANGED and other.notify is not None:
                    self._propagate_status(is_start, state, own, parent)
                self.pending.sort(key=_pair_key)
                return
            have_enabled = False
            to_enable = []
            for o in other.states():
                reason = self.compatible(state, o) if is_start else self.compatible(o, state)
                if reason is not None:
                    self._record_drop(state, o, reason, is_start)
                    continue
                st = o._key[0]
                if st == ARMED:
                    to_enable.append(o)
                    have_enabled = True
                elif st == ENABLED:
                    have_enabled = True
                insort_right(self.pending, (state, o) if is_start else (o, state), key=_pair_key)
            for o in to_enable:
                parent._set_status(is_start, self, state, o, ENABLED)
            if not have_enabled and parent._pruning:
                parent._set_status(not is_start, None, None, state, ARMED)
        finally:
            own.notify = saved

    def _propagate_status(
        self, is_start: bool, state: InterfaceState[Any], own: Interface, parent: Any
    ) -> None:
        status = state._key[0]
        if status == PRUNED:
            status = ARMED  # a pruned state arms the pending opposites, which may come back
        mine, theirs = (0, 1) if is_start else (1, 0)
        for pair in list(self.pending):
            if pair[mine] is not state:
                continue
            o = pair[theirs]
            if o._key[0] == status:
                continue
            if status != ENABLED and own.has_enabled():
                continue  # another state on my side may still connect to o
            parent._set_status(is_start, None, None, o, status)

    def _record_drop(
        self, state: InterfaceState[Any], other: InterfaceState[Any], reason: str, is_start: bool
    ) -> None:
        self.num_dropped += 1
        if len(self.dropped_pairs) < self.max_recorded_drops:
            start, end = (state, other) if is_start else (other, state)
            self.dropped_pairs.append(DroppedPair(start, end, reason))

    def _has_pending_opposites(
        self, forward: bool, source: InterfaceState[Any] | None, target: InterfaceState[Any]
    ) -> bool:
        """Whether a pending pair can still connect ``target`` through an enabled state other
        than ``source`` (then a failure of the (source, target) pair must not prune target)."""
        for a, b in self.pending:
            src, tgt = (a, b) if forward else (b, a)
            if tgt is target and src is not source and src._key[0] == 0:
                return True
            if a._key[0] != 0 or b._key[0] != 0:
                break  # only pairs with a disabled state follow
        return False
