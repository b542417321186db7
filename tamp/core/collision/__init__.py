"""Collision checking of a robot in a scene: self, world and attached objects.

The package, floor by floor:

- :mod:`~tamp.core.collision.sphere_model` -- the sphere trees of convex bodies (outer spheres
  that cover a body, inner ones it covers) and their cache;
- :mod:`~tamp.core.collision.gjk_kernels` -- the compiled GJK on exact shapes (a certified
  lower bound of the distance);
- :mod:`~tamp.core.collision.geometry` -- sphere models and exact shapes of the robot's links,
  attached objects and obstacles;
- :mod:`~tamp.core.collision.world` -- :func:`compile_world` compiles (robot, scene) once into
  a frozen :class:`CollisionWorld`: the checked pairs, coal's geometry model and the packed
  arrays the kernels read; the compiled planners take it;
- :mod:`~tamp.core.collision.kernels` -- the numba kernels of the sphere filter and the motion
  checks (forward kinematics: :mod:`tamp.core.fk_kernels`);
- :mod:`~tamp.core.collision.checker` -- :class:`CollisionChecker`, the public checks
  (``is_valid``, ``check_motion``, ``distance``, ...) on a world, and :func:`checker_for`;
- :mod:`~tamp.core.collision.signed_distance` -- signed distances and their gradients for
  trajectory optimisation (sphere models against the obstacles, compiled);
- :mod:`~tamp.core.collision.self_collision` -- the link pairs self-collision checking skips,
  found by sampling (``tamp robot self-collisions``).
"""

from tamp.core.collision.checker import (
    DEFAULT_RESOLUTION,
    LIMIT_TOLERANCE,
    CollisionChecker,
    CollisionStats,
    DistanceReport,
    MotionCheck,
    checker_for,
    clear_checker_cache,
)
from tamp.core.collision.world import PAIR_SELF, PAIR_WORLD, CollisionWorld, compile_world

__all__ = [
    "DEFAULT_RESOLUTION",
    "LIMIT_TOLERANCE",
    "PAIR_SELF",
    "PAIR_WORLD",
    "CollisionChecker",
    "CollisionStats",
    "CollisionWorld",
    "DistanceReport",
    "MotionCheck",
    "checker_for",
    "clear_checker_cache",
    "compile_world",
]
