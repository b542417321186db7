"""``tamp grasps``: :mod:`grasping.cli` with the task-spec reader.

``tamp grasps build TASK.yaml`` reads the task spec with :func:`tasks.spec.load_task_spec` and
builds the grasps of its movable objects for the gripper of its robot; ``show`` and ``list``
are :mod:`grasping.cli`'s as they are. The grasping package sits below the task layer, so the
readers are handed down from here.
"""

from __future__ import annotations

from pathlib import Path

from grasping.cli import main as grasping_main
from grasping.objects import GraspObject

__all__ = ["main", "read_movable_objects", "read_robot"]


def read_movable_objects(path: Path) -> list[tuple[str, GraspObject]]:
    """The movable objects of the task spec at ``path`` as ``(name, GraspObject)`` pairs, in
    file order (shape, mass and friction as the spec gives them). Raises InputError naming the
    file, line and key for a spec that does not load."""
    from tasks.spec import load_task_spec

    spec = load_task_spec(path)
    return [
        (o.name, GraspObject(o.shape, mass=o.mass, friction=o.friction))
        for o in spec.objects
        if o.movable
    ]


def read_robot(path: Path) -> str:
    """The robot of the task spec at ``path``: a built-in name or a robot config's path."""
    from tasks.spec import load_task_spec

    return load_task_spec(path).robot_source


def main(argv: list[str]) -> int:
    """Entry point of ``tamp grasps``; returns the exit code."""
    return grasping_main(argv, read_objects=read_movable_objects, read_robot=read_robot)
