"""Total-order HTN planning, as in SHOP (Nau et al. 1999) and GTPyhop (Nau et al. 2021).

A task is a tuple ``(name, arg, ...)``. A *primitive* task names an action of the domain and is
applied as that action (its precondition must hold); a *compound* task is decomposed by one of
its methods into a list of subtasks, which are then done in order, before the tasks that follow.
Methods are tried in the order they were declared, and a method whose subtasks cannot be done
is backtracked over (depth-first, like SHOP).

Methods are Python callables ``method(state, *args)`` returning a list of subtasks, or ``None``
(or ``False``) when they do not apply; or YAML methods
(:func:`symbolic.htn_methods.load_methods`) with a precondition formula whose free variables
the planner binds against the state, one alternative per binding. The result is an ordinary
:class:`~symbolic.plan.Plan`, which the validator can check like any other.

Primitive tasks are grounded on demand (no reachability analysis up front), which keeps HTN
planning fast on large problems.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from symbolic._gc import gc_paused
from symbolic.errors import SymbolicInputError
from symbolic.grounding import GroundAction, Grounder, apply_action, is_applicable
from symbolic.model import EQUALITY, Domain, Formula, Problem, TypedName, is_variable
from symbolic.normalize import Conjunction
from symbolic.plan import Plan, PlanStep
from symbolic.search import NO_LIMITS, SearchLimits, SearchStatus

__all__ = [
    "HtnPlanner",
    "HtnResult",
    "HtnState",
    "HtnStatistics",
    "MethodLibrary",
    "Task",
    "YamlMethod",
]

#: ``("name", "arg", ...)``.
Task = tuple[str, ...]
#: A Python method: ``method(state, *args) -> list of subtasks | None``.
PythonMethod = Callable[..., Iterable[Sequence[str]] | bool | None]

#: The prefix of the goal pseudo-predicates in YAML method preconditions (``goal on ?x ?y``).
GOAL_PREFIX = "goal:"


class HtnState:
    """A read-only view of a state for methods.

    ``holds("on", "a", "b")`` tests a fact, ``facts("on")`` lists the argument tuples of the
    true ``on`` facts, ``objects("block")`` the objects of a type; ``goal_facts("on")`` and
    ``in_goal(...)`` read the problem's goal (its positive atoms).
    """

    __slots__ = ("_bits", "_engine")

    def __init__(self, engine: _Engine, bits: int) -> None:
        self._engine = engine
        self._bits = bits

    def holds(self, predicate: str, *args: str) -> bool:
        """True when ``(predicate args...)`` holds."""
        return self._engine.holds(self._bits, (predicate, *args))

    def facts(self, predicate: str) -> list[tuple[str, ...]]:
        """The argument tuples of the ``predicate`` facts that hold."""
        return self._engine.facts(self._bits, predicate)

    def objects(self, type_name: str = "object") -> tuple[str, ...]:
        """The objects of ``type_name`` (subtypes included)."""
        return self._engine.grounder.objects_of((type_name,))

    def goal_facts(self, predicate: str) -> list[tuple[str, ...]]:
        """The argument tuples of the positive ``predicate`` atoms of the goal."""
        return self._engine.goal_by_predicate.get(predicate, [])

    def in_goal(self, predicate: str, *args: str) -> bool:
        """True when ``(predicate args...)`` is a positive atom of the goal."""
        return (predicate, *args) in self._engine.goal_set


@dataclass(frozen=True, slots=True)
class YamlMethod:
    """A method read from YAML: a task head, extra variables, a precondition, subtasks.

    The free variables of ``precondition`` are the task's ``parameters`` and ``variables``;
    ``goal:``-prefixed predicates in it test the problem's goal.
    """

    name: str
    task: str
    parameters: tuple[str, ...]
    variables: tuple[TypedName, ...]
    precondition: Formula
    subtasks: tuple[Task, ...]


@dataclass
class MethodLibrary:
    """The methods of a domain, by compound task name, and the default top-level tasks."""

    root: tuple[Task, ...] = ()
    domain: str | None = None
    _methods: dict[str, list[PythonMethod | YamlMethod]] = field(default_factory=dict)

    def declare(self, task: str, *methods: PythonMethod | YamlMethod) -> None:
        """Add ``methods`` for ``task`` (tried in this order, after earlier ones)."""
        self._methods.setdefault(task.lower(), []).extend(methods)

    def methods(self, task: str) -> list[PythonMethod | YamlMethod]:
        """The methods of ``task``, in order (empty for a primitive or unknown task)."""
        return self._methods.get(task, [])

    def tasks(self) -> list[str]:
        """The compound task names."""
        return list(self._methods)


@dataclass(frozen=True, slots=True)
class HtnStatistics:
    """What the HTN search did: methods applied, primitive tasks applied, choice points left
    after trying all their alternatives (backtracks), and ``time_s`` in seconds (wall clock)."""

    decompositions: int = 0
    primitives: int = 0
    backtracks: int = 0
    time_s: float = 0.0


@dataclass(frozen=True, slots=True)
class HtnResult:
    """The outcome of HTN planning: SOLVED with a plan, NO_DECOMPOSITION when every
    decomposition failed (for these methods: not a proof that no plan exists), or the limit
    that stopped it."""

    status: SearchStatus
    plan: Plan | None
    statistics: HtnStatistics

    def __bool__(self) -> bool:
        return bool(self.status)


class _Engine:
    """Lazily ground primitives and answer state queries over ``int`` states."""

    def __init__(self, domain: Domain, problem: Problem) -> None:
        self.domain = domain
        self.grounder = Grounder(domain, problem, reachability=False)
        self.cache: dict[Task, list[GroundAction]] = {}
        self.dnf_cache: dict[int, tuple[Conjunction, ...]] = {}
        self.actions = {a.name: len(a.parameters) for a in domain.actions}
        self.goal_set: set[tuple[str, ...]] = set()
        self.goal_by_predicate: dict[str, list[tuple[str, ...]]] = {}
        self.goal_dnf = self.grounder.normalizer.dnf(problem.goal, "the goal")
        for conjunction in self.goal_dnf[:1]:
            for positive, predicate, args in conjunction.literals:
                if positive and predicate != EQUALITY and not any(map(is_variable, args)):
                    self.goal_set.add((predicate, *args))
                    self.goal_by_predicate.setdefault(predicate, []).append(args)

    def holds(self, bits: int, key: tuple[str, ...]) -> bool:
        grounder = self.grounder
        if key[0] in grounder.fluent:
            index = grounder.fact_ids.get(key)
            return index is not None and bool(bits >> index & 1)
        return key in grounder.static

    def facts(self, bits: int, predicate: str) -> list[tuple[str, ...]]:
        grounder = self.grounder
        if predicate not in grounder.fluent:
            return [key[1:] for key in grounder.static if key[0] == predicate]
        x = bits & grounder.predicate_masks.get(predicate, 0)
        facts = grounder.facts
        result = []
        while x:
            low = x & -x
            result.append(facts[low.bit_length() - 1][1:])
            x ^= low
        return result

    def conditions(self, method: YamlMethod) -> tuple[Conjunction, ...]:
        """The precondition of ``method`` in DNF for this problem's objects (cached)."""
        key = id(method)
        cached = self.dnf_cache.get(key)
        if cached is None:
            cached = self.grounder.normalizer.dnf(
                method.precondition, f"the precondition of method '{method.name}'"
            )
            self.dnf_cache[key] = cached
        return cached

    def primitive(self, task: Task) -> list[GroundAction]:
        actions = self.cache.get(task)
        if actions is None:
            actions = self.grounder.instantiate(task[0], task[1:])
            self.cache[task] = actions
        return actions


