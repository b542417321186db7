"""HTN planning: Python and YAML methods, backtracking, and plans the validator accepts."""

from __future__ import annotations

import itertools
import random

import pytest

from symbolic.bench import _random_towers, random_blocks_problem
from symbolic.domains.blocksworld_htn import METHODS as BLOCKS_METHODS
from symbolic.errors import ModelError, SymbolicInputError
from symbolic.htn import HtnPlanner, MethodLibrary
from symbolic.htn_methods import load_methods
from symbolic.htn_yaml import parse_methods_yaml
from symbolic.pddl import parse_problem, read_domain_file, read_problem_file
from symbolic.search import SearchStatus
from symbolic.validate import validate_plan


@pytest.fixture
def blocksworld(domains):
    return read_domain_file(domains / "blocksworld.pddl")


@pytest.fixture
def manipulation(domains):
    return read_domain_file(domains / "manipulation.pddl")


@pytest.mark.parametrize("seed", range(4))
def test_blocksworld_methods_solve_random_problems_validly(blocksworld, seed) -> None:
    """Gupta-Nau methods give a valid plan of at most 4 steps per block on random problems."""
    problem = parse_problem(random_blocks_problem(30, seed), blocksworld)

    result = HtnPlanner(blocksworld, problem, BLOCKS_METHODS).plan()

    assert SearchStatus.SOLVED == result.status
    assert validate_plan(blocksworld, problem, result.plan.steps).valid
    assert len(result.plan) <= 4 * 30


def test_blocksworld_methods_move_a_block_without_a_goal_off_a_goal_block(blocksworld) -> None:
    """Goal (on a x) with y, which the goal does not mention, on x: y is in the way and is put
    down first (the methods used to count y as placed and answer "no decomposition")."""
    problem = parse_problem(
        """(define (problem a-on-x) (:domain blocksworld) (:objects x y a)
      (:init (ontable x) (on y x) (clear y) (ontable a) (clear a) (handempty))
      (:goal (on a x)))""",
        blocksworld,
    )

    result = HtnPlanner(blocksworld, problem, BLOCKS_METHODS).plan()

    expected = ["(unstack y x)", "(put-down y)", "(pick-up a)", "(stack a x)"]
    assert expected == [str(step) for step in result.plan]
    assert validate_plan(blocksworld, problem, result.plan.steps).valid


def _partial_goal_problem(rng: random.Random, n: int) -> str:
    """Random towers at the start; as the goal, about half of the on facts of other random
    towers and nothing else (so blocks without a goal sit on goal blocks)."""
    blocks = [f"b{i}" for i in range(n)]
    init = ["(handempty)"]
    for tower in _random_towers(blocks, rng):
        init.append(f"(ontable {tower[0]})")
        init.extend(f"(on {upper} {lower})" for lower, upper in itertools.pairwise(tower))
        init.append(f"(clear {tower[-1]})")
    goal = [
        f"(on {upper} {lower})"
        for tower in _random_towers(blocks, rng)
        for lower, upper in itertools.pairwise(tower)
        if rng.random() < 0.5
    ]
    return (
        f"(define (problem partial-{n}) (:domain blocksworld) (:objects {' '.join(blocks)})"
        f" (:init {' '.join(init)}) (:goal (and {' '.join(goal or ['(handempty)'])})))"
    )


def test_blocksworld_methods_solve_random_partial_goals(blocksworld) -> None:
    """On 15 random problems of 6 to 12 blocks whose goals name only some on facts, the
    methods always decompose (blocksworld is always solvable) and the validator accepts
    every plan (before the fix 3 of these 15 got no decomposition)."""
    rng = random.Random(7)
    outcomes = []
    for _ in range(15):
        n = rng.randint(6, 12)
        problem = parse_problem(_partial_goal_problem(rng, n), blocksworld)
        result = HtnPlanner(blocksworld, problem, BLOCKS_METHODS).plan()
        valid = (
            result.plan is not None and validate_plan(blocksworld, problem, result.plan.steps).valid
        )
        outcomes.append(
            (result.status, valid, result.plan is not None and len(result.plan) <= 4 * n)
        )

    assert [(SearchStatus.SOLVED, True, True)] * 15 == outcomes


def test_blocksworld_methods_work_with_the_ipc_domain(shared) -> None:
    """The same methods plan the IPC blocks instances (same predicate and action names)."""
    blocks = shared / "pddl" / "blocks"
    domain = read_domain_file(blocks / "domain.pddl")
    problem = read_problem_file(blocks / "probBLOCKS-12-0.pddl", domain)

    result = HtnPlanner(domain, problem, BLOCKS_METHODS).plan()

    assert validate_plan(domain, problem, result.plan.steps).valid


