"""Containers: their common machinery, and the serial chain.

A container owns children and keeps its own (external) interfaces apart from its children's
(internal) ones: a state that arrives from outside is copied into the children that read it,
and a child's solution is *lifted* to the container's level (new external states for its ends,
where needed). The container remembers which internal state belongs to which external one, so
that priority and pruning updates travel across the boundary in both directions.

- :class:`SerialContainer`: children in a chain; only end-to-end chains of child solutions are
  its solutions, at the sum of their costs. Each step computes every child that can compute,
  in order.
- the parallel containers (children side by side) are in :mod:`stages.parallel`.

Pruning (the ``pruning`` property, inherited from the parent): a propagator's failure prunes
the state it started from and, through it, the branch of partial solutions behind it unless
another enabled path leads there; a connector's failure *arms* both states of the pair unless
either still has another enabled partner pending; a new compatible state at a connector
re-enables armed states on the other side.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from time import perf_counter
from typing import Any, Literal

from stages.connector import Connector
from stages.flags import (
    CONNECT,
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
    describe,
    end_symbol,
    invert,
    start_symbol,
)
from stages.interface import (
    ARMED,
    ENABLED,
    PRIORITY_CHANGED,
    PRUNED,
    STATUS_CHANGED,
    Interface,
    InterfaceState,
    _seq,
)
from stages.properties import Source
from stages.solution import Solution, SolutionSequence
from stages.stage import InitProblem, Stage, TaskStatus, _StopPlanning
from tamp.errors import InputError, InternalError

__all__ = ["ContainerBase", "SerialContainer"]

INF = math.inf
_PRUNED_KEY = (2, -1, INF, 0)
_isfinite = math.isfinite


def _update_prios(forward: bool, s: InterfaceState[Any], depth: int, cost: float) -> None:
    """Give ``s`` and every state after it (forward) or before it (backward) the priority
    (depth, cost), keeping each state's status (MTC's updateStatePrios)."""
    k = s._key
    if k[1] == -depth and k[2] == cost:
        return
    s._set_priority(k[0], depth, cost)
    if forward:
        for sol in s.outgoing:
            _update_prios(True, sol.end, depth, cost)  # type: ignore[arg-type]
    else:
        for sol in s.incoming:
            _update_prios(False, sol.start, depth, cost)  # type: ignore[arg-type]


class ContainerBase(Stage):
    """Common machinery of containers: children, the internal/external state mapping,
    lifting, pruning."""

    kind = "container"
    _leaf = False

    def __init__(self, name: str, *, pruning: bool | None = None, **options: Any) -> None:
        super().__init__(name, **options)
        self.properties.declare(
            "pruning",
            type=bool,
            default=False,
            description="prune partial solutions that cannot be completed",
            init_from=Source.PARENT,
        )
        if pruning is not None:
            self.properties["pruning"] = pruning
        self._children: list[Stage] = []
        self._required_resolved = UNKNOWN
        self._pruning = False
        #: interfaces that receive what the first child sends backward / the last sends forward
        self.pending_backward = Interface()
        self.pending_forward = Interface()
        self._int2ext: dict[InterfaceState[Any], InterfaceState[Any]] = {}
        self._ext2int: dict[InterfaceState[Any], list[InterfaceState[Any]]] = {}
        #: per external state, its copies that may still wait in a child's interface
        self._waiting: dict[InterfaceState[Any], list[InterfaceState[Any]]] = {}
        #: bumped whenever a child's solution attaches to a state at this container's level
        #: that existed before (a connector's pair, a backward propagator's end...): the walks
        #: back from states that SerialContainer caches are valid while it stays the same
        self._chain_epoch = 0

    # ------------------------------------------------------------------ children
    @property
    def children(self) -> tuple[Stage, ...]:
        """The children in order."""
        return tuple(self._children)

    def __len__(self) -> int:
        return len(self._children)

    def __bool__(self) -> bool:
        return True

    def __iter__(self) -> Iterator[Stage]:
        return iter(tuple(self._children))

    def __getitem__(self, index: int) -> Stage:
        return self._children[index]

    def add(self, *stages: Stage) -> Stage:
        """Append children; returns the last one (handy: ``fwd = c.add(Fwd(...))``)."""
        if not stages:
            raise InputError(f"container {self.path!r}: add() needs at least one stage")
        for s in stages:
            self.insert(len(self._children), s)
        return stages[-1]

    def insert(self, index: int, stage: Stage) -> Stage:
        """Insert a child before position ``index``."""
        if not isinstance(stage, Stage):
            raise InputError(
                f"container {self.path!r} can hold stages only, got {type(stage).__name__}"
            )
        if stage.parent is not None:
            raise InputError(
                f"stage {stage.name!r} already belongs to {stage.parent.path!r}; "
                "a stage can have one parent only"
            )
        if stage is self or (isinstance(stage, ContainerBase) and self._is_descendant_of(stage)):
            raise InputError(f"container {self.path!r} cannot contain itself")
        if any(c.name == stage.name for c in self._children):
            raise InputError(
                f"container {self.path!r} already has a child named {stage.name!r}; "
                "child names must be unique within a container"
            )
        self._children.insert(index, stage)
        stage.parent = self
        return stage

    def _is_descendant_of(self, other: ContainerBase) -> bool:
        s: Any = self
        while s is not None:
            if s is other:
                return True
            s = s.parent
        return False

    def remove(self, stage: Stage) -> Stage:
        """Take a child out; returns it."""
        try:
            self._children.remove(stage)
        except ValueError:
            raise InputError(f"{stage.name!r} is not a child of {self.path!r}") from None
        stage.parent = None
        return stage

    def find_child(self, path: str) -> Stage | None:
        """The descendant at ``"a/b/c"`` (names relative to this container), or None."""
        first, _, rest = path.partition("/")
        for child in self._children:
            if child.name == first:
                if not rest:
                    return child
                if isinstance(child, ContainerBase):
                    return child.find_child(rest)
        return None

    def walk(self) -> Iterator[Stage]:
        """This container and all descendants, pre-order."""
        yield self
        for child in self._children:
            if isinstance(child, ContainerBase):
                yield from child.walk()
            else:
                yield child

    @property
    def required_interface(self) -> int:
        return self._required_resolved

    @property
    def pruning(self) -> bool:
        """Whether pruning is on (valid once planning started)."""
        return self._pruning

    # ------------------------------------------------------------------ setup
    def reset(self) -> None:
        super().reset()
        for child in self._children:
            child.reset()
        self._required_resolved = UNKNOWN
        self.pending_backward = Interface()
        self.pending_forward = Interface()
        self._int2ext = {}
        self._ext2int = {}
        self._waiting = {}
        self._chain_epoch = 0

    def _setup(self, task: Any, stage_id: int, problems: list[InitProblem]) -> None:
        super()._setup(task, stage_id, problems)
        try:
            self._pruning = bool(self.properties["pruning"])
        except InputError as e:
            problems.append(InitProblem(self.path, str(e)))
        if not self._children:
            problems.append(InitProblem(self.path, "a container needs at least one child"))

    def _validate(self, problems: list[InitProblem]) -> None:
        super()._validate(problems)
        for child in self._children:
            child._validate(problems)

    # ------------------------------------------------------------------ computing
    def _can_compute(self) -> bool:
        raise NotImplementedError

    def _compute(self) -> None:
        raise NotImplementedError

    def _run_compute(self) -> None:
        """One compute pass over the children (each child checks the stop conditions itself
        before it computes), timed and counted."""
        task = self._task
        if task is None:
            raise InternalError(f"stage {self.path!r} computes outside a task")
        run = task._run  # (the run context's fields, not its properties: every step is here)
        if run._preempt:
            raise _StopPlanning(TaskStatus.PREEMPTED)
        t0 = perf_counter()
        if t0 >= run.deadline:
            raise _StopPlanning(TaskStatus.TIMEOUT)
        self._call_start = t0
        self._call_deadline = INF if self._timeout is None else t0 + self._timeout
        try:
            self._compute()
        finally:
            self.compute_time += perf_counter() - t0
            self.runs += 1

    # ------------------------------------------------------------------ state mapping
    def _link(self, internal: InterfaceState[Any], external: InterfaceState[Any]) -> None:
        self._int2ext[internal] = external
        lst = self._ext2int.get(external)
        if lst is None:
            self._ext2int[external] = [internal]
        else:
            lst.append(internal)

    def _copy_state(
        self, forward: bool, external: InterfaceState[Any], target: Interface, updated: int
    ) -> None:
        """Copy an external state into a child's pull interface (updated == 0), or carry an
        update of the external state over to its internal copies."""
        if updated:
            self._carry_update(forward, external, updated)
            return
        internal = external.copy()
        # MTC adds the copy first and maps it afterwards: a connector that arms the new copy
        # right away (no partner yet) keeps that inside this container, without pruning the
        # branch outside that a later partner would re-enable
        target.add(internal)
        self._link(internal, external)
        w = self._waiting.get(external)
        if w is None:
            self._waiting[external] = [internal]
        else:
            w.append(internal)

    def _carry_update(self, forward: bool, external: InterfaceState[Any], updated: int) -> None:
        k = external._key
        if updated & STATUS_CHANGED:
            internals = self._ext2int.get(external)
            if internals:
                for i in list(internals):
                    self._set_status(forward, None, None, i, k[0])
        elif updated & PRIORITY_CHANGED:
            # Only copies still waiting in a child's interface need the new priority: a copy
            # that was consumed is sorted nowhere, and nothing lies behind it at this level
            # (copies of start states have no incoming solutions here, copies of end states no
            # outgoing ones), so MTC's update would stop right there.
            waiting = self._waiting.get(external)
            if not waiting:
                return
            nd, c = k[1], k[2]
            still = []
            for i in waiting:
                owner = i.owner
                if owner is None:
                    continue
                still.append(i)
                ik = i._key
                if ik[1] != nd or ik[2] != c:
                    if i._in_tail and (owner.notify is None or owner.status_only):
                        i._key = (ik[0], nd, c, next(_seq))  # not sorted in yet: just re-key
                    else:
                        owner._reposition(i, (ik[0], nd, c, next(_seq)), False)
            if still:
                self._waiting[external] = still
            else:
                del self._waiting[external]

    def _lift(
        self,
        solution: Solution,
        internal_from: InterfaceState[Any],
        internal_to: InterfaceState[Any],
    ) -> None:
        """Make a child-level solution a solution of this container, between external states
        (found through the mapping, or created and announced to the neighbours)."""
        if self._cost_term is not None:
            self._compute_cost(solution, internal_from, internal_to)
        int2ext = self._int2ext
        ext_from = int2ext.get(internal_from)
        created_from = ext_from is None
        if ext_from is None:  # (a new external state: _link, inlined)
            ext_from = internal_from.copy()
            int2ext[internal_from] = ext_from
            self._ext2int[ext_from] = [internal_from]
        ext_to = int2ext.get(internal_to)
        created_to = ext_to is None
        if ext_to is None:
            ext_to = internal_to.copy()
            int2ext[internal_to] = ext_to
            self._ext2int[ext_to] = [internal_to]
        self._store(solution, ext_from, ext_to)
        solution.start = ext_from
        ext_from.outgoing.append(solution)
        solution.end = ext_to
        ext_to.incoming.append(solution)
        if not created_to and self.parent is not None:
            self.parent._chain_epoch += 1  # an existing state got an incoming solution
        if _isfinite(solution.cost):
            if created_from:
                if self.prev_ends is None:
                    raise InternalError(f"{self.path!r} created a start state but cannot send it")
                self.prev_ends.add(ext_from)
            if created_to:
                if self.next_starts is None:
                    raise InternalError(f"{self.path!r} created an end state but cannot send it")
                self.next_starts.add(ext_to)
        else:
            if created_from:
                ext_from._key = _PRUNED_KEY
            if created_to:
                ext_to._key = _PRUNED_KEY
        self._new_solution(solution)

    # ------------------------------------------------------------------ pruning
    def _set_status(
        self,
        forward: bool,
        creator: Stage | None,
        source: InterfaceState[Any] | None,
        target: InterfaceState[Any],
        status: int,
    ) -> None:
        """Set the status of ``target`` and of the solution branch after it (forward) or before
        it (backward), escalating to the parent at this container's boundary."""
        if (
            status != ENABLED
            and isinstance(creator, Connector)
            and creator._has_pending_opposites(forward, source, target)
        ):
            return  # target may still be connected to another state
        if target._key[0] == status:
            return
        if status != ENABLED:
            # keep the state if another enabled path leads to it from the other side
            if forward:
                for sol in target.incoming:
                    if sol.start._key[0] == 0:  # type: ignore[union-attr]
                        return
            else:
                for sol in target.outgoing:
                    if sol.end._key[0] == 0:  # type: ignore[union-attr]
                        return
        target._set_status(status)
        nexts = target.outgoing if forward else target.incoming
        if self.parent is not None and not nexts:
            external = self._int2ext.get(target)
            if external is not None:
                if status == ENABLED:
                    # re-enabling escalates whenever the outside is disabled (MTC checks for
                    # another enabled copy here, which the target itself now is, so a
                    # re-enabled branch never reached the outside again)
                    if external._key[0] != 0:
                        self.parent._set_status(forward, None, None, external, status)
                else:
                    # disable the outside only when no other copy of it is still enabled
                    internals = self._ext2int.get(external, ())
                    if not any(i._key[0] == 0 for i in internals) and not self._has_waiting_copy(
                        external
                    ):
                        self.parent._set_status(forward, None, None, external, status)
                return
        if status == ARMED:
            status = PRUNED  # only the first state of a disabled branch is armed
        for sol in list(nexts):
            nxt = sol.end if forward else sol.start
            self._set_status(forward, sol.creator, target, nxt, status)  # type: ignore[arg-type]

    def _on_child_failure(
        self, child: Stage, start: InterfaceState[Any] | None, end: InterfaceState[Any] | None
    ) -> None:
        if not self._pruning:
            return
        flags = child.interface_flags
        if flags == PROPAGATE_FORWARD and start is not None:
            self._set_status(False, None, None, start, PRUNED)
        elif flags == PROPAGATE_BACKWARD and end is not None:
            self._set_status(True, None, None, end, PRUNED)
        elif flags == CONNECT and start is not None and end is not None:
            self._set_status(False, child, end, start, ARMED)
            self._set_status(True, child, start, end, ARMED)
        # a generator's failure leaves no state behind: nothing to prune

    def _on_child_solution(self, solution: Solution) -> None:
        raise NotImplementedError

    def _has_waiting_copy(self, external: InterfaceState[Any]) -> bool:
        """Whether a child may still take a copy of ``external`` that is not made yet."""
        return False

    def _push_interfaces_for(self, child: Stage) -> None:
        """Let a child push into this container's pending interfaces where it writes."""
        req = child.required_interface
        child.prev_ends = self.pending_backward if req & WRITES_PREV_END else None
        child.next_starts = self.pending_forward if req & WRITES_NEXT_START else None


