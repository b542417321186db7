"""Heuristic search over ground tasks: A*, weighted A*, greedy best-first (eager and lazy).

Each search reads top to bottom as a protocol: evaluate the start (a dead end is proven
unsolvable at once), loop until the open list is empty or a limit is reached, build the plan.
The outcome is a :class:`SearchResult` whose :class:`SearchStatus` says solved, unsolvable
(proven: every reachable state not pruned as a dead end was expanded, and only relaxation
heuristics, which never prune a solvable state, are used to prune), node limit or time limit.

- :func:`astar` -- A* (Hart, Nilsson & Raphael 1968), with re-opening, so an admissible
  heuristic (h_max, LM-cut, blind) gives an optimal plan even if it is inconsistent; ties on f
  go to the smaller h, then to the newest node. ``weight > 1`` gives weighted A* (Pohl 1970),
  whose plans cost at most ``weight`` times the optimum with an admissible heuristic.
- :func:`greedy_best_first` -- greedy best-first search on h. Helpful actions (preferred
  operators) feed a second open list that is taken from alternately and boosted whenever h
  improves, as in Fast Downward (Helmert 2006; Richter & Helmert 2009). With ``lazy=True``
  evaluation is deferred: successors enter the open list with their parent's h and are
  evaluated only when taken out, which saves most evaluations when the branching factor is high.
"""

from __future__ import annotations

import enum
import heapq
import math
import time
from collections.abc import Generator
from dataclasses import dataclass, field

from symbolic._gc import gc_paused
from symbolic.heuristics import Heuristic
from symbolic.plan import Plan, PlanStep
from symbolic.successors import SuccessorGenerator

__all__ = [
    "NO_LIMITS",
    "SearchLimits",
    "SearchResult",
    "SearchStatistics",
    "SearchStatus",
    "astar",
    "astar_steps",
    "greedy_best_first",
    "run_steps",
]

INF = math.inf
#: How many expansions (or evaluations) pass between two looks at the clock.
_CLOCK_EVERY = 16
_CLOCK_MASK = _CLOCK_EVERY - 1
#: A search generator pauses after every 256 expansions.
_YIELD_MASK = 255
#: The priority bonus of the preferred open list when h improves (Fast Downward's 1000).
_BOOST = 1000


class SearchStatus(enum.Enum):
    """Why a search stopped; truthy only when a plan was found.

    ``UNSOLVABLE`` is a proof (the search exhausted the reachable states). ``NO_DECOMPOSITION``
    is HTN planning's failure: the methods found no decomposition that reaches the goal, which
    says nothing about whether a plan exists (the methods may just not cover the problem).
    """

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    NO_DECOMPOSITION = "no decomposition"
    NODE_LIMIT = "node limit reached"
    TIME_LIMIT = "time limit reached"

    def __bool__(self) -> bool:
        return self is SearchStatus.SOLVED


@dataclass(frozen=True, slots=True)
class SearchLimits:
    """When to give up: after ``nodes`` expansions or ``time_s`` seconds of search (wall clock).

    ``None`` means no limit. A search expands at most ``nodes`` states. Raises
    :class:`~symbolic.errors.SymbolicInputError` unless ``nodes`` is a positive integer and
    ``time_s`` a positive number.
    """

    nodes: int | None = None
    time_s: float | None = None

    def __post_init__(self) -> None:
        from symbolic.errors import SymbolicInputError

        nodes = self.nodes
        if nodes is not None and (isinstance(nodes, bool) or not isinstance(nodes, int)):
            raise SymbolicInputError(f"the node limit must be an integer, got {nodes!r}")
        if nodes is not None and nodes < 1:
            raise SymbolicInputError(f"the node limit must be at least 1, got {nodes}")
        time_s = self.time_s
        if time_s is not None and (
            isinstance(time_s, bool) or not isinstance(time_s, int | float) or not time_s > 0
        ):
            raise SymbolicInputError(
                f"the time limit must be a positive number of seconds, got {time_s!r}"
            )


#: No node or time limit.
NO_LIMITS = SearchLimits()


@dataclass(frozen=True, slots=True)
class SearchStatistics:
    """What a search did; ``time_s`` is its wall-clock time in seconds."""

    expanded: int = 0
    generated: int = 0
    evaluated: int = 0
    reopened: int = 0
    dead_ends: int = 0
    initial_h: float = 0.0
    time_s: float = 0.0


