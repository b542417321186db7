"""Grounded execution and the lifted validator agree, step by step, on random walks."""

from __future__ import annotations

import random

import pytest

from symbolic.grounding import Grounder
from symbolic.pddl import parse_domain, parse_problem, read_domain_file, read_problem_file
from symbolic.plan import PlanStep
from symbolic.planner import search_task
from symbolic.validate import validate_plan

from .conftest import LIGHTS_DOMAIN, LIGHTS_PROBLEM
from .test_pddl import FEATURES_DOMAIN, FEATURES_PROBLEM


def _models(domains):
    pairs = []
    for domain_text, problem_text in (
        (LIGHTS_DOMAIN, LIGHTS_PROBLEM),
        (FEATURES_DOMAIN, FEATURES_PROBLEM),
    ):
        domain = parse_domain(domain_text)
        pairs.append((domain, parse_problem(problem_text, domain)))
    manipulation = read_domain_file(domains / "manipulation.pddl")
    problem = read_problem_file(domains / "pick_pour_place.pddl", manipulation)
    pairs.append((manipulation, problem))
    return pairs


@pytest.mark.parametrize("seed", range(3))
def test_random_walks_are_accepted_by_the_validator_with_the_same_states(domains, seed) -> None:
    """Every walk of applicable ground actions is applicable for the validator, same states."""
    rng = random.Random(seed)
    for domain, problem in _models(domains):
        task = Grounder(domain, problem).task()
        fluent = domain.fluent_predicates()
        state = task.init
        steps: list[PlanStep] = []
        for _ in range(12):
            applicable = [a for a in task.actions if task.applicable(a, state)]
            if not applicable:
                break
            action = rng.choice(applicable)
            state = task.apply(action, state)
            steps.append(PlanStep(action.name, action.args))

            verdict = validate_plan(domain, problem, steps)

            assert verdict.failed_step is None, verdict.message
            lifted = {(a.predicate, *a.args) for a in verdict.final_state if a.predicate in fluent}
            assert set(task.state_facts(state)) == lifted


@pytest.mark.parametrize("seed", range(3))
def test_inapplicable_ground_actions_are_rejected_by_the_validator(domains, seed) -> None:
    """A ground action that is not applicable is the step the validator names."""
    rng = random.Random(seed)
    for domain, problem in _models(domains):
        task = Grounder(domain, problem).task()
        # (a disjunctive precondition grounds into one action per disjunct: a step is
        # inapplicable when none of its ground actions applies)
        applies = {(a.name, a.args) for a in task.actions if task.applicable(a, task.init)}
        blocked = [a for a in task.actions if (a.name, a.args) not in applies]
        if not blocked:
            continue
        action = rng.choice(blocked)

        verdict = validate_plan(domain, problem, [PlanStep(action.name, action.args)])

        assert (False, 0) == (verdict.valid, verdict.failed_step)


def test_every_feature_together_plans_optimally_and_validates() -> None:
    """or/imply/exists/forall/when/costs: A* cost equals the validator's cost, blind agrees."""
    domain = parse_domain(FEATURES_DOMAIN)
    problem = parse_problem(FEATURES_PROBLEM, domain)
    task = Grounder(domain, problem).task()

    lmcut = search_task(task, search="astar", heuristic="lmcut")
    blind = search_task(task, search="astar", heuristic="blind")

    verdict = validate_plan(domain, problem, lmcut.plan.steps)
    assert verdict.valid
    assert lmcut.plan.cost == blind.plan.cost == verdict.cost
