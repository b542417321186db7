"""Interface states, their priorities, and the sorted interfaces that hold them.

An :class:`InterfaceState` is a robot state (any object: the kernel's ``RobotState``, or a mock in
tests) plus a dict of properties, linked to the solutions that end in it (``incoming``) and start
from it (``outgoing``). States live in :class:`Interface` lists, sorted best first by their
:class:`Priority`:

1. status: ``ENABLED`` before ``ARMED`` before ``PRUNED``;
2. depth: the number of stages the best partial solution through the state spans, deeper first;
3. cost: the accumulated cost of that partial solution, cheaper first;
4. ties keep arrival order (a state whose priority changed counts as newly arrived).

Internally a priority is the tuple ``(status, -depth, cost, seq)`` so that sorting is plain
tuple comparison; ``seq`` makes every key unique and encodes the arrival order.
"""

from __future__ import annotations

import itertools
import math
from bisect import bisect_left
from collections.abc import Callable, Iterator
from enum import IntEnum
from typing import TYPE_CHECKING, Any, Generic, NamedTuple, Protocol, TypeVar

from tamp.errors import InternalError

if TYPE_CHECKING:
    from stages.solution import Solution

__all__ = [
    "ARMED",
    "ENABLED",
    "PRUNED",
    "Interface",
    "InterfaceState",
    "Priority",
    "RobotStateLike",
    "SortedInterface",
    "Status",
]


class Status(IntEnum):
    """Whether a state takes part in planning."""

    ENABLED = 0
    """Actively considered."""
    ARMED = 1
    """Disabled at a connector because no compatible opposite state exists yet; a new compatible
    state on the other side re-enables it."""
    PRUNED = 2
    """Disabled because its solution branch cannot lead to a complete solution."""


ENABLED = Status.ENABLED
ARMED = Status.ARMED
PRUNED = Status.PRUNED

#: Notification flags passed to an interface's ``notify`` callback (0 means: a new state).
NEW = 0
STATUS_CHANGED = 1
PRIORITY_CHANGED = 2

_seq = itertools.count(1)
_isfinite = math.isfinite


class Priority(NamedTuple):
    """The public view of a state's priority. Compare with :meth:`sort_key`, not ``<``."""

    status: Status
    depth: int
    cost: float

    @classmethod
    def of(cls, depth: int, cost: float, status: Status | None = None) -> Priority:
        """A priority; the status defaults to ENABLED for a finite cost and PRUNED otherwise."""
        if status is None:
            status = ENABLED if _isfinite(cost) else PRUNED
        return cls(Status(status), depth, cost)

    @property
    def enabled(self) -> bool:
        """Whether the status is ENABLED."""
        return self.status == ENABLED

    def sort_key(self) -> tuple[int, int, float]:
        """Key that sorts better priorities first (status, deeper, cheaper)."""
        return (int(self.status), -self.depth, self.cost)

    def __add__(self, other: object) -> Priority:  # type: ignore[override]
        """Sum of depths and costs, with the better (lower) of the two statuses."""
        if not isinstance(other, Priority):
            return NotImplemented
        return Priority(
            Status(min(self.status, other.status)), self.depth + other.depth, self.cost + other.cost
        )


class RobotStateLike(Protocol):
    """What the framework assumes of a robot state: nothing. Stages read what they need.

    The kernel's ``tamp.core.state.RobotState`` (``.scene``, ``.q``) is the real one; tests use
    small mocks. Connectors compare ``state.scene`` when present (see
    :func:`stages.stage.default_compatibility`).
    """


S = TypeVar("S")


