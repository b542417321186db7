"""Reading and writing PDDL: round trips, the supported subset, and error messages."""

from __future__ import annotations

import pytest

from symbolic.errors import ModelError, ParseError, UnsupportedFeatureError
from symbolic.model import (
    And,
    Atom,
    EffectLiteral,
    Exists,
    Forall,
    ForallEffect,
    FunctionTerm,
    IncreaseCost,
    Not,
    Or,
    TypedName,
    When,
)
from symbolic.pddl import (
    MAX_NESTING,
    domain_to_pddl,
    parse_domain,
    parse_problem,
    problem_to_pddl,
    read_domain_file,
    read_problem_file,
)

from .conftest import LIGHTS_DOMAIN, LIGHTS_PROBLEM

FEATURES_DOMAIN = """
(define (domain features)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions :equality
                 :existential-preconditions :universal-preconditions :conditional-effects
                 :action-costs)
  (:types block table - thing)
  (:constants floor - table)
  (:predicates (on ?x - block ?y - (either block table)) (clear ?x - thing) (red ?x - block))
  (:functions (total-cost) - number (weight ?x - block) - number)
  (:action move
    :parameters (?x - block ?from - thing ?to - thing)
    :precondition (and (on ?x ?from) (not (= ?from ?to)) (or (clear ?to) (= ?to floor))
                       (imply (red ?x) (clear ?x))
                       (exists (?z - block) (not (on ?z ?x)))
                       (forall (?z - block) (not (on ?z ?x))))
    :effect (and (on ?x ?to) (not (on ?x ?from))
                 (when (red ?x) (clear ?from))
                 (forall (?z - block) (when (on ?z ?to) (not (clear ?z))))
                 (increase (total-cost) (weight ?x)))))
"""

FEATURES_PROBLEM = """
(define (problem two)
  (:domain features)
  (:objects a b - block)
  (:init (on a floor) (on b a) (clear b) (red b) (= (weight a) 2) (= (weight b) 1.5))
  (:goal (and (on a b) (not (on b a))))
  (:metric minimize (total-cost)))
"""


def test_features_domain_is_read_into_the_expected_model() -> None:
    """Every supported construct becomes the model value that says the same."""
    domain = parse_domain(FEATURES_DOMAIN)
    move = domain.actions[0]

    assert ("thing", "object") == (domain.types[2].name, domain.types[2].types[0])
    assert (TypedName("floor", ("table",)),) == domain.constants
    assert ("block", "table") == domain.predicates[0].parameters[1].types
    assert isinstance(move.precondition, And)
    parts = move.precondition.parts
    assert Not(Atom("=", ("?from", "?to"))) == parts[1]
    assert isinstance(parts[2], Or)
    assert isinstance(parts[4], Exists) and isinstance(parts[5], Forall)
    assert EffectLiteral(Atom("on", ("?x", "?from")), False) == move.effects[1]
    assert isinstance(move.effects[2], When) and isinstance(move.effects[3], ForallEffect)
    assert IncreaseCost(FunctionTerm("weight", ("?x",))) == move.effects[4]


def test_pddl_round_trip_of_a_domain_and_problem_with_every_feature() -> None:
    """Writing a domain and problem as PDDL and reading them back gives equal models."""
    domain = parse_domain(FEATURES_DOMAIN)
    problem = parse_problem(FEATURES_PROBLEM, domain)

    assert domain == parse_domain(domain_to_pddl(domain))
    assert problem == parse_problem(problem_to_pddl(problem, domain), domain)
    assert ((FunctionTerm("weight", ("b",)), 1.5),) == problem.numeric_init[1:]
    assert "total-cost" == problem.metric


def test_pddl_round_trip_of_the_shipped_domains(domains) -> None:
    """The shipped domain files survive a write-and-read round trip unchanged."""
    for name in ("blocksworld.pddl", "manipulation.pddl"):
        domain = read_domain_file(domains / name)

        assert domain == parse_domain(domain_to_pddl(domain))
    manipulation = read_domain_file(domains / "manipulation.pddl")
    problem = read_problem_file(domains / "pick_pour_place.pddl", manipulation)
    assert problem == parse_problem(problem_to_pddl(problem, manipulation), manipulation)


def test_pddl_round_trip_of_the_shared_instances(shared) -> None:
    """Every shared IPC and TAMP instance survives a PDDL round trip unchanged."""
    pairs = [
        (shared / "pddl" / "blocks" / "domain.pddl", p)
        for p in sorted((shared / "pddl" / "blocks").glob("prob*.pddl"))[:5]
    ]
    lagriffoul = shared / "tamp" / "lagriffoul2018_pddl"
    pairs += [
        (
            lagriffoul / "problem2" / "blocksworld.pddl",
            lagriffoul / "problem2" / "blocksworld_pb_D.pddl",
        ),
        (lagriffoul / "problem1" / "hanoi.pddl", lagriffoul / "problem1" / "hanoi_pb_4.pddl"),
    ]
    for domain_path, problem_path in pairs:
        domain = read_domain_file(domain_path)
        problem = read_problem_file(problem_path, domain)

        assert domain == parse_domain(domain_to_pddl(domain))
        assert problem == parse_problem(problem_to_pddl(problem, domain), domain)


