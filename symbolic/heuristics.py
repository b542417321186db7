"""Heuristics from the delete relaxation: h_max, h_add, h_FF and LM-cut, plus blind and goal count.

All of them work on a :class:`RelaxedTask`, the ground task with delete effects dropped. A
negative precondition ``(not p)`` becomes a positive one on a complement fact "not p", which a
state holds when it does not hold ``p`` and which an action that deletes ``p`` adds; the goal
becomes one artificial fact, reached by one zero-cost "goal group" per goal alternative. An
action is split into effect groups: its unconditional effects, and one group per conditional
effect (whose preconditions add the effect's condition).

- h_max (Bonet & Geffner 2001): the costliest precondition along the cheapest relaxed paths;
  admissible and consistent.
- h_add (Bonet & Geffner 2001): the same with sums; not admissible, informative for greedy
  search.
- h_FF (Hoffmann & Nebel 2001): the cost of a relaxed plan extracted from the h_add best
  supporters; its actions applicable in the state are the *helpful actions* (preferred
  operators).
- LM-cut (Helmert & Domshlak 2009): repeatedly finds a cut of actions that every relaxed plan
  must use (a disjunctive action landmark), adds its cheapest cost and lowers the costs of its
  actions; admissible. Conditional effects follow the basic extension of Röger, Pommerening &
  Helmert (2014): a cut lowers the cost of an action once for all of its effect groups.

Every heuristic returns ``math.inf`` when the relaxation cannot reach the goal (a proven dead
end).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable

from symbolic.grounding import GroundTask

__all__ = [
    "HEURISTICS",
    "BlindHeuristic",
    "GoalCountHeuristic",
    "HAddHeuristic",
    "HFFHeuristic",
    "HMaxHeuristic",
    "Heuristic",
    "LMCutHeuristic",
    "RelaxedTask",
    "make_heuristic",
]

INF = math.inf
#: Integer action costs up to this use bucket queues; larger ones a heap.
_BUCKET_COST_LIMIT = 16


class RelaxedTask:
    """The delete relaxation of a ground task, as flat lists for fast exploration.

    Relaxed facts: ``0..F-1`` the task's facts, ``F + f`` the complement of fact ``f``, ``2F``
    the goal. Groups: ``group_action[g]`` (``-1`` for a goal group), ``group_pre[g]`` and
    ``group_add[g]`` (relaxed facts), ``group_cost`` is taken from the action's cost.
    """

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        n = len(task.facts)
        self.num_task_facts = n
        self.goal_fact = 2 * n
        self.num_facts = 2 * n + 1
        actions = task.actions
        self.action_costs: list[float] = (
            list(costs) if costs is not None else [a.cost for a in actions]
        )
        complemented: set[int] = set()
        for a in actions:
            complemented.update(a.neg)
            for c in a.conditional:
                complemented.update(c.neg)
        for g in task.goals:
            complemented.update(g.neg)
        self.complement_mask = 0
        for f in complemented:
            self.complement_mask |= 1 << f
        group_action: list[int] = []
        group_pre: list[tuple[int, ...]] = []
        group_add: list[tuple[int, ...]] = []
        self.action_groups: list[list[int]] = [[] for _ in actions]

        def complement_adds(adds: tuple[int, ...], deletes: tuple[int, ...]) -> list[int]:
            added = set(adds)
            return [n + f for f in deletes if f in complemented and f not in added]

        for index, a in enumerate(actions):
            # (The tuples of a ground action hold no repeats: reuse them when nothing is added.)
            pre = tuple(dict.fromkeys((*a.pre, *(n + f for f in a.neg)))) if a.neg else a.pre
            self.action_groups[index].append(len(group_action))
            group_action.append(index)
            group_pre.append(pre)
            if complemented:
                group_add.append(tuple(dict.fromkeys((*a.add, *complement_adds(a.add, a.delete)))))
            else:
                group_add.append(a.add)
            for c in a.conditional:
                c_pre = tuple(dict.fromkeys((*pre, *c.pre, *(n + f for f in c.neg))))
                self.action_groups[index].append(len(group_action))
                group_action.append(index)
                group_pre.append(c_pre)
                group_add.append(tuple(dict.fromkeys((*c.add, *complement_adds(c.add, c.delete)))))
        self.first_goal_group = len(group_action)
        for g in task.goals:
            group_action.append(-1)
            group_pre.append(tuple(dict.fromkeys((*g.pre, *(n + f for f in g.neg)))))
            group_add.append((self.goal_fact,))
        self.group_action = group_action
        #: ``group_action`` with goal groups at index ``len(actions)`` (a cost list's last 0).
        self.group_cost_index = [a if a >= 0 else len(actions) for a in group_action]
        self.group_pre = group_pre
        self.group_add = group_add
        self.num_groups = len(group_action)
        self.group_num_pre = [len(p) for p in group_pre]
        pre_of: list[list[int]] = [[] for _ in range(self.num_facts)]
        achievers: list[list[int]] = [[] for _ in range(self.num_facts)]
        for g in range(self.num_groups):
            for f in group_pre[g]:
                pre_of[f].append(g)
            for f in group_add[g]:
                achievers[f].append(g)
        self.pre_of = pre_of
        self.achievers = achievers
        self.zero_pre_groups = [g for g in range(self.num_groups) if not group_pre[g]]

    def group_costs(self, action_costs: list[float]) -> list[float]:
        """The cost of each group under ``action_costs`` (goal groups cost 0)."""
        return [action_costs[a] if a >= 0 else 0.0 for a in self.group_action]

    def initial_facts(self, state: int) -> list[int]:
        """The relaxed facts that hold in ``state`` (its facts and the complements it holds)."""
        result = []
        x = state
        while x:
            low = x & -x
            result.append(low.bit_length() - 1)
            x ^= low
        n = self.num_task_facts
        x = self.complement_mask & ~state
        while x:
            low = x & -x
            result.append(n + low.bit_length() - 1)
            x ^= low
        return result


class Heuristic:
    """A state evaluator: ``h(state)`` is an estimate of the cost to the goal, or ``inf``."""

    #: The name used on the command line.
    name = "heuristic"
    #: True when the estimate never exceeds the true cost (A* then finds optimal plans).
    admissible = False
    #: True when :meth:`preferred` gives helpful actions.
    has_preferred = False
    #: True when the heuristic offers ``evaluate``/``remaining_costs``/``evaluate_child`` to
    #: reuse the parent's work along a search path (LM-cut).
    incremental = False

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        self.task = task

    def __call__(self, state: int) -> float:
        raise NotImplementedError

    def preferred(self) -> list[int]:
        """Helpful actions of the last evaluated state (action indices); empty by default."""
        return []


class BlindHeuristic(Heuristic):
    """0 in a goal state, else the cheapest action cost; admissible, no guidance."""

    name = "blind"
    admissible = True

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        super().__init__(task, costs)
        from symbolic.successors import SuccessorGenerator

        self._space = SuccessorGenerator(task)
        all_costs = costs if costs is not None else [a.cost for a in task.actions]
        self._min_cost = min(all_costs, default=0.0)

    def __call__(self, state: int) -> float:
        if not self._space.goals:
            return INF
        return 0.0 if self._space.is_goal(state) else self._min_cost


class GoalCountHeuristic(Heuristic):
    """The fewest goal facts not yet true over the goal alternatives; not admissible."""

    name = "goalcount"

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        super().__init__(task, costs)
        from symbolic.successors import mask_of

        self._goals = [(mask_of(g.pre), mask_of(g.neg)) for g in task.goals]

    def __call__(self, state: int) -> float:
        best = INF
        for pre, neg in self._goals:
            missing = (pre & ~state).bit_count() + (neg & state).bit_count()
            best = min(best, float(missing))
        return best


class _Exploration(Heuristic):
    """Shared generalised Dijkstra over the relaxed task (h_max when ``use_max``, else h_add)."""

    use_max = False
    #: Add 1 to every action cost when the costs are not all 1 (Fast Downward's "plusone"):
    #: an inadmissible guide must not see zero-cost actions as free, or it has no gradient.
    plus_one = False

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        super().__init__(task, costs)
        base = costs if costs is not None else [a.cost for a in task.actions]
        if self.plus_one and any(c != 1.0 for c in base):
            costs = [c + 1.0 for c in base]
        self.relaxed = RelaxedTask(task, costs)
        self._group_cost = self.relaxed.group_costs(self.relaxed.action_costs)
        self._fact_template = [INF] * self.relaxed.num_facts
        self._cost: list[float] = []
        self._supporter: list[int] = []
        self._acc: list[float] = []
        # Buckets (one list per cost value) beat a heap only for small integer costs.
        self._integer = all(
            float(c).is_integer() and 0 <= c <= _BUCKET_COST_LIMIT for c in self._group_cost
        )

    def _explore(self, state: int, want_supporters: bool) -> float:
        if self._integer:
            return self._explore_buckets(state, want_supporters)
        r = self.relaxed
        cost = self._fact_template[:]
        unsat = r.group_num_pre[:]
        acc = [0.0] * r.num_groups
        group_cost = self._group_cost
        pre_of = r.pre_of
        group_add = r.group_add
        goal = r.goal_fact
        supporter = [-1] * r.num_facts if want_supporters else None
        use_max = self.use_max
        heap: list[tuple[float, int]] = []
        push = heapq.heappush
        pop = heapq.heappop
        start = r.initial_facts(state)
        for f in start:
            cost[f] = 0.0
        for g in r.zero_pre_groups:
            value = group_cost[g]
            for e in group_add[g]:
                if value < cost[e]:
                    cost[e] = value
                    if supporter is not None:
                        supporter[e] = g
                    push(heap, (value, e))
        # The facts of the state come first (cost 0) without heap traffic.
        queue: list[tuple[float, int]] = [(0.0, f) for f in start]
        queue.reverse()
        while True:
            if queue:
                c, f = queue.pop()
            elif heap:
                c, f = pop(heap)
                if c > cost[f]:
                    continue
            else:
                break
            if f == goal:
                break
            for g in pre_of[f]:
                if use_max:
                    if c > acc[g]:
                        acc[g] = c
                else:
                    acc[g] += c
                left = unsat[g] - 1
                unsat[g] = left
                if left == 0:
                    value = acc[g] + group_cost[g]
                    for e in group_add[g]:
                        if value < cost[e]:
                            cost[e] = value
                            if supporter is not None:
                                supporter[e] = g
                            if value == c:
                                queue.append((value, e))
                            else:
                                push(heap, (value, e))
        self._cost = cost
        self._acc = acc
        if supporter is not None:
            self._supporter = supporter
        return cost[goal]

    def _explore_buckets(self, state: int, want_supporters: bool) -> float:
        """:meth:`_explore` for integer costs: facts are taken from buckets, one per cost."""
        r = self.relaxed
        cost = self._fact_template[:]
        unsat = r.group_num_pre[:]
        acc = [0.0] * r.num_groups
        group_cost = self._group_cost
        pre_of = r.pre_of
        group_add = r.group_add
        goal = r.goal_fact
        supporter = [-1] * r.num_facts if want_supporters else None
        use_max = self.use_max
        start = r.initial_facts(state)
        for f in start:
            cost[f] = 0.0
        buckets: list[list[int]] = [start]
        for g in r.zero_pre_groups:
            value = group_cost[g]
            for e in group_add[g]:
                if value < cost[e]:
                    cost[e] = value
                    if supporter is not None:
                        supporter[e] = g
                    index = int(value)
                    while len(buckets) <= index:
                        buckets.append([])
                    buckets[index].append(e)
        level = 0
        done = False
        while level < len(buckets) and not done:
            bucket = buckets[level]
            while bucket:
                f = bucket.pop()
                c = cost[f]
                if c != level:
                    continue  # lowered since it was put here, and taken already
                if f == goal:
                    done = True
                    break
                for g in pre_of[f]:
                    if use_max:
                        if c > acc[g]:
                            acc[g] = c
                    else:
                        acc[g] += c
                    left = unsat[g] - 1
                    unsat[g] = left
                    if left == 0:
                        value = acc[g] + group_cost[g]
                        for e in group_add[g]:
                            if value < cost[e]:
                                cost[e] = value
                                if supporter is not None:
                                    supporter[e] = g
                                index = int(value)
                                while len(buckets) <= index:
                                    buckets.append([])
                                buckets[index].append(e)
            level += 1
        self._cost = cost
        self._acc = acc
        if supporter is not None:
            self._supporter = supporter
        return cost[goal]

    def __call__(self, state: int) -> float:
        return self._explore(state, False)


class HMaxHeuristic(_Exploration):
    """h_max: admissible and consistent (Bonet & Geffner 2001)."""

    name = "hmax"
    admissible = True
    use_max = True


class HAddHeuristic(_Exploration):
    """h_add: the sum of precondition costs; inadmissible, informative (Bonet & Geffner 2001).

    With action costs other than 1 it counts cost + 1 per action (see ``plus_one``).
    """

    name = "hadd"
    plus_one = True


class HFFHeuristic(_Exploration):
    """h_FF: the cost of a relaxed plan over h_add best supporters (Hoffmann & Nebel 2001).

    :meth:`preferred` gives the helpful actions: relaxed-plan actions applicable in the state.
    With action costs other than 1 it counts cost + 1 per action (see ``plus_one``).
    """

    name = "hff"
    has_preferred = True
    plus_one = True

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        super().__init__(task, costs)
        self._preferred: list[int] = []

    def __call__(self, state: int) -> float:
        if self._explore(state, True) == INF:
            self._preferred = []
            return INF
        r = self.relaxed
        cost = self._cost
        supporter = self._supporter
        group_pre = r.group_pre
        group_action = r.group_action
        action_costs = r.action_costs
        acc = self._acc
        marked_facts = bytearray(r.num_facts)
        marked_actions: dict[int, None] = {}
        preferred: list[int] = []
        total = 0.0
        stack = [r.goal_fact]
        while stack:
            f = stack.pop()
            if marked_facts[f] or (cost[f] == 0.0 and f != r.goal_fact):
                continue
            marked_facts[f] = 1
            g = supporter[f]
            if g < 0:
                continue
            a = group_action[g]
            if a >= 0 and a not in marked_actions:
                marked_actions[a] = None
                total += action_costs[a]
                if acc[g] == 0.0 and all(cost[p] == 0.0 for p in group_pre[g]):
                    preferred.append(a)
            for p in group_pre[g]:
                if not marked_facts[p] and cost[p] != 0.0:
                    stack.append(p)
        self._preferred = preferred
        return total

    def preferred(self) -> list[int]:
        return self._preferred


#: Costs at most this are zero (cost partitioning adds and subtracts floats).
_EPS = 1e-9

#: A disjunctive action landmark with its cost: (bit set of action numbers, cost).
Landmark = tuple[int, float]


class LMCutHeuristic(Heuristic):
    """LM-cut (Helmert & Domshlak 2009): admissible, often near h* on STRIPS benchmarks.

    Besides plain evaluation, it supports incremental evaluation along a search path
    (Pommerening & Helmert 2013): a landmark of the parent that does not contain the action
    leading to the child is still a landmark of the child, so the child starts from the
    parent's landmarks (and their cost partitioning) and only looks for the cuts that are
    missing. The value stays admissible.
    """

    name = "lmcut"
    admissible = True
    incremental = True

    def __init__(self, task: GroundTask, costs: list[float] | None = None) -> None:
        super().__init__(task, costs)
        self.relaxed = RelaxedTask(task, costs)
        # One entry per action, and a last 0 for the goal groups.
        self.base_costs = [*self.relaxed.action_costs, 0.0]
        self._integer = all(
            float(c).is_integer() and 0 <= c <= _BUCKET_COST_LIMIT for c in self.base_costs
        )
        #: The landmarks found by the last evaluation.
        self.landmarks: tuple[Landmark, ...] = ()

    def __call__(self, state: int) -> float:
        h, landmarks = self._compute(state, self.base_costs[:])
        self.landmarks = landmarks
        return h

    def evaluate(self, state: int) -> tuple[float, tuple[Landmark, ...]]:
        """LM-cut of ``state`` from scratch, with its landmarks."""
        return self._compute(state, self.base_costs[:])

    def remaining_costs(self, landmarks: tuple[Landmark, ...]) -> list[float]:
        """The action costs left after the cost partitioning of ``landmarks``."""
        costs = self.base_costs[:]
        for mask, m in landmarks:
            x = mask
            while x:
                low = x & -x
                a = low.bit_length() - 1
                left = costs[a] - m
                costs[a] = left if left > _EPS else 0.0
                x ^= low
        return costs

    @staticmethod
    def inherit(landmarks: tuple[Landmark, ...], action: int) -> tuple[tuple[Landmark, ...], float]:
        """The landmarks of a parent that stay landmarks after ``action``, and their value.

        A landmark without ``action`` must still be used by every plan from the successor; their
        costs sum to an admissible estimate of the successor, which is cheap to know.
        """
        kept = tuple(lm for lm in landmarks if not lm[0] >> action & 1)
        return kept, sum(lm[1] for lm in kept)

    def evaluate_from(
        self, state: int, inherited: tuple[Landmark, ...], inherited_value: float
    ) -> tuple[float, tuple[Landmark, ...]]:
        """LM-cut of ``state`` that starts from landmarks known to hold for it."""
        h, new = self._compute(state, self.remaining_costs(inherited))
        if h == INF:
            return INF, ()
        return inherited_value + h, (*inherited, *new)

    def _compute(self, state: int, cost: list[float]) -> tuple[float, tuple[Landmark, ...]]:
        """LM-cut with the action costs ``cost`` (changed in place): the value and the cuts.

        ``cost`` has one entry per action plus a last 0 that goal groups use.
        """
        r = self.relaxed
        n_facts = r.num_facts
        pre_of = r.pre_of
        achievers = r.achievers
        group_add = r.group_add
        group_action = r.group_cost_index
        goal = r.goal_fact
        hmax = [INF] * n_facts
        unsat = r.group_num_pre[:]
        gmax = [0.0] * r.num_groups
        pcf = [-1] * r.num_groups
        # children[f]: the groups whose pcf is (or was) f; stale entries are skipped.
        children: list[list[int]] = [[] for _ in range(n_facts)]
        start = r.initial_facts(state)
        # h_max over every reachable fact, facts taken in order of h_max: with integer costs
        # from buckets, else from a heap. pcf[g], the precondition of g with the largest h_max,
        # is the one taken last.
        integer = self._integer
        buckets: list[list[int]] = [list(start)]
        heap: list[tuple[float, int]] = []
        push = heapq.heappush
        pop = heapq.heappop
        for f in start:
            hmax[f] = 0.0
        for g in r.zero_pre_groups:
            value = cost[group_action[g]]
            for e in group_add[g]:
                if value < hmax[e]:
                    hmax[e] = value
                    if integer:
                        while len(buckets) <= value:
                            buckets.append([])
                        buckets[int(value)].append(e)
                    else:
                        push(heap, (value, e))
        level = 0
        same = buckets[0]
        while True:
            if same:
                f = same.pop()
                c = hmax[f]
                if integer and c != level:
                    continue  # a stale bucket entry: f was lowered since
            elif integer:
                level += 1
                if level >= len(buckets):
                    break
                same = buckets[level]
                continue
            elif heap:
                c, f = pop(heap)
                if c > hmax[f]:
                    continue
            else:
                break
            for g in pre_of[f]:
                left = unsat[g] - 1
                unsat[g] = left
                if left == 0:
                    pcf[g] = f
                    children[f].append(g)
                    gmax[g] = c
                    value = c + cost[group_action[g]]
                    for e in group_add[g]:
                        if value < hmax[e]:
                            hmax[e] = value
                            if value == c:
                                same.append(e)
                            elif integer:
                                index = int(value)
                                while len(buckets) <= index:
                                    buckets.append([])
                                buckets[index].append(e)
                            else:
                                push(heap, (value, e))
        if hmax[goal] == INF:
            return INF, ()
        total = 0.0
        landmarks: list[Landmark] = []
        zero_pre_groups = r.zero_pre_groups
        goal_index = len(cost) - 1
        while hmax[goal] > _EPS:
            # The goal zone: facts from which zero-cost pcf edges lead to the goal.
            zone = bytearray(n_facts)
            zone[goal] = 1
            stack = [goal]
            while stack:
                f = stack.pop()
                for g in achievers[f]:
                    if unsat[g]:
                        continue
                    a = group_action[g]
                    if a >= 0 and cost[a] > _EPS:
                        continue
                    p = pcf[g]
                    if p >= 0 and not zone[p]:
                        zone[p] = 1
                        stack.append(p)
            # From the state along pcf edges up to the goal zone: the groups that cross it
            # form the cut (a group crossing it is not followed further).
            seen = bytearray(n_facts)
            for f in start:
                if not zone[f]:
                    seen[f] = 1
                    stack.append(f)
            cut: set[int] = set()
            for g in zero_pre_groups:
                adds = group_add[g]
                if any(zone[e] for e in adds):
                    cut.add(group_action[g])
                    continue
                for e in adds:
                    if not seen[e]:
                        seen[e] = 1
                        stack.append(e)
            while stack:
                f = stack.pop()
                for g in children[f]:
                    if pcf[g] != f:
                        continue
                    adds = group_add[g]
                    crosses = False
                    for e in adds:
                        if zone[e]:
                            crosses = True
                            break
                    if crosses:
                        cut.add(group_action[g])
                        continue
                    for e in adds:
                        if not seen[e]:
                            seen[e] = 1
                            stack.append(e)
            cut.discard(goal_index)
            if not cut:
                break  # cannot happen with h_max(goal) > 0; guards against a loop
            m = min(cost[a] for a in cut)
            total += m
            mask = 0
            for a in cut:
                mask |= 1 << a
                left = cost[a] - m
                cost[a] = left if left > _EPS else 0.0
            landmarks.append((mask, m))
            self._decrease(cut, hmax, gmax, pcf, unsat, cost, children)
        return total, tuple(landmarks)

    def _decrease(
        self,
        cut: set[int],
        hmax: list[float],
        gmax: list[float],
        pcf: list[int],
        unsat: list[int],
        cost: list[float],
        children: list[list[int]],
    ) -> None:
        """Update h_max after the costs of the ``cut`` actions went down (values only drop).

        Facts are taken in order of their new h_max (buckets for integer costs, else a heap);
        a group is re-examined only when the fact that was its pcf got cheaper.
        """
        r = self.relaxed
        group_add = r.group_add
        group_pre = r.group_pre
        group_action = r.group_cost_index
        action_groups = r.action_groups
        pre_of = r.pre_of
        integer = self._integer
        heap: list[tuple[float, int]] = []
        buckets: dict[int, list[int]] = {}
        push = heapq.heappush
        pop = heapq.heappop
        # In action order: the order facts enter the buckets decides ties between equal h_max,
        # so the landmarks found; a set's order is not one to rely on.
        for a in sorted(cut):
            c = cost[a]
            for g in action_groups[a]:
                if unsat[g]:
                    continue
                value = gmax[g] + c
                for e in group_add[g]:
                    if value < hmax[e]:
                        hmax[e] = value
                        if integer:
                            buckets.setdefault(int(value), []).append(e)
                        else:
                            push(heap, (value, e))
        levels = sorted(buckets) if integer else None
        level_index = 0
        current: list[int] = []
        level = 0
        while True:
            if integer:
                if not current:
                    if levels is None or level_index >= len(levels):
                        # New buckets may have appeared below pending ones: look again.
                        pending = [k for k in buckets if buckets[k]]
                        if not pending:
                            break
                        levels = sorted(pending)
                        level_index = 0
                    level = levels[level_index]
                    level_index += 1
                    current = buckets.pop(level, [])
                    continue
                f = current.pop()
                c = hmax[f]
                if c != level:
                    continue
            else:
                if not heap:
                    break
                c, f = pop(heap)
                if c > hmax[f]:
                    continue
            for g in pre_of[f]:
                if pcf[g] != f or unsat[g]:
                    continue
                # f was the costliest precondition of g and got cheaper: find the new maximum.
                best = -1.0
                best_f = -1
                for p in group_pre[g]:
                    value = hmax[p]
                    if value > best:
                        best = value
                        best_f = p
                if best_f != f:
                    pcf[g] = best_f
                    children[best_f].append(g)
                if best >= gmax[g]:
                    continue
                gmax[g] = best
                value = best + cost[group_action[g]]
                for e in group_add[g]:
                    if value < hmax[e]:
                        hmax[e] = value
                        if integer:
                            index = int(value)
                            if index == level:
                                current.append(e)
                            else:
                                buckets.setdefault(index, []).append(e)
                        else:
                            push(heap, (value, e))


#: Heuristic name -> class.
HEURISTICS: dict[str, type[Heuristic]] = {
    cls.name: cls
    for cls in (
        BlindHeuristic,
        GoalCountHeuristic,
        HMaxHeuristic,
        HAddHeuristic,
        HFFHeuristic,
        LMCutHeuristic,
    )
}


def make_heuristic(name: str, task: GroundTask, costs: list[float] | None = None) -> Heuristic:
    """The heuristic called ``name`` (see :data:`HEURISTICS`) for ``task``.

    ``costs`` overrides the action costs (replanning with a cost on an action).
    """
    factory: Callable[..., Heuristic] | None = HEURISTICS.get(name)
    if factory is None:
        from symbolic.errors import SymbolicInputError

        raise SymbolicInputError(
            f"unknown heuristic {name!r}; known: {', '.join(sorted(HEURISTICS))}"
        )
    return factory(task, costs)
