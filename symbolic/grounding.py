"""Grounding: from a lifted domain and problem to a ground task of facts and actions.

Only what is reachable in the delete relaxation is grounded: the grounder runs a semi-naive
fixpoint over the atoms reachable from the initial state, binding action parameters by joining
the positive preconditions against those atoms, so an action whose preconditions can never hold
together is never built. Static predicates (no action changes them) are evaluated away; fluent
atoms become fact numbers, and a state is one Python ``int`` whose bit ``i`` says fact ``i``
holds.

The grounder keeps its fixpoint: :meth:`Grounder.update_init` adds or removes initial facts
(for replanning with feedback) and grounds only what becomes newly reachable, re-checking just
the actions that depended on a changed static fact.
"""

from __future__ import annotations

import itertools
import logging
import operator
from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import NamedTuple

from symbolic._gc import gc_paused
from symbolic.errors import ModelError
from symbolic.model import (
    EQUALITY,
    OBJECT,
    TOTAL_COST,
    ActionSchema,
    And,
    Atom,
    Domain,
    Formula,
    FunctionTerm,
    Not,
    Problem,
    TypedName,
)
from symbolic.normalize import (
    Conjunction,
    DnfTooLargeError,
    EffectRule,
    Normalizer,
    ground_simplify,
)

__all__ = [
    "ConditionalEffect",
    "FactKey",
    "GoalCondition",
    "GroundAction",
    "GroundTask",
    "Grounder",
    "apply_action",
    "fact_key",
    "format_fact",
    "is_applicable",
]

logger = logging.getLogger(__name__)

#: A ground atom as a tuple: ``("on", "a", "b")``.
FactKey = tuple[str, ...]


def fact_key(atom: Atom) -> FactKey:
    """The tuple form of a ground atom."""
    return (atom.predicate, *atom.args)


def format_fact(key: FactKey) -> str:
    """``("on", "a", "b")`` -> ``"(on a b)"``."""
    return "(" + " ".join(key) + ")"


@dataclass(frozen=True, slots=True)
class ConditionalEffect:
    """Adds and deletes that happen when facts ``pre`` hold and ``neg`` do not (before)."""

    pre: tuple[int, ...]
    neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]


class GroundAction(NamedTuple):
    """A ground action over fact numbers.

    ``pre``/``neg`` are the fluent facts that must hold / must not hold; ``add``/``delete`` its
    unconditional effects (an add wins over a delete of the same fact); ``cost`` its cost (1
    without ``:action-costs``). The printed form is ``(name arg ...)``.

    A named tuple rather than a frozen dataclass: one is built for every ground action, and a
    tuple is three times cheaper to build; it is just as immutable.
    """

    name: str
    args: tuple[str, ...]
    pre: tuple[int, ...]
    neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    conditional: tuple[ConditionalEffect, ...] = ()
    cost: float = 1.0

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


def is_applicable(action: GroundAction, state: int) -> bool:
    """True when the preconditions of ``action`` hold in the bit-set ``state``."""
    return all(state >> f & 1 for f in action.pre) and not any(state >> f & 1 for f in action.neg)


def apply_action(action: GroundAction, state: int) -> int:
    """The state after ``action`` (its preconditions are not checked); adds win over deletes."""
    add = 0
    delete = 0
    for f in action.add:
        add |= 1 << f
    for f in action.delete:
        delete |= 1 << f
    for effect in action.conditional:
        if all(state >> f & 1 for f in effect.pre) and not any(state >> f & 1 for f in effect.neg):
            for f in effect.add:
                add |= 1 << f
            for f in effect.delete:
                delete |= 1 << f
    return (state & ~delete) | add


@dataclass(frozen=True, slots=True)
class GoalCondition:
    """One way to reach the goal: facts ``pre`` hold and facts ``neg`` do not."""

    pre: tuple[int, ...]
    neg: tuple[int, ...]


@dataclass(frozen=True)
class GroundTask:
    """A ground planning task; states are ``int`` bit sets over ``facts``.

    ``goals`` lists alternatives (the goal is their disjunction; one entry for a conjunctive
    goal, none when the goal cannot be reached even in the delete relaxation).
    ``unit_cost`` says every action costs 1.
    """

    name: str
    facts: tuple[FactKey, ...]
    actions: tuple[GroundAction, ...]
    init: int
    goals: tuple[GoalCondition, ...]
    unit_cost: bool
    fact_ids: dict[FactKey, int] = field(repr=False, compare=False)

    def state_facts(self, state: int) -> list[FactKey]:
        """The facts that hold in ``state``, in fact order."""
        facts = self.facts
        result = []
        while state:
            low = state & -state
            result.append(facts[low.bit_length() - 1])
            state ^= low
        return result

    def is_goal(self, state: int) -> bool:
        """True when ``state`` satisfies one of the goal alternatives."""
        for goal in self.goals:
            if all(state >> f & 1 for f in goal.pre) and not any(state >> f & 1 for f in goal.neg):
                return True
        return False

    def applicable(self, action: GroundAction, state: int) -> bool:
        """True when the preconditions of ``action`` hold in ``state``."""
        return is_applicable(action, state)

    def apply(self, action: GroundAction, state: int) -> int:
        """The state after ``action`` (its preconditions are not checked)."""
        return apply_action(action, state)


