"""``tamp demo``: the main job that ``make demo`` runs.

Until the pick-pour-place task spec exists, this is the most complete thing the project has: it
plans the pick task of :mod:`tasks.demo_motion` (the Panda picks a bottle off a table past two
obstacle boxes with collision-checked IK, RRT-Connect, Cartesian approach and lift, toppra
timing, all as a stage-framework task with alternatives and a recorded failure), writes the
solution file, and serves it in the web viewer on 127.0.0.1 until Ctrl-C.

``tamp demo [--out FILE] [--seed N] [--port P] [--no-serve] [--no-browser]``
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

log = logging.getLogger(__name__)

DEFAULT_OUT = Path("out") / "demo_solution.json"

#: The planning budget (s). The task stops as soon as its stages are exhausted (a few seconds);
#: the budget matters on a fresh machine, where compiling the kernels takes about 90 s of
#: the first run (numba caches them on disk for the next).
DEFAULT_TIMEOUT = 180.0


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="solution file to write")
    parser.add_argument("--seed", type=int, default=0, help="random seed of the planning")
    parser.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT,
        help="planning budget (s; the task stops sooner when its stages are exhausted)",
    )
    parser.add_argument("--port", type=int, default=8080, help="viewer port on 127.0.0.1")
    parser.add_argument("--no-serve", action="store_true", help="plan and write the file only")
    parser.add_argument("--no-browser", action="store_true", help="do not open a browser")
    args = parser.parse_args(argv)

    from tasks.demo_motion import plan_demo_solution

    args.out.parent.mkdir(parents=True, exist_ok=True)
    print("planning the demo pick task (first run: about 90 s more to compile kernels) ...")
    start = time.perf_counter()
    path = plan_demo_solution(args.out, seed=args.seed, timeout=args.timeout)
    from stages.record import read_solution_file

    solution = read_solution_file(path)
    print(
        f"planned in {time.perf_counter() - start:.1f} s: {len(solution.successes)} solution(s), "
        f"{len(solution.failures)} failure(s) kept; wrote {path}"
    )
    if not solution.successes:
        print("no solution was found; the viewer shows the failures", file=sys.stderr)
    if args.no_serve:
        return 0
    from web_viewer.cli import main as view

    view_args = [str(path), "--port", str(args.port), "--play"]
    if args.no_browser:
        view_args.append("--no-browser")
    return view(view_args)
