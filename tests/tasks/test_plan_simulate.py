"""``tamp plan --simulate`` as a user runs it: every solution is replayed in physics, its
verdict and track are stored in the solution file, and the best by physics is reported."""

from __future__ import annotations

import json

from stages.record import read_solution_file
from tasks.cli import main


def test_plan_simulate_stores_a_verdict_per_solution(tmp_path, helpers, grasp_db, capsys):
    """pick_place, 2 solutions: one ``physics`` line each, both stored in the file with a track
    of the bottle; the JSON line says the verdicts, the ranking and the best."""
    spec = helpers.spec_copy(tmp_path, "pick_place", grasp_db=grasp_db)
    out = tmp_path / "pp.json"

    code = main(["plan", str(spec), "--out", str(out), "--solutions", "2", "--simulate", "--json"])
    lines = capsys.readouterr().out.strip().splitlines()
    figures = json.loads(lines[-1])
    solutions = read_solution_file(out).successes
    physics = [s.physics for s in solutions]

    assert 0 == code
    assert 2 == len([line for line in lines if line.startswith("physics: solution ")])
    assert [p.verdict for p in physics] == figures["physics"]["verdicts"]
    assert sorted(figures["physics"]["order"]) == [0, 1]
    assert figures["physics"]["best"] == next(
        (k for k in figures["physics"]["order"] if physics[k]), None
    )
    for solution, p in zip(solutions, physics, strict=True):
        assert p.track.t[-1] > solution.duration
        assert (len(p.track.t), 7) == p.track.objects["bottle"].shape
