"""The multi-object tasks of tasks/specs that need geometric feedback, top-k alternatives or
HTN methods, each planned with a fixed seed and checked independently: the final plan passes
the symbolic validator, every segment the dense exact check (tamp check), and the goal holds in
the final scene. What decides each run is its solution count; budgets are safety stops."""

from __future__ import annotations

import dataclasses

import pytest

from symbolic import parse_domain, parse_problem, validate_plan
from symbolic.domains import domain_file
from tasks.check import check_solution_file
from tasks.facts import scene_facts
from tasks.pipeline import plan_symbolic, run_pipeline
from tasks.spec import load_task_spec

SAFETY_S = 600.0  # a correct run ends at its first solution, seconds in


def _valid(run) -> bool:
    """The final symbolic plan is valid from the start facts and what geometry taught."""
    domain_path = domain_file("manipulation.pddl")
    domain = parse_domain(domain_path.read_text(encoding="utf-8"))
    problem = parse_problem(run.symbolic.problem_text, domain)
    return bool(validate_plan(domain, problem, run.symbolic.plan.steps))


def _final(run):
    return scene_facts(run.spec, run.result.solutions[0].end.state.scene)


def _plan(tmp_path, helpers, grasp_db, name: str, **changes):
    spec = load_task_spec(helpers.spec_copy(tmp_path, name, grasp_db=grasp_db, **changes))
    run = run_pipeline(spec, solutions=1, timeout=SAFETY_S, seed=0)
    return spec, run, run.write(tmp_path / f"{name}.json")


def test_sort_bottles_learns_that_the_red_region_is_occupied(tmp_path, helpers, grasp_db):
    """The first plan brings the red bottle first; every place pose in the red region
    collides with the blue bottle standing there: the pipeline learns
    (occupies blue_bottle red_region) and the next plan clears the red region first."""
    _, run, path = _plan(tmp_path, helpers, grasp_db, "sort_bottles")

    assert run.result, run.explanation()
    assert 2 == len(run.rounds)
    assert ["(occupies blue_bottle red_region)"] == run.rounds[0]["facts_added"]
    assert "blue_bottle" in run.rounds[0]["reasons"][0]
    # the first round ends once its failures show the blue bottle in the way
    assert "ended early after" in run.rounds[0]["ended_early"]
    assert "blue_bottle" in run.rounds[0]["ended_early"]
    labels = [a.label for a in run.actions]
    assert labels.index("pick(blue_bottle, red_region)") < labels.index(
        "place(red_bottle, red_region)"
    )
    assert _valid(run)
    final = _final(run)
    for colour in ("red", "green", "blue"):
        assert final.holds("on", f"{colour}_bottle", f"{colour}_region")
    assert check_solution_file(path)


def test_nonmonotonic_moves_the_box_away_and_puts_it_back(tmp_path, helpers, grasp_db):
    """The box in front_region blocks the bottle's front grasps. Feedback learns that it does
    so while it stands there, (obstructs-from box front_region bottle); the next plan undoes the
    goal on(box, front_region) that held at the start, moves the bottle, and achieves it again."""
    _, run, path = _plan(tmp_path, helpers, grasp_db, "nonmonotonic")

    assert run.result, run.explanation()
    assert 2 == len(run.rounds)
    assert ["(obstructs-from box front_region bottle)"] == run.rounds[0]["facts_added"]
    labels = [a.label for a in run.actions]
    assert labels[0] == "pick(box, front_region)"
    assert labels[-1] == "place(box, front_region)"
    assert labels.index("pick(bottle, table)") > 1
    assert _valid(run)
    final = _final(run)
    assert final.holds("on", "bottle", "right_region") and final.holds("on", "box", "front_region")
    assert check_solution_file(path)


def test_hanoi3_is_the_seven_moves_with_discs_only_on_larger_ones(tmp_path, helpers, grasp_db):
    """The rules come from geometry (fits-on) and exclusive pegs: the classic 7 moves (14
    actions), every stack of a smaller disc on a larger one, and the tower on the right peg."""
    _, run, path = _plan(tmp_path, helpers, grasp_db, "hanoi3")

    assert run.result, run.explanation()
    assert 14 == len(run.actions)
    size = {"small": 1, "middle": 2, "large": 3}
    for a in run.actions:
        if a.kind == "stack":
            assert size[a.step.args[0]] < size[a.step.args[1]], a.label
        if a.kind == "place":
            assert a.step.args[1].endswith("_peg"), a.label
    assert _valid(run)
    final = _final(run)
    assert final.holds("on", "large", "right_peg")
    assert final.holds("on", "middle", "large") and final.holds("on", "small", "middle")
    assert check_solution_file(path)