class HtnPlanner:
    """HTN planning for one problem with a :class:`MethodLibrary`."""

    def __init__(self, domain: Domain, problem: Problem, methods: MethodLibrary) -> None:
        self.domain = domain
        self.problem = problem
        self.methods = methods
        self._engine = _Engine(domain, problem)
        for name in methods.tasks():
            if name in self._engine.actions:
                raise SymbolicInputError(
                    f"'{name}' is an action of domain '{domain.name}' and cannot have methods"
                )

    def plan(
        self,
        tasks: Sequence[Sequence[str]] | None = None,
        *,
        require_goal: bool = True,
        limits: SearchLimits = NO_LIMITS,
    ) -> HtnResult:
        """Decompose ``tasks`` (default: the library's root tasks) from the initial state.

        With ``require_goal`` a decomposition counts only if its final state satisfies the
        problem's goal (otherwise the planner backtracks), so a method "nothing left to do"
        cannot end the plan early. ``limits.nodes`` bounds the number of decompositions and
        primitive applications. Raises :class:`SymbolicInputError` for a task that is neither
        an action nor has methods.
        """
        with gc_paused():
            return self._plan(tasks, require_goal, limits)

    def _plan(
        self,
        tasks: Sequence[Sequence[str]] | None,
        require_goal: bool,
        limits: SearchLimits,
    ) -> HtnResult:
        todo = tuple(_task(t) for t in (tasks if tasks is not None else self.methods.root))
        if not todo:
            raise SymbolicInputError("no tasks to plan for: give tasks or a library with a root")
        engine = self._engine
        start = time.perf_counter()
        deadline = start + limits.time_s if limits.time_s is not None else float("inf")
        node_limit = limits.nodes if limits.nodes is not None else -1
        init = engine.grounder.initial_state()
        # The agenda and the plan are linked lists (head, tail) so that a choice point is O(1).
        agenda: Any = None
        for task in reversed(todo):
            agenda = (task, agenda)
        stack: list[Iterator[tuple[int, Any, Any, bool]]] = [self._alternatives(init, agenda, None)]
        decompositions = primitives = backtracks = steps = 0
        # Every alternative tried without success proves nothing about the problem, only that
        # these methods do not decompose it.
        status = SearchStatus.NO_DECOMPOSITION
        solution: Any = None
        found = False
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                stack.pop()
                backtracks += 1
                continue
            if 0 <= node_limit <= steps:
                status = SearchStatus.NODE_LIMIT
                break
            state, rest, plan, kind = nxt
            if kind:
                primitives += 1
            else:
                decompositions += 1
            steps += 1
            if steps % 256 == 0 and time.perf_counter() > deadline:
                status = SearchStatus.TIME_LIMIT
                break
            if rest is None:
                if require_goal and not self._goal_reached(state):
                    continue  # every task done but the goal is not reached: backtrack
                solution = plan
                found = True
                break
            stack.append(self._alternatives(state, rest, plan))
        elapsed = time.perf_counter() - start
        stats = HtnStatistics(decompositions, primitives, backtracks, elapsed)
        if not found:
            return HtnResult(status, None, stats)
        actions: list[GroundAction] = []
        while solution is not None:
            actions.append(solution[0])
            solution = solution[1]
        actions.reverse()
        steps_out = tuple(PlanStep(a.name, a.args) for a in actions)
        return HtnResult(SearchStatus.SOLVED, Plan(steps_out, sum(a.cost for a in actions)), stats)

    def _goal_reached(self, state: int) -> bool:
        engine = self._engine
        view = HtnState(engine, state)
        for conjunction in engine.goal_dnf:
            for _ in _satisfy(list(conjunction.literals), {}, view, engine, conjunction.variables):
                return True
        return False

    def _alternatives(
        self, state: int, agenda: Any, plan: Any
    ) -> Iterator[tuple[int, Any, Any, bool]]:
        """The ways to do the first task of ``agenda``: (state, agenda, plan, primitive?)."""
        task, rest = agenda
        name = task[0]
        engine = self._engine
        if name in engine.actions:
            if len(task) - 1 != engine.actions[name]:
                raise SymbolicInputError(
                    f"task {_show(task)}: action '{name}' takes {engine.actions[name]} argument(s)"
                )
            for action in engine.primitive(task):
                if is_applicable(action, state):
                    yield apply_action(action, state), rest, (action, plan), True
            return
        methods = self.methods.methods(name)
        if not methods:
            raise SymbolicInputError(
                f"task {_show(task)} is neither an action of '{self.domain.name}' nor has methods"
            )
        view = HtnState(engine, state)
        for method in methods:
            for subtasks in _decompose(method, view, task, engine):
                new = rest
                for sub in reversed(subtasks):
                    new = (sub, new)
                yield state, new, plan, False


