"""Read and write PDDL domains and problems in the supported subset.

The subset: STRIPS with ``:typing`` (``either`` types too), ``:negative-preconditions``,
``:disjunctive-preconditions`` (``or``, ``imply``), ``:equality``, ``:existential-preconditions``
and ``:universal-preconditions`` (``exists``, ``forall``), constants, ``:conditional-effects``
(``when`` and ``forall`` effects) and ``:action-costs`` (``(increase (total-cost) N)`` with a
number or a static function, and ``(:metric minimize (total-cost))``). Anything else that PDDL
has -- numeric fluents, durative actions, derived predicates, preferences, timed literals -- is
refused with :class:`~symbolic.errors.UnsupportedFeatureError` naming the feature.

Every syntax error is a :class:`~symbolic.errors.ParseError` with the file, line and column and
what was expected there; an inconsistent model (an undeclared predicate, type, object or
variable, a wrong arity) is a :class:`~symbolic.errors.ModelError` with its place.
"""

from __future__ import annotations

import math
from pathlib import Path

from symbolic.errors import ModelError, ParseError, SourceLocation, UnsupportedFeatureError
from symbolic.model import (
    EQUALITY,
    OBJECT,
    TOTAL_COST,
    ActionSchema,
    And,
    Atom,
    Domain,
    EffectItem,
    EffectLiteral,
    Exists,
    Forall,
    ForallEffect,
    Formula,
    FunctionDef,
    FunctionTerm,
    Imply,
    IncreaseCost,
    Not,
    Or,
    PredicateDef,
    Problem,
    TypedName,
    When,
    is_variable,
)
from symbolic.sexpr import SList, SNode, Source, read_sexprs

__all__ = [
    "SUPPORTED_REQUIREMENTS",
    "domain_to_pddl",
    "parse_domain",
    "parse_problem",
    "problem_to_pddl",
    "read_domain_file",
    "read_problem_file",
]

#: Requirement flags the planner handles.
SUPPORTED_REQUIREMENTS = frozenset(
    {
        ":strips",
        ":typing",
        ":negative-preconditions",
        ":disjunctive-preconditions",
        ":equality",
        ":existential-preconditions",
        ":universal-preconditions",
        ":quantified-preconditions",
        ":conditional-effects",
        ":adl",
        ":action-costs",
    }
)

#: Requirement flags PDDL defines that the planner refuses.
UNSUPPORTED_REQUIREMENTS = frozenset(
    {
        ":numeric-fluents",
        ":fluents",
        ":object-fluents",
        ":durative-actions",
        ":duration-inequalities",
        ":continuous-effects",
        ":derived-predicates",
        ":timed-initial-literals",
        ":preferences",
        ":constraints",
        ":time",
        ":domain-axioms",
        ":safety-constraints",
        ":expression-evaluation",
        ":open-world",
        ":true-negation",
        ":ucpop",
    }
)

#: How deep formulas and effects may nest (``(and (or (not ...)))``, an atom counts too): far
#: deeper than any real domain, and shallow enough that the recursive passes over a formula stay
#: well inside Python's recursion limit of 1000 frames (printing one, ``Formula.__str__``, takes
#: about 4 frames a level), whatever the depth of the caller. Deeper is a :class:`ParseError`.
MAX_NESTING = 100

_NUMERIC_HEADS = frozenset({"<", ">", "<=", ">=", "+", "-", "*", "/"})
_NUMERIC_EFFECTS = frozenset({"decrease", "assign", "scale-up", "scale-down"})
_QUANTIFIERS = ("exists", "forall")


def _symbol_name(node: SNode) -> str:
    return f"'{node}'" if isinstance(node, str) else "a list"


