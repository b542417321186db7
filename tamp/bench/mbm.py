"""``tamp bench mbm``: the MotionBenchMaker planning benchmark.

Reads every problem file in ``--data`` (default ``../shared/benchmarks/mbm``; any file in the
``mbm-plain-json/1`` format works), builds each scene with exact boxes and cylinders, holds the
fingers at the problem's values, uses MotionBenchMaker's joint limits, plans every problem with
``--planner`` (RRT-Connect by default) within ``--time-limit`` seconds, simplifies the path (with
``--simplifier``: ``auto``, the default, is the compiled shortcutter for RRT-Connect's paths and
OMPL's PathSimplifier for the other planners'; ``shortcut`` or ``ompl`` chooses one; planner
options with ``--option KEY=VALUE``, e.g. ``--option line_share=0.4``), and
checks every returned path densely with exact geometry: coal alone (no sphere filter), at states
spaced so that no robot point moves more than 5 mm between them.

Figures per set and over all (the last line with ``--json`` is one JSON object):
``problems``, ``valid_problems`` (start and goal collision-free), ``solved``, ``path_valid``,
``median_ms``, ``mean_ms``, ``p95_ms`` (planning time to the first path, with the
certification of that path when it is what plan() returns, but without simplification),
``simplify_median_ms`` (shortening, whose changes are checked continuously, and the
certification of the shortened path), ``total_median_ms`` (both: the time to the path a user
gets), ``certify_median_ms``, ``certified``, ``length_median_before`` and
``length_median_after`` (joint-space path length in radians, before and after simplification).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

import numpy as np

from tamp.bench.mbm_data import benchmarks_dir, load_mbm_sets
from tamp.bench.mbm_ray import run_ray
from tamp.bench.mbm_run import CHECK_RESOLUTION, run_problem, warm_up
from tamp.errors import InputError
from tamp.motion.planning import SIMPLIFIERS

log = logging.getLogger(__name__)


def _summary(rows: list[dict]) -> dict:
    times = np.array([r["ms"] for r in rows if r["solved"]])
    simplify = np.array([r["simplify_ms"] for r in rows if r["solved"]])
    total = np.array([r["ms"] + r["simplify_ms"] for r in rows if r["solved"]])
    certify = np.array([r["certify_ms"] for r in rows if r["solved"]])
    before = [r["length_before"] for r in rows if r["solved"]]
    after = [r["length_after"] for r in rows if r["solved"]]

    def stat(values, fn) -> float | None:
        return round(float(fn(values)), 3) if len(values) else None

    return {
        "problems": len(rows),
        "valid_problems": sum(r["valid"] for r in rows),
        "solved": sum(r["solved"] for r in rows),
        "path_valid": sum(r["path_valid"] for r in rows),
        "median_ms": stat(times, np.median),
        "mean_ms": stat(times, np.mean),
        "p95_ms": stat(times, lambda v: np.percentile(v, 95)),
        "simplify_median_ms": stat(simplify, np.median),
        "total_median_ms": stat(total, np.median),
        "certify_median_ms": stat(certify, np.median),
        "certified": sum(r["certified"] for r in rows if r["solved"]),
        "length_median_before": stat(before, np.median),
        "length_median_after": stat(after, np.median),
    }


def run(
    *,
    data: Path | None = None,
    sets: list[str] | None = None,
    planner: str = "rrt_connect",
    time_limit: float = 10.0,
    limit: int | None = None,
    seed: int = 0,
    progress: bool = False,
    simplifier: str = "auto",
    planner_options: dict | None = None,
) -> dict:
    """Run the benchmark and return ``{"sets": {name: summary}, "all": summary, ...}``."""
    extra = dict(planner_options or {})
    problem_sets = load_mbm_sets(data, sets)
    if not any(problem_sets.values()):
        raise InputError(
            f"no MotionBenchMaker problems found in {data or benchmarks_dir() / 'mbm'}"
        )
    first = next(problems for problems in problem_sets.values() if problems)[0]
    # compile (or load) everything first, the planner too: a straight line would skip it
    warm_up(
        first, planner=planner, time_limit=time_limit, seed=seed, simplifier=simplifier,
        planner_options=extra,
    )  # fmt: skip
    per_set: dict[str, dict] = {}
    rows_all: list[dict] = []
    for name, problems in problem_sets.items():
        rows = []
        for k, problem in enumerate(problems[:limit] if limit else problems):
            row = run_problem(
                problem, planner=planner, time_limit=time_limit, seed=seed, simplifier=simplifier,
                planner_options=extra,
            )  # fmt: skip
            rows.append(row)
            if progress:
                print(f"\r{name}: {k + 1}/{len(problems)}", end="", file=sys.stderr, flush=True)
        if progress:
            print(file=sys.stderr)
        per_set[name] = _summary(rows)
        rows_all += rows
    return {
        "planner": planner,
        "planner_options": extra,
        "simplifier": simplifier,
        "seed": seed,
        "time_limit_s": time_limit,
        "check_resolution_m": CHECK_RESOLUTION,
        "sets": per_set,
        "all": _summary(rows_all),
        "failures": [r["problem"] for r in rows_all if not (r["solved"] and r["path_valid"])],
    }


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp bench mbm", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--data", type=Path, help=f"problem folder (default {benchmarks_dir() / 'mbm'})"
    )
    parser.add_argument("--sets", help="comma-separated set names (default: every file)")
    parser.add_argument("--planner", default="rrt_connect", help="planner name (see tamp.motion)")
    parser.add_argument("--time-limit", type=float, default=10.0, help="seconds per problem")
    parser.add_argument("--limit", type=int, help="at most this many problems per set")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--simplifier",
        default="auto",
        choices=SIMPLIFIERS,
        help="how paths are shortened (default auto: the compiled shortcutter for rrt_connect)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument(
        "--ray",
        nargs="?",
        const="",
        metavar="ADDRESS",
        help="spread the problems over Ray workers (a local Ray, or the cluster at ADDRESS) and "
        "compare with one process (tamp.bench.mbm_ray)",
    )
    parser.add_argument("--workers", type=int, default=2, help="Ray workers (with --ray)")
    parser.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a planner option (a number), e.g. line_share=0.4; repeat for more",
    )
    args = parser.parse_args(argv)
    planner_options = {}
    for item in args.option:
        key, sep, value = item.partition("=")
        try:
            if not (sep and key.strip()):
                raise ValueError
            planner_options[key.strip()] = float(value)
        except ValueError:
            parser.error(f"--option expects KEY=NUMBER, got {item!r}")
    options = {
        "data": args.data,
        "sets": args.sets.split(",") if args.sets else None,
        "planner": args.planner,
        "time_limit": args.time_limit,
        "limit": args.limit,
        "seed": args.seed,
        "simplifier": args.simplifier,
        "planner_options": planner_options,
    }
    if args.ray is not None:
        if args.workers < 1:
            parser.error(f"--workers must be at least 1, got {args.workers}")
        figures = run_ray(**options, workers=args.workers, address=args.ray or None)
        print(", ".join(f"{k}={v}" for k, v in figures.items()))
        if args.json:
            print(json.dumps(figures))
        return 0 if figures["same_verdicts"] else 1
    figures = run(**options, progress=sys.stderr.isatty())
    if args.json:
        print(json.dumps(figures))
    else:
        for name, summary in [*figures["sets"].items(), ("all", figures["all"])]:
            print(f"{name}: " + ", ".join(f"{k}={v}" for k, v in summary.items()))
        if figures["failures"]:
            print("failures: " + ", ".join(figures["failures"]))
    return 0
