"""``tamp robot ...``: robot-model tools.

- ``tamp robot self-collisions ROBOT [--samples N] [--seed S] [--out FILE]`` regenerates the file of
  link pairs that self-collision checking skips (the file the robot config names in
  ``disabled_collisions_file``, unless ``--out`` says otherwise).
- ``tamp robot info ROBOT`` prints the joints (mimic joints with the joint they follow), groups,
  end effectors and named poses; ``tamp robot info`` lists the built-in robots.
- ``tamp robot schema [--out FILE]``: the JSON Schema of a robot config file, for editors;
  ``tamp robot docs [--out FILE]``: its key-by-key reference (the body of docs/robot_config.md).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tamp.core.collision.self_collision import compute_disabled_pairs, write_disabled_pairs
from tamp.core.robot_config import (
    ROBOT_CONFIG_SCHEMA,
    builtin_robots,
    command_argument,
    load_robot_config,
    robot_config_json_schema,
)
from tamp.core.robot_model import RobotModel
from tamp.core.schema import markdown_reference


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tamp robot", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sc = sub.add_parser("self-collisions", help="regenerate the self-collision pairs to skip")
    sc.add_argument("robot", help="built-in robot name (panda) or robot config YAML")
    sc.add_argument("--samples", type=int, default=20000, help="random states to sample")
    sc.add_argument("--seed", type=int, default=0, help="random seed")
    sc.add_argument("--out", help="output file (default: the config's disabled_collisions_file)")
    info = sub.add_parser("info", help="print the robot's joints, groups and poses")
    info.add_argument(
        "robot", nargs="?", help="built-in robot name (panda) or robot config YAML; none: list"
    )
    for name, what in (("schema", "the JSON Schema"), ("docs", "the key-by-key reference")):
        out = sub.add_parser(name, help=f"{what} of a robot config file")
        out.add_argument("--out", help="write it to this file (default: print it)")
    args = parser.parse_args(argv)

    if args.command in ("schema", "docs"):
        if args.command == "schema":
            text = json.dumps(robot_config_json_schema(), indent=2) + "\n"
        else:
            text = markdown_reference(ROBOT_CONFIG_SCHEMA)
        if args.out:
            Path(args.out).write_text(text)
        else:
            sys.stdout.write(text)
        return 0
    if args.command == "info" and args.robot is None:
        for name in builtin_robots():
            config = load_robot_config(name)
            print(f"{name}: {config.urdf.name} ({config.source})")
        return 0
    config = load_robot_config(args.robot, missing_pairs_ok=args.command == "self-collisions")
    if args.command == "info":
        robot = RobotModel(config)
        print(
            f"robot {robot.name}: {robot.nq} joints ({robot.dof} degrees of freedom), "
            f"URDF {config.urdf}"
        )
        for joint in robot.joints:
            follows = (
                f" mimic: {joint.mimic.multiplier:g} * {joint.mimic.joint} {joint.mimic.offset:+g}"
                if joint.mimic is not None
                else ""
            )
            print(
                f"  {joint.name:<26} {joint.kind:<9} [{joint.lower:+.4f}, {joint.upper:+.4f}] "
                f"v<={joint.max_velocity:g} a<={joint.max_acceleration:g}{follows}"
            )
        for group, joints in robot.groups.items():
            default = " (default)" if group == robot.default_group else ""
            print(f"  group {group}{default}: {', '.join(joints)}")
        for ee in robot.end_effectors.values():
            print(
                f"  end effector {ee.name}: tool frame {ee.tool_frame.name} on {ee.parent_link}, "
                f"gripper joints {', '.join(ee.gripper_joints)}"
            )
        for pose in robot.named_poses:
            print(f"  named pose {pose}")
        print(f"  self-collision pairs skipped: {len(robot.disabled_pairs)}")
        return 0

    # Sample without the old pairs so that the result depends only on the URDF and the seed.
    from dataclasses import replace

    robot = RobotModel(replace(config, disabled_collisions=()))
    report = compute_disabled_pairs(robot, samples=args.samples, seed=args.seed)
    out = args.out or config.disabled_collisions_file
    if out is None:
        print("no --out given and the config names no disabled_collisions_file", file=sys.stderr)
        return 2
    write_disabled_pairs(out, report, config.name, command_robot=command_argument(config.source))
    print(f"wrote {len(report.pairs)} disabled pairs to {out}")
    return 0
