"""tamp bench mbm --ray: the same problems, the same verdicts, on a local Ray of 2 workers
(needs Ray and the shared MotionBenchMaker data)."""

from __future__ import annotations

import pytest


def test_ray_workers_give_the_verdicts_of_one_process() -> None:
    """Three problems of one set planned in this process and on 2 Ray workers: the same
    solved / path-valid verdict for each, and the throughput figures both present."""
    pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'tamp[ray]'")
    from tamp.bench.mbm_data import benchmarks_dir
    from tamp.bench.mbm_ray import run_ray

    if not (benchmarks_dir() / "mbm").is_dir():
        pytest.skip(f"MotionBenchMaker data not found in {benchmarks_dir() / 'mbm'}")
    figures = run_ray(sets=["table_pick"], limit=3, workers=2, time_limit=30.0)

    assert 3 == figures["problems"] == figures["solved"] == figures["path_valid"]
    assert figures["same_verdicts"], figures["differences"]
    assert figures["problems_per_s"] > 0 and figures["problems_per_s_one_process"] > 0
