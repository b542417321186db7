"""Read and write domains and problems in YAML: the same model as the PDDL files.

A domain::

    domain: blocksworld
    requirements: [strips, typing]          # with or without the leading colon
    types: {block: object}                  # type: parent
    predicates:
      "on": ['?x - block', '?y - block']     # quoted: YAML 1.1 reads a bare on as a boolean
      ontable: ['?x - block']
      clear: ['?x - block']
      holding: ['?x - block']
      handempty: []
    actions:
      pick-up:
        parameters: ['?x - block']
        precondition:                       # a list is a conjunction
          - clear ?x
          - ontable ?x
          - handempty
        effect: ['not ontable ?x', 'not clear ?x', not handempty, 'holding ?x']

(Careful: inside a flow list ``[...]`` or mapping ``{...}`` PyYAML stops an unquoted item at a
``?``, so items with variables are quoted there; block lists ``- clear ?x`` need no quotes.)

A problem::

    problem: bw-3
    domain: blocksworld
    objects: {a: block, b: block}           # or a list of "a b - block"
    init: [clear a, on a b, ontable b, handempty]
    goal: [on b a]
    costs: {"road-length x y": 3}           # values of static cost functions (optional)
    metric: total-cost                      # optional

A formula is a literal string (``on ?x ?y``, ``not clear ?x``, ``= ?x ?y``), a list (the
conjunction of its items), a one-key mapping ``{and: [...]}``, ``{or: [...]}``, ``{not: F}``,
``{imply: [A, B]}``, a quantifier ``{exists: [?y - block], holds: F}`` (``forall`` alike), or
any PDDL formula written as a string in parentheses. An effect is a literal string, a list, a
conditional effect ``{when: F, then: EFFECT}``, a universal effect ``{forall: [?y - t], do:
EFFECT}``, a cost ``{cost: 3}`` or ``{cost: (road-length ?a ?b)}``, or a PDDL effect string.

Errors name the file, line and column, as for PDDL; both formats go through the same checks.
A YAML tag (``!!python/tuple``, ``!!str``, ``!mine``) is refused there, not dropped.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from symbolic.errors import ParseError, SourceLocation, SymbolicInputError
from symbolic.model import (
    TOTAL_COST,
    ActionSchema,
    And,
    Atom,
    Domain,
    EffectItem,
    EffectLiteral,
    Formula,
    IncreaseCost,
    Not,
    Problem,
    TypedName,
)
from symbolic.pddl import PddlBuilder, domain_builder
from symbolic.sexpr import SList, Source, read_sexprs

__all__ = [
    "domain_to_yaml",
    "parse_domain_yaml",
    "parse_problem_yaml",
    "problem_to_yaml",
    "read_domain_yaml",
    "read_problem_yaml",
]

_DOMAIN_KEYS = (
    "domain",
    "requirements",
    "types",
    "constants",
    "predicates",
    "functions",
    "actions",
)
_ACTION_KEYS = ("parameters", "precondition", "effect")
_PROBLEM_KEYS = ("problem", "domain", "requirements", "objects", "init", "goal", "costs", "metric")


class _YamlReader:
    """Walks a composed YAML node tree and hands formulas to a :class:`PddlBuilder`."""

    def __init__(self, builder: PddlBuilder) -> None:
        self.builder = builder
        self.source = builder.source

    # -- nodes -----------------------------------------------------------------------------

    def offset(self, node: Node) -> int:
        """The character offset where the value of ``node`` starts."""
        index = node.start_mark.index
        if isinstance(node, ScalarNode) and node.style in ("'", '"'):
            index += 1
        return index

    def where(self, node: Node) -> SourceLocation:
        return self.source.location(node.start_mark.index)

    def mapping(self, node: Node, what: str, keys: tuple[str, ...]) -> dict[str, Node]:
        """``node`` as a mapping with keys among ``keys`` (each once); key -> value node."""
        if not isinstance(node, MappingNode):
            raise ParseError(f"a mapping for {what}", found=_kind(node), where=self.where(node))
        result: dict[str, Node] = {}
        for key_node, value_node in node.value:
            key = self.scalar(key_node, f"a key of {what}")
            if key not in keys:
                raise ParseError(
                    f"a key of {what}: one of {', '.join(keys)}",
                    found=f"'{key}'",
                    where=self.where(key_node),
                )
            if key in result:
                raise ParseError(f"'{key}' only once in {what}", where=self.where(key_node))
            result[key] = value_node
        return result

    def free_mapping(self, node: Node, what: str) -> list[tuple[str, Node, Node]]:
        """``node`` as a mapping of any keys: (key, key node, value node), keys unique."""
        if not isinstance(node, MappingNode):
            raise ParseError(f"a mapping for {what}", found=_kind(node), where=self.where(node))
        seen: set[str] = set()
        result: list[tuple[str, Node, Node]] = []
        for key_node, value_node in node.value:
            key = self.scalar(key_node, f"a name in {what}")
            if key in seen:
                raise ParseError(f"'{key}' only once in {what}", where=self.where(key_node))
            seen.add(key)
            result.append((key, key_node, value_node))
        return result

    def sequence(self, node: Node, what: str) -> list[Node]:
        if not isinstance(node, SequenceNode):
            raise ParseError(f"a list for {what}", found=_kind(node), where=self.where(node))
        return list(node.value)

    def scalar(self, node: Node, what: str) -> str:
        if not isinstance(node, ScalarNode):
            raise ParseError(what, found=_kind(node), where=self.where(node))
        return str(node.value).strip().lower()

    def tokens(self, node: Node, what: str) -> SList:
        """The S-expression items of a scalar (``"on ?x ?y"`` -> ``on ?x ?y``)."""
        if not isinstance(node, ScalarNode):
            raise ParseError(what, found=_kind(node), where=self.where(node))
        return read_sexprs(self.source, str(node.value), self.offset(node))

    # -- typed lists -----------------------------------------------------------------------

    def typed_list(self, node: Node, what: str) -> SList:
        """A typed list as S-expression items: a list of ``"a b - t"`` strings or ``{a: t}``."""
        flat = SList(node.start_mark.index)
        if isinstance(node, MappingNode):
            for _key, key_node, value_node in self.free_mapping(node, what):
                for part in (key_node, None, value_node):
                    if part is None:
                        flat.append("-")
                        flat.offsets.append(value_node.start_mark.index)
                        continue
                    items = self.tokens(part, f"a name in {what}")
                    flat.extend(items)
                    flat.offsets.extend(items.offsets)
            return flat
        if isinstance(node, ScalarNode) and not str(node.value).strip():
            return flat
        if isinstance(node, ScalarNode):
            items = self.tokens(node, what)
            flat.extend(items)
            flat.offsets.extend(items.offsets)
            return flat
        for item in self.sequence(node, what):
            items = self.tokens(item, f"an entry of {what} such as '?x - block'")
            flat.extend(items)
            flat.offsets.extend(items.offsets)
        return flat

    # -- formulas and effects --------------------------------------------------------------

    def literal(self, node: Node, what: str) -> SList:
        """A scalar formula: ``(pddl ...)`` text, or ``[not] pred args`` as an S-expression."""
        items = self.tokens(node, what)
        if len(items) == 1 and isinstance(items[0], SList):
            return items[0]
        if len(items) == 2 and items[0] == "not" and isinstance(items[1], SList):
            return self._node_list("not", items.start, [(items[1], items.offsets[1])])
        if not items or not all(isinstance(item, str) for item in items):
            raise ParseError(
                f"{what}: a literal such as 'on ?x ?y' or a formula in parentheses",
                found=f"'{node.value}'",
                where=self.where(node),
            )
        if items[0] == "not":
            inner = SList(items.offsets[1] if len(items) > 1 else items.start)
            inner.extend(items[1:])
            inner.offsets.extend(items.offsets[1:])
            negated = SList(items.start)
            negated.extend(["not", inner])
            negated.offsets.extend([items.offsets[0], inner.start])
            return negated
        atom = SList(items.start)
        atom.extend(items)
        atom.offsets.extend(items.offsets)
        return atom

    def _node_list(self, head: str, head_offset: int, parts: list[tuple[Any, int]]) -> SList:
        result = SList(head_offset)
        result.append(head)
        result.offsets.append(head_offset)
        for part, offset in parts:
            result.append(part)
            result.offsets.append(offset)
        return result

    def formula_sexpr(self, node: Node) -> SList:
        """A YAML formula as the S-expression the PDDL builder reads."""
        if isinstance(node, ScalarNode):
            return self.literal(node, "a formula")
        if isinstance(node, SequenceNode):
            return self._node_list(
                "and",
                node.start_mark.index,
                [(self.formula_sexpr(item), item.start_mark.index) for item in node.value],
            )
        if not isinstance(node, MappingNode):
            raise ParseError("a formula", found=_kind(node), where=self.where(node))
        entries = self.mapping(
            node, "a formula", ("and", "or", "not", "imply", "exists", "forall", "holds")
        )
        keys = set(entries)
        start = node.start_mark.index
        if keys in ({"and"}, {"or"}):
            (key,) = keys
            items = self.sequence(entries[key], f"'{key}'")
            return self._node_list(
                key, start, [(self.formula_sexpr(i), i.start_mark.index) for i in items]
            )
        if keys == {"not"}:
            body = entries["not"]
            return self._node_list(
                "not", start, [(self.formula_sexpr(body), body.start_mark.index)]
            )
        if keys == {"imply"}:
            items = self.sequence(entries["imply"], "'imply'")
            if len(items) != 2:
                raise ParseError("two formulas under 'imply'", where=self.where(entries["imply"]))
            return self._node_list(
                "imply", start, [(self.formula_sexpr(i), i.start_mark.index) for i in items]
            )
        for quantifier in ("exists", "forall"):
            if keys == {quantifier, "holds"}:
                variables = self.typed_list(entries[quantifier], f"the variables of '{quantifier}'")
                body = entries["holds"]
                return self._node_list(
                    quantifier,
                    start,
                    [
                        (variables, variables.start),
                        (self.formula_sexpr(body), body.start_mark.index),
                    ],
                )
        raise ParseError(
            "a formula mapping with one key of and/or/not/imply, or exists/forall with holds",
            found="keys " + ", ".join(sorted(keys)),
            where=self.where(node),
        )

    def effect_sexpr(self, node: Node) -> SList:
        """A YAML effect as the S-expression the PDDL builder reads."""
        if isinstance(node, ScalarNode):
            return self.literal(node, "an effect")
        if isinstance(node, SequenceNode):
            return self._node_list(
                "and",
                node.start_mark.index,
                [(self.effect_sexpr(item), item.start_mark.index) for item in node.value],
            )
        if not isinstance(node, MappingNode):
            raise ParseError("an effect", found=_kind(node), where=self.where(node))
        entries = self.mapping(node, "an effect", ("when", "then", "forall", "do", "cost"))
        keys = set(entries)
        start = node.start_mark.index
        if keys == {"when", "then"}:
            condition, then = entries["when"], entries["then"]
            return self._node_list(
                "when",
                start,
                [
                    (self.formula_sexpr(condition), condition.start_mark.index),
                    (self.effect_sexpr(then), then.start_mark.index),
                ],
            )
        if keys == {"forall", "do"}:
            variables = self.typed_list(entries["forall"], "the variables of 'forall'")
            body = entries["do"]
            return self._node_list(
                "forall",
                start,
                [
                    (variables, variables.start),
                    (self.effect_sexpr(body), body.start_mark.index),
                ],
            )
        if keys == {"cost"}:
            amount_node = entries["cost"]
            amount_items = self.tokens(amount_node, "a cost: a number or a function term")
            if len(amount_items) != 1:
                amount: Any = SList(amount_items.start)
                amount.extend(amount_items)
                amount.offsets.extend(amount_items.offsets)
            else:
                amount = amount_items[0]
            target = self._node_list(TOTAL_COST, start, [])
            return self._node_list(
                "increase", start, [(target, start), (amount, amount_node.start_mark.index)]
            )
        raise ParseError(
            "an effect mapping: when/then, forall/do or cost",
            found="keys " + ", ".join(sorted(keys)),
            where=self.where(node),
        )


def _kind(node: Node) -> str:
    if isinstance(node, MappingNode):
        return "a mapping"
    if isinstance(node, SequenceNode):
        return "a list"
    return f"'{node.value}'"


class _UntaggedLoader(yaml.SafeLoader):
    """A loader whose composer refuses every explicit tag (``!!python/tuple``, ``!!str``, ``!x``).

    The readers here walk the composed nodes and never construct Python objects, so a tag
    would otherwise be dropped without a word (``init: !!python/tuple [p]`` read as ``[p]``).
    The kernel's loader (a safe loader) refuses such tags too; so does this one, with the
    file, line and column of the tag.
    """

    def compose_node(self, parent: Node | None, index: int) -> Node | None:
        event = self.peek_event()
        tag = getattr(event, "tag", None)
        if tag is not None and not isinstance(event, yaml.AliasEvent):
            mark = event.start_mark
            raise _TagError(tag, mark)
        return super().compose_node(parent, index)


class _TagError(Exception):
    """An explicit tag met by :class:`_UntaggedLoader`, carried out of PyYAML's composer."""

    def __init__(self, tag: str, mark: yaml.Mark) -> None:
        super().__init__(tag)
        self.tag = tag
        self.mark = mark


