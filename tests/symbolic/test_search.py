"""Search: optimal lengths on small instances, satisficing plans, unsolvable proofs, limits."""

from __future__ import annotations

import json

import pytest

from symbolic.grounding import Grounder
from symbolic.heuristics import make_heuristic
from symbolic.pddl import parse_domain, parse_problem, read_domain_file, read_problem_file
from symbolic.planner import search_task
from symbolic.search import SearchLimits, SearchStatus, astar
from symbolic.successors import SuccessorGenerator
from symbolic.validate import validate_plan

from .conftest import LIGHTS_DOMAIN, LIGHTS_PROBLEM, ONE_WAY_DOMAIN, ONE_WAY_PROBLEM


def _load(domain_text: str, problem_text: str):
    domain = parse_domain(domain_text)
    problem = parse_problem(problem_text, domain)
    return domain, problem, Grounder(domain, problem).task()


@pytest.mark.parametrize("heuristic", ["lmcut", "hmax", "blind"])
def test_optimal_plan_with_conditional_effects_and_negative_preconditions(heuristic) -> None:
    """Two toggles light a and b (through the link) and put c out; A* finds exactly that."""
    domain, problem, task = _load(LIGHTS_DOMAIN, LIGHTS_PROBLEM)

    result = search_task(task, search="astar", heuristic=heuristic)

    assert SearchStatus.SOLVED == result.status
    assert ["(toggle a)", "(toggle c)"] == sorted(str(step) for step in result.plan)
    assert validate_plan(domain, problem, result.plan.steps).valid


def test_a_dead_end_in_the_relaxation_is_proven_unsolvable_at_once() -> None:
    """A broken lamp that must go out: no action can do it, h is infinite, nothing expanded."""
    _, _, task = _load(
        LIGHTS_DOMAIN, LIGHTS_PROBLEM.replace("(:init (on c)", "(:init (on c) (broken c)")
    )

    result = search_task(task, search="astar")

    assert SearchStatus.UNSOLVABLE == result.status
    assert 0 == result.statistics.expanded


@pytest.mark.parametrize(
    "search", ["astar", "wastar", "gbfs", "lazy-gbfs", "bidirectional", "optimal"]
)
def test_exhausting_the_state_space_proves_unsolvable(search) -> None:
    """Being at a and at b at once is relaxed-reachable but not reachable: every search says so."""
    _, _, task = _load(ONE_WAY_DOMAIN, ONE_WAY_PROBLEM)

    result = search_task(task, search=search)

    assert SearchStatus.UNSOLVABLE == result.status
    assert result.plan is None
    assert not result


def test_a_node_limit_stops_the_search_with_that_status() -> None:
    """With a one-node budget A* stops and says the node limit was reached."""
    _, _, task = _load(LIGHTS_DOMAIN, LIGHTS_PROBLEM)

    result = search_task(task, search="astar", heuristic="blind", limits=SearchLimits(nodes=1))

    assert SearchStatus.NODE_LIMIT == result.status


@pytest.mark.parametrize("search", ["lazy-gbfs", "gbfs", "astar", "wastar"])
def test_a_node_limit_of_one_expands_one_state(domains, search) -> None:
    """--node-limit 1 stops every search, lazy GBFS included (it used to count the start as one
    expansion and then only stop at exactly 1, so it never stopped), after one expansion."""
    domain = read_domain_file(domains / "manipulation.pddl")
    problem = read_problem_file(domains / "pick_pour_place.pddl", domain)
    task = Grounder(domain, problem).task()

    result = search_task(task, search=search, limits=SearchLimits(nodes=1))

    assert (SearchStatus.NODE_LIMIT, 1) == (result.status, result.statistics.expanded)


def test_a_node_limit_of_n_expands_n_states(domains) -> None:
    """With a budget of N expansions each search expands exactly N states before it stops."""
    domain = read_domain_file(domains / "manipulation.pddl")
    problem = read_problem_file(domains / "pick_pour_place.pddl", domain)
    task = Grounder(domain, problem).task()

    expanded = {
        search: search_task(task, search=search, limits=SearchLimits(nodes=2)).statistics.expanded
        for search in ("lazy-gbfs", "gbfs", "astar")
    }

    assert {"lazy-gbfs": 2, "gbfs": 2, "astar": 2} == expanded


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ({"nodes": 0}, "node limit must be at least 1"),
        ({"nodes": -3}, "node limit must be at least 1"),
        ({"time_s": 0}, "time limit must be a positive number"),
        ({"time_s": -1.0}, "time limit must be a positive number"),
    ],
)
def test_limits_that_are_not_positive_are_refused(limits, message) -> None:
    """A node limit below 1 or a time limit of 0 s or less is misuse, refused by name."""
    from symbolic.errors import SymbolicInputError

    with pytest.raises(SymbolicInputError, match=message):
        SearchLimits(**limits)


def test_a_goal_true_at_the_start_gives_an_empty_plan() -> None:
    """When the initial state satisfies the goal, the plan is empty and costs nothing."""
    _, _, task = _load(
        LIGHTS_DOMAIN,
        LIGHTS_PROBLEM.replace("(:goal (and (on a) (on b) (not (on c))))", "(:goal (on c))"),
    )

    for search in ("astar", "gbfs", "lazy-gbfs"):
        result = search_task(task, search=search)

        assert (0, 0.0) == (len(result.plan), result.plan.cost)


