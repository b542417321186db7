"""The link pairs that self-collision checking skips, computed by sampling as MoveIt's setup
assistant does.

A pair of links is disabled when it is

- ``adjacent``: joined by a joint (links without collision geometry in between are skipped, so
  ``panda_link7`` and ``panda_hand`` are adjacent through the geometry-less ``panda_link8``);
- ``default``: in collision at the robot's default configuration (:meth:`RobotModel.neutral`);
- ``always``: in collision in at least ``always_fraction`` of the random states;
- ``never``: in collision in none of the random states.

The result is deterministic for a given robot, sample count and seed, and
:func:`write_disabled_pairs` writes it sorted, so regenerating gives the same file. Regenerate
with ``tamp robot self-collisions ROBOT --samples N --seed S``.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tamp.core.robot_config import DisabledPair
from tamp.core.robot_model import RobotModel

__all__ = ["SelfCollisionReport", "compute_disabled_pairs", "write_disabled_pairs"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SelfCollisionReport:
    """The disabled pairs and the sampling that produced them."""

    pairs: tuple[DisabledPair, ...]
    samples: int
    seed: int
    collision_counts: dict[tuple[str, str], int]


def _link_parents(robot: RobotModel) -> dict[str, str]:
    """Parent link of every link (by walking pinocchio's frame tree)."""
    import pinocchio as pin

    model = robot.model
    parents: dict[str, str] = {}
    for frame in model.frames:
        if frame.type != pin.FrameType.BODY:
            continue
        parent = frame.parentFrame
        while parent > 0 and model.frames[parent].type != pin.FrameType.BODY:
            parent = model.frames[parent].parentFrame
        if (
            model.frames[parent].type == pin.FrameType.BODY
            and model.frames[parent].name != frame.name
        ):
            parents[frame.name] = model.frames[parent].name
    return parents


def _adjacent_pairs(robot: RobotModel) -> set[tuple[str, str]]:
    with_geometry = set(robot.geometry_links)
    parents = _link_parents(robot)
    pairs: set[tuple[str, str]] = set()
    for link in with_geometry:
        parent = parents.get(link)
        while parent is not None:
            pairs.add(tuple(sorted((link, parent))))  # type: ignore[arg-type]
            if parent in with_geometry:
                break
            parent = parents.get(parent)
    return pairs


def _robot_only_geometry(robot: RobotModel):
    """Geometry model and data with every pair of robot geometries on different joints."""
    import coal
    import pinocchio as pin

    gm = robot.collision_model.copy()
    gm.removeAllCollisionPairs()
    n = len(gm.geometryObjects)
    for i in range(n):
        for k in range(i + 1, n):
            if gm.geometryObjects[i].parentJoint != gm.geometryObjects[k].parentJoint:
                gm.addCollisionPair(pin.CollisionPair(i, k))
    gd = pin.GeometryData(gm)
    for request in gd.collisionRequests:
        request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        request.gjk_tolerance = 1e-8
    return gm, gd


def compute_disabled_pairs(
    robot: RobotModel, *, samples: int = 20000, seed: int = 0, always_fraction: float = 0.95
) -> SelfCollisionReport:
    """Sample ``samples`` random configurations (seeded) and classify every link pair."""
    import pinocchio as pin

    if samples < 1:
        from tamp.errors import InputError

        raise InputError(f"samples must be at least 1, got {samples}")
    gm, gd = _robot_only_geometry(robot)
    links = robot.geometry_links
    pair_links = [tuple(sorted((links[p.first], links[p.second]))) for p in gm.collisionPairs]
    model, data = robot.model, robot.model.createData()
    adjacent = _adjacent_pairs(robot)

    def colliding(q: np.ndarray) -> set[tuple[str, str]]:
        pin.computeCollisions(model, data, gm, gd, q, False)
        return {pair_links[k] for k, r in enumerate(gd.collisionResults) if r.isCollision()}

    default = colliding(robot.neutral())
    counts: dict[tuple[str, str], int] = defaultdict(int)
    rng = np.random.default_rng(seed)
    Q = robot.sample_q(rng, size=samples)
    for q in Q:
        for pair in colliding(q):
            counts[pair] += 1
    disabled: dict[tuple[str, str], str] = {}
    for pair in sorted(set(pair_links)):
        if pair in adjacent:
            disabled[pair] = "adjacent"
        elif pair in default:
            disabled[pair] = "default"
        elif counts.get(pair, 0) >= always_fraction * samples:
            disabled[pair] = "always"
        elif counts.get(pair, 0) == 0:
            disabled[pair] = "never"
    for pair in sorted(adjacent):  # adjacent pairs on one joint never reach the pair list
        disabled.setdefault(pair, "adjacent")
    result = tuple(DisabledPair(a, b, reason) for (a, b), reason in sorted(disabled.items()))
    log.info(
        "self-collision pairs of %s: %d disabled of %d (%d samples, seed %d)",
        robot.name,
        len(result),
        len(set(pair_links) | adjacent),
        samples,
        seed,
    )
    return SelfCollisionReport(result, samples, seed, dict(counts))


def write_disabled_pairs(
    path: Path, report: SelfCollisionReport, robot_name: str, *, command_robot: str | None = None
) -> None:
    """Write the disabled pairs as YAML with a header naming the command that made them.

    ``command_robot`` is how that command names the robot (a built-in name, or the path of
    the robot config: see :func:`tamp.core.robot_config.command_argument`); default
    ``robot_name``, right for a built-in robot only.
    """
    argument = robot_name if command_robot is None else command_robot
    lines = [
        f"# Link pairs that self-collision checking of {robot_name!r} skips.",
        "# Generated; do not edit by hand. Regenerate with:",
        f"#   tamp robot self-collisions {argument} --samples {report.samples} "
        f"--seed {report.seed}",
        "# reasons: adjacent (joined by a joint), default (colliding at the default state),",
        "#          always (colliding in >= 95% of samples), never (colliding in no sample)",
        "disabled_collisions:",
    ]
    lines += [f"  - [{p.link_a}, {p.link_b}, {p.reason}]" for p in report.pairs]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
