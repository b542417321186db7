"""The ``tamp symbolic`` command: plans, statistics, JSON, validation, exit codes."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from symbolic.cli import main

from .conftest import REPO

#: Goal (on a x) with y sitting on x: a plan exists (put y away, stack a on x).
STUCK_PROBLEM = """(define (problem a-on-x) (:domain blocksworld) (:objects x y a)
  (:init (ontable x) (on y x) (clear y) (ontable a) (clear a) (handempty))
  (:goal (on a x)))
"""


def test_plans_and_prints_the_plan_and_statistics(domains, capsys) -> None:
    """A solvable example prints the plan, statistics and a valid verdict; exit code 0."""
    code = main(
        [
            str(domains / "manipulation.pddl"),
            str(domains / "pick_pour_place.pddl"),
            "--search",
            "astar",
        ]
    )

    out = capsys.readouterr().out
    assert 0 == code
    assert "(pour bottle glass)" in out
    assert "statistics:" in out
    assert "valid: the plan is valid" in out


def test_json_is_the_last_line(domains, capsys) -> None:
    """With --json the last line is one JSON object with the plan and its length."""
    code = main(
        [str(domains / "manipulation.pddl"), str(domains / "pick_pour_place.pddl"), "--json"]
    )

    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert (0, "solved", 3, True) == (code, report["status"], report["length"], report["valid"])


def test_htn_methods_by_shortcut(domains, capsys) -> None:
    """--htn manipulation decomposes with the shipped YAML methods."""
    code = main(
        [
            str(domains / "manipulation.pddl"),
            str(domains / "pick_pour_place.pddl"),
            "--htn",
            "manipulation",
        ]
    )

    assert 0 == code
    assert "(place bottle table-right)" in capsys.readouterr().out


def test_check_rejects_a_bad_plan_and_names_the_step(domains, tmp_path, capsys) -> None:
    """--check with a plan that pours before picking exits 4 and names step 1."""
    plan = tmp_path / "bad.plan"
    plan.write_text("(pour bottle glass)\n(place bottle table-right)\n")

    code = main(
        [
            str(domains / "manipulation.pddl"),
            str(domains / "pick_pour_place.pddl"),
            "--check",
            str(plan),
        ]
    )

    out = capsys.readouterr().out
    assert 4 == code
    assert "step 1 (pour bottle glass): precondition false: (holding bottle)" in out


def test_a_bad_input_file_is_an_error_with_its_place(tmp_path, capsys) -> None:
    """A domain with a syntax error exits 1 and prints file:line:column."""
    domain = tmp_path / "broken.pddl"
    domain.write_text("(define (domain d)\n  (:predicates (p)\n")

    code = main([str(domain), str(domain)])

    err = capsys.readouterr().err
    assert 1 == code
    assert f"{domain}:3:1: expected ')'" in err


def test_a_missing_file_is_an_error(tmp_path, capsys) -> None:
    """A domain file that does not exist exits 1 with a message naming it."""
    code = main([str(tmp_path / "nope.pddl"), str(tmp_path / "nope.pddl")])

    assert 1 == code
    assert "cannot read" in capsys.readouterr().err


def test_top_k_prints_several_valid_plans(domains, capsys) -> None:
    """--top-k 2 prints two ranked plans, each validated."""
    code = main(
        [str(domains / "manipulation.pddl"), str(domains / "pick_pour_place.pddl"), "--top-k", "2"]
    )

    out = capsys.readouterr().out
    assert 0 == code
    assert "plan 1 (3 steps, cost 3)" in out and "plan 2 " in out
    assert 2 == out.count("valid: the plan is valid")


@pytest.mark.parametrize(
    "limit", [["--time-limit", "-1"], ["--time-limit", "0"], ["--node-limit", "-3"]]
)
def test_a_limit_that_is_not_positive_is_a_usage_error(domains, limit, capsys) -> None:
    """--time-limit -1 or 0 and --node-limit -3 are refused with one error line, exit code 2."""
    with pytest.raises(SystemExit) as caught:
        main([str(domains / "manipulation.pddl"), str(domains / "pick_pour_place.pddl"), *limit])

    errors = [
        line for line in capsys.readouterr().err.splitlines() if line.startswith("tamp symbolic:")
    ]
    assert 2 == caught.value.code
    assert [f"tamp symbolic: error: argument {limit[0]}:"] == [e.split(" must")[0] for e in errors]


def test_htn_without_a_decomposition_does_not_say_unsolvable(domains, tmp_path, capsys) -> None:
    """Methods that decompose nothing report 'no decomposition', not a proof of unsolvability."""
    problem = tmp_path / "a_on_x.pddl"
    problem.write_text(STUCK_PROBLEM)
    methods = tmp_path / "idle_methods.py"
    methods.write_text(
        "from symbolic.htn import MethodLibrary\n"
        "METHODS = MethodLibrary(root=(('achieve-goals',),))\n"
        "METHODS.declare('achieve-goals', lambda state: None)\n"
    )

    code = main([str(domains / "blocksworld.pddl"), str(problem), "--htn", str(methods)])

    out = capsys.readouterr().out
    searched = main([str(domains / "blocksworld.pddl"), str(problem)])
    assert 3 == code
    assert "status: no decomposition (HTN" in out
    assert "does not prove the problem unsolvable" in out
    assert "status: unsolvable" not in out
    assert 0 == searched  # a plan exists


def test_the_same_plan_under_two_hash_seeds(shared) -> None:
    """Eager GBFS on IPC blocks 8-2 gives the same plan and the same counts whatever
    PYTHONHASHSEED is (set order once decided fact numbers: 30 steps under one seed, 22 under
    the other)."""
    blocks = shared / "pddl" / "blocks"
    reports = []
    for seed in ("0", "1"):
        run = subprocess.run(
            [
                sys.executable,
                "-m",
                "symbolic.cli",
                str(blocks / "domain.pddl"),
                str(blocks / "probBLOCKS-8-2.pddl"),
                "--search",
                "gbfs",
                "--json",
            ],
            capture_output=True,
            text=True,
            cwd=REPO,
            env={**os.environ, "PYTHONHASHSEED": seed},
            timeout=120,
            check=True,
        )
        report = json.loads(run.stdout.strip().splitlines()[-1])
        counts = {k: v for k, v in report["statistics"].items() if k != "time_s"}
        reports.append((report["plan"], counts))

    assert reports[0] == reports[1]
