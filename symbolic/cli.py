"""``tamp symbolic DOMAIN PROBLEM``: the symbolic planner alone.

Plans (or decomposes with ``--htn``), prints the plan and the statistics, and checks the plan
with the independent validator. ``--check PLAN`` validates a plan file instead of planning;
``--top-k K`` prints the K cheapest plans; ``--json`` ends with one JSON object.

Exit codes: 0 a valid plan, 1 bad input, 2 bad usage (such as ``--time-limit 0``), 3 no plan
(unsolvable, no HTN decomposition, or a limit), 4 the plan failed validation (a bug: please
report it).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

from symbolic.errors import SymbolicError
from symbolic.heuristics import HEURISTICS
from symbolic.plan import Plan, read_plan_file
from symbolic.planner import DEFAULT_HEURISTIC, SEARCHES, Planner, load_domain, load_problem
from symbolic.search import SearchLimits, SearchStatus
from symbolic.validate import ValidationResult, validate_plan

__all__ = ["main"]

EXIT_OK = 0
EXIT_INPUT = 1
EXIT_NO_PLAN = 3
EXIT_INVALID = 4

#: ``--htn`` shortcuts for the shipped method libraries.
SHIPPED_METHODS = {
    "blocksworld": "symbolic.domains.blocksworld_htn",
    "manipulation": "manipulation_methods.yaml",
}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tamp symbolic",
        description="Plan with the symbolic planner: PDDL or YAML domains, optional HTN methods.",
    )
    parser.add_argument("domain", help="domain file (.pddl, or .yaml/.yml)")
    parser.add_argument("problem", help="problem file (.pddl, or .yaml/.yml)")
    parser.add_argument(
        "--search",
        choices=SEARCHES,
        default="lazy-gbfs",
        help="search algorithm (default lazy-gbfs; astar, bidirectional and optimal give "
        "optimal plans)",
    )
    parser.add_argument(
        "--heuristic",
        choices=sorted(HEURISTICS),
        help="heuristic (default: lmcut for astar, hff otherwise)",
    )
    parser.add_argument(
        "--weight", type=float, default=2.0, help="weight of h for wastar (default 2)"
    )
    parser.add_argument(
        "--no-preferred", action="store_true", help="do not use helpful actions in greedy search"
    )
    parser.add_argument(
        "--htn",
        metavar="METHODS",
        help="HTN methods: a .yaml or .py file, a module, or one of: " + ", ".join(SHIPPED_METHODS),
    )
    parser.add_argument(
        "--task",
        action="append",
        metavar="TASK",
        help="a top-level HTN task such as '(achieve-goals)' (repeatable; "
        "default: the methods' root)",
    )
    parser.add_argument(
        "--top-k", type=_positive_int, metavar="K", help="print the K cheapest plans (K >= 1)"
    )
    parser.add_argument("--check", metavar="PLAN", help="validate this plan file; do not plan")
    parser.add_argument(
        "--node-limit",
        type=_positive_int,
        metavar="N",
        help="stop after N expansions (N >= 1)",
    )
    parser.add_argument(
        "--time-limit",
        type=_positive_seconds,
        metavar="S",
        help="stop after S seconds of search (S > 0)",
    )
    parser.add_argument("--out", metavar="FILE", help="write the plan to FILE")
    parser.add_argument(
        "--json", action="store_true", help="end the output with one JSON object of results"
    )
    return parser


def _positive_int(text: str) -> int:
    """An argparse type: a whole number of at least 1 (argparse turns the error into exit 2)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _positive_seconds(text: str) -> float:
    """An argparse type: a positive, finite number of seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


def _validation_line(result: ValidationResult) -> str:
    return ("valid" if result.valid else "INVALID") + f": {result.message}"


def _print_plan(plan: Plan, title: str) -> None:
    cost = int(plan.cost) if float(plan.cost).is_integer() else plan.cost
    print(f"{title} ({len(plan)} steps, cost {cost}):")
    for index, step in enumerate(plan.steps, start=1):
        print(f"  {index:3d} {step}")


def _load_methods(spec: str, domain: Any) -> Any:
    from symbolic.domains import domain_file
    from symbolic.htn_methods import load_methods

    target = SHIPPED_METHODS.get(spec, spec)
    if target.endswith((".yaml", ".yml")) and "/" not in target and spec in SHIPPED_METHODS:
        target = str(domain_file(target))
    return load_methods(target, domain)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit code."""
    args = _parser().parse_args(list(argv) if argv is not None else None)
    try:
        return _run(args)
    except SymbolicError as error:
        print(f"tamp symbolic: error: {error}", file=sys.stderr)
        return EXIT_INPUT