class PddlBuilder:
    """Turns S-expressions into model values, checking names against what is declared.

    Shared by the PDDL and the YAML readers (the YAML reader builds the same S-expressions, with
    offsets into the YAML text, for its formulas and effects).
    """

    def __init__(self, source: Source) -> None:
        self.source = source
        self.types: dict[str, str | None] = {OBJECT: None}
        self.predicates: dict[str, PredicateDef] = {}
        self.functions: dict[str, FunctionDef] = {}
        self.objects: dict[str, tuple[str, ...]] = {}
        self.requirements: list[str] = []
        self._fits: dict[tuple[str, tuple[str, ...]], bool] = {}
        self._depth = 0  # how deep parse_formula and parse_effect are nested now

    # -- places and errors ---------------------------------------------------------------------

    def where(self, offset: int) -> SourceLocation:
        """The location of a character offset of the source."""
        return self.source.location(offset)

    def expect_list(self, node: SNode, offset: int, what: str) -> SList:
        """``node`` as a list, or a :class:`ParseError` saying ``what`` was expected."""
        if not isinstance(node, SList):
            raise ParseError(what, found=_symbol_name(node), where=self.where(offset))
        return node

    def expect_symbol(self, node: SNode, offset: int, what: str) -> str:
        """``node`` as a symbol, or a :class:`ParseError` saying ``what`` was expected."""
        if not isinstance(node, str):
            raise ParseError(what, found="a list", where=self.where(offset))
        return node

    def expect_name(self, node: SNode, offset: int, what: str) -> str:
        """A symbol that is a plain name (not a variable, keyword or number)."""
        name = self.expect_symbol(node, offset, what)
        if name.startswith(("?", ":")) or name == "-" or not name[0].isalpha():
            raise ParseError(what, found=f"'{name}'", where=self.where(offset))
        return name

    # -- declarations --------------------------------------------------------------------------

    def parse_requirements(self, node: SList) -> tuple[str, ...]:
        """``(:requirements :flag ...)``; an unsupported flag is refused by name."""
        flags: list[str] = []
        for index in range(1, len(node)):
            flag = self.expect_symbol(node[index], node.offsets[index], "a requirement flag")
            if flag in UNSUPPORTED_REQUIREMENTS:
                raise UnsupportedFeatureError(flag, where=self.where(node.offsets[index]))
            if flag not in SUPPORTED_REQUIREMENTS:
                raise ParseError(
                    "a PDDL requirement flag such as ':strips' or ':typing'",
                    found=f"'{flag}'",
                    where=self.where(node.offsets[index]),
                )
            flags.append(flag)
        self.requirements.extend(flags)
        return tuple(flags)

    def parse_type_spec(self, node: SNode, offset: int) -> tuple[str, ...]:
        """A type after ``-``: a name or ``(either t1 t2 ...)``; each must be declared."""
        if isinstance(node, SList):
            if not node or node[0] != "either" or len(node) < 2:
                raise ParseError(
                    "a type name or (either TYPE ...)", found="a list", where=self.where(offset)
                )
            names = tuple(
                self.expect_name(node[i], node.offsets[i], "a type name")
                for i in range(1, len(node))
            )
            offsets = node.offsets[1:]
        else:
            names = (self.expect_name(node, offset, "a type name"),)
            offsets = [offset]
        for name, name_offset in zip(names, offsets, strict=True):
            if name not in self.types:
                raise ModelError(f"undeclared type '{name}'", where=self.where(name_offset))
        return names

    def parse_typed_list(
        self,
        node: SList,
        start: int,
        *,
        variables: bool,
        what: str,
        check_types: bool = True,
    ) -> list[tuple[str, tuple[str, ...], int]]:
        """``a b - t c`` from ``node[start:]``: (name, types, offset) for each name.

        ``variables`` asks for ``?x`` names; ``check_types=False`` leaves the type names
        unchecked (for the ``:types`` section, where a parent may be declared implicitly).
        """
        result: list[tuple[str, tuple[str, ...], int]] = []
        pending: list[tuple[str, int]] = []
        index = start
        while index < len(node):
            item, offset = node[index], node.offsets[index]
            if item == "-":
                if not pending:
                    raise ParseError(f"{what} before '-'", found="'-'", where=self.where(offset))
                if index + 1 >= len(node):
                    raise ParseError(
                        "a type after '-'", found="')'", where=self.where(node.end - 1)
                    )
                type_node, type_offset = node[index + 1], node.offsets[index + 1]
                if check_types:
                    types = self.parse_type_spec(type_node, type_offset)
                else:
                    types = (self.expect_name(type_node, type_offset, "a type name"),)
                result.extend((name, types, name_offset) for name, name_offset in pending)
                pending = []
                index += 2
                continue
            name = self.expect_symbol(item, offset, what)
            if variables and not is_variable(name):
                raise ParseError(
                    f"{what} (a name starting with '?')",
                    found=f"'{name}'",
                    where=self.where(offset),
                )
            if not variables:
                name = self.expect_name(item, offset, what)
            pending.append((name, offset))
            index += 1
        result.extend((name, (OBJECT,), offset) for name, offset in pending)
        return result

    def parse_types(self, node: SList) -> tuple[TypedName, ...]:
        """``(:types a b - c d)``; a parent used before its declaration is declared implicitly."""
        declared: list[TypedName] = []
        seen: dict[str, int] = {}
        parents_used: list[tuple[str, int]] = []
        for name, types, offset in self.parse_typed_list(
            node, 1, variables=False, what="a type name", check_types=False
        ):
            if len(types) != 1:
                raise ModelError(f"type '{name}' has an 'either' parent", where=self.where(offset))
            if name in seen:
                # Declaring a type again is accepted when one of the two parents is plain
                # object (IPC files do this, e.g. Storage): the more specific parent wins.
                index = next((i for i, t in enumerate(declared) if t.name == name), None)
                previous = declared[index].types[0] if index is not None else OBJECT
                if previous != OBJECT and types[0] != OBJECT and previous != types[0]:
                    raise ModelError(
                        f"type '{name}' declared twice, under '{previous}' and '{types[0]}'",
                        where=self.where(offset),
                    )
                if index is not None and types[0] != OBJECT:
                    declared[index] = TypedName(name, types)
                    parents_used.append((types[0], offset))
                continue
            seen[name] = offset
            parents_used.append((types[0], offset))
            if name == OBJECT:
                continue
            declared.append(TypedName(name, types))
        for parent, _offset in parents_used:
            if parent not in seen and parent != OBJECT:
                seen[parent] = _offset
                declared.append(TypedName(parent, (OBJECT,)))
        for typed in declared:
            self.types[typed.name] = typed.types[0]
        self._check_type_cycles(declared, node)
        return tuple(declared)

    def _check_type_cycles(self, declared: list[TypedName], node: SList) -> None:
        for typed in declared:
            seen = {typed.name}
            parent = self.types.get(typed.name)
            while parent is not None:
                if parent in seen:
                    raise ModelError(
                        f"the type hierarchy has a cycle through '{typed.name}'",
                        where=self.where(node.start),
                    )
                seen.add(parent)
                parent = self.types.get(parent)

    def declare_objects(
        self, items: list[tuple[str, tuple[str, ...], int]], what: str
    ) -> tuple[TypedName, ...]:
        """Record constants or objects; a name declared twice with another type is an error."""
        declared: list[TypedName] = []
        for name, types, offset in items:
            if name in self.objects:
                if self.objects[name] != types:
                    raise ModelError(
                        f"{what} '{name}' declared twice with different types",
                        where=self.where(offset),
                    )
                continue
            self.objects[name] = types
            declared.append(TypedName(name, types))
        return tuple(declared)

    def parse_predicates(self, node: SList) -> tuple[PredicateDef, ...]:
        """``(:predicates (p ?x - t ...) ...)``."""
        result: list[PredicateDef] = []
        for index in range(1, len(node)):
            item = self.expect_list(node[index], node.offsets[index], "a predicate (NAME ?x ...)")
            if not item:
                raise ParseError("a predicate name", found="'()'", where=self.where(item.start))
            name = self.expect_name(item[0], item.offsets[0], "a predicate name")
            if name == EQUALITY or name in self.predicates:
                raise ModelError(
                    f"predicate '{name}' declared twice or reserved",
                    where=self.where(item.offsets[0]),
                )
            parameters = tuple(
                TypedName(var, types)
                for var, types, _ in self.parse_typed_list(
                    item, 1, variables=True, what="a parameter variable"
                )
            )
            definition = PredicateDef(name, parameters)
            self.predicates[name] = definition
            result.append(definition)
        return tuple(result)

    def parse_functions(self, node: SList) -> tuple[FunctionDef, ...]:
        """``(:functions (total-cost) - number (f ?x) ...)``: only for action costs."""
        result: list[FunctionDef] = []
        index = 1
        while index < len(node):
            item, offset = node[index], node.offsets[index]
            if item == "-":
                type_name = node[index + 1] if index + 1 < len(node) else None
                if type_name != "number":
                    raise UnsupportedFeatureError(":object-fluents", where=self.where(offset))
                index += 2
                continue
            item = self.expect_list(item, offset, "a function (NAME ?x ...)")
            if not item:
                raise ParseError("a function name", found="'()'", where=self.where(item.start))
            name = self.expect_name(item[0], item.offsets[0], "a function name")
            if name in self.functions:
                raise ModelError(
                    f"function '{name}' declared twice", where=self.where(item.offsets[0])
                )
            parameters = tuple(
                TypedName(var, types)
                for var, types, _ in self.parse_typed_list(
                    item, 1, variables=True, what="a parameter variable"
                )
            )
            definition = FunctionDef(name, parameters)
            self.functions[name] = definition
            result.append(definition)
            index += 1
        return tuple(result)

    # -- terms, atoms, formulas ----------------------------------------------------------------

    def is_subtype(self, sub: str, sup: str) -> bool:
        """True when type ``sub`` is ``sup`` or below it."""
        current: str | None = sub
        while current is not None:
            if current == sup:
                return True
            current = self.types.get(current)
        return False

    def parse_term(
        self, node: SNode, offset: int, scope: dict[str, tuple[str, ...]]
    ) -> tuple[str, tuple[str, ...]]:
        """A variable in scope or a declared object; returns the term and its types."""
        term = self.expect_symbol(node, offset, "a term (a variable or an object name)")
        if is_variable(term):
            if term not in scope:
                raise ModelError(
                    f"variable '{term}' is not a parameter here", where=self.where(offset)
                )
            return term, scope[term]
        if term not in self.objects:
            raise ModelError(f"undeclared object or constant '{term}'", where=self.where(offset))
        return term, self.objects[term]

    def parse_atom(self, node: SList, scope: dict[str, tuple[str, ...]]) -> Atom:
        """``(p t1 ...)`` with ``p`` declared and the right number of terms."""
        head = node[0]
        definition = self.predicates.get(head) if isinstance(head, str) else None
        if definition is None:
            if head == EQUALITY:
                return self._parse_equality(node, scope)
            name = self.expect_name(head, node.offsets[0], "a predicate name")
            raise ModelError(f"undeclared predicate '{name}'", where=self.where(node.offsets[0]))
        parameters = definition.parameters
        if len(node) - 1 != len(parameters):
            raise ModelError(
                f"predicate '{head}' takes {len(parameters)} argument(s), given {len(node) - 1}",
                where=self.where(node.start),
            )
        args = node[1:]
        for index, term in enumerate(args):
            if isinstance(term, str) and term[0] == "?":
                if term not in scope:
                    self.parse_term(term, node.offsets[index + 1], scope)  # raises
                continue
            term, term_types = self.parse_term(term, node.offsets[index + 1], scope)
            wanted = parameters[index].types
            key = (term, wanted)
            fits = self._fits.get(key)
            if fits is None:
                fits = self._fits[key] = any(
                    self.is_subtype(t, w) for t in term_types for w in wanted
                )
            if not fits:
                raise ModelError(
                    f"object '{term}' of type {'/'.join(term_types)} cannot be argument "
                    f"{index + 1} of '{head}', which wants {'/'.join(wanted)}",
                    where=self.where(node.offsets[index + 1]),
                )
        return Atom(head, tuple(args))

    def _parse_equality(self, node: SList, scope: dict[str, tuple[str, ...]]) -> Atom:
        if len(node) != 3:
            raise ParseError("two terms after '='", where=self.where(node.start))
        left, _ = self.parse_term(node[1], node.offsets[1], scope)
        right, _ = self.parse_term(node[2], node.offsets[2], scope)
        return Atom(EQUALITY, (left, right))

    def parse_variables(
        self, node: SNode, offset: int, scope: dict[str, tuple[str, ...]]
    ) -> tuple[tuple[TypedName, ...], dict[str, tuple[str, ...]]]:
        """A quantifier's ``(?x - t ...)``; returns the variables and the extended scope."""
        var_list = self.expect_list(node, offset, "a list of variables (?x - TYPE ...)")
        items = self.parse_typed_list(var_list, 0, variables=True, what="a variable")
        inner = dict(scope)
        variables: list[TypedName] = []
        for var, types, _ in items:
            inner[var] = types
            variables.append(TypedName(var, types))
        return tuple(variables), inner

    def _enter(self, offset: int, what: str) -> None:
        """Count one more level of nesting; a :class:`ParseError` at ``offset`` past
        :data:`MAX_NESTING` (the parsers recurse, and Python's stack is not deep)."""
        if self._depth >= MAX_NESTING:
            raise ParseError(
                f"{what} nested at most {MAX_NESTING} deep",
                found="a deeper one",
                where=self.where(offset),
            )
        self._depth += 1

    def parse_formula(self, node: SNode, offset: int, scope: dict[str, tuple[str, ...]]) -> Formula:
        """A goal description: atoms, ``and or not imply exists forall =``; nested at most
        :data:`MAX_NESTING` deep."""
        self._enter(offset, "formulas")
        try:
            return self._parse_formula(node, offset, scope)
        finally:
            self._depth -= 1

    def _parse_formula(
        self, node: SNode, offset: int, scope: dict[str, tuple[str, ...]]
    ) -> Formula:
        formula_list = self.expect_list(node, offset, "a formula in parentheses")
        if not formula_list:
            return And(())
        head = formula_list[0]
        if not isinstance(head, str):
            raise ParseError(
                "a predicate name or a connective",
                found="a list",
                where=self.where(formula_list.offsets[0]),
            )
        n = len(formula_list)
        if head in ("and", "or"):
            parts = []
            for i in range(1, n):  # a loop, not a generator: one stack frame less per level
                parts.append(self.parse_formula(formula_list[i], formula_list.offsets[i], scope))
            return And(tuple(parts)) if head == "and" else Or(tuple(parts))
        if head == "not":
            if n != 2:
                raise ParseError(
                    "exactly one formula after 'not'", where=self.where(formula_list.start)
                )
            return Not(self.parse_formula(formula_list[1], formula_list.offsets[1], scope))
        if head == "imply":
            if n != 3:
                raise ParseError("two formulas after 'imply'", where=self.where(formula_list.start))
            return Imply(
                self.parse_formula(formula_list[1], formula_list.offsets[1], scope),
                self.parse_formula(formula_list[2], formula_list.offsets[2], scope),
            )
        if head in _QUANTIFIERS:
            if n != 3:
                raise ParseError(
                    f"a variable list and one formula after '{head}'",
                    where=self.where(formula_list.start),
                )
            variables, inner = self.parse_variables(formula_list[1], formula_list.offsets[1], scope)
            body = self.parse_formula(formula_list[2], formula_list.offsets[2], inner)
            return Exists(variables, body) if head == "exists" else Forall(variables, body)
        if head in _NUMERIC_HEADS:
            raise UnsupportedFeatureError(
                ":numeric-fluents (comparison '" + head + "')", where=self.where(formula_list.start)
            )
        if head == "preference":
            raise UnsupportedFeatureError(":preferences", where=self.where(formula_list.start))
        return self.parse_atom(formula_list, scope)

    # -- effects -------------------------------------------------------------------------------

    def parse_effect(
        self, node: SNode, offset: int, scope: dict[str, tuple[str, ...]]
    ) -> tuple[EffectItem, ...]:
        """An effect: atoms, ``(not atom)``, ``and``, ``when``, ``forall``, ``increase``;
        nested at most :data:`MAX_NESTING` deep."""
        self._enter(offset, "effects")
        try:
            return self._parse_effect(node, offset, scope)
        finally:
            self._depth -= 1

    def _parse_effect(
        self, node: SNode, offset: int, scope: dict[str, tuple[str, ...]]
    ) -> tuple[EffectItem, ...]:
        effect = self.expect_list(node, offset, "an effect in parentheses")
        if not effect:
            return ()
        head = effect[0]
        if not isinstance(head, str):
            raise ParseError(
                "a predicate name or an effect keyword",
                found="a list",
                where=self.where(effect.offsets[0]),
            )
        n = len(effect)
        if head == "and":
            items: list[EffectItem] = []
            for i in range(1, n):
                items.extend(self.parse_effect(effect[i], effect.offsets[i], scope))
            return tuple(items)
        if head == "not":
            if n != 2:
                raise ParseError("exactly one atom after 'not'", where=self.where(effect.start))
            inner = self.expect_list(effect[1], effect.offsets[1], "an atom after 'not'")
            if not inner or inner[0] in ("and", "or", "not", "when", "forall", "exists"):
                raise ParseError(
                    "an atom after 'not' in an effect",
                    found=f"'{inner[0]}'" if inner else "'()'",
                    where=self.where(inner.start),
                )
            return (EffectLiteral(self._effect_atom(inner, scope), False),)
        if head == "when":
            if n != 3:
                raise ParseError(
                    "a condition and an effect after 'when'", where=self.where(effect.start)
                )
            condition = self.parse_formula(effect[1], effect.offsets[1], scope)
            return (When(condition, self.parse_effect(effect[2], effect.offsets[2], scope)),)
        if head == "forall":
            if n != 3:
                raise ParseError(
                    "a variable list and an effect after 'forall'", where=self.where(effect.start)
                )
            variables, inner_scope = self.parse_variables(effect[1], effect.offsets[1], scope)
            inner_effects = self.parse_effect(effect[2], effect.offsets[2], inner_scope)
            return (ForallEffect(variables, inner_effects),)
        if head == "increase":
            return (self._parse_increase(effect, scope),)
        if head in _NUMERIC_EFFECTS:
            raise UnsupportedFeatureError(
                f":numeric-fluents ('{head}' effect)", where=self.where(effect.start)
            )
        return (EffectLiteral(self._effect_atom(effect, scope), True),)

    def _effect_atom(self, node: SList, scope: dict[str, tuple[str, ...]]) -> Atom:
        atom = self.parse_atom(node, scope)
        if atom.predicate == EQUALITY:
            raise ModelError("an effect cannot change equality", where=self.where(node.start))
        return atom

    def _parse_increase(self, node: SList, scope: dict[str, tuple[str, ...]]) -> IncreaseCost:
        if len(node) != 3:
            raise ParseError("(increase (total-cost) AMOUNT)", where=self.where(node.start))
        target = node[1]
        if not (isinstance(target, SList) and len(target) == 1 and target[0] == TOTAL_COST):
            raise UnsupportedFeatureError(
                ":numeric-fluents (only (increase (total-cost) ...) is supported)",
                where=self.where(node.offsets[1]),
            )
        amount_node, amount_offset = node[2], node.offsets[2]
        if isinstance(amount_node, str):
            value = self.parse_number(amount_node, amount_offset)
            if value < 0:
                raise ModelError(
                    "an action cost must not be negative", where=self.where(amount_offset)
                )
            return IncreaseCost(value)
        if not amount_node:
            raise ParseError(
                "a number or a function term", found="'()'", where=self.where(amount_offset)
            )
        name = self.expect_name(amount_node[0], amount_node.offsets[0], "a function name")
        definition = self.functions.get(name)
        if definition is None or name == TOTAL_COST:
            if name in _NUMERIC_HEADS:
                raise UnsupportedFeatureError(
                    ":numeric-fluents (arithmetic in a cost)", where=self.where(amount_offset)
                )
            raise ModelError(f"undeclared function '{name}'", where=self.where(amount_offset))
        if len(amount_node) - 1 != len(definition.parameters):
            raise ModelError(
                f"function '{name}' takes {len(definition.parameters)} argument(s)",
                where=self.where(amount_offset),
            )
        args = tuple(
            self.parse_term(amount_node[i], amount_node.offsets[i], scope)[0]
            for i in range(1, len(amount_node))
        )
        return IncreaseCost(FunctionTerm(name, args))

    def parse_number(self, text: str, offset: int) -> float:
        """A finite number."""
        try:
            value = float(text)
        except ValueError:
            raise ParseError("a number", found=f"'{text}'", where=self.where(offset)) from None
        if not math.isfinite(value):
            raise ParseError("a finite number", found=f"'{text}'", where=self.where(offset))
        return value

    # -- actions -------------------------------------------------------------------------------

    def parse_action(self, node: SList) -> ActionSchema:
        """``(:action NAME :parameters (...) :precondition F :effect E)``."""
        if len(node) < 2:
            raise ParseError("an action name after ':action'", where=self.where(node.start))
        name = self.expect_name(node[1], node.offsets[1], "an action name")
        parts: dict[str, tuple[SNode, int]] = {}
        index = 2
        keys = (":parameters", ":precondition", ":effect")
        while index < len(node):
            key = node[index]
            if key not in keys:
                raise ParseError(
                    "one of ':parameters', ':precondition', ':effect'",
                    found=_symbol_name(key) if isinstance(key, SList) else f"'{key}'",
                    where=self.where(node.offsets[index]),
                )
            assert isinstance(key, str)
            if key in parts:
                raise ParseError(f"'{key}' only once", where=self.where(node.offsets[index]))
            if index + 1 >= len(node):
                raise ParseError(
                    f"a value after '{key}'", found="')'", where=self.where(node.end - 1)
                )
            parts[key] = (node[index + 1], node.offsets[index + 1])
            index += 2
        scope: dict[str, tuple[str, ...]] = {}
        parameters: list[TypedName] = []
        if ":parameters" in parts:
            params_node, params_offset = parts[":parameters"]
            params = self.expect_list(
                params_node, params_offset, "a parameter list (?x - TYPE ...)"
            )
            for var, types, offset in self.parse_typed_list(
                params, 0, variables=True, what="a parameter variable"
            ):
                if var in scope:
                    raise ModelError(f"parameter '{var}' appears twice", where=self.where(offset))
                scope[var] = types
                parameters.append(TypedName(var, types))
        precondition: Formula = And(())
        if ":precondition" in parts:
            precondition = self.parse_formula(*parts[":precondition"], scope)
        effects: tuple[EffectItem, ...] = ()
        if ":effect" in parts:
            effects = self.parse_effect(*parts[":effect"], scope)
        if sum(isinstance(item, IncreaseCost) for item in effects) > 1:
            raise ModelError(
                f"action '{name}' increases total-cost more than once", where=self.where(node.start)
            )
        return ActionSchema(name, tuple(parameters), precondition, effects)