@dataclass(slots=True)
class _Step:
    """One atom of a join: look up by ``bound`` positions, then bind or check ``free`` ones."""

    predicate: str
    bound: tuple[int, ...]
    key_terms: tuple[str, ...]
    free: tuple[tuple[int, str], ...]


@dataclass(slots=True)
class _Rule:
    """A schema (or the goal) with one conjunction of its precondition in DNF."""

    index: int
    schema: ActionSchema | None
    variables: tuple[str, ...]
    domains: dict[str, frozenset[str]]
    positive: list[tuple[str, tuple[str, ...]]]
    negative: list[tuple[str, tuple[str, ...]]]
    equal: list[tuple[str, str]]
    unequal: list[tuple[str, str]]
    effects: list[EffectRule]
    cost: float | FunctionTerm | None
    plans: list[list[_Step] | None] = field(default_factory=list)
    free_plan: list[_Step] | None = None
    compiled: _CompiledRule | None = None
    #: The part of the precondition left for each binding (too large for DNF up front).
    residual: Formula | None = None


#: Builds a ground atom from a tuple of values (the binding of a rule's variables).
KeyMaker = Callable[[tuple[str, ...]], FactKey]
_FLUENT_KIND = 0
_STATIC_KIND = 1
_EQUALITY_KIND = 2


def _key_maker(predicate: str, args: tuple[str, ...], positions: dict[str, int]) -> KeyMaker:
    """A fast function from a binding tuple to the ground atom ``(predicate args...)``."""
    if all(a.startswith("?") for a in args):
        indices = [positions[a] for a in args]
        n = len(indices)
        if n == 0:
            constant = (predicate,)
            return lambda v: constant
        if n == 1:
            (i,) = indices
            return lambda v: (predicate, v[i])
        if n == 2:
            i, j = indices
            return lambda v: (predicate, v[i], v[j])
        if n == 3:
            i, j, k = indices
            return lambda v: (predicate, v[i], v[j], v[k])
        getter = operator.itemgetter(*indices)
        return lambda v: (predicate, *getter(v))
    # Constants among the arguments: (index or -1, constant) for each position.
    spec = [(positions[a], "") if a.startswith("?") else (-1, a) for a in args]
    return lambda v: (predicate, *[v[i] if i >= 0 else c for i, c in spec])


@dataclass(slots=True)
class _CompiledEffect:
    """An effect rule with makers over ``values + forall binding``."""

    variables: tuple[TypedName, ...]
    positive: bool
    literal: KeyMaker
    conditions: list[list[tuple[bool, int, KeyMaker]]]
    #: A condition simplified per binding, and the variable names of ``values + binding``.
    deferred: Formula | None = None
    names: tuple[str, ...] = ()


class _CompiledRule:
    """The makers that turn a binding of a rule into the atoms of its ground action."""

    def __init__(self, rule: _Rule, fluent: frozenset[str]) -> None:
        schema = rule.schema
        assert schema is not None
        self.arity = len(schema.parameters)
        positions = {v: i for i, v in enumerate(rule.variables)}
        self.pre_fluent = [_key_maker(p, a, positions) for p, a in rule.positive if p in fluent]
        self.pre_static = [_key_maker(p, a, positions) for p, a in rule.positive if p not in fluent]
        self.neg_fluent = [_key_maker(p, a, positions) for p, a in rule.negative if p in fluent]
        self.neg_static = [_key_maker(p, a, positions) for p, a in rule.negative if p not in fluent]
        self.add: list[KeyMaker] = []
        self.delete: list[KeyMaker] = []
        self.complex: list[_CompiledEffect] = []
        always = (Conjunction(()),)
        for effect in rule.effects:
            positive, predicate, args = effect.literal
            if not effect.variables and effect.condition == always and effect.deferred is None:
                (self.add if positive else self.delete).append(
                    _key_maker(predicate, args, positions)
                )
                continue
            local = dict(positions)
            for offset, variable in enumerate(effect.variables):
                local[variable.name] = len(rule.variables) + offset
            conditions = []
            for conjunction in effect.condition:
                literals: list[tuple[bool, int, KeyMaker]] = []
                for c_positive, c_predicate, c_args in conjunction.literals:
                    if c_predicate == EQUALITY:
                        kind = _EQUALITY_KIND
                    elif c_predicate in fluent:
                        kind = _FLUENT_KIND
                    else:
                        kind = _STATIC_KIND
                    literals.append((c_positive, kind, _key_maker(c_predicate, c_args, local)))
                conditions.append(literals)
            names = (*rule.variables, *(v.name for v in effect.variables))
            self.complex.append(
                _CompiledEffect(
                    effect.variables,
                    positive,
                    _key_maker(predicate, args, local),
                    conditions,
                    effect.deferred,
                    names,
                )
            )