@dataclass(frozen=True, slots=True)
class SearchResult:
    """The outcome of a search: a status, the plan when solved, and statistics.

    ``actions`` are the plan's action numbers in the ground task (``None`` when unsolved).
    """

    status: SearchStatus
    plan: Plan | None
    statistics: SearchStatistics
    algorithm: str
    heuristic: str
    actions: tuple[int, ...] | None = field(default=None, repr=False)

    def __bool__(self) -> bool:
        return bool(self.status)


class _Clock:
    """Node and time limits, looked at cheaply."""

    def __init__(self, limits: SearchLimits) -> None:
        self.start = time.perf_counter()
        self.node_limit = limits.nodes if limits.nodes is not None else -1
        self.deadline = self.start + limits.time_s if limits.time_s is not None else INF

    def exceeded(self, expanded: int) -> SearchStatus | None:
        """Whether to stop before one more expansion, ``expanded`` having been done (looks at
        the clock every few calls)."""
        if 0 <= self.node_limit <= expanded:
            return SearchStatus.NODE_LIMIT
        if expanded % _CLOCK_EVERY == 0 and time.perf_counter() > self.deadline:
            return SearchStatus.TIME_LIMIT
        return None

    def out_of_time(self) -> bool:
        """True once the time limit is over (looks at the clock)."""
        return time.perf_counter() > self.deadline

    def exceeded_now(self, nodes: int) -> SearchStatus | None:
        """Like :meth:`exceeded` for a count of ``nodes``, looking at the clock every time."""
        if 0 <= self.node_limit <= nodes:
            return SearchStatus.NODE_LIMIT
        if time.perf_counter() > self.deadline:
            return SearchStatus.TIME_LIMIT
        return None

    def elapsed(self) -> float:
        return time.perf_counter() - self.start


def _plan(
    space: SuccessorGenerator, parent: dict[int, tuple[int, int] | None], state: int
) -> tuple[Plan, tuple[int, ...]]:
    indices: list[int] = []
    entry = parent[state]
    while entry is not None:
        previous, action = entry
        indices.append(action)
        entry = parent[previous]
    indices.reverse()
    actions = space.actions
    steps = tuple(PlanStep(actions[i].name, actions[i].args) for i in indices)
    cost = sum(space.costs[i] for i in indices)
    return Plan(steps, cost), tuple(indices)


def astar(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    *,
    weight: float = 1.0,
    reopen: bool | None = None,
    limits: SearchLimits = NO_LIMITS,
) -> SearchResult:
    """A* (``weight == 1``) or weighted A* from the task's initial state.

    ``reopen`` (default: only for ``weight == 1``) re-expands a state reached again more
    cheaply, which optimality needs when the heuristic is admissible but not consistent.
    """
    with gc_paused():
        return run_steps(astar_steps(space, heuristic, weight=weight, reopen=reopen, limits=limits))


def run_steps(steps: Generator[None, None, SearchResult]) -> SearchResult:
    """Drive a search generator (see :func:`astar_steps`) to its end; its result."""
    while True:
        try:
            next(steps)
        except StopIteration as stop:
            return stop.value