class InterfaceState(Generic[S]):
    """A robot state at a stage boundary, with properties and links to solutions.

    ``state`` is never modified by the framework; ``properties`` is this state's own dict (copied
    when the framework copies the state into another interface). Treat both as read-only once the
    state has been sent: other stages hold references to it.
    """

    __slots__ = (
        "_back",
        "_in_tail",
        "_key",
        "incoming",
        "outgoing",
        "owner",
        "properties",
        "state",
    )

    def __init__(self, state: S, properties: dict[str, Any] | None = None) -> None:
        self.state: S = state
        self.properties: dict[str, Any] = {} if properties is None else dict(properties)
        #: solutions that end in this state (they are *before* it in time)
        self.incoming: list[Solution] = []
        #: solutions that start from this state (they are *after* it in time)
        self.outgoing: list[Solution] = []
        self._key: tuple[int, int, float, int] = (0, 0, 0.0, 0)
        #: the interface that currently holds this state, if any
        self.owner: Interface | None = None
        self._in_tail = False
        #: the serial container's walk back from this state, with the container's chain epoch
        #: when it was made (see stages.container.SerialContainer._on_child_solution)
        self._back: tuple[int, Any] | None = None

    # ------------------------------------------------------------------ priority
    @property
    def priority(self) -> Priority:
        """(status, depth, cost) of the best known partial solution through this state."""
        k = self._key
        return Priority(Status(k[0]), -k[1], k[2])

    @property
    def status(self) -> Status:
        """ENABLED, ARMED or PRUNED."""
        return Status(self._key[0])

    @property
    def enabled(self) -> bool:
        """Whether the state is ENABLED."""
        return self._key[0] == 0

    @property
    def depth(self) -> int:
        """Number of stages spanned by the best known partial solution through this state."""
        return -self._key[1]

    @property
    def cost(self) -> float:
        """Accumulated cost of that partial solution."""
        return self._key[2]

    def _set_priority(self, status: int, depth: int, cost: float) -> None:
        """Update the priority and re-sort the owning interface (MTC's updatePriority)."""
        key = self._key
        if status == 2 and key[0] == 1:
            return  # never overwrite ARMED with PRUNED: an armed state must stay re-enableable
        if key[0] == status and key[1] == -depth and key[2] == cost:
            return
        owner = self.owner
        if owner is None:
            self._key = (status, -depth, cost, 0)
        else:
            owner._reposition(self, (status, -depth, cost, next(_seq)), key[0] != status)

    def _set_status(self, status: int) -> None:
        k = self._key
        self._set_priority(status, -k[1], k[2])

    def copy(self) -> InterfaceState[S]:
        """A new state with the same robot state, the same properties (shared: they are
        read-only once a state was sent) and the same priority, linked to no solution."""
        new = InterfaceState.__new__(InterfaceState)
        new.state = self.state
        new.properties = self.properties  # shared: properties are read-only once sent
        new.incoming = []
        new.outgoing = []
        new._key = self._key
        new.owner = None
        new._in_tail = False
        new._back = None
        return new

    def __repr__(self) -> str:
        p = self.priority
        return f"<InterfaceState {p.status.name} depth={p.depth} cost={p.cost:g}>"


NotifyFn = Callable[[InterfaceState[Any], int], None]


