"""``tamp warmup [--robot NAME]``: compile (or load from numba's cache) every kernel the
planners run, once, and say how long it took. ``make demo`` and ``make test`` run it in their
setup step, so no planning budget is spent compiling."""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp warmup", description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="panda", help="built-in robot name or config file")
    args = parser.parse_args(argv)
    from tamp.core.robot_model import load_robot
    from tamp.warmup import warm_up

    result = warm_up(load_robot(args.robot))
    print(
        f"warm-up: the planning kernels for {result.robot} are compiled and cached "
        f"({result.seconds:.1f} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