def _shared_instances(shared, limit_length: int):
    listing = json.loads((shared / "pddl" / "instances.json").read_text())
    for entry in listing["instances"]:
        if (
            entry["optimal_plan_length"] is not None
            and entry["optimal_plan_length"] <= limit_length
        ):
            yield (
                shared / "pddl" / entry["domain"],
                shared / "pddl" / entry["problem"],
                entry["optimal_plan_length"],
            )
    lagriffoul = shared / "tamp" / "lagriffoul2018_pddl"
    listing = json.loads((lagriffoul / "optimal_symbolic_plans.json").read_text())
    for key, entry in listing.items():
        if (
            entry["optimal_plan_length"] is not None
            and entry["optimal_plan_length"] <= limit_length
        ):
            yield lagriffoul / entry["domain"], lagriffoul / key, entry["optimal_plan_length"]


@pytest.mark.parametrize("search", ["astar", "bidirectional", "optimal"])
def test_optimal_searches_match_known_optimal_lengths(shared, search) -> None:
    """A* (LM-cut), bidirectional search and the portfolio find the published optimal lengths."""
    checked = 0
    for domain_path, problem_path, optimum in _shared_instances(shared, 12):
        domain = read_domain_file(domain_path)
        problem = read_problem_file(problem_path, domain)
        task = Grounder(domain, problem).task()

        result = search_task(task, search=search)

        assert (problem_path.name, optimum) == (problem_path.name, len(result.plan))
        assert validate_plan(domain, problem, result.plan.steps).valid
        checked += 1
    assert checked >= 8


def test_admissible_heuristics_agree_on_the_optimal_cost(shared) -> None:
    """A* with h_max and with LM-cut return plans of the same (optimal) cost."""
    domain = read_domain_file(shared / "pddl" / "gripper" / "domain.pddl")
    problem = read_problem_file(shared / "pddl" / "gripper" / "prob01.pddl", domain)
    task = Grounder(domain, problem).task()
    space = SuccessorGenerator(task)

    costs = {name: astar(space, make_heuristic(name, task)).plan.cost for name in ("hmax", "lmcut")}

    assert {"hmax": 11.0, "lmcut": 11.0} == costs


@pytest.mark.parametrize("search", ["gbfs", "lazy-gbfs", "wastar"])
@pytest.mark.parametrize("heuristic", ["hff", "hadd", "goalcount"])
def test_satisficing_searches_find_valid_plans(shared, search, heuristic) -> None:
    """Every greedy and weighted search, with every inadmissible heuristic, plans validly."""
    blocks = shared / "pddl" / "blocks"
    domain = read_domain_file(blocks / "domain.pddl")
    problem = read_problem_file(blocks / "probBLOCKS-8-1.pddl", domain)
    task = Grounder(domain, problem).task()

    result = search_task(task, search=search, heuristic=heuristic)

    assert SearchStatus.SOLVED == result.status
    assert validate_plan(domain, problem, result.plan.steps).valid


def test_bidirectional_search_refuses_tasks_with_action_costs() -> None:
    """Bidirectional search needs unit costs; asking for it otherwise is an input error."""
    from symbolic.errors import SymbolicInputError

    domain_text = """
    (define (domain c) (:requirements :action-costs) (:predicates (p) (q))
      (:functions (total-cost) - number)
      (:action a :parameters () :precondition (p) :effect (and (q) (increase (total-cost) 2))))"""
    _, _, task = _load(
        domain_text,
        "(define (problem x) (:domain c) (:init (p)) (:goal (q)) (:metric minimize (total-cost)))",
    )

    with pytest.raises(SymbolicInputError, match="unit action costs"):
        search_task(task, search="bidirectional")
    assert 2.0 == search_task(task, search="optimal").plan.cost


def test_action_costs_are_minimised() -> None:
    """With :action-costs A* prefers two cheap actions to one expensive one."""
    domain_text = """
    (define (domain roads) (:requirements :typing :action-costs)
      (:types city) (:predicates (at ?c - city) (road ?a ?b - city))
      (:functions (total-cost) - number (length ?a ?b - city) - number)
      (:action drive :parameters (?a ?b - city)
        :precondition (and (at ?a) (road ?a ?b))
        :effect (and (at ?b) (not (at ?a)) (increase (total-cost) (length ?a ?b)))))"""
    problem_text = """
    (define (problem trip) (:domain roads) (:objects x y z - city)
      (:init (at x) (road x z) (road x y) (road y z)
             (= (length x z) 10) (= (length x y) 3) (= (length y z) 4))
      (:goal (at z)) (:metric minimize (total-cost)))"""
    domain, problem, task = _load(domain_text, problem_text)

    result = search_task(task, search="astar")

    assert (["(drive x y)", "(drive y z)"], 7.0) == (
        [str(s) for s in result.plan],
        result.plan.cost,
    )
    assert 7.0 == validate_plan(domain, problem, result.plan.steps).cost