def test_names_are_case_insensitive() -> None:
    """Upper-case PDDL reads as the same lower-case model."""
    upper = parse_domain(LIGHTS_DOMAIN.upper())

    assert parse_domain(LIGHTS_DOMAIN) == upper


def test_a_syntax_error_names_file_line_column_and_what_was_expected() -> None:
    """A missing parameter list is reported at its place with what was expected."""
    text = "(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters ?x))\n"

    with pytest.raises(ParseError) as caught:
        parse_domain(text, file="d.pddl")

    where = caught.value.where
    assert ("d.pddl", 3, 26) == (where.file, where.line, where.column)
    assert "expected a parameter list" in str(caught.value)
    assert str(caught.value).startswith("d.pddl:3:26: ")


def test_an_unclosed_list_is_reported() -> None:
    """A missing closing parenthesis names where the list opened."""
    with pytest.raises(ParseError) as caught:
        parse_domain("(define (domain d)\n (:predicates (p))", file="d.pddl")

    assert "')' to close the list opened at d.pddl:1:1" in str(caught.value)


@pytest.mark.parametrize(
    ("text", "feature"),
    [
        ("(define (domain d) (:requirements :durative-actions))", ":durative-actions"),
        ("(define (domain d) (:requirements :fluents))", ":fluents"),
        ("(define (domain d) (:predicates (p)) (:derived (p) (p)))", ":derived-predicates"),
        ("(define (domain d) (:predicates (p)) (:durative-action a))", ":durative-actions"),
        (
            "(define (domain d) (:functions (f)) (:predicates (p))"
            " (:action a :parameters () :precondition (> (f) 1)))",
            ":numeric-fluents",
        ),
        (
            "(define (domain d) (:functions (f)) (:predicates (p))"
            " (:action a :parameters () :effect (assign (f) 1)))",
            ":numeric-fluents",
        ),
    ],
)
def test_features_outside_the_subset_are_refused_by_name(text: str, feature: str) -> None:
    """A feature the planner does not handle is refused and named, not misread."""
    with pytest.raises(UnsupportedFeatureError) as caught:
        parse_domain(text)

    assert caught.value.feature.startswith(feature)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("(:action a :parameters (?x) :precondition (q ?x))", "undeclared predicate 'q'"),
        ("(:action a :parameters (?x) :precondition (p ?x ?x))", "takes 1 argument(s), given 2"),
        ("(:action a :parameters (?x) :effect (p ?y))", "variable '?y' is not a parameter"),
        ("(:action a :parameters (?x - box) :effect (p ?x))", "undeclared type 'box'"),
        ("(:action a :parameters (?x) :effect (p k))", "undeclared object or constant 'k'"),
    ],
)
def test_inconsistent_models_are_model_errors(body: str, message: str) -> None:
    """Undeclared names and wrong arities are reported with the offending name."""
    with pytest.raises(ModelError) as caught:
        parse_domain(f"(define (domain d) (:predicates (p ?x)) {body})")

    assert message in str(caught.value)


def test_problem_errors_name_the_object_and_its_place() -> None:
    """An init atom with an unknown object is refused at its line."""
    domain = parse_domain(LIGHTS_DOMAIN)
    text = LIGHTS_PROBLEM.replace("(linked a b)", "\n(linked a z)")

    with pytest.raises(ModelError) as caught:
        parse_problem(text, domain, file="p.pddl")

    assert "undeclared object or constant 'z'" in str(caught.value)
    assert 6 == caught.value.where.line


def test_an_object_of_the_wrong_type_is_refused() -> None:
    """An init atom whose object has a type the predicate does not accept is an error."""
    domain = parse_domain(FEATURES_DOMAIN)
    text = FEATURES_PROBLEM.replace("(red b)", "(red floor)")

    with pytest.raises(ModelError) as caught:
        parse_problem(text, domain)

    assert "object 'floor' of type table cannot be argument 1 of 'red'" in str(caught.value)


def test_a_type_declared_again_under_object_keeps_its_specific_parent() -> None:
    """'area - object' then 'area - surface' (as in IPC Storage) gives area under surface."""
    domain = parse_domain("""(define (domain s) (:requirements :typing)
      (:types place area - object area crate - surface) (:predicates (p ?a - area)))""")

    assert ("surface",) == next(t.types for t in domain.types if t.name == "area")
    assert domain == parse_domain(domain_to_pddl(domain))


def test_a_type_with_two_different_parents_is_refused() -> None:
    """A type declared under two different non-object parents is a model error."""
    with pytest.raises(ModelError, match="declared twice, under 'a' and 'b'"):
        parse_domain("(define (domain s) (:types x - a x - b) (:predicates (p)))")


def test_a_variable_glued_to_a_name_is_its_own_token() -> None:
    """'(p?x)' reads as '(p ?x)', as IPC files (Zenotravel) sometimes write it."""
    domain = parse_domain("""(define (domain z) (:predicates (p ?x))
      (:action a :parameters (?x) :precondition (p?x) :effect (not (p ?x))))""")

    assert Atom("p", ("?x",)) == domain.actions[0].precondition