def test_manipulation_methods_pour_then_place(domains, manipulation) -> None:
    """The shipped YAML methods give pick, pour, place for the pick-pour-place problem."""
    problem = read_problem_file(domains / "pick_pour_place.pddl", manipulation)
    methods = load_methods(domains / "manipulation_methods.yaml", manipulation)

    result = HtnPlanner(manipulation, problem, methods).plan()

    expected = ["(pick bottle table-left)", "(pour bottle glass)", "(place bottle table-right)"]
    assert expected == [str(step) for step in result.plan]


def test_manipulation_methods_clear_an_obstruction_first(domains, manipulation) -> None:
    """When the glass is in the way of the bottle the methods move the glass first."""
    problem = read_problem_file(domains / "pick_pour_place.pddl", manipulation)
    text_init = (
        "(on bottle table-left) (on glass table-left) (clear bottle) (clear glass) "
        "(hand-empty) (filled bottle) (obstructs glass bottle)"
    )
    problem = parse_problem(
        f"""(define (problem obstructed) (:domain manipulation)
      (:objects bottle glass - container table-left table-right - surface)
      (:init {text_init}) (:goal (and (poured bottle glass) (on bottle table-right))))""",
        manipulation,
    )
    methods = load_methods(domains / "manipulation_methods.yaml", manipulation)

    result = HtnPlanner(manipulation, problem, methods).plan()

    steps = [str(step) for step in result.plan]
    assert "(pick glass table-left)" == steps[0]
    assert validate_plan(manipulation, problem, result.plan.steps).valid


def test_backtracking_over_a_method_whose_subtasks_fail(blocksworld) -> None:
    """A first method that leads to an impossible primitive is undone; the second one works."""
    problem = parse_problem(random_blocks_problem(3, 1), blocksworld)
    library = MethodLibrary(root=(("go",),))
    library.declare("go", lambda state: [("stack", "b0", "b0")], lambda state: [("achieve",)])
    library.declare("achieve", *BLOCKS_METHODS.methods("achieve-goals"))
    for name in ("move-one", "get", "put", "achieve-goals"):
        library.declare(name, *BLOCKS_METHODS.methods(name))

    result = HtnPlanner(blocksworld, problem, library).plan()

    assert SearchStatus.SOLVED == result.status
    assert result.statistics.backtracks >= 1


def test_no_decomposition_is_its_own_status(blocksworld) -> None:
    """If every method fails the result is NO_DECOMPOSITION (no proof that no plan exists, so
    not UNSOLVABLE), not an exception."""
    problem = parse_problem(random_blocks_problem(3, 2), blocksworld)
    library = MethodLibrary(root=(("go",),))
    library.declare("go", lambda state: [("stack", "b0", "b0")], lambda state: None)

    result = HtnPlanner(blocksworld, problem, library).plan()

    assert (SearchStatus.NO_DECOMPOSITION, None) == (result.status, result.plan)


def test_an_unknown_task_is_an_input_error(blocksworld) -> None:
    """A subtask that is neither an action nor has methods is reported by name."""
    problem = parse_problem(random_blocks_problem(3, 2), blocksworld)
    library = MethodLibrary(root=(("go",),))
    library.declare("go", lambda state: [("fly", "b0")])

    with pytest.raises(SymbolicInputError) as caught:
        HtnPlanner(blocksworld, problem, library).plan()

    assert "task (fly b0) is neither an action" in str(caught.value)


def test_yaml_methods_with_an_unknown_subtask_name_its_place(manipulation) -> None:
    """A YAML method whose subtask is not an action nor a task is refused at its line."""
    text = """
domain: manipulation
methods:
  - task: deliver ?o ?s
    subtasks:
      - teleport ?o ?s
"""
    with pytest.raises(ModelError) as caught:
        parse_methods_yaml(text, manipulation, file="m.yaml")

    assert "'teleport' is neither an action of 'manipulation' nor a task" in str(caught.value)
    assert 6 == caught.value.where.line


def test_yaml_methods_bind_variables_one_alternative_per_binding(manipulation) -> None:
    """A method whose precondition has two bindings offers both, in order, on backtracking."""
    text = """
domain: manipulation
methods:
  - task: go ?o
    vars:
      - ?s - surface
    precondition:
      - not on ?o ?s
    subtasks:
      - pick ?o ?s
"""
    library = parse_methods_yaml(text, manipulation)
    problem = parse_problem(
        """(define (problem p) (:domain manipulation)
      (:objects bottle - container t1 t2 t3 - surface)
      (:init (on bottle t3) (clear bottle) (hand-empty)) (:goal (holding bottle)))""",
        manipulation,
    )

    result = HtnPlanner(manipulation, problem, library).plan([("go", "bottle")])

    # t1 and t2 are offered (the bottle is not on them) and both fail: pick needs it there.
    assert (SearchStatus.NO_DECOMPOSITION, 2) == (
        result.status,
        result.statistics.decompositions,
    )
