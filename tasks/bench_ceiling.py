"""The machine's own ceiling for two-way parallel planning (``tamp bench tasks --ceiling``).

Issue 20's target compares a task's ten-solution run with two stage workers against the run
with one. How much of the gap is the machine and how much the parallel planning? This runs the
same one-worker ten-solution run (seed 0) alone, and as two independent copies at once (this
process and a second one, each planning the whole task by itself), alternated ``repeat``
times. Two copies that each keep their speed mean the machine has two cores' worth of compute
for this work; a copy that slows down when the other runs (cores that share an execution
unit, a host that steals time) shows what any two-process split loses.

- ``ten_solutions_s_alone``: the median of the runs alone (s);
- ``ten_solutions_s_two_copies``: the median of both copies' runs while the other ran (s);
- ``two_copies_ceiling``: ``ten_solutions_s_two_copies / (2 * ten_solutions_s_alone)``, the
  ratio ``ten_solutions_s_workers_2 / ten_solutions_s_workers_1`` a two-worker run would reach
  if it split the one-worker run's work into two equal halves with nothing added: 0.5 on a
  machine whose two cores do not slow each other.
"""

from __future__ import annotations

import multiprocessing
import statistics
from pathlib import Path
from typing import Any

__all__ = ["measure_two_copies"]

#: untimed runs each copy makes first (the grasp database, first-call imports and caches)
WARM_RUNS = 2


def _runs(spec: Any, n: int) -> list[float]:
    from tasks.bench import planning_s
    from tasks.pipeline import run_pipeline

    return [planning_s(run_pipeline(spec, solutions=10, seed=0)) for _ in range(n)]


def _copy(conn: Any, spec_path: str) -> None:
    """The second copy: warm, then answer each number n with n timed runs; ``None`` ends."""
    from tamp.warmup import warm_up
    from tasks.spec import load_task_spec

    warm_up()
    spec = load_task_spec(Path(spec_path))
    _runs(spec, WARM_RUNS)
    conn.send("ready")
    while (n := conn.recv()) is not None:
        conn.send(_runs(spec, n))


def measure_two_copies(spec_path: Path, *, repeat: int, runs: int = 5) -> dict[str, Any]:
    """The figures of the module docstring for the task spec at ``spec_path``: ``repeat``
    alternations of ``runs`` runs alone and ``runs`` runs of each copy at once."""
    from tasks.spec import load_task_spec

    spec = load_task_spec(spec_path)
    _runs(spec, WARM_RUNS)
    ctx = multiprocessing.get_context("spawn")  # (no forked copy of this process's threads)
    here, there = ctx.Pipe()
    process = ctx.Process(target=_copy, args=(there, str(spec_path)), daemon=True)
    process.start()
    alone: list[float] = []
    both: list[float] = []
    try:
        if here.recv() != "ready":
            raise RuntimeError("the second copy did not start")
        for _ in range(repeat):
            alone += _runs(spec, runs)
            here.send(runs)  # the other copy plans while this one does
            both += _runs(spec, runs)
            both += here.recv()
        here.send(None)
    finally:
        process.join(timeout=30.0)
        if process.is_alive():
            process.kill()
    t_alone = statistics.median(alone)
    t_both = statistics.median(both)
    return {
        "ten_solutions_s_alone": t_alone,
        "ten_solutions_s_two_copies": t_both,
        "two_copies_ceiling": t_both / (2.0 * t_alone),
    }