# -- domains ---------------------------------------------------------------------------------

_DOMAIN_SECTIONS = (
    ":requirements",
    ":types",
    ":constants",
    ":predicates",
    ":functions",
    ":action",
)
_UNSUPPORTED_SECTIONS = {
    ":durative-action": ":durative-actions",
    ":derived": ":derived-predicates",
    ":constraints": ":constraints",
    ":process": ":time (PDDL+ processes)",
    ":event": ":time (PDDL+ events)",
}


def _define_header(builder: PddlBuilder, exprs: SList, kind: str) -> tuple[SList, str]:
    source = builder.source
    if not exprs:
        raise ParseError(
            f"(define ({kind} NAME) ...)", found="an empty file", where=source.location(0)
        )
    top = builder.expect_list(exprs[0], exprs.offsets[0], f"(define ({kind} NAME) ...)")
    if len(exprs) > 1:
        raise ParseError(
            "end of file after the definition",
            found=_symbol_name(exprs[1]),
            where=source.location(exprs.offsets[1]),
        )
    if not top or top[0] != "define":
        raise ParseError(
            "'define'",
            found=_symbol_name(top[0]) if top else "'()'",
            where=source.location(top.offsets[0] if top else top.start),
        )
    if len(top) < 2:
        raise ParseError(f"({kind} NAME) after 'define'", where=source.location(top.start))
    header = builder.expect_list(top[1], top.offsets[1], f"({kind} NAME)")
    if len(header) != 2 or header[0] != kind:
        found = "'domain'" if kind == "problem" and header and header[0] == "domain" else None
        if found is not None:
            raise ParseError(
                "a problem file (define (problem NAME) ...)",
                found="a domain file",
                where=source.location(header.start),
            )
        if kind == "domain" and header and header[0] == "problem":
            raise ParseError(
                "a domain file (define (domain NAME) ...)",
                found="a problem file",
                where=source.location(header.start),
            )
        raise ParseError(f"({kind} NAME)", where=source.location(header.start))
    name = builder.expect_name(header[1], header.offsets[1], f"a {kind} name")
    return top, name


