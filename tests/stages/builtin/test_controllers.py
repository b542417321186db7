"""The controller each built-in motion stage puts on its trajectory (stages.Controller): the
gripper closes by force at the end effector's max grasp force and opens by position, moves
are position-controlled, Place lowers compliantly, and a stage's ``controller`` overrides."""

from __future__ import annotations

import pytest

from stages import Controller, Task
from stages.builtin import FixedState, Gripper, MoveRelative, Place, set_robot
from stages.builtin.place import LOWER_CONTROLLER


@pytest.fixture(scope="module")
def start(panda, helpers):
    return helpers.ready_state(panda, helpers.table_scene())


def _solved(panda, start, *stages):
    task = Task("t", FixedState("s", start), *stages)
    set_robot(task, panda)
    task.plan(timeout=10.0)
    for stage in stages:
        assert 1 == len(stage.solutions), [f.comment for f in stage.failures]
    return [stage.solutions[0] for stage in stages]


def test_the_gripper_closes_by_force_and_opens_by_position(panda, start):
    """Close: effort at the Panda's max_grasp_force (70 N per finger); open: position."""
    close, open_ = _solved(panda, start, Gripper("close", "close"), Gripper("open", "open"))

    assert Controller.effort(panda.end_effector().max_grasp_force) == close.controller
    assert Controller.position() == open_.controller


def test_a_move_is_position_controlled_unless_told_otherwise(panda, start):
    """MoveRelative: position by default; ``controller=`` sets another, carried as given."""
    soft = Controller.compliant([300.0] * 7, 15.0)
    plain, told = _solved(
        panda,
        start,
        MoveRelative("up", (0, 0, 1), max_distance=0.02),
        MoveRelative("down", (0, 0, -1), max_distance=0.02, controller=soft),
    )

    assert Controller.position() == plain.controller
    assert soft == told.controller


def test_place_lowers_compliantly():
    """The lowering ends on the support: compliant by default, or the controller given."""
    assert LOWER_CONTROLLER == Place(object="can", support="table").lower.controller_for(True)
    assert Controller.position() == Place(
        object="can", support="table", lower_controller=Controller.position()
    ).lower.controller_for(True)
