"""Parallel containers: children with the same interface, side by side.

- :class:`ParallelContainer`: the base; what arrives from outside goes to every child; the
  kinds (Alternatives, Fallbacks, Merger, wrappers) differ in which child computes and what a
  child's solution becomes.
- :class:`Alternatives`: every child computes; all their solutions are the container's.
- :class:`FeedView`: how propagator children share their container's queue.
"""

from __future__ import annotations

import math
from typing import Any

from stages.compute import Propagator
from stages.container import ContainerBase
from stages.flags import (
    END_MASK,
    PROPAGATE_BACKWARD,
    PROPAGATE_FORWARD,
    READS_END,
    READS_START,
    START_MASK,
    UNKNOWN,
    describe,
)
from stages.interface import (
    STATUS_CHANGED,
    Interface,
    InterfaceState,
    SortedInterface,
    _seq,
)
from stages.solution import Solution, WrappedSolution
from stages.stage import InitProblem
from tamp.errors import InternalError

__all__ = ["Alternatives", "FeedView", "ParallelContainer"]

_isfinite = math.isfinite
_new = object.__new__


class FeedView(Interface):
    """One child's view of its parallel container's shared queue: the states of the queue
    that this child has not taken yet, best first. Taking one makes the child's copy."""

    __slots__ = ("_consumed", "_container", "_feed")

    def __init__(self, feed: SortedInterface, container: ParallelContainer) -> None:
        super().__init__(None)
        self._feed = feed
        self._container = container
        self._consumed: set[InterfaceState[Any]] = set()

    def _first(self) -> InterfaceState[Any] | None:
        feed = self._feed
        if feed._tail:
            feed._flush()
        consumed = self._consumed
        states = feed._states  # (best last)
        if not consumed:
            return states[-1] if states else None
        for e in reversed(states):
            if e not in consumed:
                return e
        return None

    def __len__(self) -> int:
        return len(self._feed) - len(self._consumed)

    def states(self) -> list[InterfaceState[Any]]:
        return [e for e in self._feed.states() if e not in self._consumed]

    def front(self) -> InterfaceState[Any] | None:
        return self._first()

    def has_enabled(self) -> bool:
        feed = self._feed  # (_first, inlined for the common case: nothing taken yet)
        if feed._tail:
            feed._flush()
        if not self._consumed:
            states = feed._states
            return bool(states) and states[-1]._key[0] == 0
        e = self._first()
        return e is not None and e._key[0] == 0

    def pop_front(self) -> InterfaceState[Any]:
        e = self._first()
        if e is None:
            raise InternalError("pop_front() on an empty interface")
        self._consumed.add(e)
        return self._container._take(e, self)

    def _pop_enabled(self) -> InterfaceState[Any] | None:
        consumed = self._consumed
        if consumed:
            e = self._first()
        else:  # (_first, inlined for the common case: nothing taken yet)
            feed = self._feed
            if feed._tail:
                feed._flush()
            states = feed._states
            e = states[-1] if states else None
        if e is None or e._key[0] != 0:
            return None
        consumed.add(e)
        return self._container._take(e, self)

    def add(self, state: InterfaceState[Any]) -> None:
        raise InternalError("a feed view is filled by its container's queue")

    def remove(self, state: InterfaceState[Any]) -> None:
        raise InternalError("a feed view is emptied by taking states")

    def clear(self) -> None:
        self._consumed.clear()