class Interface:
    """A set of states with an optional ``notify(state, flags)`` callback that hears of every
    new state (flags 0) and of every priority change (STATUS_CHANGED and/or PRIORITY_CHANGED);
    with ``status_only=True`` it hears of status changes only (a listener that ignores the rest
    is then not called for the most frequent changes of all). ``notify`` is fixed when the
    interface is made (a connector silences its own interfaces for a moment, see
    stages.connector).

    This base keeps states in arrival order: containers use it where states only pass through
    (MTC sorts those too, needlessly). :class:`SortedInterface` keeps them best first, for the
    stages that consume them. :meth:`states` always returns them best first.

    Note: ``len()`` works, so test an optional interface with ``is not None``, never by truth.
    """

    __slots__ = ("_quiet", "_states", "notify", "status_only")

    def __init__(self, notify: NotifyFn | None = None, *, status_only: bool = False) -> None:
        self._states: list[InterfaceState[Any]] = []
        self.notify: NotifyFn | None = notify
        #: whether ``notify`` hears of status changes only (not of new states, nor of changes
        #: of depth and cost alone)
        self.status_only = status_only
        #: whether a change of depth and cost alone is just a new key here: nothing to re-sort,
        #: nobody to tell (stages.container re-keys such states in place)
        self._quiet = notify is None or status_only

    def __len__(self) -> int:
        return len(self._states)

    def __bool__(self) -> bool:
        return True  # an interface exists even when empty; see the class docstring

    def __iter__(self) -> Iterator[InterfaceState[Any]]:
        return iter(self.states())

    def states(self) -> list[InterfaceState[Any]]:
        """A snapshot of the states, best first."""
        return sorted(self._states, key=_key_of)

    def front(self) -> InterfaceState[Any] | None:
        """The best state, or None when empty."""
        return min(self._states, key=_key_of) if self._states else None

    def has_enabled(self) -> bool:
        """Whether some state is ENABLED."""
        return any(s._key[0] == 0 for s in self._states)

    def _pop_enabled(self) -> InterfaceState[Any] | None:
        """Take out and return the best state if it is ENABLED, else None (has_enabled and
        pop_front in one)."""
        state = self.front()
        if state is None or state._key[0] != 0:
            return None
        self.remove(state)
        return state

    @staticmethod
    def _initial_key(state: InterfaceState[Any]) -> tuple[int, int, float, int]:
        if state.incoming:
            c = state.incoming[0].cost
            return (0 if _isfinite(c) else 2, -1, c, next(_seq))
        if state.outgoing:
            c = state.outgoing[0].cost
            return (0 if _isfinite(c) else 2, -1, c, next(_seq))
        k = state._key  # a copy of another state: keep its priority
        return (k[0], k[1], k[2], next(_seq))

    def add(self, state: InterfaceState[Any]) -> None:
        """Insert a state sent by a stage; its priority comes from its single solution, if any."""
        if state.owner is not None:
            raise InternalError("an interface state can be added to only one interface")
        # (_initial_key, inlined: every state a stage sends passes here)
        if state.incoming:
            c = state.incoming[0].cost
            state._key = (0 if _isfinite(c) else 2, -1, c, next(_seq))
        else:
            state._key = self._initial_key(state)
        self._states.append(state)
        state.owner = self
        if self.notify is not None and not self.status_only:
            self.notify(state, NEW)

    def remove(self, state: InterfaceState[Any]) -> None:
        """Take a state out of this interface."""
        self._states.remove(state)
        state.owner = None

    def _adopt(self, state: InterfaceState[Any]) -> None:
        """Take over a state from another interface as it is (no new priority, no notice)."""
        if state.owner is not None:
            raise InternalError("adopt a state only after removing it from its interface")
        self._states.append(state)
        state.owner = self

    def pop_front(self) -> InterfaceState[Any]:
        """Take out and return the best state."""
        state = self.front()
        if state is None:
            raise InternalError("pop_front() on an empty interface")
        self.remove(state)
        return state

    def _reposition(
        self, state: InterfaceState[Any], key: tuple[int, int, float, int], status_changed: bool
    ) -> None:
        state._key = key
        notify = self.notify
        if notify is not None:
            if status_changed:
                notify(state, STATUS_CHANGED | PRIORITY_CHANGED)
            elif not self.status_only:
                notify(state, PRIORITY_CHANGED)

    def clear(self) -> None:
        """Drop every state."""
        for s in self._states:
            s.owner = None
        self._states.clear()

    def __repr__(self) -> str:
        return f"{type(self).__name__}[" + ", ".join(repr(s) for s in self.states()) + "]"


def _key_of(state: InterfaceState[Any]) -> tuple[int, int, float, int]:
    return state._key