def _task(task: Sequence[str]) -> Task:
    if isinstance(task, str):
        from symbolic.plan import parse_step

        step = parse_step(task)
        return (step.name, *step.args)
    return tuple(str(part).lower() for part in task)


def _show(task: Task) -> str:
    return "(" + " ".join(task) + ")"


def _decompose(
    method: PythonMethod | YamlMethod, view: HtnState, task: Task, engine: _Engine
) -> Iterator[list[Task]]:
    if isinstance(method, YamlMethod):
        yield from _yaml_decompositions(method, view, task, engine)
        return
    result = method(view, *task[1:])
    if result is None or result is False:
        return
    yield [_task(sub) for sub in result]  # type: ignore[union-attr]


# -- YAML methods ------------------------------------------------------------------------------


def _yaml_decompositions(
    method: YamlMethod, view: HtnState, task: Task, engine: _Engine
) -> Iterator[list[Task]]:
    if len(task) - 1 != len(method.parameters):
        return
    binding: dict[str, str] = {}
    for var, value in zip(method.parameters, task[1:], strict=True):
        if is_variable(var):
            if binding.get(var, value) != value:
                return
            binding[var] = value
        elif var != value:
            return
    seen: set[tuple[Task, ...]] = set()
    for conjunction in engine.conditions(method):
        variables = (*method.variables, *conjunction.variables)
        for full in _satisfy(list(conjunction.literals), binding, view, engine, variables):
            if not all(
                full.get(v.name) is None or full[v.name] in engine.grounder.objects_of(v.types)
                for v in variables
            ):
                continue
            subtasks = tuple(
                (sub[0], *(full.get(a, a) for a in sub[1:])) for sub in method.subtasks
            )
            if subtasks in seen:
                continue
            seen.add(subtasks)
            yield list(subtasks)


