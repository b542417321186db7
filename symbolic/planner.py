"""The planner facade: parse and ground once, then plan, replan with feedback, and rank plans.

>>> planner = Planner.from_files("domain.pddl", "problem.pddl")   # doctest: +SKIP
>>> result = planner.plan(search="astar")                         # optimal, LM-cut
>>> planner.add_facts(["(blocked cup)"])                          # feedback from geometry
>>> planner.forbid("(place cup table-left)")
>>> planner.set_cost("(pick bottle table-right)", 5)
>>> result = planner.plan()                                       # no re-parsing or regrounding
>>> best = planner.top_k(3)

Feedback changes only what it touches: extra initial facts extend the grounding incrementally
(:meth:`symbolic.grounding.Grounder.update_init`), a forbidden action instance is left out of
the search and a cost override changes one number; the search structures are rebuilt from the
ground actions, which is cheap.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Generator, Iterable
from pathlib import Path

from symbolic._gc import gc_paused
from symbolic.bidirectional import bidirectional_applicable, bidirectional_steps
from symbolic.errors import SymbolicInputError
from symbolic.grounding import FactKey, Grounder, GroundTask
from symbolic.heuristics import make_heuristic
from symbolic.model import Atom, Domain, Problem
from symbolic.pddl import domain_builder
from symbolic.plan import Plan, PlanStep, parse_step
from symbolic.search import (
    NO_LIMITS,
    SearchLimits,
    SearchResult,
    SearchStatus,
    astar,
    astar_steps,
    greedy_best_first,
    run_steps,
)
from symbolic.sexpr import Source, read_sexprs
from symbolic.successors import SuccessorGenerator
from symbolic.topk import TopKResult, top_k_plans
from symbolic.validate import ValidationResult, validate_plan

__all__ = [
    "DEFAULT_HEURISTIC",
    "SEARCHES",
    "Planner",
    "load_domain",
    "load_problem",
    "search_task",
]

logger = logging.getLogger(__name__)

#: Search algorithms by name: optimal A*, weighted A*, eager and lazy greedy best-first,
#: bidirectional breadth-first search (optimal, unit costs), and ``optimal``: A* with LM-cut
#: and bidirectional search side by side, the first to finish wins.
SEARCHES = ("astar", "wastar", "gbfs", "lazy-gbfs", "bidirectional", "optimal")
#: The heuristic each search uses unless told otherwise.
DEFAULT_HEURISTIC = {
    "astar": "lmcut",
    "wastar": "hff",
    "gbfs": "hff",
    "lazy-gbfs": "hff",
    "bidirectional": "blind",
    "optimal": "lmcut",
}
#: How long each search of the ``optimal`` portfolio runs before the other takes its turn.
PORTFOLIO_SLICE_S = 0.05


def load_domain(path: str | Path) -> Domain:
    """Read a domain from a PDDL file, or from YAML (``.yaml``/``.yml``)."""
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        from symbolic.yaml_io import read_domain_yaml

        return read_domain_yaml(path)
    from symbolic.pddl import read_domain_file

    return read_domain_file(path)


def load_problem(path: str | Path, domain: Domain) -> Problem:
    """Read a problem of ``domain`` from a PDDL file, or from YAML (``.yaml``/``.yml``)."""
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        from symbolic.yaml_io import read_problem_yaml

        return read_problem_yaml(path, domain)
    from symbolic.pddl import read_problem_file

    return read_problem_file(path, domain)


def search_task(
    task: GroundTask,
    *,
    search: str = "lazy-gbfs",
    heuristic: str | None = None,
    weight: float = 2.0,
    preferred: bool = True,
    limits: SearchLimits = NO_LIMITS,
) -> SearchResult:
    """Run the search called ``search`` (see :data:`SEARCHES`) on a ground task.

    ``heuristic`` defaults to :data:`DEFAULT_HEURISTIC`; ``weight`` is for ``wastar`` only;
    ``preferred`` uses helpful actions where the heuristic has them (greedy searches).
    """
    if search not in SEARCHES:
        raise SymbolicInputError(f"unknown search {search!r}; known: {', '.join(SEARCHES)}")
    if search == "bidirectional":
        if not bidirectional_applicable(task):
            raise SymbolicInputError(
                "bidirectional search needs unit action costs and no conditional effects; "
                "use search='astar' or 'optimal'"
            )
        with gc_paused():
            return run_steps(bidirectional_steps(task, limits=limits))
    name = heuristic or DEFAULT_HEURISTIC[search]
    if search == "optimal":
        return _optimal_portfolio(task, name, limits)
    h = make_heuristic(name, task)
    if search == "astar" and not h.admissible:
        logger.warning("A* with the inadmissible heuristic %s: the plan may not be optimal", name)
    space = SuccessorGenerator(task)
    if search == "astar":
        return astar(space, h, limits=limits)
    if search == "wastar":
        return astar(space, h, weight=weight, limits=limits)
    return greedy_best_first(
        space, h, preferred=preferred, lazy=search == "lazy-gbfs", limits=limits
    )


def _optimal_portfolio(task: GroundTask, heuristic: str, limits: SearchLimits) -> SearchResult:
    """A* (with ``heuristic``) and, where it applies, bidirectional search, in turns.

    Each runs for :data:`PORTFOLIO_SLICE_S` seconds before the other continues; both are
    optimal, so the first that solves the task (or proves it unsolvable) decides. The time
    limit applies to the whole; a node limit to each.
    """
    h = make_heuristic(heuristic, task)
    if not h.admissible:
        raise SymbolicInputError(f"search 'optimal' needs an admissible heuristic, not {heuristic}")
    runners: list[tuple[str, Generator[None, None, SearchResult]]] = [
        ("astar", astar_steps(SuccessorGenerator(task), h, limits=limits))
    ]
    if bidirectional_applicable(task):
        runners.append(("bidirectional", bidirectional_steps(task, limits=limits)))
    last: SearchResult | None = None
    with gc_paused():
        while runners:
            for entry in list(runners):
                steps = entry[1]
                end = time.perf_counter() + PORTFOLIO_SLICE_S
                try:
                    while time.perf_counter() < end:
                        next(steps)
                except StopIteration as stop:
                    result: SearchResult = stop.value
                    if result.status in (SearchStatus.SOLVED, SearchStatus.UNSOLVABLE):
                        return dataclasses.replace(result, algorithm=f"optimal[{result.algorithm}]")
                    runners.remove(entry)
                    last = result
    assert last is not None
    return dataclasses.replace(last, algorithm=f"optimal[{last.algorithm}]")


class Planner:
    """One problem, grounded once, planned as often as feedback asks."""

    def __init__(self, domain: Domain, problem: Problem) -> None:
        self.domain = domain
        self._problem = problem
        self._grounder = Grounder(domain, problem)
        self._forbidden: set[tuple[str, tuple[str, ...]]] = set()
        self._costs: dict[tuple[str, tuple[str, ...]], float] = {}
        self._task: GroundTask | None = None

    @classmethod
    def from_files(cls, domain_path: str | Path, problem_path: str | Path) -> Planner:
        """A planner for the domain and problem files (PDDL or YAML)."""
        domain = load_domain(domain_path)
        return cls(domain, load_problem(problem_path, domain))

    @property
    def problem(self) -> Problem:
        """The problem with every extra or removed initial fact applied."""
        return self._problem

    @property
    def task(self) -> GroundTask:
        """The ground task under the current feedback (forbidden actions out, costs changed)."""
        if self._task is None:
            base = self._grounder.task()
            actions = []
            for action in base.actions:
                key = (action.name, action.args)
                if key in self._forbidden:
                    continue
                cost = self._costs.get(key)
                actions.append(action if cost is None else action._replace(cost=cost))
            unit = all(a.cost == 1.0 for a in actions)
            self._task = dataclasses.replace(base, actions=tuple(actions), unit_cost=unit)
        return self._task

    # -- planning --------------------------------------------------------------------------------

    def plan(
        self,
        *,
        search: str = "lazy-gbfs",
        heuristic: str | None = None,
        weight: float = 2.0,
        preferred: bool = True,
        limits: SearchLimits = NO_LIMITS,
    ) -> SearchResult:
        """Search for a plan (see :func:`search_task` for the options)."""
        return search_task(
            self.task,
            search=search,
            heuristic=heuristic,
            weight=weight,
            preferred=preferred,
            limits=limits,
        )

    def top_k(
        self, k: int, *, heuristic: str = "hmax", limits: SearchLimits = NO_LIMITS
    ) -> TopKResult:
        """The ``k`` cheapest loop-free plans, cheapest first (see :mod:`symbolic.topk`)."""
        task = self.task
        return top_k_plans(
            SuccessorGenerator(task), make_heuristic(heuristic, task), k, limits=limits
        )

    def validate(self, plan: Plan | Iterable[PlanStep | str]) -> ValidationResult:
        """Check a plan against the current problem with the independent validator."""
        steps = plan.steps if isinstance(plan, Plan) else plan
        return validate_plan(self.domain, self._problem, steps)

    # -- feedback ------------------------------------------------------------------------------

    def add_facts(self, facts: Iterable[str | Atom]) -> None:
        """Make ``facts`` (``"(blocked cup)"`` or :class:`Atom`) true in the initial state."""
        atoms = [self._atom(f) for f in facts]
        present = set(self._problem.init)
        new = [a for a in atoms if a not in present]
        if not new:
            return
        self._problem = dataclasses.replace(self._problem, init=(*self._problem.init, *new))
        self._grounder.update_init(add=[_key(a) for a in new])
        self._task = None

    def remove_facts(self, facts: Iterable[str | Atom]) -> None:
        """Make ``facts`` false in the initial state."""
        atoms = dict.fromkeys(self._atom(f) for f in facts)  # ordered: it orders the regrounding
        kept = tuple(a for a in self._problem.init if a not in atoms)
        if len(kept) == len(self._problem.init):
            return
        self._problem = dataclasses.replace(self._problem, init=kept)
        self._grounder.update_init(remove=[_key(a) for a in atoms])
        self._task = None

    def forbid(self, step: str | PlanStep) -> None:
        """Leave the action instance ``step`` (``"(place cup table)"``) out of every plan."""
        self._forbidden.add(self._step_key(step))
        self._task = None

    def allow(self, step: str | PlanStep) -> None:
        """Undo :meth:`forbid` for ``step``."""
        self._forbidden.discard(self._step_key(step))
        self._task = None

    def set_cost(self, step: str | PlanStep, cost: float | None) -> None:
        """Give the action instance ``step`` the cost ``cost`` (``None`` restores its own)."""
        key = self._step_key(step)
        if cost is None:
            self._costs.pop(key, None)
        else:
            if cost < 0:
                raise SymbolicInputError(f"the cost of {step} must not be negative, got {cost}")
            self._costs[key] = float(cost)
        self._task = None

    # -- input checks --------------------------------------------------------------------------

    def _atom(self, fact: str | Atom) -> Atom:
        text = str(fact)
        source = Source(text)
        builder = domain_builder(self.domain, source)
        for typed in self._problem.objects:
            builder.objects.setdefault(typed.name, typed.types)
        items = read_sexprs(source)
        if len(items) != 1:
            raise SymbolicInputError(f"expected one fact such as '(on a b)', got {text!r}")
        node = builder.expect_list(items[0], items.offsets[0], "a fact (PREDICATE ARGS)")
        if not node:
            raise SymbolicInputError(f"expected a fact such as '(on a b)', got {text!r}")
        atom = builder.parse_atom(node, {})
        if atom.predicate == "=":
            raise SymbolicInputError(f"an equality is not a fact: {text!r}")
        return atom

    def _step_key(self, step: str | PlanStep) -> tuple[str, tuple[str, ...]]:
        parsed = step if isinstance(step, PlanStep) else parse_step(step)
        name = parsed.name.lower()
        args = tuple(a.lower() for a in parsed.args)
        schema = self.domain.action(name)
        if schema is None:
            raise SymbolicInputError(f"{parsed}: the domain has no action '{name}'")
        if len(args) != len(schema.parameters):
            raise SymbolicInputError(
                f"{parsed}: '{name}' takes {len(schema.parameters)} argument(s)"
            )
        known = {t.name for t in (*self.domain.constants, *self._problem.objects)}
        for arg in args:
            if arg not in known:
                raise SymbolicInputError(f"{parsed}: unknown object '{arg}'")
        return name, args


def _key(atom: Atom) -> FactKey:
    return (atom.predicate, *atom.args)
