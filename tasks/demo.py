"""``tamp demo``: the main job that ``make demo`` runs.

It plans the pick-pour-place task spec (``tasks/specs/pick_pour_place.yaml``: the Panda at a
table picks a bottle, pours it into a glass and stands it in a region on the right) through the
whole pipeline -- facts from the scene, the symbolic plan, the stage tree of each action,
collision-checked IK, RRT-Connect, Cartesian approach, lift, tilt and lowering, toppra timing
-- writes the solution file and serves it in the web viewer on 127.0.0.1 until Ctrl-C.

``tamp demo [--spec FILE] [--out FILE] [--seed N] [--solutions K] [--port P] [--no-serve]
[--no-browser]``
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from tamp.errors import InputError

log = logging.getLogger(__name__)

SPECS_DIR = Path(__file__).resolve().parent / "specs"
DEFAULT_SPEC = SPECS_DIR / "pick_pour_place.yaml"
DEFAULT_OUT = Path("out") / "demo_solution.json"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp demo", description=__doc__.splitlines()[0])
    parser.add_argument("--spec", type=Path, default=DEFAULT_SPEC, help="task spec to plan")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="solution file to write")
    parser.add_argument("--seed", type=int, default=0, help="random seed of the planning")
    parser.add_argument("--solutions", type=int, default=5, help="solutions to find")
    parser.add_argument("--timeout", type=float, default=None, help="planning budget (s)")
    parser.add_argument("--port", type=int, default=8080, help="viewer port on 127.0.0.1")
    parser.add_argument("--no-serve", action="store_true", help="plan and write the file only")
    parser.add_argument("--no-browser", action="store_true", help="do not open a browser")
    args = parser.parse_args(argv)
    check_writable(args.out)

    from tasks.pipeline import run_pipeline
    from tasks.plan_cli import format_summary
    from tasks.spec import load_task_spec

    spec = load_task_spec(args.spec)
    print(f"planning {spec.name}: {spec.description}")
    start = time.perf_counter()
    run = run_pipeline(spec, solutions=args.solutions, timeout=args.timeout, seed=args.seed)
    print(format_summary(run))
    path = run.write(args.out)
    print(f"done in {time.perf_counter() - start:.1f} s; wrote {path}")
    if not run.result:
        print("no solution was found; the viewer shows the failures", file=sys.stderr)
    if args.no_serve:
        return 0 if run.result else 1
    from web_viewer.cli import main as view

    view_args = [str(path), "--port", str(args.port), "--play"]
    if args.no_browser:
        view_args.append("--no-browser")
    return view(view_args)


def check_writable(path: Path) -> None:
    """Make sure the solution file ``path`` can be written, before minutes of planning.

    Creates its folder if needed. Raises :class:`~tamp.errors.InputError` naming the path and
    the operating system's reason (``--out /proc/nope/x.json: cannot create the folder
    /proc/nope: No such file or directory``).
    """
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(
            f"--out {path}: cannot create the folder {folder}: {error.strerror or error}"
        ) from None
    if path.is_dir():
        raise InputError(f"--out {path}: is a folder, not a file")
    existed = path.exists()
    try:
        # Append mode leaves an existing file as it is; a file made here is removed again.
        with open(path, "a", encoding="utf-8"):
            pass
    except OSError as error:
        raise InputError(
            f"--out {path}: cannot write the file: {error.strerror or error}"
        ) from None
    if not existed:
        path.unlink(missing_ok=True)
