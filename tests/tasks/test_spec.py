"""The task spec: the shipped specs load, and bad specs give one clear error (file:line, key)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from tamp.errors import InputError
from tasks.spec import load_task_spec, parse_literal, spec_json_schema, spec_reference

GOOD = """\
objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.5, -0.2]}
    movable: true
    mass: 0.5
    friction: 0.8
regions:
  - {name: right, support: table, center: [0.5, 0.25], size: [0.1, 0.1]}
goal:
  - on(bottle, right)
"""


def _error(text: str) -> str:
    with pytest.raises(InputError) as info:
        load_task_spec("task.yaml", text=text)
    return str(info.value)


def test_the_shipped_specs_load(helpers):
    """Every spec in tasks/specs validates, with its start inside the joint limits."""
    names = sorted(p.stem for p in helpers.SPECS.glob("*.yaml"))
    for path in helpers.SPECS.glob("*.yaml"):
        spec = load_task_spec(path)
        spec.start_q()

    assert {"pick_place", "pick_pour_place"} <= set(names)


def test_an_object_on_a_support_stands_on_its_top():
    """pose.on puts the bottle's lowest point on the table's top (0.2 m): centre at 0.3 m."""
    spec = load_task_spec("task.yaml", text=GOOD)

    np.testing.assert_allclose([0.5, -0.2, 0.3], spec.object("bottle").X_WO[:3, 3], atol=1e-12)
    assert spec.region("right").bounds == pytest.approx((0.45, 0.55, 0.2, 0.3))


def test_a_typo_names_the_nearest_key_with_file_and_line():
    """'frictoin' (line 11) is unknown; the error suggests 'friction'."""
    message = _error(GOOD.replace("friction: 0.8", "frictoin: 0.8"))

    assert message.startswith("task.yaml:11 (objects[1].frictoin)")
    assert "did you mean 'friction'?" in message


def test_a_wrong_type_says_what_was_expected():
    message = _error(GOOD.replace("mass: 0.5", "mass: heavy"))

    assert message.startswith("task.yaml:10 (objects[1].mass)")
    assert "expected a number, got a string 'heavy'" in message


def test_a_negative_size_points_at_the_size():
    message = _error(GOOD.replace("size: [0.6, 1.0, 0.2]", "size: [0.6, -1.0, 0.2]"))

    assert message.startswith("task.yaml:3 (objects[0].shape.size[1])")
    assert "must be > 0" in message


def test_a_missing_reference_is_named():
    """A support that does not exist (with the nearest name), a goal over an unknown region."""
    support = _error(GOOD.replace("pose: {on: table,", "pose: {on: tabel,"))
    goal = _error(GOOD.replace("on(bottle, right)", "on(bottle, left)"))

    assert support.startswith("task.yaml:8 (objects[1].pose.on)")
    assert "did you mean 'table'?" in support
    assert goal.startswith("task.yaml:14 (goal[0])")
    assert "no object or region 'left'" in goal


def test_a_python_tag_is_refused_with_its_line():
    """The safe loader refuses any python tag: nothing is constructed."""
    message = _error(GOOD.replace("mass: 0.5", "mass: !!python/object/apply:os.getcwd []"))

    assert message.startswith("task.yaml:10:")
    assert "python/object/apply" in message


def test_goal_kinds_are_checked():
    """Pouring into a table, or an unknown predicate, is an error before anything plans."""
    kind = _error(GOOD.replace("on(bottle, right)", "poured(bottle, table)"))
    unknown = _error(GOOD.replace("on(bottle, right)", "onn(bottle, right)"))

    assert "'bottle' is not a container" in kind
    assert "unknown predicate 'onn'; did you mean 'on'?" in unknown


def test_a_movable_object_needs_a_mass():
    message = _error(GOOD.replace("    mass: 0.5\n", ""))

    assert "a movable object needs a mass" in message


def test_the_start_is_checked_against_the_robot():
    """An unknown named pose names the known ones; a joint vector of the wrong length says how
    many values the robot needs."""
    bad_pose = load_task_spec("task.yaml", text=GOOD + "start: raedy\n")
    bad_len = load_task_spec("task.yaml", text=GOOD + "start: [0, 0]\n")

    with pytest.raises(
        InputError,
        match=r"task.yaml:16 \(start\): unknown named pose 'raedy'; did you mean 'ready'",
    ):
        bad_pose.start_q()
    with pytest.raises(InputError, match="expected 9 joint values"):
        bad_len.start_q()


def test_literals_read_in_both_forms():
    assert "on(bottle, right)" == str(parse_literal("on(bottle, right)"))
    assert "on(bottle, right)" == str(parse_literal("(on bottle right)"))
    assert "not on(a, b)" == str(parse_literal("not on(a, b)"))
    assert "(not (on a b))" == parse_literal("(not (on a b))").pddl()


def test_the_schema_file_and_the_docs_are_generated_from_the_schema(helpers):
    """tasks/task_spec.schema.json and docs/task_spec.md hold what the schema makes today."""
    root = helpers.SPECS.parents[1]
    schema = json.loads((root / "tasks" / "task_spec.schema.json").read_text())
    docs = (root / "docs" / "task_spec.md").read_text()

    assert spec_json_schema() == schema
    assert spec_reference() in docs


TREE = """\
stages:
  type: serial
  name: t
  children:
    - {type: current_state, name: start}
    - {type: connect, name: go}
    - {type: pick, name: pick, object: bottle}
    - {type: connect, name: carry}
    - {type: place, name: place, object: bottle, "on": right, monitored: pick}
