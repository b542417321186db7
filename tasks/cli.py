"""The ``tamp`` command: one front door that dispatches to each package.

Subcommands and where they live:

- ``tamp bench NAME [ARGS]``   -- a benchmark; ``NAME`` maps to a module with ``main(argv) -> int``
  (see :data:`BENCHMARKS`). With ``--json`` the last line printed is one JSON object of figures.
- ``tamp symbolic ...``        -- the symbolic planner alone (``symbolic.cli``).
- ``tamp grasps ...``          -- build or inspect the grasp database (``grasping.cli``, with the
  task spec read by ``tasks.grasps_cli``).
- ``tamp robot ...``           -- robot-model tools, such as regenerating the self-collision pairs
  to skip (``tamp.core.cli``).
- ``tamp view FILE``           -- the web viewer for a solution file (``web_viewer.cli``).
- ``tamp plan TASK.yaml``      -- a task spec planned end to end (``tasks.plan_cli``).
- ``tamp check FILE``          -- an independent dense check of a solution file (``tasks.check``).
- ``tamp batch SPECS --out DIR`` -- many task specs planned on Ray (``tasks.batch``).
- ``tamp spec ...``            -- the task spec's schema, reference and checks (``tasks.spec_cli``).
- ``tamp warmup``              -- compile the planning kernels once (``tasks.warmup_cli``).
- ``tamp demo``                -- the main job that ``make demo`` runs (``tasks.demo``).

Each package owns its own command-line module; this file only routes, so that packages on lower
floors never import the task layer.
"""

from __future__ import annotations

import importlib
import logging
import sys
from collections.abc import Sequence

from symbolic.errors import SymbolicError, SymbolicInputError
from tamp.errors import InputError, TampError

#: ``tamp bench NAME`` -> module that provides ``main(argv: list[str]) -> int``.
BENCHMARKS: dict[str, str] = {
    "kernel": "tamp.bench.kernel",
    "mbm": "tamp.bench.mbm",
    "mbm-convert": "tamp.bench.mbm_convert",
    "local": "tamp.bench.local",
    "stages": "stages.bench",
    "grasps": "grasping.bench",
    "symbolic": "symbolic.bench",
    "tasks": "tasks.bench",
    "reliability": "tasks.reliability_bench",
    "viewer": "tasks.viewer_bench",
}

#: ``tamp COMMAND`` -> module that provides ``main(argv: list[str]) -> int``.
COMMANDS: dict[str, tuple[str, str]] = {
    "plan": ("tasks.plan_cli", "plan a task spec (YAML) end to end and write its solution file"),
    "check": ("tasks.check", "independent dense check of every segment of a solution file"),
    "batch": ("tasks.batch", "plan many task specs on Ray (local or a cluster) into a folder"),
    "simulate": ("tasks.replay", "replay a solution file in pybullet physics and judge it"),
    "spec": ("tasks.spec_cli", "the task spec's JSON Schema, reference and checks"),
    "warmup": ("tasks.warmup_cli", "compile the planning kernels once (setup)"),
    "symbolic": ("symbolic.cli", "plan with the symbolic planner alone (PDDL or YAML domains)"),
    "grasps": ("tasks.grasps_cli", "build or inspect the grasp database"),
    "robot": ("tamp.core.cli", "robot-model tools (self-collision pairs to skip, ...)"),
    "view": ("web_viewer.cli", "show a solution file in the web viewer (127.0.0.1)"),
    "demo": ("tasks.demo", "plan the pick-pour-place task and serve it (what `make demo` runs)"),
}

_USAGE = """usage: tamp COMMAND [ARGS...]

commands:
  bench NAME [--json]   run a benchmark; NAME is one of: {benches}
{commands}
  tamp COMMAND --help   for the options of a command
"""


def _usage() -> str:
    commands = "\n".join(f"  {name:<20}  {text}" for name, (_, text) in COMMANDS.items())
    return _USAGE.format(benches=", ".join(BENCHMARKS), commands=commands)


def _run_module(module_name: str, argv: list[str]) -> int:
    module = importlib.import_module(module_name)
    result = module.main(argv)
    return int(result or 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tamp`` console script; returns the process exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    logging.basicConfig(
        level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr
    )
    if not args or args[0] in ("-h", "--help", "help"):
        print(_usage())
        return 0 if args else 2
    command, rest = args[0], args[1:]
    try:
        if command == "bench":
            if not rest or rest[0] in ("-h", "--help"):
                print(f"usage: tamp bench NAME [ARGS...]; NAME is one of: {', '.join(BENCHMARKS)}")
                return 0 if rest else 2
            name = rest[0]
            if name not in BENCHMARKS:
                print(
                    f"tamp bench: unknown benchmark {name!r}; known: {', '.join(BENCHMARKS)}",
                    file=sys.stderr,
                )
                return 2
            return _run_module(BENCHMARKS[name], rest[1:])
        if command in COMMANDS:
            return _run_module(COMMANDS[command][0], rest)
    except (TampError, SymbolicError) as error:
        print(f"tamp {command}: error: {error}", file=sys.stderr)
        return 2 if isinstance(error, InputError | SymbolicInputError) else 1
    print(f"tamp: unknown command {command!r}\n\n{_usage()}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