def _compose(text: str, file: str | None) -> Node:
    try:
        node = yaml.compose(text, Loader=_UntaggedLoader)
    except _TagError as error:
        raise ParseError(
            "plain YAML (tags are not allowed)",
            found=f"the tag '{_short_tag(error.tag)}'",
            where=SourceLocation(file, error.mark.line + 1, error.mark.column + 1),
        ) from None
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = SourceLocation(file, mark.line + 1, mark.column + 1) if mark else None
        raise ParseError(f"valid YAML ({error.problem or error.context})", where=where) from None
    except yaml.YAMLError as error:
        raise ParseError(f"valid YAML ({error})", where=SourceLocation(file, 1, 1)) from None
    if node is None:
        raise ParseError(
            "a YAML mapping", found="an empty document", where=SourceLocation(file, 1, 1)
        )
    return node


def _short_tag(tag: str) -> str:
    """``tag:yaml.org,2002:python/tuple`` -> ``!!python/tuple`` (as it was written)."""
    prefix = "tag:yaml.org,2002:"
    return "!!" + tag[len(prefix) :] if tag.startswith(prefix) else tag


def _section(key: str, offset: int, items: SList) -> SList:
    section = SList(offset)
    section.append(key)
    section.offsets.append(offset)
    section.extend(items)
    section.offsets.extend(items.offsets)
    return section


