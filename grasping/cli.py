"""``tamp grasps``: build and inspect the grasp database.

- ``tamp grasps build TASK.yaml`` evaluates the grasps of the task's movable objects (only what
  the database lacks) for the gripper of the task's robot (``--robot`` overrides it) and prints
  a line per object.
- ``tamp grasps show OBJECT`` lists the stored grasps of an object (by the name it was built
  under, or by a key prefix), best first.
- ``tamp grasps list`` lists every entry.

``--db DIR`` picks the database folder (default ``$TAMP_CACHE_DIR/grasps`` or
``~/.cache/tamp/grasps``).

This package sits below the task layer and does not read task specs: :func:`build_objects`
takes the objects as data, and :func:`main` takes a ``read_objects(path)`` callable for
``build``. ``tamp grasps`` runs through ``tasks.grasps_cli``, which passes the task-spec reader.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from grasping.api import build_grasps
from grasping.database import GraspDatabase
from grasping.evaluate import TrialPool
from grasping.gripper import load_gripper
from grasping.objects import GraspObject
from grasping.trial import TrialSettings
from tamp.errors import InputError

__all__ = ["ReadObjects", "ReadRobot", "build_objects", "main"]

#: Reads a task file: its movable objects as ``(name, GraspObject)`` pairs, in file order.
ReadObjects = Callable[[Path], Sequence[tuple[str, GraspObject]]]
#: Reads a task file's robot: a built-in name or the path of a robot config.
ReadRobot = Callable[[Path], "str | Path"]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tamp grasps", description="Build and inspect the grasp database."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    build = sub.add_parser("build", help="evaluate the grasps of a task's movable objects")
    build.add_argument("task", type=Path, help="task spec (YAML)")
    build.add_argument("--object", action="append", default=[], help="only this object (repeat)")
    build.add_argument(
        "--robot", default=None, help="robot config name or file (default: the task's robot)"
    )
    build.add_argument(
        "--end-effector", default=None, help="end effector of the robot (default: its only one)"
    )
    build.add_argument("--seed", type=int, default=0, help="base seed of the trial noise (0)")
    build.add_argument("--trials", type=int, default=None, help="trials per candidate (3)")
    build.add_argument("--force", type=float, default=None, help="grasp force per finger, N")
    build.add_argument("--workers", type=int, default=None, help="processes (all cores)")
    build.add_argument(
        "--ray",
        nargs="?",
        const="",
        metavar="ADDRESS",
        help="run the trials on Ray: a local Ray of --workers CPUs, or the cluster at ADDRESS",
    )
    build.add_argument("--no-progress", action="store_true", help="no progress bar")

    show = sub.add_parser("show", help="list the stored grasps of an object")
    show.add_argument("object", help="object name (as built) or entry key prefix")
    show.add_argument("--top", type=int, default=20, help="how many grasps to list (20)")

    sub.add_parser("list", help="list every entry of the database")
    for command in (build, show, sub.choices["list"]):
        command.add_argument("--db", type=Path, default=None, help="database folder")
    return parser


def _vector(v: list[float] | tuple[float, ...], scale: float = 1.0, digits: int = 2) -> str:
    return "(" + ", ".join(f"{x * scale:.{digits}f}" for x in v) + ")"


def build_objects(
    objects: Iterable[tuple[str, GraspObject]],
    *,
    db: Path | str | None = None,
    robot: str | Path = "panda",
    end_effector: str | None = None,
    seed: int = 0,
    trials: int | None = None,
    force: float | None = None,
    workers: int | None = None,
    progress: bool | None = None,
    only: Iterable[str] = (),
    source: str | Path | None = None,
    ray: str | None = None,
) -> int:
    """Evaluate the grasps of ``objects`` (``(name, GraspObject)`` pairs) into the database at
    ``db`` (default: the user's cache) and print a line per object; returns the exit code (0).

    ``only`` keeps the objects of those names; a name not among ``objects`` is an InputError.
    ``trials`` (per candidate) and ``force`` (grasp force per finger, N) override the
    :class:`~grasping.trial.TrialSettings` defaults; ``progress`` as in
    :func:`~grasping.api.build_grasps`. ``source`` (the task file) prefixes the messages.
    ``end_effector`` defaults to the robot's only one. ``ray`` (an address, or ``""`` for a
    local Ray) runs the trials as Ray tasks (:class:`~grasping.evaluate.TrialPool`).
    """
    objects = list(objects)
    only = list(only)
    prefix = f"{source}: " if source is not None else ""
    unknown = set(only) - {name for name, _ in objects}
    if unknown:
        raise InputError(f"{prefix}no movable object named {', '.join(sorted(unknown))}")
    chosen = [(name, obj) for name, obj in objects if not only or name in only]
    if not chosen:
        print(f"{prefix}no movable objects to build grasps for")
        return 0
    if end_effector is None:
        from tamp.core.robot_config import load_robot_config

        config = load_robot_config(robot)
        if len(config.end_effectors) != 1:
            raise InputError(
                f"{prefix}robot {config.name!r} has {len(config.end_effectors)} end effectors; "
                f"name one with --end-effector: {', '.join(config.end_effectors) or '(none)'}"
            )
        end_effector = next(iter(config.end_effectors))
    gripper = load_gripper(robot, end_effector)
    print(f"{prefix}gripper {gripper.name}")
    settings = TrialSettings(
        **({"trials": trials} if trials is not None else {}),
        **({"grasp_force": force} if force is not None else {}),
    )
    database = GraspDatabase(db)
    with TrialPool(workers, ray=ray) as pool:
        for name, obj in chosen:
            start = time.perf_counter()
            result = build_grasps(
                obj,
                name=name,
                gripper=gripper,
                database=database,
                trial_settings=settings,
                seed=seed,
                pool=pool,
                progress=progress,
            )
            elapsed = time.perf_counter() - start
            holding = [g for g in result.grasps if g.holds]
            if not result.candidates:
                print(f"{name}: {result.message}")
                continue
            best = f", best score {holding[0].score:.2f}" if holding else ""
            print(
                f"{name}: {result.candidates} candidates, {len(holding)} hold{best}; "
                f"simulated {result.simulated_trials} trials in {elapsed:.1f} s -> {result.path}"
            )
            if not holding:
                print(f"  {result.message}")
    return 0


def _build(
    args: argparse.Namespace, read_objects: ReadObjects | None, read_robot: ReadRobot | None
) -> int:
    if read_objects is None:
        raise InputError(
            "grasping.cli cannot read a task file by itself; run `tamp grasps build TASK.yaml` "
            "(tasks.grasps_cli, the task layer), or call grasping.cli.build_objects with the "
            "objects"
        )
    objects = read_objects(args.task)
    robot = args.robot
    if robot is None:
        robot = read_robot(args.task) if read_robot is not None else "panda"
    return build_objects(
        objects,
        db=args.db,
        robot=robot,
        end_effector=args.end_effector,
        seed=args.seed,
        trials=args.trials,
        force=args.force,
        workers=args.workers,
        progress=False if args.no_progress else None,
        only=args.object,
        source=args.task,
        ray=args.ray,
    )


def _show(args: argparse.Namespace) -> int:
    database = GraspDatabase(args.db)
    entries = database.find(args.object)
    if not entries:
        print(
            f"no grasps stored for {args.object!r} in {database.path}; "
            "run `tamp grasps build TASK.yaml` first",
            file=sys.stderr,
        )
        return 1
    for entry in entries:
        obj = entry["object"]
        grasps = GraspDatabase.grasps(entry)
        holding = sum(1 for g in grasps if g.holds)
        names = ", ".join(entry["names"]) or "(no name)"
        print(
            f"{names}: {obj['description']}, {obj['mass']} kg, friction {obj['friction']}, "
            f"gripper {entry['gripper']} (tool frame {entry['tool_frame']})"
        )
        print(
            f"  key {entry['key'][:16]}  {len(entry['candidates'])} candidates, "
            f"{len(grasps)} evaluated, {holding} hold  ({database.file_of(entry['key'])})"
        )
        if entry["message"]:
            print(f"  {entry['message']}")
        if not grasps:
            continue
        print(
            f"  {'rank':>4} {'#':>3} {'kind':<9} {'score':>5} {'holds':<5} "
            f"{'p_OG (mm)':<24} {'approach_O':<22} {'open mm':>7}  worst trial"
        )
        for rank, grasp in enumerate(grasps[: args.top], start=1):
            worst = min(grasp.trials, key=lambda t: (t.held, t.score))
            note = (
                f"slip {worst.slip_translation * 1000:.1f} mm "
                f"{math.degrees(worst.slip_rotation):.1f} deg"
                if worst.held
                else worst.reason
            )
            print(
                f"  {rank:>4} {grasp.index:>3} {grasp.kind:<9} {grasp.score:>5.2f} "
                f"{'yes' if grasp.holds else 'no':<5} {_vector(grasp.p_OG, 1000, 1):<24} "
                f"{_vector(grasp.approach_O):<22} {grasp.opening * 1000:>7.1f}  {note}"
            )
    return 0


def _list(args: argparse.Namespace) -> int:
    database = GraspDatabase(args.db)
    summaries = database.entries()
    if not summaries:
        print(f"the grasp database {database.path} is empty")
        return 0
    for s in summaries:
        names = ", ".join(s.names) or "(no name)"
        print(
            f"{names:<20} {s.description:<36} {s.mass:g} kg  mu {s.friction:g}  {s.gripper}  "
            f"{s.evaluated}/{s.candidates} evaluated, {s.holding} hold  {s.key[:16]}"
        )
    return 0


def main(
    argv: list[str],
    read_objects: ReadObjects | None = None,
    read_robot: ReadRobot | None = None,
) -> int:
    """Entry point of ``tamp grasps``; returns the exit code.

    ``build`` needs ``read_objects(path)``, the reader of the task file (its movable objects as
    ``(name, GraspObject)`` pairs); without one it raises InputError. ``read_robot(path)`` gives
    the task's robot (the gripper's robot unless ``--robot`` says otherwise; without a reader,
    the Panda). ``show`` and ``list`` need neither.
    """
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exit_:  # --help or a usage error: argparse has printed why
        return int(exit_.code or 0)
    if args.command == "build":
        return _build(args, read_objects, read_robot)
    if args.command == "show":
        return _show(args)
    return _list(args)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