"""


def test_an_explicit_stage_tree_needs_no_goal():
    """With stages the goal may be left out; the tree is kept as validated data."""
    spec = load_task_spec("task.yaml", text=GOOD.replace("goal:\n  - on(bottle, right)\n", TREE))

    assert () == spec.goal
    assert ["start", "go", "pick", "carry", "place"] == [c["name"] for c in spec.stages["children"]]


def test_stage_tree_references_are_checked():
    """An unknown stage type, a place on an unknown region, a monitored stage that does not
    exist: each one error with its line and key."""
    base = GOOD.replace("goal:\n  - on(bottle, right)\n", TREE)
    kind = _error(base.replace("type: connect, name: go", "type: conect, name: go"))
    where = _error(base.replace('"on": right', '"on": rihgt'))
    monitored = _error(base.replace("monitored: pick", "monitored: pik"))
    neither = _error(GOOD.replace("goal:\n  - on(bottle, right)\n", ""))

    assert "(stages.children[1].type): expected one of" in kind and "'connect'?" in kind
    assert "(stages.children[4].on): no object or region 'rihgt'; did you mean 'right'?" in where
    assert "(stages.children[4].monitored): no stage named 'pik'" in monitored
    assert "missing key 'goal'" in neither


def test_template_errors_are_located():
    """An unknown placeholder, an unknown key in a template, a reference that is wrong once
    the plan fills it in: each one error at the template's line."""
    base = GOOD + (
        "templates:\n"
        "  pick:\n"
        "    type: serial\n"
        "    name: take {object}\n"
        "    children:\n"
        "      - {type: connect, name: go}\n"
        "      - {type: pick, name: grab, object: '{object}'}\n"
    )
    placeholder = _error(base.replace("take {object}", "take {thing}"))
    key = _error(base.replace("name: grab,", "nmae: grab,"))
    spec = load_task_spec(
        "task.yaml", text=base.replace("object: '{object}'", "object: '{support}'")
    )

    assert "unknown placeholder {thing}; known: {k}, {object}, {support}" in placeholder
    assert "(templates.pick.children[1].nmae): unknown key 'nmae'; did you mean 'name'?" in key
    with pytest.raises(InputError, match=r"templates.pick.children\[1\].object\): 'table' is not"):
        spec.template("pick", ("bottle", "table"), 1)


def test_spec_facts_are_checked_with_their_line():
    """planning.symbolic.facts: unknown predicates, unknown names and wrong kinds are refused
    with the file, the line and the key; washes needs a support."""
    base = (
        "objects:\n"
        "  - {name: table, shape: {type: box, size: [1, 1, 0.2]}, pose: {xyz: [0.5, 0, 0.1]},\n"
        "     role: support}\n"
        "  - {name: a, shape: {type: box, size: [0.05, 0.05, 0.05]}, movable: true, mass: 0.1,\n"
        "     pose: {on: table, xy: [0.5, 0]}}\n"
        "goal:\n  - on(a, table)\n"
        "planning:\n"
        "  symbolic:\n"
        "    facts:\n"
    )
    cases = {
        "      - cannot-plase(a, table)\n": "t.yaml:10 (planning.symbolic.facts[0]): unknown "
        "predicate 'cannot-plase'; did you mean 'cannot-place'?",
        "      - blocked(b)\n": "no object or region 'b'",
        "      - exclusive(table)\n": "'table' is not a region",
    }
    for line, message in cases.items():
        with pytest.raises(InputError, match=re.escape(message)):
            load_task_spec("t.yaml", text=base + line)
    washer = base.replace("movable: true, mass: 0.1,", "movable: true, mass: 0.1, washes: true,")
    with pytest.raises(InputError, match=r"must be a support \(role: support\)"):
        load_task_spec("t.yaml", text=washer + "      - blocked(a)\n")