def _requirements(reader: _YamlReader, node: Node) -> tuple[str, ...]:
    flags = SList(node.start_mark.index)
    for item in reader.sequence(node, "requirements"):
        flag = reader.scalar(item, "a requirement flag")
        flags.append(flag if flag.startswith(":") else ":" + flag)
        flags.offsets.append(item.start_mark.index)
    return reader.builder.parse_requirements(_section(":requirements", flags.start, flags))


def parse_domain_yaml(text: str, *, file: str | None = None) -> Domain:
    """Parse a YAML domain (see the module docstring for the format)."""
    root = _compose(text, file)
    builder = PddlBuilder(Source(text, file))
    reader = _YamlReader(builder)
    entries = reader.mapping(root, "a domain", _DOMAIN_KEYS)
    if "domain" not in entries:
        raise ParseError("a 'domain' key with the domain's name", where=reader.where(root))
    name_node = entries["domain"]
    name = builder.expect_name(
        reader.scalar(name_node, "a domain name"), name_node.start_mark.index, "a domain name"
    )
    requirements = (
        _requirements(reader, entries["requirements"]) if "requirements" in entries else ()
    )
    types: tuple[TypedName, ...] = ()
    if "types" in entries:
        node = entries["types"]
        types = builder.parse_types(
            _section(":types", node.start_mark.index, reader.typed_list(node, "types"))
        )
    constants: tuple[TypedName, ...] = ()
    if "constants" in entries:
        node = entries["constants"]
        items = builder.parse_typed_list(
            reader.typed_list(node, "constants"), 0, variables=False, what="a constant name"
        )
        constants = builder.declare_objects(items, "constant")
    predicates = ()
    if "predicates" in entries:
        node = entries["predicates"]
        section = SList(node.start_mark.index)
        section.append(":predicates")
        section.offsets.append(node.start_mark.index)
        for key, key_node, value_node in reader.free_mapping(node, "predicates"):
            declaration = _section(
                key,
                key_node.start_mark.index,
                reader.typed_list(value_node, f"the parameters of '{key}'"),
            )
            section.append(declaration)
            section.offsets.append(key_node.start_mark.index)
        predicates = builder.parse_predicates(section)
    functions = ()
    if "functions" in entries:
        node = entries["functions"]
        section = SList(node.start_mark.index)
        section.append(":functions")
        section.offsets.append(node.start_mark.index)
        for key, key_node, value_node in reader.free_mapping(node, "functions"):
            declaration = _section(
                key,
                key_node.start_mark.index,
                reader.typed_list(value_node, f"the parameters of '{key}'"),
            )
            section.append(declaration)
            section.offsets.append(key_node.start_mark.index)
        functions = builder.parse_functions(section)
    actions: list[ActionSchema] = []
    if "actions" in entries:
        for key, key_node, value_node in reader.free_mapping(entries["actions"], "actions"):
            actions.append(_action(reader, key, key_node, value_node))
    return Domain(name, requirements, types, constants, predicates, functions, tuple(actions))