class SerialContainer(ContainerBase):
    """Children in a chain. A solution is a chain of child solutions from the first child's
    start to the last child's end, at the sum of their costs (unless a cost term re-costs it).

    Neighbouring children must fit: one writes where the other reads (two generators or two
    connectors in a row do not fit; a propagator between them takes the direction they need).
    """

    kind = "serial"

    def _can_compute(self) -> bool:
        if self._budget is not None and self.compute_time >= self._budget:
            return False
        return any(c._can_compute() for c in self._children)

    def _compute(self) -> None:
        for child in self._children:
            if child._can_compute():
                child._run_compute()

    def _resolve_interface(self, expected: int, problems: list[InitProblem]) -> None:
        children = self._children
        if not children:
            return  # reported by _setup
        if not expected & START_MASK:
            problems.append(
                InitProblem(self.path, "its start interface is unknown (nothing before it says)")
            )
            return
        first, last = children[0], children[-1]
        first._resolve_interface(expected & START_MASK, problems)
        self._check_side(first, expected, START_MASK, "start", problems)
        first.prev_ends = (
            self.pending_backward if first.required_interface & WRITES_PREV_END else None
        )
        for prev, child in itertools.pairwise(children):
            prev_req = prev.required_interface
            child._resolve_interface(invert(prev_req) & START_MASK, problems)
            if prev_req == UNKNOWN or child.required_interface == UNKNOWN:
                continue  # reported where the resolution failed
            self._connect(prev, child, problems)
        last.next_starts = (
            self.pending_forward if last.required_interface & WRITES_NEXT_START else None
        )
        self._check_side(last, expected, END_MASK, "end", problems)
        if first.starts is not None:
            target = first.starts
            self.starts = Interface(lambda s, u, t=target: self._copy_state(True, s, t, u))
        if last.ends is not None:
            target_e = last.ends
            self.ends = Interface(lambda s, u, t=target_e: self._copy_state(False, s, t, u))
        start = first.required_interface & START_MASK
        end = last.required_interface & END_MASK
        # half-known flags would only make the neighbours report this container's problem again
        self._required_resolved = start | end if start and end else UNKNOWN

    def _check_side(
        self, child: Stage, expected: int, mask: int, side: str, problems: list[InitProblem]
    ) -> bool:
        want = expected & mask
        if want == UNKNOWN:
            return True
        have = child.required_interface & mask
        if have == UNKNOWN:
            return False  # the child could not be resolved; already reported
        if have != want:
            sym = start_symbol if mask == START_MASK else end_symbol
            problems.append(
                InitProblem(
                    self.path,
                    f"the {side} of its {'first' if side == 'start' else 'last'} child "
                    f"{child.name!r} ({sym(have)} {_words(have)}) does not fit the {side} this "
                    f"place needs ({sym(want)} {_words(want)})",
                )
            )
            return False
        return True

    def _connect(self, a: Stage, b: Stage, problems: list[InitProblem]) -> bool:
        fa, fb = a.required_interface, b.required_interface
        if fb == UNKNOWN:
            return False  # b could not be resolved; already reported
        if fa & WRITES_NEXT_START and fb & READS_START:
            a.next_starts = b.starts
            return True
        if fa & READS_END and fb & WRITES_PREV_END:
            b.prev_ends = a.ends
            return True
        hint = ""
        if fa == GENERATE and fb == GENERATE:
            hint = ": two generators in a row (put a connector between them)"
        elif fa == CONNECT and fb == CONNECT:
            hint = ": two connectors in a row (put a generator between them)"
        elif fa & WRITES_NEXT_START and fb & WRITES_PREV_END:
            hint = ": both write states to each other (put a connector between them)"
        elif fa & READS_END and fb & READS_START:
            hint = ": both wait for states from each other (put a generator between them)"
        problems.append(
            InitProblem(
                self.path,
                f"cannot connect {a.name!r} ({describe(fa)}) to {b.name!r} ({describe(fb)})" + hint,
            )
        )
        return False

    def _validate(self, problems: list[InitProblem]) -> None:
        super()._validate(problems)
        children = self._children
        for i, child in enumerate(children):
            req = child.interface_flags
            if i > 0 and req & READS_START and children[i - 1].next_starts is None:
                problems.append(InitProblem(child.path, "nothing feeds its start interface"))
            if i + 1 < len(children) and req & READS_END and children[i + 1].prev_ends is None:
                problems.append(InitProblem(child.path, "nothing feeds its end interface"))

    def _on_child_solution(self, current: Solution) -> None:
        """Find every chain through ``current``: lift the complete ones, and raise the
        priorities of the states along each partial chain."""
        start, end = current.start, current.end
        # The walk back from ``start`` is the same for every solution that starts there (a
        # propagator's alternatives, the children of a parallel container) until a solution
        # attaches to a state of this level that existed before: cache it on the state.
        epoch = self._chain_epoch
        cached = start._back  # type: ignore[union-attr]
        if cached is not None and cached[0] == epoch:
            back = cached[1]
        else:
            back = _chain(start, False)  # type: ignore[arg-type]
            start._back = (epoch, back)  # type: ignore[union-attr]
        if back is False:
            return  # only failures lead here
        if back is None or end.outgoing:  # type: ignore[union-attr]
            self._on_child_solution_chained(current, back)
            return
        # One chain back, nothing after the new solution yet (the common case: the new
        # solution's end is a new state): lift it if it is complete, and give the chain's
        # states and the end the chain's priority (_apply_prio, inlined: this walk is the
        # largest part of the framework's own work per solution)
        b_states, b_sols, b_depth, b_cost = back
        depth = b_depth + 1
        cost = b_cost + current.cost
        if depth == len(self._children):
            chain = [*reversed(b_sols), current]
            self._lift(SolutionSequence(chain, cost), chain[0].start, end)  # type: ignore[arg-type]
        if depth <= 1:
            return
        nd = -depth
        seq = next(_seq)
        enabled_key = (0, nd, cost, seq)
        for s in b_states:
            k = s._key
            if k[2] == cost and k[1] == nd:
                break
            owner = s.owner
            if owner is None or (type(owner) is Interface and owner._quiet):
                # nobody to tell (an unowned state's arrival number orders nothing: an
                # interface gives a state a new one when it takes it)
                s._key = enabled_key if k[0] == 0 else (k[0], nd, cost, seq)
            else:
                owner._reposition(s, enabled_key if k[0] == 0 else (k[0], nd, cost, seq), False)
        k = end._key  # type: ignore[union-attr]
        if k[2] == cost and k[1] == nd:
            return
        owner = end.owner  # type: ignore[union-attr]
        if owner is None:
            end._key = (k[0], nd, cost, 0)  # type: ignore[union-attr]
        elif (end._in_tail and owner.status_only) or (  # type: ignore[union-attr]
            type(owner) is Interface and owner._quiet  # (type first: keeps it monomorphic)
        ):  # new in a shared queue, or nobody to tell: just re-key, with the walk's arrival
            # number (no state of the walk is in the end's interface: the order is the same
            # as with a number of its own, and the enabled key is shared)
            end._key = enabled_key if k[0] == 0 else (k[0], nd, cost, seq)  # type: ignore[union-attr]
        else:
            owner._reposition(end, (k[0], nd, cost, next(_seq)), False)

    def _on_child_solution_chained(self, current: Solution, back: _Chain | None) -> None:
        """_on_child_solution when there is no single chain back (``back`` is None) or the
        new solution's end already leads on."""
        end = current.end
        assert end is not None
        if back is None:
            self._on_child_solution_general(current)
            return
        fwd = _chain(end, True)
        if fwd is False:
            return
        if fwd is None:
            self._on_child_solution_general(current)
            return
        f_states, f_sols, f_depth, f_cost = fwd
        b_states, b_sols, b_depth, b_cost = back
        depth = b_depth + 1 + f_depth
        cost = b_cost + current.cost + f_cost
        if depth == len(self._children):
            chain = [*reversed(b_sols), current, *f_sols]
            self._lift(SolutionSequence(chain, cost), chain[0].start, chain[-1].end)  # type: ignore[arg-type]
        if depth > 1:
            _apply_prio(b_states, depth, cost)
            _apply_prio(f_states, depth, cost)

    def _on_child_solution_general(self, current: Solution) -> None:
        n = len(self._children)
        assert current.start is not None and current.end is not None
        incoming = _collect(current.start, False)
        if not incoming:
            return
        outgoing = _collect(current.end, True)
        c_cost = current.cost
        for in_trace, in_depth, in_cost in incoming:
            for out_trace, out_depth, out_cost in outgoing:
                depth = in_depth + 1 + out_depth
                cost = in_cost + c_cost + out_cost
                if depth == n:
                    chain = [*reversed(in_trace), current, *out_trace]
                    seq = SolutionSequence(chain, cost)
                    self._lift(seq, chain[0].start, chain[-1].end)  # type: ignore[arg-type]
                if depth > 1:
                    _update_prios(False, current.start, depth, cost)
                    _update_prios(True, current.end, depth, cost)


