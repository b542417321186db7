"""Facts from geometry: the symbolic state is derived from the scene, never written by hand."""

from __future__ import annotations

from tamp.core.kinematics import attach_object
from tamp.core.state import RobotState
from tasks.facts import scene_facts, symbolic_problem
from tasks.pipeline import plan_symbolic
from tasks.spec import load_task_spec

STACK = """\
objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0, 0.1]}
    role: support
  - {name: a, shape: {type: box, size: [0.04, 0.04, 0.04]}, movable: true, mass: 0.1,
     pose: {on: table, xy: [0.5, 0.2]}}
  - {name: b, shape: {type: box, size: [0.04, 0.04, 0.04]}, movable: true, mass: 0.1,
     pose: {on: a, xy: [0.5, 0.2]}}
  - {name: c, shape: {type: box, size: [0.04, 0.04, 0.04]}, movable: true, mass: 0.1,
     pose: {xyz: [0.5, -0.2, 0.35]}}
regions:
  - {name: left, support: table, center: [0.5, 0.2], size: [0.2, 0.2]}
goal:
  - on(a, b)
"""


def test_on_clear_and_regions_come_from_the_poses():
    """b stands on a, a on the table and in the region around it; c floats (on nothing)."""
    state = scene_facts(load_task_spec("stack.yaml", text=STACK))

    assert state.holds("on", "a", "table")
    assert state.holds("on", "a", "left")
    assert state.holds("on", "b", "a")
    assert not state.holds("on", "b", "table")
    assert state.holds("clear", "b") and not state.holds("clear", "a")
    assert not any(p == "on" and a[0] == "c" for p, a in state.facts)
    assert state.holds("hand-empty")
    assert state.holds("part-of", "left", "table")
    assert state.holds("stackable", "a")


def test_holding_comes_from_the_attached_objects(helpers):
    """With the bottle attached to the hand: (holding bottle), no (hand-empty), no (on ...)."""
    spec = load_task_spec(helpers.SPECS / "pick_place.yaml")
    robot = spec.robot
    start = RobotState(spec.scene(), spec.start_q(), robot.joint_names)
    held = attach_object(robot, start, "bottle", "panda_hand")
    state = scene_facts(spec, held)

    assert state.holds("holding", "bottle")
    assert not state.holds("hand-empty")
    assert not state.holds("on", "bottle", "table")


def test_filled_and_fixed_containers(helpers):
    """The bottle holds liquid; the glass is a fixed container: blocked (never picked)."""
    state = scene_facts(load_task_spec(helpers.SPECS / "pick_pour_place.yaml"))

    assert state.holds("filled", "bottle") and not state.holds("filled", "glass")
    assert state.holds("blocked", "glass")
    assert state.holds("on", "glass", "table")


def test_the_goal_decides_the_actions(helpers):
    """The pick-pour-place scene with only on(bottle, right_region) plans no pour; with the
    pour in the goal the plan is pick, pour, place; stacking a on b first moves b off a."""
    spec = load_task_spec(helpers.SPECS / "pick_pour_place.yaml")
    only_place = load_task_spec(
        spec.path,
        text=spec.path.read_text().replace("  - poured(bottle, glass)\n", ""),
    )
    full = [str(s) for s in plan_symbolic(spec).plan.steps]
    place = [str(s) for s in plan_symbolic(only_place).plan.steps]
    stack = [str(s) for s in plan_symbolic(load_task_spec("stack.yaml", text=STACK)).plan]

    assert ["(pick bottle table)", "(pour bottle glass)", "(place bottle right_region)"] == full
    assert ["(pick bottle table)", "(place bottle right_region)"] == place
    assert "(unstack b a)" == stack[0] and "(stack a b)" == stack[-1]


def test_the_problem_text_is_independent_of_hashing(helpers):
    """Objects and facts are sorted: the same spec gives the same PDDL text."""
    spec = load_task_spec(helpers.SPECS / "pick_pour_place.yaml")

    assert symbolic_problem(spec, scene_facts(spec)) == symbolic_problem(spec, scene_facts(spec))