def _source(text: str, file: str | None) -> Source:
    """The source of a PDDL text, without the UTF-8 byte-order mark some editors put first (so
    columns on line 1 count as the editor shows them)."""
    return Source(text.removeprefix("\ufeff"), file)


def parse_domain(text: str, *, file: str | None = None) -> Domain:
    """Parse a PDDL domain from ``text`` (``file`` names it in error messages)."""
    source = _source(text, file)
    builder = PddlBuilder(source)
    top, name = _define_header(builder, read_sexprs(source), "domain")
    requirements: tuple[str, ...] = ()
    types: tuple[TypedName, ...] = ()
    constants: tuple[TypedName, ...] = ()
    predicates: tuple[PredicateDef, ...] = ()
    functions: tuple[FunctionDef, ...] = ()
    action_nodes: list[SList] = []
    seen: set[str] = set()
    for index in range(2, len(top)):
        section = builder.expect_list(top[index], top.offsets[index], "a domain section")
        key = section[0] if section else None
        if isinstance(key, str) and key in _UNSUPPORTED_SECTIONS:
            raise UnsupportedFeatureError(
                _UNSUPPORTED_SECTIONS[key], where=source.location(section.start)
            )
        if key not in _DOMAIN_SECTIONS:
            raise ParseError(
                "a domain section (" + ", ".join(_DOMAIN_SECTIONS) + ")",
                found=_symbol_name(key) if key is not None else "'()'",
                where=source.location(section.start),
            )
        assert isinstance(key, str)
        if key != ":action":
            if key in seen:
                raise ParseError(f"'{key}' only once", where=source.location(section.start))
            seen.add(key)
            if action_nodes:
                raise ParseError(
                    "actions after all declarations",
                    found=f"'{key}'",
                    where=source.location(section.start),
                )
        if key == ":requirements":
            requirements = builder.parse_requirements(section)
        elif key == ":types":
            types = builder.parse_types(section)
        elif key == ":constants":
            items = builder.parse_typed_list(section, 1, variables=False, what="a constant name")
            constants = builder.declare_objects(items, "constant")
        elif key == ":predicates":
            predicates = builder.parse_predicates(section)
        elif key == ":functions":
            functions = builder.parse_functions(section)
        else:
            action_nodes.append(section)
    actions: list[ActionSchema] = []
    names: set[str] = set()
    for node in action_nodes:
        action = builder.parse_action(node)
        if action.name in names:
            raise ModelError(
                f"action '{action.name}' defined twice", where=source.location(node.start)
            )
        names.add(action.name)
        actions.append(action)
    return Domain(name, requirements, types, constants, predicates, functions, tuple(actions))