def astar_steps(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    *,
    weight: float = 1.0,
    reopen: bool | None = None,
    limits: SearchLimits = NO_LIMITS,
) -> Generator[None, None, SearchResult]:
    """:func:`astar` as a generator that pauses every few hundred expansions.

    Its return value (``StopIteration.value``) is the result; a caller that runs several
    searches side by side advances each in turn (:func:`symbolic.planner.search_task`).
    """
    if weight < 1.0:
        from symbolic.errors import SymbolicInputError

        raise SymbolicInputError(f"the A* weight must be at least 1, got {weight}")
    reopen = weight == 1.0 if reopen is None else reopen
    name = "astar" if weight == 1.0 else f"wastar(w={weight:g})"
    clock = _Clock(limits)
    init = space.task.init
    lazy = _LazyLMCut(heuristic) if getattr(heuristic, "incremental", False) else None
    h0 = heuristic(init) if lazy is None else lazy.start(init)
    evaluated = 1
    if h0 == INF:
        stats = SearchStatistics(evaluated=1, dead_ends=1, initial_h=h0, time_s=clock.elapsed())
        return SearchResult(SearchStatus.UNSOLVABLE, None, stats, name, heuristic.name)
    g: dict[int, float] = {init: 0.0}
    h_cache: dict[int, float] = {init: h0}  # (eager evaluation: every state's h)
    parent: dict[int, tuple[int, int] | None] = {init: None}
    closed: set[int] = set()
    counter = 0
    open_list: list[tuple[float, float, int, float, int]] = [(weight * h0, h0, 0, 0.0, init)]
    pop = heapq.heappop
    push = heapq.heappush
    applicable = space.applicable
    successor = space.successor
    is_goal = space.is_goal
    costs = space.costs
    expanded = generated = reopened = dead_ends = 0
    status = SearchStatus.UNSOLVABLE
    while open_list:
        _f, h_entry, _c, g_entry, state = pop(open_list)
        if g_entry > g[state]:
            continue
        if state in closed:
            if not reopen:
                continue
            reopened += 1
        if lazy is not None and not lazy.is_exact(state):
            # lazy A*: the state entered with an estimate; its full value now
            h_state = lazy.evaluate_popped(state)
            evaluated += 1
            if evaluated & _CLOCK_MASK == 0 and clock.out_of_time():
                status = SearchStatus.TIME_LIMIT
                break
            if h_state == INF:
                dead_ends += 1
                continue
            if h_state > h_entry:  # back in, in order of its true f
                counter -= 1
                push(open_list, (g_entry + weight * h_state, h_state, counter, g_entry, state))
                continue
        if is_goal(state):
            plan, actions = _plan(space, parent, state)
            stats = SearchStatistics(
                expanded, generated, evaluated, reopened, dead_ends, h0, clock.elapsed()
            )
            return SearchResult(SearchStatus.SOLVED, plan, stats, name, heuristic.name, actions)
        stop = clock.exceeded(expanded)
        if stop is not None:
            status = stop
            break
        closed.add(state)
        expanded += 1
        if expanded & _YIELD_MASK == 0:
            yield
        if lazy is not None:
            evaluated += lazy.expand(state)
        for a in applicable(state):
            child = successor(state, a)
            generated += 1
            g_child = g_entry + costs[a]
            old = g.get(child)
            if old is not None and g_child >= old:
                continue
            if old is not None and not reopen and child in closed:
                continue
            if lazy is not None:
                h_child = lazy.estimate(child, a)
                if h_child is None:  # known to be a dead end
                    continue
            else:
                h_child = h_cache.get(child)
                if h_child is None:
                    h_child = heuristic(child)
                    evaluated += 1
                    h_cache[child] = h_child
                    if evaluated & _CLOCK_MASK == 0 and clock.out_of_time():
                        status = SearchStatus.TIME_LIMIT
                        break
                if h_child == INF:
                    dead_ends += 1
                    continue
            g[child] = g_child
            parent[child] = (state, a)
            counter -= 1
            push(open_list, (g_child + weight * h_child, h_child, counter, g_child, child))
        if status is SearchStatus.TIME_LIMIT:
            break
    stats = SearchStatistics(
        expanded, generated, evaluated, reopened, dead_ends, h0, clock.elapsed()
    )
    return SearchResult(status, None, stats, name, heuristic.name)