_Chain = tuple[list[InterfaceState[Any]], list[Solution], int, float]


def _chain(state: InterfaceState[Any], forward: bool) -> _Chain | Literal[False] | None:
    """Walk from ``state`` away from the new solution while every state has exactly one
    successful solution on that side: (states visited, solutions, depth, cost accumulated from
    the nearest solution outwards). None if some state has several solutions (use the general
    search); False if the walk meets a failure as the only way on (no chain at all)."""
    states = [state]
    sols: list[Solution] = []
    depth = 0
    cost = 0.0
    st = state
    while True:
        nexts = st.outgoing if forward else st.incoming
        if not nexts:
            return states, sols, depth, cost
        if len(nexts) != 1:
            return None
        sol = nexts[0]
        c = sol.cost
        if not _isfinite(c):
            return False
        sols.append(sol)
        depth += 1
        cost += c
        nxt = sol.end if forward else sol.start
        if nxt is None:
            raise InternalError("a registered solution lacks an end state")
        st = nxt
        states.append(st)


def _apply_prio(states: list[InterfaceState[Any]], depth: int, cost: float) -> None:
    """_update_prios along an unbranched chain of states (same early stop).

    Every state of the walk gets the same arrival number: the states of one unbranched chain
    sit in different interfaces (one per boundary between children), so within each interface
    the order is the one separate numbers in walk order would give; and most states share one
    key tuple (status ENABLED, the chain's depth and cost)."""
    nd = -depth
    seq = next(_seq)
    enabled_key = (0, nd, cost, seq)
    for s in states:
        k = s._key
        if k[2] == cost and k[1] == nd:
            return
        owner = s.owner
        if owner is None or (type(owner) is Interface and owner._quiet):  # (type first: keeps
            # it monomorphic) (Interface._reposition, with nobody to tell; an unowned state's
            # arrival number orders nothing: an interface gives it a new one when it takes it)
            s._key = enabled_key if k[0] == 0 else (k[0], nd, cost, seq)
        else:
            owner._reposition(s, enabled_key if k[0] == 0 else (k[0], nd, cost, seq), False)


def _words(flags: int) -> str:
    if flags & (READS_START | READS_END):
        return "reads"
    if flags & (WRITES_PREV_END | WRITES_NEXT_START):
        return "writes"
    return "unknown"


def _collect(state: InterfaceState[Any], forward: bool) -> list[tuple[list[Solution], int, float]]:
    """Every chain of successful solutions that starts at ``state`` and leads away from it
    (forward: later in time; backward: earlier), nearest solution first, each with its depth and
    its cost accumulated from the nearest solution outwards (as MTC does, for equal sums)."""
    out: list[tuple[list[Solution], int, float]] = []
    trace: list[Solution] = []

    def visit(st: InterfaceState[Any], depth: int, cost: float) -> None:
        nexts = st.outgoing if forward else st.incoming
        if not nexts:
            out.append((list(trace), depth, cost))
            return
        for sol in nexts:
            c = sol.cost
            if not _isfinite(c):
                continue
            trace.append(sol)
            visit(sol.end if forward else sol.start, depth + 1, cost + c)  # type: ignore[arg-type]
            trace.pop()

    visit(state, 0, 0.0)
    return out