def domain_builder(domain: Domain, source: Source) -> PddlBuilder:
    """A builder that knows the declarations of ``domain`` (to read a problem against it)."""
    builder = PddlBuilder(source)
    for typed in domain.types:
        builder.types[typed.name] = typed.types[0]
    for constant in domain.constants:
        builder.objects[constant.name] = constant.types
    for predicate in domain.predicates:
        builder.predicates[predicate.name] = predicate
    for function in domain.functions:
        builder.functions[function.name] = function
    return builder


# -- problems --------------------------------------------------------------------------------

_PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")


def parse_problem(text: str, domain: Domain, *, file: str | None = None) -> Problem:
    """Parse a PDDL problem of ``domain`` from ``text`` (``file`` names it in errors)."""
    source = _source(text, file)
    builder = domain_builder(domain, source)
    top, name = _define_header(builder, read_sexprs(source), "problem")
    domain_name = domain.name
    requirements: tuple[str, ...] = ()
    objects: tuple[TypedName, ...] = ()
    init: list[Atom] = []
    numeric: list[tuple[FunctionTerm, float]] = []
    goal: Formula | None = None
    metric: str | None = None
    seen: set[str] = set()
    init_node: SList | None = None
    goal_node: tuple[SNode, int] | None = None
    for index in range(2, len(top)):
        section = builder.expect_list(top[index], top.offsets[index], "a problem section")
        key = section[0] if section else None
        if key == ":constraints":
            raise UnsupportedFeatureError(":constraints", where=source.location(section.start))
        if key not in _PROBLEM_SECTIONS:
            raise ParseError(
                "a problem section (" + ", ".join(_PROBLEM_SECTIONS) + ")",
                found=_symbol_name(key) if key is not None else "'()'",
                where=source.location(section.start),
            )
        assert isinstance(key, str)
        if key in seen:
            raise ParseError(f"'{key}' only once", where=source.location(section.start))
        seen.add(key)
        if key == ":domain":
            if len(section) != 2:
                raise ParseError("(:domain NAME)", where=source.location(section.start))
            domain_name = builder.expect_name(section[1], section.offsets[1], "a domain name")
        elif key == ":requirements":
            requirements = builder.parse_requirements(section)
        elif key == ":objects":
            items = builder.parse_typed_list(section, 1, variables=False, what="an object name")
            objects = builder.declare_objects(items, "object")
        elif key == ":init":
            init_node = section
        elif key == ":goal":
            if len(section) != 2:
                raise ParseError("(:goal FORMULA)", where=source.location(section.start))
            goal_node = (section[1], section.offsets[1])
        else:
            metric = _parse_metric(builder, section)
    if init_node is not None:
        _parse_init(builder, init_node, init, numeric)
    if goal_node is None:
        raise ParseError("a (:goal ...) section", found="none", where=source.location(top.end - 1))
    goal = builder.parse_formula(goal_node[0], goal_node[1], {})
    return Problem(
        name, domain_name, objects, tuple(init), goal, tuple(numeric), metric, requirements
    )