def _action(reader: _YamlReader, name: str, key_node: Node, node: Node) -> ActionSchema:
    builder = reader.builder
    action = SList(key_node.start_mark.index)
    action.extend([":action", name])
    action.offsets.extend([key_node.start_mark.index, key_node.start_mark.index])
    if isinstance(node, ScalarNode) and not str(node.value).strip():
        return builder.parse_action(action)
    entries = reader.mapping(node, f"action '{name}'", _ACTION_KEYS)
    for key in _ACTION_KEYS:
        if key not in entries:
            continue
        value = entries[key]
        if key == "parameters":
            sexpr = reader.typed_list(value, f"the parameters of '{name}'")
        elif key == "precondition":
            sexpr = reader.formula_sexpr(value)
        else:
            sexpr = reader.effect_sexpr(value)
        action.extend([":" + key, sexpr])
        action.offsets.extend([value.start_mark.index, value.start_mark.index])
    return builder.parse_action(action)


def parse_problem_yaml(text: str, domain: Domain, *, file: str | None = None) -> Problem:
    """Parse a YAML problem of ``domain`` (see the module docstring for the format)."""
    root = _compose(text, file)
    builder = domain_builder(domain, Source(text, file))
    reader = _YamlReader(builder)
    entries = reader.mapping(root, "a problem", _PROBLEM_KEYS)
    if "problem" not in entries:
        raise ParseError("a 'problem' key with the problem's name", where=reader.where(root))
    name_node = entries["problem"]
    name = builder.expect_name(
        reader.scalar(name_node, "a problem name"), name_node.start_mark.index, "a problem name"
    )
    domain_name = domain.name
    if "domain" in entries:
        domain_name = builder.expect_name(
            reader.scalar(entries["domain"], "a domain name"),
            entries["domain"].start_mark.index,
            "a domain name",
        )
    requirements = (
        _requirements(reader, entries["requirements"]) if "requirements" in entries else ()
    )
    objects: tuple[TypedName, ...] = ()
    if "objects" in entries:
        items = builder.parse_typed_list(
            reader.typed_list(entries["objects"], "objects"),
            0,
            variables=False,
            what="an object name",
        )
        objects = builder.declare_objects(items, "object")
    init: list[Atom] = []
    if "init" in entries:
        seen: set[Atom] = set()
        for item in reader.sequence(entries["init"], "init"):
            sexpr = reader.literal(item, "a fact of the initial state")
            if sexpr and sexpr[0] == "not":
                raise ParseError(
                    "a positive fact (the initial state lists what is true)",
                    where=reader.where(item),
                )
            atom = builder.parse_atom(sexpr, {})
            if atom.predicate == "=":
                raise ParseError("a fact, not an equality", where=reader.where(item))
            if atom not in seen:
                seen.add(atom)
                init.append(atom)
    numeric = []
    if "costs" in entries:
        from symbolic.pddl import _parse_function_value

        for _key, key_node, value_node in reader.free_mapping(entries["costs"], "costs"):
            term = reader.literal(key_node, "a function term such as 'road-length a b'")
            value_items = reader.tokens(value_node, "a number")
            equation = SList(key_node.start_mark.index)
            equation.extend(["=", term, value_items[0] if value_items else ""])
            equation.offsets.extend(
                [key_node.start_mark.index, term.start, value_node.start_mark.index]
            )
            numeric.append(_parse_function_value(builder, equation))
    if "goal" not in entries:
        raise ParseError("a 'goal' key", where=reader.where(root))
    goal_node = entries["goal"]
    goal = builder.parse_formula(reader.formula_sexpr(goal_node), goal_node.start_mark.index, {})
    metric = None
    if "metric" in entries:
        metric_name = reader.scalar(entries["metric"], "a metric")
        if metric_name != TOTAL_COST:
            raise ParseError(
                "'total-cost'", found=f"'{metric_name}'", where=reader.where(entries["metric"])
            )
        metric = TOTAL_COST
    return Problem(
        name, domain_name, objects, tuple(init), goal, tuple(numeric), metric, requirements
    )


