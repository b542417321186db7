"""The YAML form of domains and problems: same model as PDDL, round trips, located errors."""

from __future__ import annotations

import pytest

from symbolic.errors import ModelError, ParseError
from symbolic.pddl import parse_domain, parse_problem, read_domain_file, read_problem_file
from symbolic.yaml_io import domain_to_yaml, parse_domain_yaml, parse_problem_yaml, problem_to_yaml

from .conftest import LIGHTS_DOMAIN, LIGHTS_PROBLEM

LIGHTS_YAML = """
domain: lights
requirements: [strips, typing, negative-preconditions, conditional-effects]
types: {lamp: object}
predicates:
  "on": ['?l - lamp']
  linked: ['?a - lamp', '?b - lamp']
  broken: ['?l - lamp']
actions:
  toggle:
    parameters:
      - ?l - lamp
    precondition: not broken ?l
    effect:
      - when: on ?l
        then: not on ?l
      - when: not on ?l
        then: on ?l
      - forall: ['?m - lamp']
        do:
          when: linked ?l ?m
          then: on ?m
"""

LIGHTS_PROBLEM_YAML = """
problem: three-lamps
domain: lights
objects: {a: lamp, b: lamp, c: lamp}
init: [on c, linked a b]
goal: [on a, on b, not on c]
"""


def test_a_yaml_domain_is_the_same_model_as_its_pddl() -> None:
    """The lights domain written in YAML reads as the model of its PDDL text."""
    pddl = parse_domain(LIGHTS_DOMAIN)
    yaml_model = parse_domain_yaml(LIGHTS_YAML)

    assert pddl == yaml_model


def test_a_yaml_problem_is_the_same_model_as_its_pddl() -> None:
    """The lights problem in YAML reads as the model of its PDDL text."""
    domain = parse_domain(LIGHTS_DOMAIN)

    assert parse_problem(LIGHTS_PROBLEM, domain) == parse_problem_yaml(LIGHTS_PROBLEM_YAML, domain)


def test_yaml_round_trip_of_the_shipped_domains(domains) -> None:
    """Shipped domains and problems survive a YAML write-and-read round trip."""
    for name in ("blocksworld.pddl", "manipulation.pddl"):
        domain = read_domain_file(domains / name)

        assert domain == parse_domain_yaml(domain_to_yaml(domain))
    manipulation = read_domain_file(domains / "manipulation.pddl")
    problem = read_problem_file(domains / "pick_pour_place.pddl", manipulation)
    assert problem == parse_problem_yaml(problem_to_yaml(problem), manipulation)


def test_yaml_formula_mappings_and_pddl_strings_mean_the_same() -> None:
    """A precondition as YAML mappings and as one PDDL string give the same model."""
    mapping = LIGHTS_YAML.replace(
        "precondition: not broken ?l",
        "precondition: {or: [{not: 'broken ?l'}, {exists: ['?m - lamp'], holds: 'linked ?m ?l'}]}",
    )
    string = LIGHTS_YAML.replace(
        "precondition: not broken ?l",
        "precondition: '(or (not (broken ?l)) (exists (?m - lamp) (linked ?m ?l)))'",
    )

    assert parse_domain_yaml(string) == parse_domain_yaml(mapping)


def test_a_yaml_error_names_file_line_and_column() -> None:
    """An undeclared predicate in a YAML action is reported at its line and column."""
    text = LIGHTS_YAML.replace("precondition: not broken ?l", "precondition: not smashed ?l")

    with pytest.raises(ModelError) as caught:
        parse_domain_yaml(text, file="lights.yaml")

    where = caught.value.where
    assert ("lights.yaml", 13) == (where.file, where.line)
    assert "undeclared predicate 'smashed'" in str(caught.value)


def test_a_misspelt_yaml_key_is_a_parse_error_listing_the_keys() -> None:
    """An unknown key of an action says which keys are allowed."""
    text = LIGHTS_YAML.replace("    precondition:", "    precondtion:")

    with pytest.raises(ParseError) as caught:
        parse_domain_yaml(text, file="lights.yaml")

    assert "one of parameters, precondition, effect" in str(caught.value)
    assert 13 == caught.value.where.line


def test_invalid_yaml_syntax_is_a_parse_error_with_its_place() -> None:
    """Broken YAML (an unclosed flow list) is reported with its line."""
    with pytest.raises(ParseError) as caught:
        parse_domain_yaml("domain: d\npredicates: [p\n", file="d.yaml")

    assert "valid YAML" in str(caught.value)
    assert "d.yaml:3" in str(caught.value)


@pytest.mark.parametrize(
    ("value", "tag", "column"),
    [
        ('!!python/tuple ["on c"]', "!!python/tuple", 7),
        ("[!!str on c]", "!!str", 8),
        ("!lamps [on c]", "!lamps", 7),
    ],
)
def test_a_yaml_tag_is_refused_with_its_place(value, tag, column) -> None:
    """A tag in a YAML problem is refused at its file, line and column, not dropped (the
    kernel's YAML loader refuses such tags too)."""
    domain = parse_domain_yaml(LIGHTS_YAML)
    text = LIGHTS_PROBLEM_YAML.replace("init: [on c, linked a b]", f"init: {value}")

    with pytest.raises(ParseError) as caught:
        parse_problem_yaml(text, domain, file="lamps.yaml")

    where = caught.value.where
    assert ("lamps.yaml", 5, column) == (where.file, where.line, where.column)
    assert f"found the tag '{tag}'" in str(caught.value)


def test_a_yaml_tag_in_a_domain_is_refused_too() -> None:
    """The domain reader refuses tags as the problem reader does."""
    text = LIGHTS_YAML.replace("types: {lamp: object}", "types: !!map {lamp: object}")

    with pytest.raises(ParseError) as caught:
        parse_domain_yaml(text, file="lights.yaml")

    assert "lights.yaml:4:" in str(caught.value)
    assert "tags are not allowed" in str(caught.value)