class SortedInterface(Interface):
    """An interface that keeps its states best first (for stages that consume them).

    New and re-prioritised states wait in a small unsorted tail until someone reads the order
    (``front``, ``has_enabled``, ``states``...). Keys are unique, so the order a reader sees is
    the same as if every change had been sorted in at once; only the work is saved (a state's
    priority usually changes right after it arrived).

    Inside, the states are kept *best last*, with their keys negated (so that the list of
    negated keys is ascending, for bisect): the states that come and go are mostly the best
    ones (the deepest partial solutions), and at the end of a list they are appended and taken
    without moving the others (in the stage benchmark a queue holds about 900 states).
    """

    __slots__ = ("_nkeys", "_tail")

    def __init__(self, notify: NotifyFn | None = None, *, status_only: bool = False) -> None:
        super().__init__(notify, status_only=status_only)
        self._quiet = False  # a new priority moves the state
        #: the negated keys of ``_states`` (best last), ascending
        self._nkeys: list[tuple[int, int, float, int]] = []
        self._tail: list[InterfaceState[Any]] = []

    def __len__(self) -> int:
        return len(self._states) + len(self._tail)

    def _flush(self) -> None:
        nkeys = self._nkeys
        states = self._states
        for st in self._tail:
            st._in_tail = False
            k = st._key
            nk = (-k[0], -k[1], -k[2], -k[3])
            if not nkeys or nk > nkeys[-1]:  # the new best (the common case)
                nkeys.append(nk)
                states.append(st)
            else:
                i = bisect_left(nkeys, nk)  # (keys are unique: left or right alike)
                nkeys.insert(i, nk)
                states.insert(i, st)
        self._tail.clear()

    def states(self) -> list[InterfaceState[Any]]:
        if self._tail:
            self._flush()
        return self._states[::-1]

    def front(self) -> InterfaceState[Any] | None:
        if self._tail:
            self._flush()
        return self._states[-1] if self._states else None

    def has_enabled(self) -> bool:
        if self._tail:
            self._flush()
        nkeys = self._nkeys
        return bool(nkeys) and nkeys[-1][0] == 0

    def _pop_enabled(self) -> InterfaceState[Any] | None:
        if self._tail:
            self._flush()
        nkeys = self._nkeys
        if not nkeys or nkeys[-1][0] != 0:
            return None
        nkeys.pop()
        state = self._states.pop()
        state.owner = None
        return state

    def add(self, state: InterfaceState[Any]) -> None:
        if state.owner is not None:
            raise InternalError("an interface state can be added to only one interface")
        if state.incoming:  # (_initial_key, inlined)
            c = state.incoming[0].cost
            state._key = (0 if _isfinite(c) else 2, -1, c, next(_seq))
        else:
            state._key = self._initial_key(state)
        state._in_tail = True
        self._tail.append(state)
        state.owner = self
        if self.notify is not None and not self.status_only:
            self.notify(state, NEW)

    def _index(self, state: InterfaceState[Any]) -> int:
        k = state._key
        i = bisect_left(self._nkeys, (-k[0], -k[1], -k[2], -k[3]))
        if i >= len(self._states) or self._states[i] is not state:
            raise InternalError("interface state is not where its priority says")
        return i

    def remove(self, state: InterfaceState[Any]) -> None:
        if state._in_tail:
            self._tail.remove(state)
            state._in_tail = False
        else:
            i = self._index(state)
            del self._nkeys[i]
            del self._states[i]
        state.owner = None

    def pop_front(self) -> InterfaceState[Any]:
        if self._tail:
            self._flush()
        if not self._states:
            raise InternalError("pop_front() on an empty interface")
        self._nkeys.pop()
        state = self._states.pop()
        state.owner = None
        return state

    def _reposition(
        self, state: InterfaceState[Any], key: tuple[int, int, float, int], status_changed: bool
    ) -> None:
        if not state._in_tail:
            states = self._states
            nkeys = self._nkeys
            if states[-1] is state:  # the best state (most often): no search
                nk = (-key[0], -key[1], -key[2], -key[3])
                if len(nkeys) < 2 or nk > nkeys[-2]:
                    nkeys[-1] = nk  # still the best: it stays where it is
                else:
                    states.pop()
                    nkeys.pop()
                    state._in_tail = True
                    self._tail.append(state)
            else:
                i = self._index(state)
                del nkeys[i]
                del states[i]
                state._in_tail = True
                self._tail.append(state)
        state._key = key
        notify = self.notify
        if notify is not None:
            if status_changed:
                notify(state, STATUS_CHANGED | PRIORITY_CHANGED)
            elif not self.status_only:
                notify(state, PRIORITY_CHANGED)

    def clear(self) -> None:
        super().clear()
        for st in self._tail:
            st.owner = None
            st._in_tail = False
        self._nkeys.clear()
        self._tail.clear()
