"""Planner conformance, OMPL-style: every planner of the registry on the same shared problems,
held to its own thresholds of success, planning time and path length.

The problems are the first of each shared MotionBenchMaker set (``../shared/benchmarks/mbm``:
bookshelf_small, box, table_pick), planned with seeds 0 and 1. Like OMPL's own planner tests
(``test/geometric/solvers``), each planner declares what it must reach: how many of the six
runs it solves (at least), the median planning time of its solved runs (s), and the largest
length of its paths after simplification as a ratio to the straight joint-space line from start
to goal (rad/rad). Every returned path must be free under the checker's continuous motion check (the
independent dense exact check of every planner's paths is ``test_planners.py``'s, on its own
scenes: here it would cost 2-3 s a path).

The thresholds were set from runs on a 2-core machine under load 7 (other work beside it),
with room: the success counts are what every run gave under load (the unidirectional RRTs solve
only table_pick in their time limit, as in the MotionBenchMaker papers; KPIECE and EST solve box
too when the machine is quiet, which a count "at least" allows); the time bounds are at least
ten times the measured medians, so a busy machine does not decide the verdict (the planning
time figures themselves are ``tamp bench mbm --planner NAME``'s); the length bounds are about
15 % above the largest measured ratio (2.2 for the planners whose solved set depends on the
load).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from tamp.bench.mbm_data import MBMProblem, load_mbm_sets
from tamp.bench.mbm_run import run_problem
from tamp.motion.planning import PLANNERS


@dataclass(frozen=True)
class Conformance:
    """What a planner must reach on the six runs (see the module docstring)."""

    #: runs solved, of 6
    solved: int
    #: median planning time of the solved runs (s)
    median_s: float
    #: the largest path length after simplification / straight-line length of a solved run
    length_ratio: float
    #: each run's time limit (s), a safety stop for the planners that solve all six; the weak
    #: planners fail in it, at its cost
    time_limit: float = 10.0


#: per planner; measured (load 7): runs solved, median ms, largest length ratio in the comments
THRESHOLDS: dict[str, Conformance] = {
    "rrt_connect": Conformance(6, 0.5, 1.5),  # 6, 2 ms, 1.31
    "ompl_rrt_connect": Conformance(6, 0.5, 1.5),  # 6, 5 ms, 1.27
    "rrt": Conformance(2, 1.0, 2.2, time_limit=1.0),  # 2 (table_pick), 1.00
    "prm": Conformance(6, 1.5, 1.95),  # 6, 50 ms, 1.68
    "prm_star": Conformance(6, 1.5, 1.75),  # 6, 39 ms, 1.52
    "rrt_star": Conformance(2, 1.0, 2.2, time_limit=1.0),  # 2 (table_pick), 1.00
    "informed_rrt_star": Conformance(2, 1.0, 2.2, time_limit=1.0),  # 2 (table_pick), 1.00
    "bit_star": Conformance(6, 1.0, 1.85),  # 6, 18 ms, 1.61
    "aorrtc": Conformance(6, 0.5, 1.9),  # 6, 10 ms, 1.65
    "fmt": Conformance(6, 5.0, 1.65),  # 6, 522 ms, 1.41
    "kpiece": Conformance(
        4, 2.5, 2.2, time_limit=3.0
    ),  # 4 (box in 1.3-1.7 s when quiet), 349 ms, 1.63
    "bkpiece": Conformance(6, 0.5, 2.05),  # 6, 9 ms, 1.78
    "lbkpiece": Conformance(6, 0.5, 2.2),  # 6, 11 ms, 1.90
    "est": Conformance(4, 1.5, 2.2, time_limit=3.0),  # 4 (not box), 108 ms, 1.12
    "biest": Conformance(6, 1.0, 2.1),  # 6, 18 ms, 1.84
}


@pytest.fixture(scope="module")
def problems() -> list[MBMProblem]:
    return [
        found[0] for found in load_mbm_sets(None, ["bookshelf_small", "box", "table_pick"]).values()
    ]


def test_every_planner_has_thresholds() -> None:
    """A planner added to the registry must declare its thresholds here."""
    assert set(PLANNERS) == set(THRESHOLDS)


@pytest.mark.parametrize("planner", PLANNERS)
def test_planner_meets_its_thresholds(planner: str, problems: list[MBMProblem]) -> None:
    """Six runs (three shared problems, seeds 0 and 1): solved count, median planning time of
    the solved runs, mean length ratio, and every path certified by continuous checks."""
    want = THRESHOLDS[planner]
    rows = []
    for problem in problems:
        for seed in (0, 1):
            row = run_problem(
                problem, planner=planner, time_limit=want.time_limit, seed=seed, validate=False
            )
            line = float(np.linalg.norm(problem.goals[0] - problem.start))
            rows.append((problem.name, seed, row, line))
    solved = [(name, seed, row, line) for name, seed, row, line in rows if row["solved"]]
    report = [(name, seed, row["status"], round(row["ms"], 1)) for name, seed, row, _ in rows]

    assert len(solved) >= want.solved, report
    assert all(row["certified"] for _, _, row, _ in solved), report
    median_s = float(np.median([row["ms"] for _, _, row, _ in solved])) / 1e3
    assert median_s <= want.median_s, report
    ratio = max(row["length_after"] / line for _, _, row, line in solved)
    assert ratio <= want.length_ratio, (ratio, report)
