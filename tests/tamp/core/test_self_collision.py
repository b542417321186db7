"""The shipped self-collision pairs regenerate to the same content with the same seed."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

from tamp.core.collision.self_collision import compute_disabled_pairs, write_disabled_pairs
from tamp.core.robot_config import load_robot_config
from tamp.core.robot_model import RobotModel


def test_shipped_pairs_regenerate_identically(tmp_path: Path) -> None:
    """Running the generator with the seed and sample count in the file's header reproduces it."""
    config = load_robot_config("panda")
    shipped = config.disabled_collisions_file
    assert shipped is not None and shipped.is_file()
    text = shipped.read_text()
    samples, seed = map(int, re.search(r"--samples (\d+) --seed (\d+)", text).groups())
    robot = RobotModel(replace(config, disabled_collisions=()))
    out = tmp_path / "pairs.yaml"
    write_disabled_pairs(
        out, compute_disabled_pairs(robot, samples=samples, seed=seed), config.name
    )
    assert text == out.read_text()


def test_adjacent_links_are_disabled_and_distant_ones_checked() -> None:
    """Neighbouring links are skipped; the hand and the base are still checked."""
    pairs = load_robot_config("panda").disabled_pairs
    assert frozenset(("panda_link1", "panda_link2")) in pairs
    assert frozenset(("panda_link7", "panda_hand")) in pairs
    assert frozenset(("panda_link0", "panda_hand")) not in pairs
