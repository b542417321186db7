"""The physics replay (tasks.replay): the planned pick-pour-place holds the bottle by friction
alone, pours the liquid into the glass and stands the bottle in its region; a grasp that does
not close fails at the segment where the bottle is lost; a grasp closed by force holds a
bottle thinner than its model where one closed to a position does not; the same file and seed
give the same report; ``--write`` stores the verdict and the track in the file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stages.record import read_solution_file
from tasks.pipeline import run_pipeline
from tasks.replay import ReplayReport, main, physics_order, replay_solution, simulate_solutions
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


WALL_CLOCK = ("wall_seconds", "sim_speed", "cpu_seconds")


def _without_wall_clock(report: ReplayReport) -> dict:
    data = report.to_dict()
    for key in WALL_CLOCK:
        del data[key]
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


def _edited(solution_file: Path, folder: Path, edit, scene_edit=None) -> Path:
    data = json.loads(solution_file.read_text())
    best = next(s for s in data["solutions"] if not s["failed"])
    (close,) = [seg for seg in best["segments"] if seg["stage_name"] == "close gripper"]
    edit(close)
    if scene_edit is not None:
        for scene in data["scenes"]:
            scene_edit(scene)
    path = folder / "edited.json"
    path.write_text(json.dumps(data))
    return path


def test_the_stages_declare_a_controller_per_phase(solution_file):
    """Position for transit, transfer, lift, pour and retreat; effort at the Panda's 70 N for
    the close; compliant for the lowering that ends on the table; an open by position."""
    best = read_solution_file(solution_file).successes[0]
    driven = {s.stage_name: s.controller.to_dict() for s in best.segments if s.controller}

    assert {"type": "effort", "force": 70.0} == driven["close gripper"]
    assert "compliant" == driven["lower object"]["type"]
    assert {"position"} == {
        driven[name]["type"]
        for name in ("transit", "approach object", "lift object", "pour", "open gripper")
    }
    assert {s.kind for s in best.segments if s.controller} == {"trajectory"}


def _thinner_bottle(scene: dict) -> None:
    """The bottle 4 mm thinner (radius 31 mm) than the model the plan closed the fingers on."""
    for obj in scene.get("objects", []) + [a["object"] for a in scene.get("attached", [])]:
        if obj["name"] == "bottle":
            obj["shape"]["radius"] = 0.031


def test_a_grasp_closed_by_force_holds_a_thinner_bottle(solution_file, tmp_path):
    """The plan closes the fingers where they touch a 35 mm bottle; the world's is 31 mm.
    Driven by force (the close's declared effort controller) they close on it and lift it."""
    path = _edited(solution_file, tmp_path, lambda close: None, _thinner_bottle)

    report = replay_solution(path, seed=0)
    bottle = report.object("bottle")

    assert (
        "effort" == next(s for s in report.segments if s.stage_name == "close gripper").controller
    )
    assert None is bottle.first_drift_segment, report.reasons
    assert bottle.ok, report.reasons


def test_a_grasp_closed_to_a_position_drops_the_thinner_bottle(solution_file, tmp_path):
    """The same file with the close driven to its planned positions: 4 mm short on each side,
    the fingers never touch, and the bottle stays on the table when the hand lifts."""

    def to_position(close: dict) -> None:
        close["controller"] = {"type": "position"}

    report = replay_solution(_edited(solution_file, tmp_path, to_position, _thinner_bottle))
    bottle = report.object("bottle")

    assert not report.success
    assert "lift object" == bottle.first_drift_stage
    assert any("bottle" in r and "'lift object'" in r for r in report.reasons), report.reasons


def test_write_stores_the_verdict_and_the_track(solution_file, report, tmp_path, capsys):
    """``tamp simulate FILE --write``: the solution record's ``physics`` holds the verdict, the
    reasons and the objects' and spheres' simulated poses at about 24 Hz on the plan's clock."""
    path = tmp_path / "written.json"
    path.write_text(solution_file.read_text())

    code = main([str(path), "--write"])
    best = read_solution_file(path).successes[0]
    physics, track = best.physics, best.physics.track
    capsys.readouterr()

    assert (0 if report.success else 1) == code
    assert ("success" if report.success else "failure") == physics.verdict
    assert list(report.reasons) == list(physics.reasons)
    assert report.first_drift_segment == physics.first_drift_segment
    assert 0.0 == track.t[0] and track.t[-1] == pytest.approx(best.duration + 0.5, abs=1e-4)
    assert 23.0 < (len(track.t) - 1) / track.t[-1] < 25.0
    assert (len(track.t), 7) == track.objects["bottle"].shape
    assert (len(track.t), 30, 3) == track.liquid["bottle"].shape
    assert track.objects["bottle"][0, :3] == pytest.approx(
        read_solution_file(path).initial_scene.object("bottle").X_WO[:3, 3], abs=1e-3
    )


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
    assert _without_wall_clock(report) == {k: v for k, v in data.items() if k not in WALL_CLOCK}


def test_simulating_every_solution_marks_the_failures_and_ranks_by_physics(solution_file, tmp_path):
    """Two solutions, the cheaper with its grasp left open: it is marked a failure in the file
    (where: the segment and stage), the other a success, and the ranking puts the one that
    passes first."""
    data = json.loads(solution_file.read_text())
    best = next(s for s in data["solutions"] if not s["failed"])
    broken = json.loads(json.dumps(best))
    (close,) = [seg for seg in broken["segments"] if seg["stage_name"] == "close gripper"]
    close["trajectory"]["positions"] = [[0.04] * 2 for _ in close["trajectory"]["positions"]]
    close["trajectory"].pop("velocities", None)
    broken["id"], broken["cost"] = 10_000, best["cost"] - 1.0  # cheaper: listed first
    lift = next(i for i, s in enumerate(broken["segments"]) if s["stage_name"] == "lift object")
    data["solutions"].insert(0, broken)
    path = tmp_path / "two.json"
    path.write_text(json.dumps(data))

    reports = simulate_solutions(path, seed=0)
    costs = [s.cost for s in read_solution_file(path).successes]
    stored = [s.physics for s in read_solution_file(path).successes]

    assert [False, True] == [bool(r) for r in reports]
    assert [1, 0] == physics_order(reports, costs)
    assert ["failure", "success"] == [p.verdict for p in stored]
    assert lift == stored[0].first_drift_segment
    assert any(f"segment {lift} ('lift object'" in r for r in stored[0].reasons), stored[0].reasons
