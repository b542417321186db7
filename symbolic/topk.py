"""The k cheapest plans: A* over paths instead of states.

Search nodes are paths from the initial state; a state may be expanded up to ``k`` times (once
per cheapest path into it that is still useful), a path never visits a state twice and ends at
its first goal state, so every plan returned is free of loops, has no useless tail, and each
is a different action sequence. With an
admissible heuristic the plans come out in order of cost and the first is optimal. (Bounding
the expansions per state by ``k`` is what keeps this polynomial; it is exact for the k shortest
walks, and for loop-free plans it can skip a plan only when a cheaper plan through the same
state had to be dropped for revisiting one of its own states, which a TAMP task does not meet
in practice.)
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

from symbolic._gc import gc_paused
from symbolic.heuristics import Heuristic
from symbolic.plan import Plan, PlanStep
from symbolic.search import NO_LIMITS, SearchLimits, SearchStatistics, SearchStatus, _Clock
from symbolic.successors import SuccessorGenerator

__all__ = ["TopKResult", "top_k_plans"]

INF = math.inf


@dataclass(frozen=True, slots=True)
class TopKResult:
    """Up to ``k`` plans, cheapest first, and why the search stopped.

    ``status`` is SOLVED when at least one plan was found and the search ended normally,
    UNSOLVABLE when there is no plan, or the limit that stopped it (``plans`` then holds what
    was found before). ``exhausted`` says the search ran out of paths before finding ``k``
    plans: there are no more.
    """

    plans: tuple[Plan, ...]
    status: SearchStatus
    statistics: SearchStatistics
    exhausted: bool = False

    def __bool__(self) -> bool:
        return bool(self.plans)


def top_k_plans(
    space: SuccessorGenerator,
    heuristic: Heuristic,
    k: int,
    *,
    limits: SearchLimits = NO_LIMITS,
) -> TopKResult:
    """The ``k`` cheapest loop-free plans (see the module docstring)."""
    with gc_paused():
        return _top_k_plans(space, heuristic, k, limits)


def _top_k_plans(
    space: SuccessorGenerator, heuristic: Heuristic, k: int, limits: SearchLimits
) -> TopKResult:
    if k < 1:
        from symbolic.errors import SymbolicInputError

        raise SymbolicInputError(f"k must be at least 1, got {k}")
    clock = _Clock(limits)
    init = space.task.init
    h_cache: dict[int, float] = {init: heuristic(init)}
    h0 = h_cache[init]
    evaluated = 1
    plans: list[Plan] = []
    if h0 == INF:
        stats = SearchStatistics(evaluated=1, dead_ends=1, initial_h=h0, time_s=clock.elapsed())
        return TopKResult((), SearchStatus.UNSOLVABLE, stats, exhausted=True)
    # A node is (state, g, parent node, action).
    root: tuple = (init, 0.0, None, -1)
    counter = 0
    open_list: list[tuple[float, float, int, tuple]] = [(h0, h0, 0, root)]
    expansions: dict[int, int] = {}
    applicable = space.applicable
    successor = space.successor
    is_goal = space.is_goal
    costs = space.costs
    expanded = generated = dead_ends = 0
    status: SearchStatus | None = None
    actions = space.actions
    # One ground action per disjunct of a precondition: several with the same name and
    # arguments may lead to the same state; a path takes each such step once.
    label = [(a.name, a.args) for a in actions]
    while open_list:
        _f, _h, _c, node = heapq.heappop(open_list)
        state, g, _parent, _action = node
        if is_goal(state):
            # A plan ends at its first goal state: going on from there only adds steps.
            plans.append(_plan(space, node))
            if len(plans) == k:
                status = SearchStatus.SOLVED
                break
            continue
        count = expansions.get(state, 0)
        if count >= k:
            continue
        stop = clock.exceeded(expanded)
        if stop is not None:
            status = stop
            break
        expansions[state] = count + 1
        expanded += 1
        on_path = _path_states(node)
        seen: set[tuple] = set()
        for a in applicable(state):
            child = successor(state, a)
            generated += 1
            if child in on_path:
                continue
            step = (label[a], child)
            if step in seen:
                continue
            seen.add(step)
            h = h_cache.get(child)
            if h is None:
                h = heuristic(child)
                evaluated += 1
                h_cache[child] = h
            if h == INF:
                dead_ends += 1
                continue
            g_child = g + costs[a]
            counter += 1
            heapq.heappush(open_list, (g_child + h, h, counter, (child, g_child, node, a)))
    stats = SearchStatistics(expanded, generated, evaluated, 0, dead_ends, h0, clock.elapsed())
    exhausted = status is None
    if status is None:
        status = SearchStatus.SOLVED if plans else SearchStatus.UNSOLVABLE
    return TopKResult(tuple(plans), status, stats, exhausted)


def _path_states(node: tuple) -> set[int]:
    states = set()
    while node is not None:
        states.add(node[0])
        node = node[2]
    return states


def _plan(space: SuccessorGenerator, node: tuple) -> Plan:
    indices: list[int] = []
    while node[2] is not None:
        indices.append(node[3])
        node = node[2]
    indices.reverse()
    actions = space.actions
    steps = tuple(PlanStep(actions[i].name, actions[i].args) for i in indices)
    return Plan(steps, sum(space.costs[i] for i in indices))
