"""The same spec and seed give the same solutions with 1 and 2 stage workers
(``run_pipeline(plan_workers=N)``, ``Task.plan(workers=N)``), on the pick-pour-place task."""

from __future__ import annotations

import numpy as np

from tasks.pipeline import run_pipeline


def _motions(solution) -> list[np.ndarray]:
    return [s.trajectory.positions for s in solution.sub_trajectories() if s.trajectory is not None]


def test_one_and_two_workers_give_the_same_solutions(planned):
    """pick_pour_place, seed 0, 4 solutions (the budget is a safety stop: the runs end on the
    solution count): with 2 workers the workers ran jobs, and every solution has the same
    cost and the same motions as with 1."""
    run, _ = planned["pick_pour_place"]
    one = run_pipeline(run.spec, solutions=4, timeout=300.0, seed=0, plan_workers=1)
    two = run_pipeline(run.spec, solutions=4, timeout=300.0, seed=0, plan_workers=2)

    assert one.result.jobs is None
    assert two.result.jobs is not None and two.result.jobs.submitted > 0
    assert two.result.jobs.errors == 0 and two.result.jobs.worker_deaths == 0
    assert len(one.result.solutions) == 4
    assert one.result.costs == two.result.costs
    for a, b in zip(one.result.solutions, two.result.solutions, strict=True):
        first, second = _motions(a), _motions(b)
        assert len(first) == len(second)
        for x, y in zip(first, second, strict=True):
            np.testing.assert_array_equal(x, y)