class ParallelContainer(ContainerBase):
    """Children side by side with one common interface; what arrives from outside is copied to
    every child. Subclasses decide which child computes and what a child's solution becomes."""

    kind = "parallel"
    #: let propagator children share one queue (False: copy every state into every child, as
    #: MTC does; both search the same way, the shared queue is cheaper)
    share_queues = True

    def __init__(self, name: str, **options: Any) -> None:
        super().__init__(name, **options)
        self._clear_feed()

    def reset(self) -> None:
        super().reset()
        self._clear_feed()

    def _clear_feed(self) -> None:
        #: with propagator children: their shared queue (see FeedView), and the states every
        #: child took (still heard of, for status changes)
        self._feed: SortedInterface | None = None
        self._taken_all: Interface | None = None
        self._views: list[FeedView] = []

    def _resolve_interface(self, expected: int, problems: list[InitProblem]) -> None:
        if not self._children:
            return
        ext = expected
        n_before = len(problems)
        for i, child in enumerate(self._children):
            child._resolve_interface(ext, problems)
            req = child.required_interface
            valid = True
            for mask in (START_MASK, END_MASK):
                if ext & mask == UNKNOWN:
                    ext |= req & mask
                valid = valid and (ext & mask) == (req & mask)
            if not valid:
                if req != UNKNOWN:
                    what = "the interface this place needs" if i == 0 else "its siblings'"
                    problems.append(
                        InitProblem(
                            self.path,
                            f"the interface of {child.name!r} ({describe(req)}) does not fit "
                            f"{what} ({describe(ext)})",
                        )
                    )
                continue
            self._push_interfaces_for(child)
        if len(problems) > n_before:
            return
        self._required_resolved = ext
        self._init_external_interfaces(problems)

    def _init_external_interfaces(self, problems: list[InitProblem]) -> None:
        """Create the external pull interfaces for the resolved interface.

        When every child is a propagator, the children share one queue (a FeedView each):
        for them a copy of a state only ever mirrors the original's priority and status while
        it waits, so a child takes the states in the order of the originals, and a copy is made
        only when a child takes one (most states never are, before planning stops). Otherwise
        each arriving state is copied into every child, as MTC does.
        """
        req = self._required_resolved
        propagators = self.share_queues and all(isinstance(c, Propagator) for c in self._children)
        if req & READS_START:
            if propagators and req == PROPAGATE_FORWARD:
                self.starts = self._make_feed(True)
            else:
                self.starts = Interface(self._notify_start)
        if req & READS_END:
            if propagators and req == PROPAGATE_BACKWARD:
                self.ends = self._make_feed(False)
            else:
                self.ends = Interface(self._notify_end)

    def _make_feed(self, forward: bool) -> SortedInterface:
        notify = self._feed_status_start if forward else self._feed_status_end
        # (status changes only: a state's depth and cost reach the children's copies when they
        # take them, and change most often of all)
        feed = SortedInterface(notify, status_only=True)
        # states every child took: still heard of
        self._taken_all = Interface(notify, status_only=True)
        views = []
        for child in self._children:
            view = FeedView(feed, self)
            views.append(view)
            if forward:
                child.starts = view
            else:
                child.ends = view
        self._feed = feed
        self._views = views
        return feed

    def _take(self, external: InterfaceState[Any], view: FeedView) -> InterfaceState[Any]:
        """A child takes ``external`` from the shared queue: make its copy now."""
        internal = _new(InterfaceState)  # (external.copy(), inlined)
        internal.state = external.state
        internal.properties = external.properties
        internal.incoming = []
        internal.outgoing = []
        internal._key = external._key
        internal.owner = None
        internal._in_tail = False
        internal._back = None
        self._int2ext[internal] = external  # (_link, inlined)
        lst = self._ext2int.get(external)
        if lst is None:
            lst = self._ext2int[external] = [internal]
        else:
            lst.append(internal)
        # (a state of the shared queue gets its copies here only: one per child that took it)
        if len(lst) >= len(self._views):  # every child has it: out of the queue
            assert self._feed is not None and self._taken_all is not None
            self._feed.remove(external)
            self._taken_all._adopt(external)
            for v in self._views:
                v._consumed.discard(external)
        return internal

    def _feed_status_start(self, state: InterfaceState[Any], updated: int) -> None:
        if updated & STATUS_CHANGED:
            self._carry_status(True, state)

    def _feed_status_end(self, state: InterfaceState[Any], updated: int) -> None:
        if updated & STATUS_CHANGED:
            self._carry_status(False, state)

    def _carry_status(self, forward: bool, external: InterfaceState[Any]) -> None:
        # the copies not made yet mirror the original; the ones made carry the change into
        # the branches their children built on them (as MTC's copies all do)
        internals = self._ext2int.get(external)
        if internals:
            status = external._key[0]
            for i in list(internals):
                self._set_status(forward, None, None, i, status)

    def _has_waiting_copy(self, external: InterfaceState[Any]) -> bool:
        # a state still in the shared queue is, for the children that have not taken it yet,
        # an enabled copy (it mirrors the original)
        return external.owner is not None and external.owner is self._feed and external.enabled

    def _notify_start(self, state: InterfaceState[Any], updated: int) -> None:
        if updated:
            self._carry_update(True, state, updated)
        else:
            self._to_all_children(True, state, 0)

    def _notify_end(self, state: InterfaceState[Any], updated: int) -> None:
        if updated:
            self._carry_update(False, state, updated)
        else:
            self._to_all_children(False, state, 0)

    def _to_all_children(self, forward: bool, external: InterfaceState[Any], updated: int) -> None:
        if updated:
            self._carry_update(forward, external, updated)
            return
        int2ext = self._int2ext
        copies = []
        k0, k1, k2, _ = external._key
        state, props = external.state, external.properties
        new = InterfaceState.__new__
        for child in self._children:
            target = child.starts if forward else child.ends
            if target is None:
                continue
            if type(target) is SortedInterface and target.notify is None:
                # a propagator's queue: external.copy() and SortedInterface.add, inlined (this
                # is the hottest loop of the framework: every state, times every child)
                internal = new(InterfaceState)
                internal.state = state
                internal.properties = props
                internal.incoming = []
                internal.outgoing = []
                internal._key = (k0, k1, k2, next(_seq))
                internal.owner = target
                internal._in_tail = True
                internal._back = None
                target._tail.append(internal)
            else:
                internal = external.copy()
                target.add(internal)  # before mapping it, as in _copy_state
            copies.append(internal)
            int2ext[internal] = external
        if copies:
            lst = self._ext2int.get(external)
            if lst is None:
                self._ext2int[external] = list(copies)
            else:
                lst.extend(copies)
            w = self._waiting.get(external)
            if w is None:
                self._waiting[external] = copies
            else:
                w.extend(copies)

    def _validate(self, problems: list[InitProblem]) -> None:
        super()._validate(problems)
        mine = self.interface_flags
        for child in self._children:
            req = child.required_interface
            if (mine & START_MASK) != (req & START_MASK) or (mine & END_MASK) != (req & END_MASK):
                problems.append(
                    InitProblem(
                        child.path,
                        f"its interface ({describe(req)}) does not fit its container's "
                        f"({describe(mine)})",
                    )
                )

    def _lift_child(
        self, solution: Solution, cost: float | None = None, comment: str | None = None
    ) -> None:
        """Lift a child's solution as a WrappedSolution (optionally re-costed)."""
        start, end = solution.start, solution.end
        int2ext = self._int2ext
        ext_from = int2ext.get(start)  # type: ignore[arg-type]
        next_starts = self.next_starts
        c = solution.cost if cost is None else cost
        if (
            ext_from is None
            or next_starts is None
            or self._cost_term is not None
            or end in int2ext
            or not _isfinite(c)
        ):
            self._lift(WrappedSolution(solution, cost, comment), start, end)  # type: ignore[arg-type]
            return
        # The common case, a propagator child's solution from a state this container passed
        # on to a new state: WrappedSolution(), InterfaceState.copy, ContainerBase._lift,
        # _store and _new_solution, inlined (a parallel container lifts every solution of its
        # children; this path is about a tenth of the stage benchmark's time, and a separate
        # copy keeps the attribute lookups monomorphic).
        wrapped = _new(WrappedSolution)
        wrapped.cost = c if type(c) is float else float(c)
        wrapped.comment = solution.comment if comment is None else comment
        wrapped.markers = ()
        wrapped.wrapped = solution
        wrapped.creator = self
        registry = self._task._all  # type: ignore[union-attr]
        registry.append(wrapped)
        wrapped.id = len(registry)
        self._solutions.append(wrapped)
        self._sorted_solutions = None
        ext_to = _new(InterfaceState)
        ext_to.state = end.state  # type: ignore[union-attr]
        ext_to.properties = end.properties  # type: ignore[union-attr]
        ext_to.incoming = [wrapped]
        ext_to.outgoing = []
        ext_to._key = end._key  # type: ignore[union-attr]
        ext_to.owner = None
        ext_to._in_tail = False
        ext_to._back = None
        int2ext[end] = ext_to  # type: ignore[index]
        self._ext2int[ext_to] = [end]  # type: ignore[list-item]
        wrapped.start = ext_from
        ext_from.outgoing.append(wrapped)
        wrapped.end = ext_to
        if type(next_starts) is SortedInterface and (
            next_starts.notify is None or next_starts.status_only
        ):  # (SortedInterface.add, inlined: the next stage's shared queue, most often)
            ext_to._key = (0, -1, wrapped.cost, next(_seq))
            ext_to._in_tail = True
            next_starts._tail.append(ext_to)
            ext_to.owner = next_starts
        else:
            next_starts.add(ext_to)
        if self._solution_callbacks:
            for cb in self._solution_callbacks:
                cb(wrapped)
        parent = self.parent
        if parent is not None:
            parent._on_child_solution(wrapped)


class Alternatives(ParallelContainer):
    """Every child plans for every state; all their solutions are the container's, in cost
    order. Each step computes every child that can compute, in order."""

    kind = "alternatives"

    def _can_compute(self) -> bool:
        if self._budget is not None and self.compute_time >= self._budget:
            return False
        return any(c._can_compute() for c in self._children)

    def _compute(self) -> None:
        for child in self._children:
            if child._can_compute():
                child._run_compute()

    # (no wrapper around _lift_child: one call less per solution)
    _on_child_solution = ParallelContainer._lift_child