class Grounder:
    """Grounds ``problem`` of ``domain`` and keeps its fixpoint for incremental updates.

    With ``reachability=False`` nothing is grounded up front; :meth:`instantiate` then builds
    single actions on demand (the HTN planner's use).
    """

    def __init__(self, domain: Domain, problem: Problem, *, reachability: bool = True) -> None:
        self.domain = domain
        self.problem = problem
        self.fluent = domain.fluent_predicates()
        self._types_below = self._type_closure(domain)
        self.objects: dict[str, tuple[str, ...]] = {}
        for typed in (*domain.constants, *problem.objects):
            self.objects.setdefault(typed.name, typed.types)
        self._objects_of_cache: dict[tuple[str, ...], tuple[str, ...]] = {}
        self._domain_cache: dict[tuple[str, ...], frozenset[str]] = {}
        self.normalizer = Normalizer(self.objects_of)
        self.use_costs = problem.metric == TOTAL_COST
        self.function_values: dict[FactKey, float] = {
            (term.name, *term.args): value for term, value in problem.numeric_init
        }
        # Truth of the initial state: static facts and fluent facts. These, and every other
        # collection of facts that is iterated, are dicts used as ordered sets: a set of
        # strings iterates in an order that changes with PYTHONHASHSEED, and that order
        # would decide fact numbers, action order and so search tie-breaking (plans of
        # different lengths from run to run).
        self.static: dict[FactKey, None] = {}
        self.init_fluent: dict[FactKey, None] = {}
        for atom in problem.init:
            key = fact_key(atom)
            (self.init_fluent if atom.predicate in self.fluent else self.static)[key] = None
        # Fact numbering (fluent facts only).
        self.facts: list[FactKey] = []
        self.fact_ids: dict[FactKey, int] = {}
        #: For each fluent predicate, the bit set of its facts numbered so far.
        self.predicate_masks: dict[str, int] = {}
        # The relaxed fixpoint: reached atoms (static and fluent) with join indexes.
        self.reached: dict[FactKey, None] = {}
        self._index: dict[str, dict[tuple[int, ...], dict[tuple[str, ...], list[FactKey]]]] = (
            defaultdict(dict)
        )
        # The same tables by predicate, with the function that gives a fact's key in each.
        self._index_entries: dict[
            str, list[tuple[dict[tuple[str, ...], list[FactKey]], Callable[[FactKey], tuple]]]
        ] = {}
        self.rules: list[_Rule] = []
        self.goal_rules: list[_Rule] = []
        self._build_rules()
        # Bindings found so far and their ground actions (None: a static precondition fails).
        self._binding_ids: dict[tuple[int, tuple[str, ...]], int] = {}
        self._bindings: list[tuple[_Rule, tuple[str, ...]]] = []
        self._actions: list[tuple[GroundAction, ...]] = []
        self._static_deps: dict[FactKey, set[int]] = defaultdict(set)
        if reachability:
            with gc_paused():
                self._start()

    # -- types and objects ---------------------------------------------------------------------

    @staticmethod
    def _type_closure(domain: Domain) -> dict[str, set[str]]:
        parents = domain.type_parents()
        below: dict[str, set[str]] = defaultdict(set)
        for name in {OBJECT, *parents}:
            current: str | None = name
            while current is not None:
                below[current].add(name)
                current = parents.get(current) if current != OBJECT else None
                if current is None and name != OBJECT:
                    below[OBJECT].add(name)
        return below

    def objects_of(self, types: tuple[str, ...]) -> tuple[str, ...]:
        """The objects (and constants) of any of ``types``, subtypes included, in order."""
        cached = self._objects_of_cache.get(types)
        if cached is not None:
            return cached
        wanted: set[str] = set()
        for name in types:
            wanted |= self._types_below.get(name, {name})
        result = tuple(
            obj for obj, obj_types in self.objects.items() if any(t in wanted for t in obj_types)
        )
        self._objects_of_cache[types] = result
        return result

    def _domain(self, types: tuple[str, ...]) -> frozenset[str]:
        cached = self._domain_cache.get(types)
        if cached is None:
            cached = self._domain_cache[types] = frozenset(self.objects_of(types))
        return cached

    # -- rules and join plans ------------------------------------------------------------------

    def _make_rule(
        self,
        schema: ActionSchema | None,
        parameters: tuple[TypedName, ...],
        conjunction: Conjunction,
        effects: list[EffectRule],
        cost: float | FunctionTerm | None,
    ) -> _Rule:
        variables = tuple(p.name for p in parameters) + tuple(v.name for v in conjunction.variables)
        domains = {v.name: self._domain(v.types) for v in (*parameters, *conjunction.variables)}
        rule = _Rule(
            len(self.rules) + len(self.goal_rules),
            schema,
            variables,
            domains,
            [],
            [],
            [],
            [],
            effects,
            cost,
        )
        for positive, predicate, args in conjunction.literals:
            if predicate == EQUALITY:
                (rule.equal if positive else rule.unequal).append((args[0], args[1]))
            elif positive:
                rule.positive.append((predicate, args))
            else:
                rule.negative.append((predicate, args))
        # Join plans are made when first needed (see _delta_plan and _free_plan).
        rule.plans = [None] * len(rule.positive)
        return rule

    def _delta_plan(self, rule: _Rule, i: int) -> list[_Step]:
        """The join plan of ``rule`` for a new atom matching its positive atom ``i``."""
        plan = rule.plans[i]
        if plan is None:
            bound = set(_variables_of(rule.positive[i][1]))
            others = [j for j in range(len(rule.positive)) if j != i]
            plan = rule.plans[i] = self._plan(rule, others, bound)
        return plan

    def _free_plan(self, rule: _Rule) -> list[_Step]:
        """The join plan of ``rule`` from scratch (no variable bound)."""
        if rule.free_plan is None:
            rule.free_plan = self._plan(rule, list(range(len(rule.positive))), set())
        return rule.free_plan

    def _plan(self, rule: _Rule, atoms: list[int], bound: set[str]) -> list[_Step]:
        """A greedy join order: next the atom with the fewest unbound variables (static first)."""
        bound = set(bound)
        steps: list[_Step] = []
        remaining = list(atoms)
        fluent = self.fluent
        while remaining:
            best = remaining[0]
            best_score: tuple[int, bool] | None = None
            for j in remaining:
                predicate, args = rule.positive[j]
                unknown = 0
                for a in args:
                    if a[0] == "?" and a not in bound:
                        unknown += 1
                score = (unknown, predicate in fluent)
                if best_score is None or score < best_score:
                    best, best_score = j, score
            remaining.remove(best)
            predicate, args = rule.positive[best]
            bound_positions: list[int] = []
            key_terms: list[str] = []
            free: list[tuple[int, str]] = []
            newly: set[str] = set()
            for position, term in enumerate(args):
                if term[0] != "?" or (term in bound and term not in newly):
                    bound_positions.append(position)
                    key_terms.append(term)
                else:
                    free.append((position, term))
                    newly.add(term)
            bound |= newly
            steps.append(_Step(predicate, tuple(bound_positions), tuple(key_terms), tuple(free)))
            self._index_table(predicate, tuple(bound_positions))
        return steps

    def _index_table(
        self, predicate: str, positions: tuple[int, ...]
    ) -> dict[tuple[str, ...], list[FactKey]]:
        """The index of reached ``predicate`` atoms by their values at ``positions``."""
        tables = self._index[predicate]
        table = tables.get(positions)
        if table is None:
            table = tables[positions] = {}
            getter = _key_getter(positions)
            self._index_entries.setdefault(predicate, []).append((table, getter))
            for key in self.reached:
                if key[0] == predicate:
                    table.setdefault(getter(key), []).append(key)
        return table

    def _build_rules(self) -> None:
        for schema in self.domain.actions:
            where = f"action '{schema.name}'"
            effects, cost = self.normalizer.effects(schema.effects, where)
            try:
                conjunctions = self.normalizer.dnf(
                    schema.precondition, f"the precondition of {where}"
                )
            except DnfTooLargeError:
                # Bind the parameters with the plain literals of the precondition, and
                # simplify the rest per binding, where static facts decide most of it.
                plain, residual = _split_precondition(schema.precondition)
                rule = self._make_rule(schema, schema.parameters, Conjunction(plain), effects, cost)
                rule.residual = residual
                self.rules.append(rule)
                continue
            for conjunction in conjunctions:
                self.rules.append(
                    self._make_rule(schema, schema.parameters, conjunction, effects, cost)
                )
        for conjunction in self.normalizer.dnf(self.problem.goal, "the goal"):
            self.goal_rules.append(self._make_rule(None, (), conjunction, [], None))

    # -- the fixpoint --------------------------------------------------------------------------

    def _add_reached(self, key: FactKey) -> bool:
        if key in self.reached:
            return False
        self.reached[key] = None
        for table, getter in self._index_entries.get(key[0], ()):
            table.setdefault(getter(key), []).append(key)
        return True

    def _start(self) -> None:
        delta = [key for key in (*self.static, *self.init_fluent) if self._add_reached(key)]
        found: list[tuple[_Rule, tuple[str, ...]]] = []
        for rule in self.rules:
            if not rule.positive:
                self._join(rule, self._free_plan(rule), 0, {}, found)
        self._fixpoint(delta, found)

    def _fixpoint(self, delta: list[FactKey], found: list[tuple[_Rule, tuple[str, ...]]]) -> None:
        while True:
            delta = delta + self._emit(found)
            if not delta:
                return
            by_predicate: dict[str, list[FactKey]] = defaultdict(list)
            for key in delta:
                by_predicate[key[0]].append(key)
            found = []
            for rule in self.rules:
                for i, (predicate, args) in enumerate(rule.positive):
                    facts = by_predicate.get(predicate)
                    if not facts:
                        continue
                    plan = rule.plans[i]
                    if plan is None:
                        plan = self._delta_plan(rule, i)
                    for key in facts:
                        binding = _unify(args, key, rule.domains)
                        if binding is not None:
                            self._join(rule, plan, 0, binding, found)
            delta = []

    def _join(
        self,
        rule: _Rule,
        plan: list[_Step],
        k: int,
        binding: dict[str, str],
        out: list[tuple[_Rule, tuple[str, ...]]],
    ) -> None:
        if k == len(plan):
            self._complete(rule, binding, out)
            return
        step = plan[k]
        key = tuple([binding.get(t, t) for t in step.key_terms])
        candidates = self._index[step.predicate][step.bound].get(key)
        if not candidates:
            return
        domains = rule.domains
        for fact in candidates:
            newly: list[str] = []
            ok = True
            for position, var in step.free:
                value = fact[position + 1]
                current = binding.get(var)
                if current is None:
                    if value not in domains[var]:
                        ok = False
                        break
                    binding[var] = value
                    newly.append(var)
                elif current != value:
                    ok = False
                    break
            if ok:
                self._join(rule, plan, k + 1, binding, out)
            for var in newly:
                del binding[var]

    def _complete(
        self, rule: _Rule, binding: dict[str, str], out: list[tuple[_Rule, tuple[str, ...]]]
    ) -> None:
        """Bind the variables that no positive atom binds (over their types), then check."""
        if len(binding) == len(rule.variables):
            if not (rule.equal or rule.unequal) or _equalities_hold(rule, binding):
                out.append((rule, tuple([binding[v] for v in rule.variables])))
            return
        unbound = [v for v in rule.variables if v not in binding]
        for values in itertools.product(*(sorted(rule.domains[v]) for v in unbound)):
            full = dict(binding)
            full.update(zip(unbound, values, strict=True))
            if _equalities_hold(rule, full):
                out.append((rule, tuple(full[v] for v in rule.variables)))

    def _emit(self, found: list[tuple[_Rule, tuple[str, ...]]]) -> list[FactKey]:
        """Record new bindings, build their actions, return the atoms they newly reach."""
        delta: list[FactKey] = []
        for rule, values in found:
            key = (rule.index, values)
            if key in self._binding_ids:
                continue
            index = len(self._bindings)
            self._binding_ids[key] = index
            self._bindings.append((rule, values))
            actions = self._instantiate(index)
            self._actions.append(actions)
            facts = self.facts
            reached = self.reached
            for action in actions:
                for f in action.add:
                    key = facts[f]
                    if key not in reached:
                        self._add_reached(key)
                        delta.append(key)
                if action.conditional:
                    delta.extend(self._relaxed_adds(action))
        return delta

    def _relaxed_adds(self, action: GroundAction) -> Iterator[FactKey]:
        facts = self.facts
        for f in action.add:
            if self._add_reached(facts[f]):
                yield facts[f]
        for effect in action.conditional:
            for f in effect.add:
                if self._add_reached(facts[f]):
                    yield facts[f]

    # -- instantiation ---------------------------------------------------------------------

    def fact_id(self, key: FactKey) -> int:
        """The number of fluent fact ``key``, allocating one on first use."""
        index = self.fact_ids.get(key)
        if index is None:
            index = len(self.facts)
            self.fact_ids[key] = index
            self.facts.append(key)
            masks = self.predicate_masks
            masks[key[0]] = masks.get(key[0], 0) | 1 << index
        return index

    def initial_state(self) -> int:
        """The bit set of the fluent facts of the current initial state."""
        state = 0
        for key in self.init_fluent:
            state |= 1 << self.fact_id(key)
        return state

    def _instantiate(self, binding_index: int) -> tuple[GroundAction, ...]:
        """The ground actions of a binding under the current static facts (none if false).

        One action, except when the rule has a residual precondition whose simplified DNF has
        several alternatives (one action each).
        """
        rule, values = self._bindings[binding_index]
        schema = rule.schema
        assert schema is not None
        compiled = rule.compiled
        if compiled is None:
            compiled = rule.compiled = _CompiledRule(rule, self.fluent)
        static = self.static
        deps = self._static_deps
        ok = True
        for make in compiled.pre_static:
            key = make(values)
            deps[key].add(binding_index)
            if key not in static:
                ok = False
        for make in compiled.neg_static:
            key = make(values)
            deps[key].add(binding_index)
            if key in static:
                ok = False
        if not ok:
            return ()
        alternatives: list[tuple[tuple[int, ...], tuple[int, ...]]] = [((), ())]
        if rule.residual is not None:
            alternatives = self._ground_formula(
                rule.residual, rule.variables, values, binding_index, f"action '{schema.name}'"
            )
            if not alternatives:
                return ()
        ids = self.fact_ids
        fact_id = self.fact_id
        lists: list[list[int]] = []
        for makers in (compiled.pre_fluent, compiled.neg_fluent, compiled.add, compiled.delete):
            numbers: list[int] = []
            for make in makers:
                key = make(values)
                number = ids.get(key)
                numbers.append(number if number is not None else fact_id(key))
            lists.append(numbers)
        pre_l, neg_l, add_l, delete_l = lists
        pre = _unique(pre_l)
        neg = _unique(neg_l)
        if compiled.complex:
            add: dict[int, None] = dict.fromkeys(add_l)
            delete: dict[int, None] = dict.fromkeys(delete_l)
            conditional: dict[
                tuple[tuple[int, ...], tuple[int, ...]], tuple[list[int], list[int]]
            ] = {}
            for effect in compiled.complex:
                self._instantiate_effect(effect, values, binding_index, add, delete, conditional)
            add_t = tuple(add)
            delete_t = tuple(delete)
            cond = tuple(
                ConditionalEffect(cpre, cneg, _unique(cadd), _unique(cdel))
                for (cpre, cneg), (cadd, cdel) in conditional.items()
            )
        else:
            add_t = _unique(add_l)
            delete_t = _unique(delete_l)
            cond = ()
        name = schema.name
        args = values[: compiled.arity]
        cost = self._cost(rule, values, name, args) if self.use_costs else 1.0
        if len(alternatives) == 1 and not alternatives[0][0] and not alternatives[0][1]:
            return (GroundAction(name, args, pre, neg, add_t, delete_t, cond, cost),)
        return tuple(
            GroundAction(
                name,
                args,
                _unique([*pre, *extra_pre]),
                _unique([*neg, *extra_neg]),
                add_t,
                delete_t,
                cond,
                cost,
            )
            for extra_pre, extra_neg in alternatives
        )

    def _ground_formula(
        self,
        formula: Formula,
        names: tuple[str, ...],
        values: tuple[str, ...],
        binding_index: int,
        where: str,
    ) -> list[tuple[tuple[int, ...], tuple[int, ...]]]:
        """``formula`` under a binding, simplified, in DNF over fact numbers: its
        alternatives as (facts that must hold, facts that must not); empty if false."""
        static = self.static
        fluent = self.fluent
        deps = self._static_deps

        def static_value(key: tuple[str, ...]) -> bool | None:
            if key[0] in fluent:
                return None
            deps[key].add(binding_index)
            return key in static

        simplified = ground_simplify(
            formula, dict(zip(names, values, strict=True)), self.objects_of, static_value
        )
        if simplified is False:
            return []
        if simplified is True:
            return [((), ())]
        result = []
        for conjunction in self.normalizer.dnf(simplified, f"a condition of {where}"):
            pre = sorted({self.fact_id((p, *a)) for s_, p, a in conjunction.literals if s_})
            neg = sorted({self.fact_id((p, *a)) for s_, p, a in conjunction.literals if not s_})
            result.append((tuple(pre), tuple(neg)))
        return result

    def _instantiate_effect(
        self,
        effect: _CompiledEffect,
        values: tuple[str, ...],
        binding_index: int,
        add: dict[int, None],
        delete: dict[int, None],
        conditional: dict[tuple[tuple[int, ...], tuple[int, ...]], tuple[list[int], list[int]]],
    ) -> None:
        combos: Iterable[tuple[str, ...]]
        if effect.variables:
            combos = itertools.product(*(self.objects_of(v.types) for v in effect.variables))
        else:
            combos = ((),)
        for combo in combos:
            local = values + combo
            key = effect.literal(local)
            extras: list[tuple[tuple[int, ...], tuple[int, ...]]] = [((), ())]
            if effect.deferred is not None:
                extras = self._ground_formula(
                    effect.deferred, effect.names, local, binding_index, "an effect"
                )
            for conjunction in effect.conditions:
                base = self._ground_condition(conjunction, local, binding_index)
                if base is None:
                    continue
                fact = self.fact_id(key)
                for extra_pre, extra_neg in extras:
                    condition = base
                    if extra_pre or extra_neg:
                        condition = (
                            tuple(sorted({*base[0], *extra_pre})),
                            tuple(sorted({*base[1], *extra_neg})),
                        )
                    self._add_effect(effect.positive, fact, condition, add, delete, conditional)

    @staticmethod
    def _add_effect(
        positive: bool,
        fact: int,
        condition: tuple[tuple[int, ...], tuple[int, ...]],
        add: dict[int, None],
        delete: dict[int, None],
        conditional: dict[tuple[tuple[int, ...], tuple[int, ...]], tuple[list[int], list[int]]],
    ) -> None:
        if not condition[0] and not condition[1]:
            (add if positive else delete)[fact] = None
        else:
            entry = conditional.setdefault(condition, ([], []))
            entry[0 if positive else 1].append(fact)

    def _ground_condition(
        self,
        conjunction: list[tuple[bool, int, KeyMaker]],
        local: tuple[str, ...],
        binding_index: int,
    ) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
        """Fluent (pre, neg) facts of an effect condition; ``None`` if a static part fails.

        Each literal is (positive, kind, maker): kind 0 fluent, 1 static, 2 equality (the
        maker then gives the two terms).
        """
        pre: list[int] = []
        neg: list[int] = []
        for positive, kind, make in conjunction:
            key = make(local)
            if kind == _EQUALITY_KIND:
                if (key[1] == key[2]) != positive:
                    return None
            elif kind == _FLUENT_KIND:
                (pre if positive else neg).append(self.fact_id(key))
            else:
                self._static_deps[key].add(binding_index)
                if (key in self.static) != positive:
                    return None
        return tuple(sorted(set(pre))), tuple(sorted(set(neg)))

    def _cost(
        self, rule: _Rule, values: tuple[str, ...], name: str, args: tuple[str, ...]
    ) -> float:
        if not self.use_costs:
            return 1.0
        amount = rule.cost
        if amount is None:
            return 0.0
        if isinstance(amount, FunctionTerm):
            subst = dict(zip(rule.variables, values, strict=True))
            key = (amount.name, *(subst.get(a, a) for a in amount.args))
            value = self.function_values.get(key)
            if value is None:
                raise ModelError(
                    f"the cost of ({' '.join((name, *args))}) needs the value of "
                    f"({' '.join(key)}), which the problem's :init does not give"
                )
            if value < 0:
                raise ModelError(f"({' '.join(key)}) is negative, an action cost must not be")
            return value
        return float(amount)

    # -- results -------------------------------------------------------------------------------

    def goal_conditions(self) -> tuple[GoalCondition, ...]:
        """The goal's alternatives over fact numbers, only those reachable when relaxed."""
        result: dict[GoalCondition, None] = {}
        for rule in self.goal_rules:
            found: list[tuple[_Rule, tuple[str, ...]]] = []
            self._join(rule, self._free_plan(rule), 0, {}, found)
            for _, values in found:
                subst = dict(zip(rule.variables, values, strict=True))
                pre: list[int] = []
                neg: list[int] = []
                ok = True
                for predicate, args in rule.positive:
                    key = (predicate, *(subst.get(a, a) for a in args))
                    if predicate in self.fluent:
                        pre.append(self.fact_id(key))
                    elif key not in self.static:
                        ok = False
                for predicate, args in rule.negative:
                    key = (predicate, *(subst.get(a, a) for a in args))
                    if predicate in self.fluent:
                        neg.append(self.fact_id(key))
                    elif key in self.static:
                        ok = False
                if ok:
                    result[GoalCondition(tuple(sorted(set(pre))), tuple(sorted(set(neg))))] = None
        return tuple(result)

    def task(self) -> GroundTask:
        """The ground task for the current initial state."""
        actions = tuple(a for group in self._actions for a in group)
        goals = self.goal_conditions()
        init = self.initial_state()
        unit = all(a.cost == 1.0 for a in actions)
        logger.debug(
            "grounded %s: %d facts, %d actions, %d goal alternative(s)",
            self.problem.name,
            len(self.facts),
            len(actions),
            len(goals),
        )
        return GroundTask(
            self.problem.name, tuple(self.facts), actions, init, goals, unit, dict(self.fact_ids)
        )

    # -- incremental updates -----------------------------------------------------------------

    def update_init(self, add: Iterable[FactKey] = (), remove: Iterable[FactKey] = ()) -> None:
        """Change the initial state and ground what becomes reachable.

        A removed fact stays in the relaxed fixpoint (an over-approximation is still sound); a
        changed static fact re-checks only the actions whose preconditions or effect conditions
        mention it.
        """
        changed_static: dict[FactKey, None] = {}
        for key in remove:
            if key[0] in self.fluent:
                self.init_fluent.pop(key, None)
            elif key in self.static:
                del self.static[key]
                changed_static[key] = None
        delta: list[FactKey] = []
        for key in add:
            if key[0] in self.fluent:
                self.init_fluent[key] = None
            elif key not in self.static:
                self.static[key] = None
                changed_static[key] = None
            if self._add_reached(key):
                delta.append(key)
        with gc_paused():
            for key in changed_static:
                for index in sorted(self._static_deps.get(key, ())):
                    before = set(self._actions[index])
                    after = self._instantiate(index)
                    self._actions[index] = after
                    for action in after:
                        if action not in before:
                            delta.extend(self._relaxed_adds(action))
            self._fixpoint(delta, [])

    def instantiate(self, schema_name: str, args: tuple[str, ...]) -> list[GroundAction]:
        """The ground actions of ``(schema_name args...)`` whose static preconditions hold.

        Without search or reachability: for the HTN planner, which applies primitive tasks one
        at a time. Several results come from a disjunctive or existential precondition.
        """
        result: list[GroundAction] = []
        for rule in self.rules:
            schema = rule.schema
            if schema is None or schema.name != schema_name:
                continue
            if len(args) != len(schema.parameters):
                return []
            binding = {}
            for parameter, value in zip(schema.parameters, args, strict=True):
                if value not in rule.domains[parameter.name]:
                    return []
                binding[parameter.name] = value
            found: list[tuple[_Rule, tuple[str, ...]]] = []
            self._complete(rule, binding, found)
            for _, values in found:
                key = (rule.index, values)
                index = self._binding_ids.get(key)
                if index is None:
                    index = len(self._bindings)
                    self._binding_ids[key] = index
                    self._bindings.append((rule, values))
                    self._actions.append(self._instantiate(index))
                result.extend(self._actions[index])
        return result