def test_htn_methods_give_the_searchs_plan_for_pick_pour_place(helpers):
    """planning.symbolic.htn: the manipulation methods decompose the pick-pour-place goal into
    the same plan the A* search finds, and it validates."""
    path = helpers.SPECS / "pick_pour_place.yaml"
    text = path.read_text().replace("planning:\n", "planning:\n  symbolic: {htn: true}\n", 1)
    htn = plan_symbolic(load_task_spec(path, text=text))
    search = plan_symbolic(load_task_spec(path))

    assert "htn" == htn.algorithm
    assert [str(s) for s in search.plan.steps] == [str(s) for s in htn.plan.steps]


TOWER = """\
objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0, 0.1]}
    role: support
  - name: rack
    shape: {type: box, size: [0.2, 0.2, 0.05]}
    pose: {on: table, xy: [0.5, -0.3]}
    role: support
    washes: true
  - {name: big, shape: {type: box, size: [0.07, 0.07, 0.04]}, movable: true, mass: 0.1,
     pose: {on: table, xy: [0.5, 0.2]}}
  - {name: same, shape: {type: box, size: [0.07, 0.07, 0.04]}, movable: true, mass: 0.1,
     pose: {on: table, xy: [0.4, 0.0]}}
  - {name: small, shape: {type: box, size: [0.05, 0.05, 0.04]}, movable: true, mass: 0.1,
     pose: {on: big, xy: [0.5, 0.2]}}
regions:
  - {name: peg, support: table, center: [0.5, 0.2], size: [0.02, 0.02], exclusive: true}
  - {name: free_peg, support: table, center: [0.6, 0.0], size: [0.02, 0.02], exclusive: true}
  - {name: slot, support: rack, center: [0.5, -0.3], size: [0.04, 0.04]}
goal:
  - on(small, same)
planning:
  symbolic:
    facts:
      - cannot-place(small, table)
"""


def test_fits_on_exclusive_full_and_washer_come_from_the_geometry():
    """A block fits on one no smaller (equal sizes within 2 mm), never on a smaller one; an
    exclusive region with a block in it is full, an empty one is not; the washing rack's
    region is the washer (not the rack itself); the spec's own facts reach the problem."""
    spec = load_task_spec("tower.yaml", text=TOWER)
    state = scene_facts(spec)

    assert state.holds("fits-on", "small", "big") and state.holds("fits-on", "same", "big")
    assert state.holds("fits-on", "big", "same")
    assert not state.holds("fits-on", "big", "small")
    assert state.holds("exclusive", "peg") and state.holds("full", "peg")
    assert state.holds("exclusive", "free_peg") and not state.holds("full", "free_peg")
    assert state.holds("washer", "slot") and not state.holds("washer", "rack")
    result = plan_symbolic(spec)
    assert "(cannot-place small table)" in result.problem_text
    assert ["unstack(small,big)", "stack(small,same)"] == [
        f"{s.name}({','.join(s.args)})" for s in result.plan.steps
    ]


def test_an_exclusive_region_is_cleared_before_anything_is_placed_in_it():
    """The goal puts small in peg, where big stands: big must leave the peg first."""
    spec = load_task_spec(
        "tower.yaml", text=TOWER.replace("  - on(small, same)", "  - on(same, peg)")
    )
    steps = [f"{s.name}({','.join(s.args)})" for s in plan_symbolic(spec).plan.steps]

    assert steps.index("place(same,peg)") > steps.index("pick(big,peg)")


def test_htn_methods_give_the_searchs_plan_on_every_shipped_goal(helpers):
    """With planning.symbolic.htn the methods decompose every shipped task's goal into the same
    plan as the A* search (the Sussman anomaly included: misplaced blocks come off first and
    towers are built from the bottom); hanoi3 has no decomposition and falls back to A*."""
    import dataclasses

    for name in (
        "pick_place",
        "pick_pour_place",
        "blocks_sussman",
        "cluttered_pick",
        "sort_bottles",
        "nonmonotonic",
        "wash_and_store",
        "hanoi3",
    ):
        spec = load_task_spec(helpers.SPECS / f"{name}.yaml")
        plans = {}
        for htn in (True, False):
            planning = dict(spec.planning)
            planning["symbolic"] = dict(planning["symbolic"], htn=htn)
            result = plan_symbolic(dataclasses.replace(spec, planning=planning))
            plans[htn] = (result.algorithm, result.plan.steps)
        assert plans[True][1] == plans[False][1], name
        assert ("astar" if name == "hanoi3" else "htn") == plans[True][0], name