class _LazyLMCut:
    """A*'s evaluation with lazy, incremental LM-cut (a heuristic with ``incremental``).

    A successor enters the open list with the cheap estimate of the parent's landmarks that it
    inherits (:meth:`LMCutHeuristic.inherit`); the full heuristic is computed only when it
    reaches the front (lazy A*, Tolpin et al. 2013), starting from those landmarks
    (incremental LM-cut, Pommerening & Helmert 2013). If the full value is larger the state
    goes back with it, so states are still expanded in order of their true f.

    A state is either estimated (its inherited landmarks wait in ``estimates``) or evaluated
    (its value in ``exact`` and, until it is expanded, its landmarks in ``landmarks_of``).
    """

    def __init__(self, heuristic: Heuristic) -> None:
        self.inherit = heuristic.inherit  # type: ignore[attr-defined]
        self.evaluate_from = heuristic.evaluate_from  # type: ignore[attr-defined]
        self.evaluate = heuristic.evaluate  # type: ignore[attr-defined]
        self.exact: dict[int, float] = {}
        self.landmarks_of: dict[int, tuple] = {}
        self.estimates: dict[int, tuple[tuple, float]] = {}
        self.landmarks: tuple = ()  # of the state being expanded

    def start(self, init: int) -> float:
        """The initial state's full value."""
        h0, landmarks0 = self.evaluate(init)
        self.exact[init] = h0
        self.landmarks_of[init] = landmarks0
        return h0

    def is_exact(self, state: int) -> bool:
        """Whether ``state`` has its full value already."""
        return state in self.exact

    def evaluate_popped(self, state: int) -> float:
        """The full value of an estimated ``state``, from the landmarks it inherited."""
        inherited, inherited_value = self.estimates.pop(state)
        h_state, landmarks = self.evaluate_from(state, inherited, inherited_value)
        self.exact[state] = h_state
        if h_state != INF:
            self.landmarks_of[state] = landmarks
        return h_state

    def expand(self, state: int) -> int:
        """Take ``state``'s landmarks for its successors; returns the evaluations it took (1
        when they were gone: a state expanded again after re-opening)."""
        landmarks = self.landmarks_of.pop(state, None)
        if landmarks is None:
            _, landmarks = self.evaluate(state)
            self.landmarks = landmarks
            return 1
        self.landmarks = landmarks
        return 0

    def estimate(self, child: int, action: int) -> float | None:
        """``child``'s value for the open list when reached by ``action`` from the state being
        expanded: its full value if known (None for a dead end), else the best inherited
        estimate so far."""
        h_child = self.exact.get(child)
        if h_child is not None:
            return None if h_child == INF else h_child
        inherited, h_child = self.inherit(self.landmarks, action)
        previous = self.estimates.get(child)
        if previous is None or previous[1] < h_child:
            self.estimates[child] = (inherited, h_child)
        else:
            h_child = previous[1]
        return h_child


def greedy_best_first(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    *,
    preferred: bool = True,
    lazy: bool = False,
    limits: SearchLimits = NO_LIMITS,
) -> SearchResult:
    """Greedy best-first search on h, eager or lazy, with helpful actions when available."""
    with gc_paused():
        return _greedy_best_first(space, heuristic, preferred=preferred, lazy=lazy, limits=limits)


def _greedy_best_first(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    *,
    preferred: bool,
    lazy: bool,
    limits: SearchLimits,
) -> SearchResult:
    use_preferred = preferred and heuristic.has_preferred
    name = ("lazy-gbfs" if lazy else "gbfs") + ("+pref" if use_preferred else "")
    clock = _Clock(limits)
    init = space.task.init
    h0 = heuristic(init)
    if h0 == INF:
        stats = SearchStatistics(evaluated=1, dead_ends=1, initial_h=h0, time_s=clock.elapsed())
        return SearchResult(SearchStatus.UNSOLVABLE, None, stats, name, heuristic.name)
    parent: dict[int, tuple[int, int] | None] = {init: None}
    if space.is_goal(init):
        stats = SearchStatistics(evaluated=1, initial_h=h0, time_s=clock.elapsed())
        return SearchResult(SearchStatus.SOLVED, Plan((), 0.0), stats, name, heuristic.name, ())
    if lazy:
        return _lazy_gbfs(space, heuristic, use_preferred, clock, name, h0, parent)
    return _eager_gbfs(space, heuristic, use_preferred, clock, name, h0, parent)