def _run(args: argparse.Namespace) -> int:
    report: dict[str, Any] = {"domain": args.domain, "problem": args.problem}
    start = time.perf_counter()
    domain = load_domain(args.domain)
    problem = load_problem(args.problem, domain)
    report["parse_s"] = round(time.perf_counter() - start, 6)
    limits = SearchLimits(nodes=args.node_limit, time_s=args.time_limit)
    if args.check:
        steps = read_plan_file(args.check)
        verdict = validate_plan(domain, problem, steps)
        print(_validation_line(verdict))
        report.update(valid=verdict.valid, message=verdict.message, failed_step=verdict.failed_step)
        return _finish(args, report, EXIT_OK if verdict.valid else EXIT_INVALID)
    if args.htn:
        return _run_htn(args, domain, problem, limits, report)
    ground_start = time.perf_counter()
    planner = Planner(domain, problem)
    task = planner.task
    report["ground_s"] = round(time.perf_counter() - ground_start, 6)
    report["facts"] = len(task.facts)
    report["actions"] = len(task.actions)
    print(
        f"grounded: {len(task.facts)} facts, {len(task.actions)} actions, "
        f"{len(task.goals)} goal alternative(s), {report['ground_s']:.3f} s"
    )
    if args.top_k is not None:
        heuristic = args.heuristic or "hmax"
        top = planner.top_k(args.top_k, heuristic=heuristic, limits=limits)
        print(f"status: {top.status.value} ({len(top.plans)} plan(s), heuristic {heuristic})")
        plans_report = []
        for rank, plan in enumerate(top.plans, start=1):
            _print_plan(plan, f"plan {rank}")
            verdict = planner.validate(plan)
            print(f"  {_validation_line(verdict)}")
            plans_report.append(
                {"steps": [str(s) for s in plan.steps], "cost": plan.cost, "valid": verdict.valid}
            )
        _print_statistics(top.statistics)
        report.update(
            status=top.status.value, plans=plans_report, statistics=_stats_dict(top.statistics)
        )
        if not top.plans:
            return _finish(args, report, EXIT_NO_PLAN)
        ok = all(p["valid"] for p in plans_report)
        return _finish(args, report, EXIT_OK if ok else EXIT_INVALID)
    heuristic = args.heuristic or DEFAULT_HEURISTIC[args.search]
    result = planner.plan(
        search=args.search,
        heuristic=heuristic,
        weight=args.weight,
        preferred=not args.no_preferred,
        limits=limits,
    )
    print(f"status: {result.status.value} (search {result.algorithm}, heuristic {heuristic})")
    report.update(
        status=result.status.value,
        search=result.algorithm,
        heuristic=heuristic,
        statistics=_stats_dict(result.statistics),
    )
    if result.plan is None:
        _print_statistics(result.statistics)
        return _finish(args, report, EXIT_NO_PLAN)
    return _report_plan(args, planner.validate(result.plan), result.plan, result.statistics, report)


def _run_htn(
    args: argparse.Namespace,
    domain: Any,
    problem: Any,
    limits: SearchLimits,
    report: dict[str, Any],
) -> int:
    from symbolic.htn import HtnPlanner

    methods = _load_methods(args.htn, domain)
    planner = HtnPlanner(domain, problem, methods)
    result = planner.plan(args.task, limits=limits)
    stats = result.statistics
    print(f"status: {result.status.value} (HTN, methods {args.htn})")
    if result.status is SearchStatus.NO_DECOMPOSITION:
        # Not "unsolvable": the methods are hand-written advice, and a plan may still exist.
        print(
            "the HTN methods found no decomposition that reaches the goal; this does not prove "
            "the problem unsolvable (plan without --htn to search for a plan)"
        )
    report.update(
        status=result.status.value,
        search="htn",
        statistics={
            "decompositions": stats.decompositions,
            "primitives": stats.primitives,
            "backtracks": stats.backtracks,
            "time_s": round(stats.time_s, 6),
        },
    )
    print(
        f"statistics: {stats.decompositions} decompositions, {stats.primitives} primitive "
        f"applications, {stats.backtracks} backtracks, {stats.time_s:.3f} s"
    )
    if result.plan is None:
        return _finish(args, report, EXIT_NO_PLAN)
    verdict = validate_plan(domain, problem, result.plan.steps)
    return _report_plan(args, verdict, result.plan, None, report)


def _report_plan(
    args: argparse.Namespace,
    verdict: ValidationResult,
    plan: Plan,
    statistics: Any,
    report: dict[str, Any],
) -> int:
    _print_plan(plan, "plan")
    if statistics is not None:
        _print_statistics(statistics)
    print(_validation_line(verdict))
    if args.out:
        try:
            with open(args.out, "w", encoding="utf-8") as handle:
                handle.write(plan.to_text())
        except OSError as error:
            print(f"tamp symbolic: error: cannot write {args.out}: {error}", file=sys.stderr)
            return EXIT_INPUT
    report.update(
        plan=[str(s) for s in plan.steps], cost=plan.cost, length=len(plan), valid=verdict.valid
    )
    return _finish(args, report, EXIT_OK if verdict.valid else EXIT_INVALID)


def _stats_dict(stats: Any) -> dict[str, Any]:
    return {
        "expanded": stats.expanded,
        "generated": stats.generated,
        "evaluated": stats.evaluated,
        "reopened": stats.reopened,
        "dead_ends": stats.dead_ends,
        "initial_h": stats.initial_h if stats.initial_h != float("inf") else None,
        "time_s": round(stats.time_s, 6),
    }


def _print_statistics(stats: Any) -> None:
    print(
        f"statistics: {stats.expanded} expanded, {stats.generated} generated, "
        f"{stats.evaluated} evaluated, {stats.reopened} reopened, {stats.dead_ends} dead ends, "
        f"initial h {stats.initial_h:g}, search {stats.time_s:.3f} s"
    )


def _finish(args: argparse.Namespace, report: dict[str, Any], code: int) -> int:
    if args.json:
        print(json.dumps(report))
    return code


if __name__ == "__main__":
    raise SystemExit(main())