def _satisfy(
    literals: list[tuple[bool, str, tuple[str, ...]]],
    binding: dict[str, str],
    view: HtnState,
    engine: _Engine,
    variables: tuple[TypedName, ...],
) -> Iterator[dict[str, str]]:
    """Every binding of the free variables that makes all ``literals`` true."""
    # Take the first literal that can be checked now, else a positive atom to bind from.
    for index, (positive, predicate, args) in enumerate(literals):
        if all(not is_variable(a) or a in binding for a in args):
            ground = tuple(binding.get(a, a) for a in args)
            if _literal_true(positive, predicate, ground, view):
                rest = literals[:index] + literals[index + 1 :]
                yield from _satisfy(rest, binding, view, engine, variables)
            return
    for index, (positive, predicate, args) in enumerate(literals):
        if not positive or predicate == EQUALITY:
            continue
        rest = literals[:index] + literals[index + 1 :]
        if predicate.startswith(GOAL_PREFIX):
            candidates = view.goal_facts(predicate[len(GOAL_PREFIX) :])
        else:
            candidates = view.facts(predicate)
        for values in candidates:
            extended = _match(args, values, binding)
            if extended is not None:
                yield from _satisfy(rest, extended, view, engine, variables)
        return
    # Only negative or equality literals with unbound variables left: enumerate by type.
    unbound = [
        v
        for v in variables
        if v.name not in binding and any(v.name in args for _, _, args in literals)
    ]
    domains = [engine.grounder.objects_of(v.types) for v in unbound]
    for values in itertools.product(*domains):
        extended = dict(binding)
        extended.update(zip((v.name for v in unbound), values, strict=True))
        if all(
            _literal_true(p, pred, tuple(extended.get(a, a) for a in args), view)
            for p, pred, args in literals
        ):
            yield extended


def _literal_true(positive: bool, predicate: str, args: tuple[str, ...], view: HtnState) -> bool:
    if predicate == EQUALITY:
        return (args[0] == args[1]) == positive
    if predicate.startswith(GOAL_PREFIX):
        return view.in_goal(predicate[len(GOAL_PREFIX) :], *args) == positive
    return view.holds(predicate, *args) == positive


def _match(
    args: tuple[str, ...], values: tuple[str, ...], binding: dict[str, str]
) -> dict[str, str] | None:
    extended = dict(binding)
    for term, value in zip(args, values, strict=True):
        if is_variable(term):
            current = extended.get(term)
            if current is None:
                extended[term] = value
            elif current != value:
                return None
        elif term != value:
            return None
    return extended
