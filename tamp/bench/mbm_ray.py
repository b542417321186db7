"""``tamp bench mbm --ray [ADDRESS] --workers N``: the MotionBenchMaker benchmark spread over Ray.

Every problem is planned twice in one run, with the same seeds: first one after the other in this
process (the baseline), then on ``N`` Ray workers (actors, one CPU each; without an address a
local Ray of ``N`` CPUs, with one an existing cluster). Each side is warmed up (kernels compiled
or loaded, one problem planned) before its clock starts; the problems are sent to the workers by
value in chunks, each worker takes the next chunk when it is free. Figures (the last line with
``--json`` is one JSON object):

- ``problems``, ``workers``;
- ``problems_per_s`` (Ray) and ``problems_per_s_one_process`` (baseline): problems planned and
  checked (build the checker, plan, simplify, the dense exact check) per second of wall time;
  ``speedup``, their ratio;
- ``same_verdicts``: every problem solved (and its path valid) on Ray exactly when it was in
  one process; ``differences`` names any that differ;
- ``solved``, ``path_valid``: counts on Ray.

Ray is the optional extra ``tamp[ray]``. Target (issue 20): ``speedup`` >= 1.7 with 2 workers
on a 2-core machine, with the same verdicts.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

from tamp.bench.mbm_data import MBMProblem, load_mbm_sets
from tamp.bench.mbm_run import run_problem, warm_up
from tamp.errors import InputError

__all__ = ["run_ray"]

log = logging.getLogger(__name__)

#: Problems per message to a worker (fewer messages, still an even spread).
CHUNK = 5


def _verdict(row: dict[str, Any]) -> tuple[bool, bool]:
    return bool(row["solved"]), bool(row["path_valid"])


class _Worker:
    """A Ray actor that plans problems (see :func:`tamp.bench.mbm_run.run_problem`)."""

    def __init__(self, options: dict[str, Any]) -> None:
        self.options = dict(options)  # run_problem's planner, time_limit, seed, simplifier

    def warm_up(self, problem: MBMProblem) -> bool:
        warm_up(problem, **self.options)
        return True

    def plan(self, problems: list[MBMProblem]) -> list[dict[str, Any]]:
        return [run_problem(p, **self.options) for p in problems]


def run_ray(
    *,
    data: Path | None = None,
    sets: list[str] | None = None,
    planner: str = "rrt_connect",
    time_limit: float = 10.0,
    limit: int | None = None,
    seed: int = 0,
    simplifier: str = "auto",
    workers: int = 2,
    address: str | None = None,
    planner_options: dict | None = None,
) -> dict[str, Any]:
    """The figures of the module docstring."""
    try:
        import ray
    except ImportError:
        raise InputError("--ray needs Ray: pip install 'tamp[ray]'") from None

    problem_sets = load_mbm_sets(data, sets)
    problems = [p for ps in problem_sets.values() for p in (ps[:limit] if limit else ps)]
    if not problems:
        raise InputError("no MotionBenchMaker problems found")
    options = {
        "planner": planner,
        "time_limit": time_limit,
        "seed": seed,
        "simplifier": simplifier,
        "planner_options": dict(planner_options or {}),
    }

    # the baseline: one process, warmed up first
    warm_up(problems[0], **options)
    t0 = time.perf_counter()
    local = {p.name: run_problem(p, **options) for p in problems}
    one_s = time.perf_counter() - t0

    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        actor = ray.remote(num_cpus=1)(_Worker)
        pool = [actor.remote(options) for _ in range(workers)]
        ray.get([w.warm_up.remote(problems[0]) for w in pool])
        chunks = [problems[i : i + CHUNK] for i in range(0, len(problems), CHUNK)]
        t0 = time.perf_counter()
        rows: list[dict[str, Any]] = []
        busy = {}
        for w in pool:  # one chunk each, then the next chunk to whoever is free
            if chunks:
                busy[w.plan.remote(chunks.pop(0))] = w
        while busy:
            done, _ = ray.wait(list(busy), num_returns=1)
            for ref in done:
                w = busy.pop(ref)
                rows.extend(ray.get(ref))
                if chunks:
                    busy[w.plan.remote(chunks.pop(0))] = w
        ray_s = time.perf_counter() - t0
    finally:
        if started_here:
            ray.shutdown()
    remote = {r["problem"]: r for r in rows}
    differences = [n for n in local if _verdict(local[n]) != _verdict(remote[n])]
    per_s = len(problems) / ray_s
    per_s_one = len(problems) / one_s
    return {
        "problems": len(problems),
        "workers": workers,
        "problems_per_s": per_s,
        "problems_per_s_one_process": per_s_one,
        "speedup": per_s / per_s_one,
        "same_verdicts": not differences,
        "differences": differences,
        "solved": sum(r["solved"] for r in rows),
        "path_valid": sum(r["path_valid"] for r in rows),
        "wall_s": ray_s,
        "wall_s_one_process": one_s,
    }
