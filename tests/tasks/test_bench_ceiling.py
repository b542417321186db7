"""The machine's ceiling for two-way parallel planning (``tamp bench tasks --ceiling``)."""

from __future__ import annotations

import math

from tasks.bench import SPECS_DIR
from tasks.bench_ceiling import measure_two_copies


def test_two_copies_plan_the_task_at_once_and_report_the_ceiling() -> None:
    figures = measure_two_copies(SPECS_DIR / "pick_place.yaml", repeat=1, runs=1)
    alone = figures["ten_solutions_s_alone"]
    both = figures["ten_solutions_s_two_copies"]
    assert alone > 0.0 and both > 0.0
    assert math.isclose(figures["two_copies_ceiling"], both / (2.0 * alone))
