"""``tamp plan`` as a user runs it: a bad spec is one line with file:line and key, exit 2, and
no solution file; a good one prints the plan, the stage table and the best cost."""

from __future__ import annotations

import json

import pytest

from tasks.cli import main


def test_a_bad_spec_plans_nothing(tmp_path, helpers, capsys):
    """A typo in a key: exit 2, one line naming file, line and key, and no file written."""
    text = (helpers.SPECS / "pick_place.yaml").read_text().replace("friction:", "frictoin:")
    spec = tmp_path / "typo.yaml"
    spec.write_text(text)
    out = tmp_path / "out.json"

    code = main(["plan", str(spec), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()

    assert 2 == code
    assert not out.exists()
    assert err[-1].startswith("tamp plan: error: typo.yaml:")
    assert "(objects[1].frictoin): unknown key 'frictoin'; did you mean 'friction'?" in err[-1]


def test_a_good_spec_prints_the_plan_and_writes_the_file(tmp_path, helpers, grasp_db, capsys):
    """pick_place: the plan, the stage table, the best cost, the file; --json ends the output."""
    spec = helpers.spec_copy(tmp_path, "pick_place", grasp_db=grasp_db)
    out = tmp_path / "pp.json"

    code = main(["plan", str(spec), "--out", str(out), "--json"])
    lines = capsys.readouterr().out.strip().splitlines()
    figures = json.loads(lines[-1])

    assert 0 == code
    assert "symbolic plan:" in lines
    assert any(line.startswith("stage ") and "solved" in line for line in lines)
    assert ["pick(bottle, table)", "place(bottle, right_region)"] == figures["plan"]
    assert 1 == figures["solutions"] and out.is_file()


def test_workers_below_one_is_a_usage_error(tmp_path, helpers, capsys):
    """--workers 0: exit 2 with the option named, before the spec is read."""
    spec = tmp_path / "never_read.yaml"

    with pytest.raises(SystemExit) as stop:
        main(["plan", str(spec), "--workers", "0"])
    err = capsys.readouterr().err

    assert 2 == stop.value.code
    assert "--workers must be >= 1, got 0" in err


def test_two_workers_plan_and_say_so(tmp_path, helpers, grasp_db, capsys):
    """pick_place with --workers 2: a solution, and the JSON line reports the workers."""
    spec = helpers.spec_copy(tmp_path, "pick_place", grasp_db=grasp_db)
    out = tmp_path / "pp2.json"

    code = main(["plan", str(spec), "--out", str(out), "--workers", "2", "--json"])
    figures = json.loads(capsys.readouterr().out.strip().splitlines()[-1])

    assert 0 == code
    assert 2 == figures["workers"]
    assert 1 == figures["solutions"] and out.is_file()
