"""The physics replay of the xArm 6 (tasks.replay, issue 21), on the best of ten planned
pick-pour-place solutions (seed 0; the spec's annotated grasp: no grasp trials), as
``tamp bench tasks`` replays it:

- its URDF damps every arm joint (``<dynamics damping="1.0">``), which pybullet applies as an
  explicit torque; with the motors off for Place's compliant ``lower object``, that torque
  made the light wrist (joint6, 0.0016 kg m^2) flip its speed every step and the bottle fell
  from the hand. The compliant controller now applies the joints' own damping implicitly;
- the open after it started from the planned close (the model's contact, 0.024 rad more
  closed than where the squeezed drive joint stopped), a step its motor took with 50 N m: the
  pads pressed harder, let go unevenly, and the bottle slid onto a finger that dragged it
  9.8 cm on the retreat. The open now starts where the fingers are."""

from __future__ import annotations

import pytest

from tasks.pipeline import run_pipeline
from tasks.replay import ReplayReport, replay_solution
from tasks.spec import load_task_spec

#: The largest drift (m) of the bottle in the compliant lowering: 0.2 cm measured
#: (docs/replay.md, "The controllers"); 1 cm is the replay's own drift limit.
LOWER_DRIFT_REACHED = 0.01
#: The largest drift (m) of the bottle in the open and the retreat after it: 0.18 cm measured.
RELEASE_DRIFT_REACHED = 0.005


@pytest.fixture(scope="module")
def xarm_report(tmp_path_factory, helpers, grasp_db) -> ReplayReport:
    folder = tmp_path_factory.mktemp("replay_xarm6")
    spec = load_task_spec(helpers.spec_copy(folder, "pick_pour_place_xarm6", grasp_db=grasp_db))
    # the budget is a safety stop only: the run ends at the tenth solution
    run = run_pipeline(spec, solutions=10, timeout=300.0, seed=0)
    assert run.result.solutions, run.explanation()
    return replay_solution(run.write(folder / "pick_pour_place_xarm6.json"), seed=0)


def test_the_xarm_pick_pour_place_replays_successfully(xarm_report: ReplayReport) -> None:
    """The bottle stays in the xArm's hand through the pour and stands in its region."""
    bottle = xarm_report.object("bottle")

    assert xarm_report.success, xarm_report.reasons
    assert bottle.first_drift_segment is None


def test_the_open_lets_go_of_the_bottle_where_it_stands(xarm_report: ReplayReport) -> None:
    """The open and the retreat leave the bottle where the lowering put it: 0.2 cm measured
    (0.7 cm in the open and 9.8 cm on the retreat when the open started from the plan)."""
    drift = {s.stage_name: s.max_drift["bottle"] for s in xarm_report.segments}

    assert drift["open gripper"] < RELEASE_DRIFT_REACHED
    assert drift["retreat"] < RELEASE_DRIFT_REACHED


def test_the_compliant_lowering_keeps_the_bottle_where_the_plan_has_it(
    xarm_report: ReplayReport,
) -> None:
    """Place's lowering is driven by the compliant controller (torques, motors off: where the
    explicit damping blew up), and the bottle follows the plan within the drift limit."""
    lower = [s for s in xarm_report.segments if s.stage_name == "lower object"]

    assert ["compliant"] == [s.controller for s in lower]
    assert lower[0].max_drift["bottle"] < LOWER_DRIFT_REACHED