def test_a_leading_byte_order_mark_is_accepted() -> None:
    """A file that an editor saved with a UTF-8 byte-order mark first reads as without it, and
    columns on line 1 count as the editor shows them (the mark was once a stray symbol)."""
    assert parse_domain(LIGHTS_DOMAIN) == parse_domain("\ufeff" + LIGHTS_DOMAIN)
    domain = parse_domain(LIGHTS_DOMAIN)
    assert parse_problem(LIGHTS_PROBLEM, domain) == parse_problem("\ufeff" + LIGHTS_PROBLEM, domain)

    with pytest.raises(ParseError) as caught:
        parse_domain("\ufeff(define (domain d) (:action))", file="d.pddl")

    assert str(caught.value).startswith("d.pddl:1:20: ")


def test_a_byte_order_mark_in_a_file_read_from_disk_is_accepted(tmp_path) -> None:
    """read_domain_file and read_problem_file accept a file that starts with the mark."""
    domain_path, problem_path = tmp_path / "d.pddl", tmp_path / "p.pddl"
    domain_path.write_text("\ufeff" + LIGHTS_DOMAIN, encoding="utf-8")
    problem_path.write_text("\ufeff" + LIGHTS_PROBLEM, encoding="utf-8")

    domain = read_domain_file(domain_path)

    assert parse_domain(LIGHTS_DOMAIN) == domain
    assert parse_problem(LIGHTS_PROBLEM, domain) == read_problem_file(problem_path, domain)


@pytest.mark.parametrize("newline", ["\r", "\r\n"], ids=["CR", "CR LF"])
def test_a_lone_cr_or_a_crlf_ends_a_line_and_a_comment(newline: str) -> None:
    """Old Mac (CR-only) and Windows line ends: a comment stops at the end of its line (a
    CR-only file once read as one long comment) and errors count lines as an editor does."""
    lines = ["; a comment", "(define (domain d) ; another", "  (:predicates (p))", "  (:action))"]
    text = newline.join(lines)

    with pytest.raises(ParseError) as caught:
        parse_domain(text, file="d.pddl")

    assert str(caught.value).startswith("d.pddl:4:3: expected an action name")
    assert parse_domain(LIGHTS_DOMAIN.replace("\n", newline)) == parse_domain(LIGHTS_DOMAIN)


def _nested(head: str, depth: int, inner: str) -> str:
    return f"({head} " * depth + inner + ")" * depth


@pytest.mark.parametrize(
    ("section", "head"),
    [(":precondition", "and"), (":precondition", "not"), (":effect", "and")],
)
def test_formulas_and_effects_nest_up_to_the_limit(section: str, head: str) -> None:
    """MAX_NESTING levels (the atom counts as one) read; one more is a ParseError at the
    list that goes too deep, not a RecursionError."""
    inner = "(p)"

    def domain(depth: int) -> str:
        return (
            "(define (domain d) (:predicates (p))\n"
            f"  (:action a :parameters () {section} {_nested(head, depth, inner)}))"
        )

    parse_domain(domain(MAX_NESTING - 1))
    with pytest.raises(ParseError) as caught:
        parse_domain(domain(MAX_NESTING), file="d.pddl")

    kind = "formulas" if section == ":precondition" else "effects"
    column = 1 + len(f"  (:action a :parameters () {section} ") + len(f"({head} ") * MAX_NESTING
    assert str(caught.value).startswith(f"d.pddl:2:{column}: expected {kind} nested at most ")


def test_a_deep_condition_inside_effects_counts_the_effects_too() -> None:
    """The nesting of a 'when' condition adds to that of the effects around it."""
    when = _nested("and", 10, "(when " + _nested("and", MAX_NESTING - 11, "(p)") + " (p))")
    text = f"(define (domain d) (:predicates (p)) (:action a :parameters () :effect {when}))"

    with pytest.raises(ParseError, match="formulas nested at most"):
        parse_domain(text)


def test_a_deep_goal_is_a_located_error() -> None:
    """A goal nested 1000 deep: a ParseError at its place (it was a RecursionError)."""
    domain = parse_domain(LIGHTS_DOMAIN)
    goal = "(and (on a) (on b) (not (on c)))"
    assert goal in LIGHTS_PROBLEM
    text = LIGHTS_PROBLEM.replace(goal, _nested("and", 1000, goal))

    with pytest.raises(ParseError, match=r"^p\.pddl:\d+:\d+: expected formulas nested at most"):
        parse_problem(text, domain, file="p.pddl")


def test_a_domain_section_that_starts_with_a_list_is_a_parse_error() -> None:
    """(define (domain d) ((x))): as a problem section of that shape (it was a TypeError,
    unhashable 'SList')."""
    with pytest.raises(ParseError) as caught:
        parse_domain("(define (domain d) ((x)))", file="d.pddl")

    assert str(caught.value).startswith("d.pddl:1:20: expected a domain section (")
    assert str(caught.value).endswith(", found a list")