def read_domain_yaml(path: str | Path) -> Domain:
    """Parse the YAML domain file at ``path``."""
    path = Path(path)
    return parse_domain_yaml(_read_text(path), file=str(path))


def read_problem_yaml(path: str | Path, domain: Domain) -> Problem:
    """Parse the YAML problem file at ``path`` against ``domain``."""
    path = Path(path)
    return parse_problem_yaml(_read_text(path), domain, file=str(path))


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as error:
        raise SymbolicInputError(f"cannot read {path}: {error.strerror or error}") from None


# -- writing ---------------------------------------------------------------------------------


def _type_text(types: tuple[str, ...]) -> str:
    return types[0] if len(types) == 1 else f"(either {' '.join(types)})"


def _typed(items: tuple[TypedName, ...]) -> list[str]:
    return [f"{item.name} - {_type_text(item.types)}" for item in items]


def _literal_text(atom: Atom) -> str:
    return " ".join((atom.predicate, *atom.args))


def _formula_yaml(formula: Formula) -> Any:
    if isinstance(formula, Atom):
        return _literal_text(formula)
    if isinstance(formula, Not) and isinstance(formula.body, Atom):
        return "not " + _literal_text(formula.body)
    if isinstance(formula, And):
        return [_formula_yaml(part) for part in formula.parts]
    return str(formula)


