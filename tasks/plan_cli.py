"""``tamp plan TASK.yaml``: plan a task spec end to end and write its solution file.

``tamp plan TASK.yaml [--out FILE] [--solutions K] [--timeout S] [--seed N] [--workers N]
[--view] [--port P] [--no-browser] [--simulate] [--json]``

Prints the symbolic plan, a table of the stage tree (solutions, failures, compute time per
stage) and the best cost; writes the solution file (default ``out/<task>_solution.json``);
``--workers N`` runs the stages' motion planning in N worker processes
(``Task.plan(workers=N)``; the same seed gives the same solutions for any N). ``--view`` serves
the task in the web viewer on 127.0.0.1 while it plans (counts, solutions and failures as
they are found, a Stop button) and the written file afterwards, until Ctrl-C.
``--simulate`` replays every solution in physics (``tamp simulate``), marks in the file
those that fail (each solution record's ``physics``, docs/replay.md) and prints the best by
physics: the cheapest that passes. Exit status 0 with a solution, 1 without one (the
explanation names the action, the stage and the reason), 2 for a spec that cannot be read
(file:line and key).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

__all__ = ["format_summary", "main", "stage_table"]

log = logging.getLogger(__name__)


def stage_table(task: Any) -> str:
    """One line per stage, indented by depth: solutions, failures, compute time (s)."""
    rows = []
    for stage in task.walk():
        depth = stage.path.count("/")
        name = "  " * depth + stage.name
        rows.append((name, len(stage.solutions), stage.num_failures, stage.compute_time))
    width = max(len(r[0]) for r in rows)
    lines = [f"{'stage':<{width}}  {'solved':>6}  {'failed':>6}  {'time s':>7}"]
    lines += [f"{n:<{width}}  {s:>6}  {f:>6}  {t:>7.3f}" for n, s, f, t in rows]
    return "\n".join(lines)


def format_summary(run: Any) -> str:
    """The symbolic plan, the stage table and the outcome of a pipeline run."""
    if run.symbolic is None:
        lines = ["explicit stage tree (no symbolic plan)"]
    else:
        lines = ["symbolic plan:"]
        for a in run.actions:
            lines.append(f"  {a.index}. {a.label}")
        if not run.actions:
            lines.append("  (empty: the goal holds at the start)")
        lines.append(f"  ({run.symbolic.algorithm}, {run.symbolic.seconds * 1000:.1f} ms)")
    if len(run.rounds) > 1 or any("alternatives" in e for e in run.rounds):
        lines.append("symbolic plans tried:")
        for i, entry in enumerate(run.rounds, start=1):
            outcome = "solved" if entry.get("outcome") == "solved" else "failed"
            if entry.get("ended_early"):
                outcome += f" ({entry['ended_early'].split(':')[0]})"
            seconds = f"{entry.get('planning_s', 0.0):.2f} s"
            lines.append(f"  {i}. {', '.join(entry['plan']) or '(empty)'}: {outcome}, {seconds}")
            for branch in entry.get("alternatives", ()):
                lines.append(f"     alternative: {', '.join(branch) or '(empty)'}")
            for fact, reason in zip(
                entry.get("facts_added", ()), entry.get("reasons", ()), strict=False
            ):
                lines.append(f"     learned {fact}: {reason}")
    lines.append("")
    lines.append(stage_table(run.task))
    lines.append("")
    result = run.result
    setup = run.setup
    lines.append(
        f"setup (not in the budget): compile {setup.get('compile_s', 0.0):.1f} s, "
        f"warm-up {setup.get('warm_up_s', 0.0):.1f} s, grasps {setup.get('grasps_s', 0.0):.1f} s"
    )
    if result:
        costs = ", ".join(f"{c:.2f}" for c in result.costs[:5])
        lines.append(
            f"{len(result.solutions)} solution(s) in {result.elapsed:.2f} s "
            f"(stopped: {result.reason.value}); best cost {result.costs[0]:.2f} s; costs {costs}"
        )
        if run.spec.goal:
            holds = run.goal_holds()
            lines.append(
                f"goal holds in the final scene of {sum(holds)} of {len(holds)} solution(s)"
            )
    else:
        lines.append(f"no solution in {result.elapsed:.2f} s (stopped: {result.reason.value})")
        lines.append(run.explanation())
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp plan", description=__doc__.splitlines()[0])
    parser.add_argument("task", type=Path, help="task spec (YAML)")
    parser.add_argument("--out", type=Path, default=None, help="solution file to write")
    parser.add_argument("--solutions", type=int, default=None, help="solutions to find")
    parser.add_argument("--timeout", type=float, default=None, help="planning budget (s)")
    parser.add_argument("--seed", type=int, default=None, help="random seed")
    parser.add_argument(
        "--workers", type=int, default=1, help="processes for the stages' motion planning"
    )
    parser.add_argument("--view", action="store_true", help="serve the result in the viewer")
    parser.add_argument("--port", type=int, default=8080, help="viewer port on 127.0.0.1")
    parser.add_argument("--no-browser", action="store_true", help="do not open a browser")
    parser.add_argument("--json", action="store_true", help="last line: one JSON object")
    parser.add_argument(
        "--simulate", action="store_true", help="replay every solution in physics, rank by it"
    )
    args = parser.parse_args(argv)
    if args.solutions is not None and args.solutions < 1:
        parser.error(f"--solutions must be >= 1, got {args.solutions}")
    if args.timeout is not None and not args.timeout > 0:
        parser.error(f"--timeout must be > 0 s, got {args.timeout}")
    if args.seed is not None and args.seed < 0:
        parser.error(f"--seed must be >= 0, got {args.seed}")
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")

    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    spec = load_task_spec(args.task)
    out = args.out or Path("out") / f"{spec.name}_solution.json"
    live = _live_view(spec, args.port, not args.no_browser) if args.view else None
    try:
        run = run_pipeline(
            spec,
            solutions=args.solutions,
            timeout=args.timeout,
            seed=args.seed,
            on_task=None if live is None else live.watch,
            plan_workers=args.workers,
        )
    except BaseException:
        if live is not None:
            live.close()
        raise
    print(format_summary(run))
    path = run.write(out)
    print(f"wrote {path}")
    physics = _simulate(path) if args.simulate and run.result else None
    if args.json:
        result = run.result
        print(
            json.dumps(
                {
                    "task": spec.name,
                    "solutions": len(result.solutions),
                    "costs": list(result.costs),
                    "elapsed_s": result.elapsed,
                    "workers": args.workers,
                    "stop_reason": result.reason.value,
                    "plan": [a.label for a in run.actions],
                    "explanation": run.explanation() or None,
                    "out": str(path),
                    **({} if physics is None else {"physics": physics}),
                }
            )
        )
    if live is not None:
        try:
            live.finish(path, reason=run.result.reason.value)
            print(f"tamp plan: {path} at {live.url} (Ctrl-C to stop)", flush=True)
            live.serve()
        finally:
            live.close()
    return 0 if run.result else 1


def _live_view(spec: Any, port: int, open_browser: bool) -> Any:
    """The viewer that serves the task while it plans (``--view``): it starts when the
    first stage tree is built, shows the counts and solutions as they are found, and its
    Stop button preempts planning (web_viewer.live)."""
    from web_viewer.live import LiveView

    def started(url: str) -> None:
        print(f"tamp plan: planning {spec.name}, live at {url}", flush=True)

    return LiveView(spec.robot, port=port, open_browser=open_browser, on_start=started)


def _simulate(path: Path) -> dict[str, Any]:
    """``--simulate``: replay every solution of the written file in pybullet physics
    (tasks.replay, seed 0), store each one's verdict and track in the file (the solution
    record's ``physics``), print them and the best by physics: those that pass first, then
    by cost. Returns ``{"verdicts", "order", "best"}`` (indices of the file's solutions,
    cheapest first; ``best`` None when none passes)."""
    from stages.record import read_solution_file
    from tasks.replay import physics_order, simulate_solutions

    reports = simulate_solutions(path, seed=0)
    costs = [s.cost for s in read_solution_file(path).successes]
    order = physics_order(reports, costs)
    for k, report in enumerate(reports):
        verdict = "passes" if report else "FAILS: " + "; ".join(report.reasons)
        print(f"physics: solution {k} (cost {costs[k]:.2f} s) {verdict}")
    best = order[0] if order and reports[order[0]] else None
    passing = sum(bool(r) for r in reports)
    if best is None:
        print(f"physics: none of the {len(reports)} solution(s) passes (marked in {path})")
    else:
        print(
            f"physics: {passing} of {len(reports)} pass; best by physics: solution {best} "
            f"(cost {costs[best]:.2f} s); verdicts stored in {path}"
        )
    return {
        "verdicts": ["success" if r else "failure" for r in reports],
        "order": order,
        "best": best,
    }


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
