"""Fuzzing the PDDL reader: a mutated domain or problem parses, or raises a
SymbolicInputError that starts with ``file:line:column``; never another exception, never a
hang."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symbolic import SymbolicInputError, parse_domain, parse_problem

DOMAINS = Path(__file__).resolve().parents[2] / "symbolic" / "domains"
DOMAIN_FILE = "manipulation.pddl"
PROBLEM_FILE = "pick_pour_place.pddl"
DOMAIN_TEXT = (DOMAINS / DOMAIN_FILE).read_text(encoding="utf-8")
PROBLEM_TEXT = (DOMAINS / PROBLEM_FILE).read_text(encoding="utf-8")
DOMAIN = parse_domain(DOMAIN_TEXT, file=DOMAIN_FILE)
SCALE = max(1, int(os.environ.get("TAMP_FUZZ_SCALE", "1")))
FUZZ = settings(
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _parse_and_check(parse, text: str, file: str, fuzz) -> None:
    """The law: it parses, or the SymbolicInputError starts with ``file:line:column: ``."""
    try:
        with fuzz.within():
            parse(text)
    except SymbolicInputError as error:
        message = str(error)
        assert re.match(rf"^{re.escape(file)}:\d+:\d+: \S", message), message
    except Exception as error:
        fuzz.skip_known(error)
        raise


@settings(FUZZ, max_examples=100 * SCALE)
@given(data=st.data())
def test_a_mutated_domain_parses_or_names_file_line_and_column(fuzz, data):
    """Truncated text, a deleted span (a lost parenthesis), spliced parentheses, names and
    control characters, unicode."""
    text = fuzz.mutate_text(data, DOMAIN_TEXT)

    _parse_and_check(lambda t: parse_domain(t, file=DOMAIN_FILE), text, DOMAIN_FILE, fuzz)


@settings(FUZZ, max_examples=100 * SCALE)
@given(data=st.data())
def test_a_mutated_problem_parses_or_names_file_line_and_column(fuzz, data):
    """As for the domain, for a problem read against the (valid) manipulation domain."""
    text = fuzz.mutate_text(data, PROBLEM_TEXT)

    _parse_and_check(
        lambda t: parse_problem(t, DOMAIN, file=PROBLEM_FILE), text, PROBLEM_FILE, fuzz
    )


def test_the_unmutated_files_parse():
    """The fuzzed files are valid before mutation (else the fuzzing would test nothing)."""
    problem = parse_problem(PROBLEM_TEXT, DOMAIN, file=PROBLEM_FILE)

    assert "manipulation" == DOMAIN.name
    assert "pick-pour-place" == problem.name


# ---- bugs found by fuzzing, fixed in symbolic/pddl.py: the minimal reproducers


def _deep_goal(depth: int) -> str:
    goal = "(:goal (and (poured bottle glass) (on bottle table-right)))"
    assert goal in PROBLEM_TEXT
    return PROBLEM_TEXT.replace(
        goal, "(:goal " + "(and " * depth + "(hand-empty)" + ")" * depth + ")"
    )


def test_a_deeply_nested_formula_is_a_located_error():
    """(:goal (and (and ... (hand-empty)))) 1000 deep: a SymbolicInputError with file:line:col
    (the recursive parser raised RecursionError)."""
    with pytest.raises(SymbolicInputError, match=rf"^{PROBLEM_FILE}:\d+:\d+: "):
        parse_problem(_deep_goal(1000), DOMAIN, file=PROBLEM_FILE)


def test_a_section_that_starts_with_a_list_is_a_located_error():
    """(define (domain d) ((x))): the section's first item, a list, was looked up in a dict of
    section names and raised TypeError (unhashable type: 'SList'); now it is refused as
    parse_problem refuses the same shape ("expected a ... section ..., found a list")."""
    with pytest.raises(SymbolicInputError, match=r"^d\.pddl:1:\d+: "):
        parse_domain("(define (domain d) ((x)))", file="d.pddl")