def _effect_yaml(item: EffectItem) -> Any:
    if isinstance(item, EffectLiteral):
        return _literal_text(item.atom) if item.positive else "not " + _literal_text(item.atom)
    if isinstance(item, IncreaseCost):
        amount = item.amount
        if isinstance(amount, float):
            return {"cost": int(amount) if amount.is_integer() else amount}
        return {"cost": str(amount)}
    return str(item)


def _dump(data: dict[str, Any]) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def domain_to_yaml(domain: Domain) -> str:
    """The YAML text of ``domain``; reading it back gives an equal :class:`Domain`."""
    data: dict[str, Any] = {"domain": domain.name}
    if domain.requirements:
        data["requirements"] = [flag.lstrip(":") for flag in domain.requirements]
    if domain.types:
        data["types"] = {typed.name: typed.types[0] for typed in domain.types}
    if domain.constants:
        data["constants"] = {c.name: _type_text(c.types) for c in domain.constants}
    if domain.predicates:
        data["predicates"] = {p.name: _typed(p.parameters) for p in domain.predicates}
    if domain.functions:
        data["functions"] = {f.name: _typed(f.parameters) for f in domain.functions}
    actions: dict[str, Any] = {}
    for action in domain.actions:
        actions[action.name] = {
            "parameters": _typed(action.parameters),
            "precondition": _formula_yaml(action.precondition),
            "effect": [_effect_yaml(item) for item in action.effects],
        }
    if actions:
        data["actions"] = actions
    return _dump(data)


def problem_to_yaml(problem: Problem) -> str:
    """The YAML text of ``problem``; reading it back gives an equal :class:`Problem`."""
    data: dict[str, Any] = {"problem": problem.name, "domain": problem.domain_name}
    if problem.requirements:
        data["requirements"] = [flag.lstrip(":") for flag in problem.requirements]
    if problem.objects:
        data["objects"] = {o.name: _type_text(o.types) for o in problem.objects}
    data["init"] = [_literal_text(atom) for atom in problem.init]
    if problem.numeric_init:
        data["costs"] = {
            " ".join((term.name, *term.args)): int(value) if float(value).is_integer() else value
            for term, value in problem.numeric_init
        }
    data["goal"] = _formula_yaml(problem.goal)
    if problem.metric is not None:
        data["metric"] = problem.metric
    return _dump(data)