def _split_precondition(
    formula: Formula,
) -> tuple[tuple[tuple[bool, str, tuple[str, ...]], ...], Formula]:
    """The plain literals of a conjunctive precondition, and the And of its other parts."""
    parts = formula.parts if isinstance(formula, And) else (formula,)
    plain: list[tuple[bool, str, tuple[str, ...]]] = []
    rest: list[Formula] = []
    for part in parts:
        if isinstance(part, Atom):
            plain.append((True, part.predicate, part.args))
        elif isinstance(part, Not) and isinstance(part.body, Atom):
            plain.append((False, part.body.predicate, part.body.args))
        else:
            rest.append(part)
    return tuple(plain), And(tuple(rest))


def _key_getter(positions: tuple[int, ...]) -> Callable[[FactKey], tuple[str, ...]]:
    """A function from a fact to its arguments at ``positions`` (as a tuple)."""
    if not positions:
        return lambda key: ()
    if len(positions) == 1:
        (p,) = positions
        return lambda key: (key[1 + p],)
    return operator.itemgetter(*(1 + p for p in positions))


def _unique(items: list[int]) -> tuple[int, ...]:
    """``items`` without repeats, in order."""
    if len(items) < 2 or len(set(items)) == len(items):
        return tuple(items)
    return tuple(dict.fromkeys(items))


def _variables_of(args: tuple[str, ...]) -> Iterator[str]:
    return (a for a in args if a.startswith("?"))


def _unify(
    args: tuple[str, ...], key: FactKey, domains: dict[str, frozenset[str]]
) -> dict[str, str] | None:
    binding: dict[str, str] = {}
    for term, value in zip(args, key[1:], strict=True):
        if term.startswith("?"):
            current = binding.get(term)
            if current is None:
                if value not in domains[term]:
                    return None
                binding[term] = value
            elif current != value:
                return None
        elif term != value:
            return None
    return binding


def _equalities_hold(rule: _Rule, binding: dict[str, str]) -> bool:
    for left, right in rule.equal:
        if binding.get(left, left) != binding.get(right, right):
            return False
    return all(binding.get(left, left) != binding.get(right, right) for left, right in rule.unequal)