def test_wash_and_store_decomposes_with_the_htn_methods(tmp_path, helpers, grasp_db):
    """The HTN methods give pick, place in the washer's slot, wash, pick, place in the
    cupboard: the same plan as the A* search; the cup ends on the cupboard's shelf."""
    spec, run, path = _plan(tmp_path, helpers, grasp_db, "wash_and_store")

    assert run.result, run.explanation()
    assert "htn" == run.symbolic.algorithm
    expected = [
        "pick(cup, table)",
        "place(cup, washer_slot)",
        "wash(cup, washer_slot)",
        "pick(cup, washer)",
        "place(cup, cupboard)",
    ]
    assert expected == [a.label for a in run.actions]
    planning = dict(spec.planning)
    planning["symbolic"] = dict(planning["symbolic"], htn=False)
    searched = plan_symbolic(dataclasses.replace(spec, planning=planning))
    assert "htn" != searched.algorithm
    assert run.symbolic.plan.steps == searched.plan.steps
    assert _valid(run)
    assert _final(run).holds("on", "cup", "cupboard")
    assert check_solution_file(path)


def test_without_early_feedback_the_first_round_explores_its_whole_tree(
    tmp_path, helpers, grasp_db
):
    """planning.feedback_early: 0 lets sort_bottles' first round try every combination: it
    learns the same fact from more failures than the early round needed."""
    planning = helpers.read(helpers.SPECS / "sort_bottles.yaml")["planning"]
    early = run_pipeline(
        load_task_spec(helpers.spec_copy(tmp_path, "sort_bottles", grasp_db=grasp_db)),
        solutions=1,
        timeout=SAFETY_S,
        seed=0,
    )
    planning["feedback_early"] = 0
    planning["grasp_database"] = str(grasp_db)
    spec_path = helpers.spec_copy(tmp_path, "sort_bottles", grasp_db=grasp_db, planning=planning)
    full = run_pipeline(load_task_spec(spec_path), solutions=1, timeout=SAFETY_S, seed=0)

    assert early.result and full.result
    assert "ended_early" not in full.rounds[0]
    assert early.rounds[0]["facts_added"] == full.rounds[0]["facts_added"]
    assert early.rounds[0]["failures"] < full.rounds[0]["failures"]


def test_top_k_alternatives_solve_sort_bottles_in_one_round(tmp_path, helpers, grasp_db):
    """With 3 symbolic plans expanded at once, the plan that clears the red region first is
    among them: one round, no feedback; the plans' shared first steps are one set of stages,
    and the solution file lists every alternative and which solved."""
    planning = helpers.read(helpers.SPECS / "sort_bottles.yaml")["planning"]
    planning["symbolic"] = {"alternatives": 3}
    planning["grasp_database"] = str(grasp_db)
    spec_path = helpers.spec_copy(tmp_path, "sort_bottles", grasp_db=grasp_db, planning=planning)
    run = run_pipeline(load_task_spec(spec_path), solutions=1, timeout=SAFETY_S, seed=0)
    doc_path = run.write(tmp_path / "sort_alt.json")

    assert run.result, run.explanation()
    assert 1 == len(run.rounds)
    branches = run.branches()
    assert 3 == len(branches) == len(run.rounds[0]["alternatives"])
    assert len({tuple(a.label for a in b) for b in branches}) == 3
    shared = [b for b in branches if b[0].label == "pick(blue_bottle, red_region)"]
    assert len(shared) >= 2 and shared[0][0].stage is shared[1][0].stage
    assert run.actions in branches
    assert "place(red_bottle, red_region)" != run.actions[1].label
    import json

    alternatives = json.loads(doc_path.read_text())["pipeline"]["symbolic"]["alternatives"]
    assert 3 == len(alternatives) and any(a["solved"] for a in alternatives)
    assert check_solution_file(doc_path)


def test_an_unreachable_region_ends_with_the_object_the_region_and_why(tmp_path, helpers, grasp_db):
    """A region at the far end of a long table, out of the arm's reach: the place fails, the
    pipeline learns (cannot-place bottle far_region), no plan avoids it, and the run ends
    (well within its budget) saying which object, which region and why."""
    data = helpers.read(helpers.SPECS / "pick_place.yaml")
    table = next(o for o in data["objects"] if o["name"] == "table")
    table["shape"]["size"] = [1.6, 1.0, 0.2]
    table["pose"]["xyz"] = [0.9, 0.0, 0.1]
    far = {"name": "far_region", "support": "table", "center": [1.5, 0.25], "size": [0.1, 0.1]}
    _, run, _ = _plan(
        tmp_path,
        helpers,
        grasp_db,
        "pick_place",
        objects=data["objects"],
        regions=[far],
        goal=["on(bottle, far_region)"],
    )

    assert not run.result
    assert ["(cannot-place bottle far_region)"] == run.rounds[0]["facts_added"]
    why = run.explanation()
    assert "bottle" in why and "far_region" in why
    assert why.startswith("action 2 place(bottle, far_region) failed: stage ")
    assert "out of reach" in why and "no symbolic plan reaches the goal" in why
    assert run.result.elapsed < SAFETY_S / 2


@pytest.mark.parametrize("name", ["sort_bottles", "nonmonotonic", "hanoi3", "wash_and_store"])
def test_the_symbolic_plan_is_the_same_in_every_call(name, helpers):
    """Same spec, same plan (the plans above are what the tests check)."""
    spec = load_task_spec(helpers.SPECS / f"{name}.yaml")

    assert plan_symbolic(spec).plan == plan_symbolic(spec).plan