def _parse_init(
    builder: PddlBuilder,
    node: SList,
    init: list[Atom],
    numeric: list[tuple[FunctionTerm, float]],
) -> None:
    seen: set[Atom] = set()
    for index in range(1, len(node)):
        item = builder.expect_list(node[index], node.offsets[index], "an atom of the initial state")
        if not item:
            raise ParseError("an atom", found="'()'", where=builder.where(item.start))
        head = item[0]
        if head == "=":
            numeric.append(_parse_function_value(builder, item))
            continue
        if head == "at" and "at" not in builder.predicates:
            raise UnsupportedFeatureError(
                ":timed-initial-literals", where=builder.where(item.start)
            )
        if head == "not":
            # Closed world: a negative literal in the initial state says nothing new.
            if len(item) != 2:
                raise ParseError("(not ATOM)", where=builder.where(item.start))
            inner = builder.expect_list(item[1], item.offsets[1], "an atom after 'not'")
            if not inner:
                raise ParseError("an atom", found="'()'", where=builder.where(inner.start))
            builder.parse_atom(inner, {})
            continue
        if not isinstance(head, str) or head in ("and", "or", "forall", "exists", "when"):
            raise ParseError(
                "a ground atom of the initial state",
                found=_symbol_name(head),
                where=builder.where(item.start),
            )
        atom = builder.parse_atom(item, {})
        if atom.predicate == EQUALITY:
            raise ModelError(
                "equality is not a fact of the initial state", where=builder.where(item.start)
            )
        if atom not in seen:
            seen.add(atom)
            init.append(atom)