def _eager_gbfs(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    use_preferred: bool,
    clock: _Clock,
    name: str,
    h0: float,
    parent: dict[int, tuple[int, int] | None],
) -> SearchResult:
    init = space.task.init
    applicable = space.applicable
    successor = space.successor
    is_goal = space.is_goal
    push = heapq.heappush
    pop = heapq.heappop
    regular: list[tuple[float, int, int]] = [(h0, 0, init)]
    preferred_list: list[tuple[float, int, int]] = []
    preferred_of: dict[int, frozenset[int]] = {}
    if use_preferred:
        preferred_of[init] = frozenset(heuristic.preferred())
    priorities = [0, 0]  # regular, preferred: the list with the smaller value goes next
    closed: set[int] = set()
    best_h = h0
    counter = 0
    expanded = generated = dead_ends = 0
    evaluated = 1
    status = SearchStatus.UNSOLVABLE
    while regular or preferred_list:
        if preferred_list and (priorities[1] <= priorities[0] or not regular):
            _h, _c, state = pop(preferred_list)
            priorities[1] += 1
        else:
            _h, _c, state = pop(regular)
            priorities[0] += 1
        if state in closed:
            continue  # taken from the other open list before
        stop = clock.exceeded(expanded)
        if stop is not None:
            status = stop
            break
        closed.add(state)
        helpful = preferred_of.pop(state, None) if use_preferred else None
        expanded += 1
        for a in applicable(state):
            child = successor(state, a)
            generated += 1
            if child in parent:
                continue
            parent[child] = (state, a)
            if is_goal(child):
                plan, actions = _plan(space, parent, child)
                stats = SearchStatistics(
                    expanded, generated, evaluated, 0, dead_ends, h0, clock.elapsed()
                )
                return SearchResult(SearchStatus.SOLVED, plan, stats, name, heuristic.name, actions)
            h_child = heuristic(child)
            evaluated += 1
            if evaluated & _CLOCK_MASK == 0 and clock.out_of_time():
                status = SearchStatus.TIME_LIMIT
                break
            if h_child == INF:
                dead_ends += 1
                continue
            counter += 1
            push(regular, (h_child, counter, child))
            if use_preferred:
                preferred_of[child] = frozenset(heuristic.preferred())
                if helpful and a in helpful:
                    push(preferred_list, (h_child, counter, child))
            if h_child < best_h:
                best_h = h_child
                if use_preferred:
                    priorities[1] -= _BOOST
        if status is SearchStatus.TIME_LIMIT:
            break
    stats = SearchStatistics(expanded, generated, evaluated, 0, dead_ends, h0, clock.elapsed())
    return SearchResult(status, None, stats, name, heuristic.name)


def _lazy_gbfs(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    use_preferred: bool,
    clock: _Clock,
    name: str,
    h0: float,
    parent: dict[int, tuple[int, int] | None],
) -> SearchResult:
    init = space.task.init
    applicable = space.applicable
    successor = space.successor
    is_goal = space.is_goal
    push = heapq.heappush
    pop = heapq.heappop
    # Entries: (h of the parent, tie-breaker, parent state, action).
    regular: list[tuple[float, int, int, int]] = []
    preferred_list: list[tuple[float, int, int, int]] = []
    priorities = [0, 0]
    counter = 0
    best_h = h0
    # The initial state is expanded below, before the loop: it counts as the first expansion.
    expanded = 1
    generated = dead_ends = 0
    evaluated = 1

    def expand(state: int, h_state: float) -> None:
        nonlocal counter, generated
        helpful = set(heuristic.preferred()) if use_preferred else ()
        for a in applicable(state):
            counter += 1
            generated += 1
            push(regular, (h_state, counter, state, a))
            if a in helpful:
                push(preferred_list, (h_state, counter, state, a))

    expand(init, h0)
    status = SearchStatus.UNSOLVABLE
    while regular or preferred_list:
        if preferred_list and (priorities[1] <= priorities[0] or not regular):
            _h, _c, state, action = pop(preferred_list)
            priorities[1] += 1
        else:
            _h, _c, state, action = pop(regular)
            priorities[0] += 1
        child = successor(state, action)
        if child in parent:
            continue
        parent[child] = (state, action)
        if is_goal(child):
            plan, actions = _plan(space, parent, child)
            stats = SearchStatistics(
                expanded, generated, evaluated, 0, dead_ends, h0, clock.elapsed()
            )
            return SearchResult(SearchStatus.SOLVED, plan, stats, name, heuristic.name, actions)
        h_child = heuristic(child)
        evaluated += 1
        if h_child == INF:
            dead_ends += 1
            continue
        stop = clock.exceeded(expanded)
        if stop is not None:
            status = stop
            break
        expanded += 1
        if h_child < best_h:
            best_h = h_child
            if use_preferred:
                priorities[1] -= _BOOST
        expand(child, h_child)
    stats = SearchStatistics(expanded, generated, evaluated, 0, dead_ends, h0, clock.elapsed())
    return SearchResult(status, None, stats, name, heuristic.name)
