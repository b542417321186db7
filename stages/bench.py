"""``tamp bench stages``: the stage framework's own overhead per complete solution.

Mock stages that cost nothing (no computation, scripted costs), arranged as a serial chain of
10 stages with 10 alternatives each, planned for a fixed number of solutions; the figure is the
wall-clock time of ``Task.plan`` divided by the number of complete solutions found, so it counts
everything the framework does, including the partial solutions the search makes on the way.

Two shapes of "10 alternatives each" are measured:

- ``alternatives``: each stage is an :class:`~stages.Alternatives` container of 10 children
  (10 generators first, then 10 forward propagators per stage): every state is copied to 10
  children, every child solution is lifted through the container.
- ``solutions``: each stage is one mock that makes 10 solutions per input state (a generator
  with 10 states, then forward propagators with 10 results each).

The headline ``overhead_us_per_solution`` is the wall-clock time of the ``alternatives`` shape
(the one that uses containers, as real task trees do); ``overhead_cpu_us_per_solution`` is the
same in CPU time of this process, which a busy shared machine disturbs less. Each figure is the
best of ``--repeat`` runs (the best run is the least disturbed one); ``load_1min`` is the
machine's load average when the runs started.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

from stages.parallel import Alternatives
from stages.task import Task
from stages.testing import ForwardMock, GeneratorMock, ScriptedCosts

__all__ = ["build_alternatives_chain", "build_solutions_chain", "main", "measure"]


def _costs(width: int) -> list[float]:
    return [0.125 * j for j in range(width)]


def build_alternatives_chain(length: int = 10, width: int = 10) -> Task:
    """A task: ``length`` Alternatives in a row, each with ``width`` mock children."""
    task = Task("bench_alternatives")
    first = Alternatives("stage0")
    for j, c in enumerate(_costs(width)):
        first.add(GeneratorMock(f"gen{j}", [c]))
    task.add(first)
    for i in range(1, length):
        alt = Alternatives(f"stage{i}")
        for j, c in enumerate(_costs(width)):
            alt.add(ForwardMock(f"fwd{j}", ScriptedCosts.constant(c)))
        task.add(alt)
    return task


def build_solutions_chain(length: int = 10, width: int = 10, max_calls: int = 100_000) -> Task:
    """A task: a generator of ``width`` states, then ``length - 1`` forward mocks that make
    ``width`` solutions per input state."""
    task = Task("bench_solutions")
    task.add(GeneratorMock("gen", _costs(width), per_call=width))
    for i in range(1, length):
        script = ScriptedCosts(_costs(width) * max_calls)
        task.add(ForwardMock(f"fwd{i}", script, per_call=width))
    return task


def measure(build, solutions: int, repeat: int) -> dict[str, float]:  # type: ignore[no-untyped-def]
    """Best-of-``repeat`` wall-clock and CPU time of planning ``solutions`` solutions of a fresh
    ``build()``, per complete solution, in microseconds."""
    best_wall = best_cpu = float("inf")
    made = found = 0
    for _ in range(repeat):
        task = build()
        w0, c0 = time.perf_counter(), time.process_time()
        result = task.plan(solutions)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        found = len(result.solutions)
        if found == 0:
            raise RuntimeError(f"benchmark task {task.name!r} found no solution")
        best_wall = min(best_wall, wall / found)
        best_cpu = min(best_cpu, cpu / found)
        made = len(task.all_solutions)
    return {
        "wall_us": best_wall * 1e6,
        "cpu_us": best_cpu * 1e6,
        "solutions_found": float(found),
        "solutions_made_per_complete": made / found,
    }


def main(argv: list[str]) -> int:
    """Run the benchmark; with ``--json`` the last line is one JSON object of figures."""
    parser = argparse.ArgumentParser(
        prog="tamp bench stages", description=(__doc__ or "").split("\n")[0]
    )
    parser.add_argument("--json", action="store_true", help="print the figures as JSON last")
    parser.add_argument("--solutions", type=int, default=1000, help="solutions per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (best counts)")
    args = parser.parse_args(argv)
    if args.solutions < 1 or args.repeat < 1:
        parser.error("--solutions and --repeat must be >= 1")
    # the machine's load when the runs started (a figure taken on a busy shared machine is
    # slower than the framework is: see docs/stages.md)
    load = round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None
    alt = measure(build_alternatives_chain, args.solutions, args.repeat)
    flat = measure(build_solutions_chain, args.solutions, args.repeat)
    figures = {
        "overhead_us_per_solution": round(alt["wall_us"], 1),
        "overhead_cpu_us_per_solution": round(alt["cpu_us"], 1),
        "overhead_us_per_solution_10_solutions_per_stage": round(flat["wall_us"], 1),
        "overhead_cpu_us_per_solution_10_solutions_per_stage": round(flat["cpu_us"], 1),
        "solutions_made_per_complete": round(alt["solutions_made_per_complete"], 2),
        "solutions": args.solutions,
        "repeat": args.repeat,
        "target_us_per_solution": 200,
        "load_1min": load,
        "python": platform.python_version(),
    }
    print(
        f"stage framework overhead per complete solution (chain of 10 stages x 10 alternatives, "
        f"{args.solutions} solutions, best of {args.repeat}; wall / cpu; load {load}):"
    )
    print(
        f"  Alternatives containers:  {alt['wall_us']:.1f} / {alt['cpu_us']:.1f} us "
        f"({alt['solutions_made_per_complete']:.1f} solutions made per complete one)"
    )
    print(f"  10 solutions per stage:   {flat['wall_us']:.1f} / {flat['cpu_us']:.1f} us")
    if args.json:
        print(json.dumps(figures))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main(sys.argv[1:]))