def _parse_function_value(builder: PddlBuilder, item: SList) -> tuple[FunctionTerm, float]:
    if len(item) != 3:
        raise ParseError("(= (FUNCTION ARGS) NUMBER)", where=builder.where(item.start))
    term = builder.expect_list(item[1], item.offsets[1], "a function term (FUNCTION ARGS)")
    if not term:
        raise ParseError("a function name", found="'()'", where=builder.where(term.start))
    name = builder.expect_name(term[0], term.offsets[0], "a function name")
    definition = builder.functions.get(name)
    if definition is None:
        raise ModelError(f"undeclared function '{name}'", where=builder.where(term.offsets[0]))
    if len(term) - 1 != len(definition.parameters):
        raise ModelError(
            f"function '{name}' takes {len(definition.parameters)} argument(s)",
            where=builder.where(term.start),
        )
    args = tuple(builder.parse_term(term[i], term.offsets[i], {})[0] for i in range(1, len(term)))
    value_node = builder.expect_symbol(item[2], item.offsets[2], "a number")
    value = builder.parse_number(value_node, item.offsets[2])
    if name != TOTAL_COST and value < 0:
        raise ModelError(
            "an action cost must not be negative", where=builder.where(item.offsets[2])
        )
    return FunctionTerm(name, args), value


