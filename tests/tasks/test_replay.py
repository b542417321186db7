"""The physics replay (tasks.replay): the planned pick-pour-place holds the bottle by friction
alone, pours the liquid into the glass and stands the bottle in its region; a grasp that does
not close fails at the segment where the bottle is lost; the same file and seed give the same
report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tasks.pipeline import run_pipeline
from tasks.replay import ReplayReport, main, replay_solution
from tasks.spec import load_task_spec

SPEC = Path(__file__).resolve().parents[2] / "tasks" / "specs" / "pick_pour_place.yaml"

#: Where the liquid reaches (docs/replay.md, "Figures"): the plan pours from beside the glass
#: with the mouth just inside its near rim and the hand at the bottle's middle; 30 of 30
#: spheres end in the glass (seeds 0 to 3).
LIQUID_IN_GLASS_REACHED = 0.9


@pytest.fixture(scope="module")
def solution_file(tmp_path_factory) -> Path:
    run = run_pipeline(load_task_spec(str(SPEC)), solutions=1, seed=0, timeout=300)
    assert run.result.solutions, run.explanation()
    path = tmp_path_factory.mktemp("replay") / "pick_pour_place.json"
    run.write(path)
    return path


@pytest.fixture(scope="module")
def report(solution_file) -> ReplayReport:
    return replay_solution(solution_file, seed=0)


def _without_wall_clock(report: ReplayReport) -> dict:
    data = report.to_dict()
    del data["wall_seconds"], data["sim_speed"]
    return data


def test_the_bottle_ends_upright_where_the_plan_puts_it(report):
    """Held by friction alone through pick, pour and place: within 2 cm and 10 deg, upright,
    and never more than 1 cm from its planned pose."""
    bottle = report.object("bottle")

    assert bottle.ok, report.reasons
    assert bottle.position_error < 0.02
    assert bottle.tilt_error < 10.0
    assert bottle.upright
    assert bottle.first_drift_segment is None
    assert [] == [s.stage_name for s in report.segments if s.max_drift.get("bottle", 0) > 0.01]


def test_the_liquid_is_counted_and_judged(report):
    """Every sphere is somewhere; the target is the glass; the verdict follows the fraction
    in it."""
    (liquid,) = report.liquid

    assert "bottle" == liquid.source
    assert 30 == liquid.particles
    assert "glass" == liquid.target
    assert 1.0 == pytest.approx(sum(liquid.fractions.values()))
    assert liquid.in_target >= LIQUID_IN_GLASS_REACHED
    assert (liquid.in_target >= 0.9) == report.success


def _edited(solution_file: Path, folder: Path, edit) -> Path:
    data = json.loads(solution_file.read_text())
    best = next(s for s in data["solutions"] if not s["failed"])
    (close,) = [seg for seg in best["segments"] if seg["stage_name"] == "close gripper"]
    edit(close)
    path = folder / "edited.json"
    path.write_text(json.dumps(data))
    return path


def test_a_grasp_left_open_fails_and_names_the_segment(solution_file, tmp_path):
    """Close-gripper targets left wide open: the bottle stays on the table when the hand lifts,
    and the verdict names the bottle and the segment. (A close replayed as a plain position
    move, no squeeze, holds this plan's side grasp: the fingers' collision hulls wedge the
    bottle at its middle and free it on release; docs/replay.md, "Limits".)"""
    expected = "lift object"

    def edit(segment: dict) -> None:
        positions = segment["trajectory"]["positions"]
        segment["trajectory"]["positions"] = [[0.04] * len(row) for row in positions]
        segment["trajectory"].pop("velocities", None)

    report = replay_solution(_edited(solution_file, tmp_path, edit), seed=0)
    bottle = report.object("bottle")

    assert not report.success
    assert not bottle.ok
    assert expected == bottle.first_drift_stage
    assert any("bottle" in r and f"{expected!r}" in r for r in report.reasons), report.reasons


def test_the_same_file_and_seed_give_the_same_report(solution_file, report):
    """Deterministic: nothing but the wall-clock figures changes between two replays."""
    again = replay_solution(solution_file, seed=0)

    assert _without_wall_clock(report) == _without_wall_clock(again)


def test_the_command_prints_the_verdict_and_ends_with_json(solution_file, report, capsys):
    """``tamp simulate FILE --json``: the table, the verdict, a JSON last line; the exit code
    follows the verdict."""
    code = main([str(solution_file), "--json"])
    out = capsys.readouterr().out.strip().splitlines()
    data = json.loads(out[-1])

    assert (0 if report.success else 1) == code
    assert any(line.startswith("verdict: ") for line in out)
    assert _without_wall_clock(report) == {
        k: v for k, v in data.items() if k not in ("wall_seconds", "sim_speed")
    }