def _parse_metric(builder: PddlBuilder, node: SList) -> str:
    if len(node) != 3:
        raise ParseError("(:metric minimize (total-cost))", where=builder.where(node.start))
    direction = builder.expect_symbol(node[1], node.offsets[1], "'minimize'")
    if direction == "maximize":
        raise UnsupportedFeatureError(
            ":numeric-fluents (maximize metric)", where=builder.where(node.offsets[1])
        )
    if direction != "minimize":
        raise ParseError("'minimize'", found=f"'{direction}'", where=builder.where(node.offsets[1]))
    expression = node[2]
    if not (isinstance(expression, SList) and len(expression) == 1 and expression[0] == TOTAL_COST):
        raise UnsupportedFeatureError(
            ":numeric-fluents (a metric other than (total-cost))",
            where=builder.where(node.offsets[2]),
        )
    return TOTAL_COST


def read_domain_file(path: str | Path) -> Domain:
    """Parse the PDDL domain file at ``path``."""
    path = Path(path)
    return parse_domain(_read_text(path), file=str(path))


def read_problem_file(path: str | Path, domain: Domain) -> Problem:
    """Parse the PDDL problem file at ``path`` against ``domain``."""
    path = Path(path)
    return parse_problem(_read_text(path), domain, file=str(path))


def _read_text(path: Path) -> str:
    from symbolic.errors import SymbolicInputError

    try:
        return path.read_text(encoding="utf-8")
    except OSError as error:
        raise SymbolicInputError(f"cannot read {path}: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise SymbolicInputError(f"{path} is not UTF-8 text: {error}") from None


# -- writing ---------------------------------------------------------------------------------


def _typed_list(items: tuple[TypedName, ...], *, typed: bool) -> str:
    """``a b - t c - u``: consecutive names of one type share the ``- t``."""
    if not typed:
        return " ".join(item.name for item in items)
    words: list[str] = []
    for index, item in enumerate(items):
        words.append(item.name)
        last = index + 1 == len(items)
        if last or items[index + 1].types != item.types:
            kind = item.types[0] if len(item.types) == 1 else f"(either {' '.join(item.types)})"
            words.extend(("-", kind))
    return " ".join(words)


def _effects_text(effects: tuple[EffectItem, ...]) -> str:
    if len(effects) == 1:
        return str(effects[0])
    return "(and " + " ".join(map(str, effects)) + ")" if effects else "(and)"


def domain_to_pddl(domain: Domain) -> str:
    """The PDDL text of ``domain``; reading it back gives an equal :class:`Domain`."""
    typed = bool(domain.types) or ":typing" in domain.requirements
    lines = [f"(define (domain {domain.name})"]
    if domain.requirements:
        lines.append(f"  (:requirements {' '.join(domain.requirements)})")
    if domain.types:
        lines.append(f"  (:types {_typed_list(domain.types, typed=True)})")
    if domain.constants:
        lines.append(f"  (:constants {_typed_list(domain.constants, typed=typed)})")
    if domain.predicates:
        lines.append("  (:predicates")
        for predicate in domain.predicates:
            params = _typed_list(predicate.parameters, typed=typed)
            lines.append(f"    ({predicate.name}{' ' + params if params else ''})")
        lines.append("  )")
    if domain.functions:
        parts = []
        for function in domain.functions:
            params = _typed_list(function.parameters, typed=typed)
            parts.append(f"({function.name}{' ' + params if params else ''}) - number")
        lines.append(f"  (:functions {' '.join(parts)})")
    for action in domain.actions:
        lines.append(f"  (:action {action.name}")
        lines.append(f"    :parameters ({_typed_list(action.parameters, typed=typed)})")
        lines.append(f"    :precondition {action.precondition}")
        lines.append(f"    :effect {_effects_text(action.effects)})")
    lines.append(")")
    return "\n".join(lines) + "\n"


def problem_to_pddl(problem: Problem, domain: Domain | None = None) -> str:
    """The PDDL text of ``problem``; reading it back gives an equal :class:`Problem`."""
    typed = domain is None or bool(domain.types) or ":typing" in domain.requirements
    lines = [f"(define (problem {problem.name})", f"  (:domain {problem.domain_name})"]
    if problem.requirements:
        lines.append(f"  (:requirements {' '.join(problem.requirements)})")
    if problem.objects:
        lines.append(f"  (:objects {_typed_list(problem.objects, typed=typed)})")
    lines.append("  (:init")
    lines.extend(f"    {atom}" for atom in problem.init)
    for term, value in problem.numeric_init:
        number = int(value) if float(value).is_integer() else value
        lines.append(f"    (= {term} {number})")
    lines.append("  )")
    lines.append(f"  (:goal {problem.goal})")
    if problem.metric is not None:
        lines.append(f"  (:metric minimize ({problem.metric}))")
    lines.append(")")
    return "\n".join(lines) + "\n"
