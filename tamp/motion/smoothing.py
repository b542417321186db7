"""Path post-processing: shortcutting, B-spline smoothing and waypoint perturbation.

Every function takes a path (M, nq) of full joint vectors and a collision checker (anything with
the :meth:`~tamp.core.collision.CollisionChecker.check_motion` method of
:class:`~tamp.core.collision.CollisionChecker`), changes the path only where the changed motion
is checked free of collision (no robot point moves more than ``resolution`` metres between
checked states), keeps both ends, and returns ``(new_path, SmoothingStats)`` with the joint-space
lengths before and after (rad, Euclidean over all joints).

- :func:`shortcut` -- random shortcutting: connect two random points of the path by a straight
  joint-space motion when that is free (Geraerts & Overmars, "Creating high-quality paths for
  motion planning", IJRR 2007; Hauser & Ng-Thow-Hing, "Fast smoothing of manipulator
  trajectories using optimal bounded-acceleration shortcuts", ICRA 2010). Never lengthens.
- :func:`reduce_vertices` -- drop waypoints whose neighbours see each other.
- :func:`smooth_bspline` -- corner cutting by Chaikin's subdivision (Chaikin, "An algorithm
  for high-speed curve generation", 1974), whose limit is the uniform quadratic B-spline of the
  waypoints; a corner whose cut collides is kept (as OMPL's ``PathSimplifier::smoothBSpline``
  does per state; Şucan, Moll & Kavraki, IEEE RAM 2012).
- :func:`perturb` -- move single waypoints randomly and keep a move when it shortens the path
  and is free (OMPL's ``perturbPath`` idea).
- :func:`simplify` -- what a planner calls on its raw path: reduce vertices, shortcut, smooth.

The functions are deterministic for a given ``rng`` (a ``numpy.random.Generator`` or a seed).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from tamp.core.collision import DEFAULT_RESOLUTION
from tamp.core.seeds import as_generator
from tamp.errors import InputError

__all__ = [
    "MotionValidator",
    "SmoothingStats",
    "perturb",
    "reduce_vertices",
    "shortcut",
    "simplify",
    "smooth_bspline",
]

log = logging.getLogger(__name__)


class MotionValidator(Protocol):
    """What the smoothers need of a collision checker."""

    def check_motion(
        self, q0: np.ndarray, q1: np.ndarray, *, resolution: float = ..., check_start: bool = ...
    ) -> object:  # truthy when free
        ...


@dataclass(frozen=True)
class SmoothingStats:
    """What one smoothing call did: ``length_before`` and ``length_after`` (rad, joint space),
    ``iterations`` tried, changes ``accepted``, ``motion_checks`` made, ``time_s`` spent (s),
    and the number of waypoints before and after."""

    method: str
    length_before: float
    length_after: float
    iterations: int
    accepted: int
    motion_checks: int
    time_s: float
    waypoints_before: int
    waypoints_after: int

    @property
    def ratio(self) -> float:
        """``length_after / length_before`` (1 for a path of zero length)."""
        return self.length_after / self.length_before if self.length_before > 0 else 1.0


def _as_path(path: np.ndarray) -> np.ndarray:
    array = np.array(path, dtype=float)
    if array.ndim != 2 or array.shape[0] == 0:
        raise InputError(f"path: expected a (M, nq) array with M >= 1, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise InputError("path: non-finite values")
    return array


def _check_options(resolution: float, time_limit: float | None) -> None:
    if not math.isfinite(resolution) or resolution <= 0:
        raise InputError(f"resolution must be a positive length in metres, got {resolution!r}")
    if time_limit is not None and (not math.isfinite(time_limit) or time_limit < 0):
        raise InputError(f"time_limit must be >= 0 seconds, got {time_limit!r}")


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0


def _stats(
    method: str,
    before: np.ndarray,
    after: np.ndarray,
    iterations: int,
    accepted: int,
    checks: int,
    start: float,
) -> SmoothingStats:
    return SmoothingStats(
        method,
        _length(before),
        _length(after),
        iterations,
        accepted,
        checks,
        time.perf_counter() - start,
        len(before),
        len(after),
    )


def _free(checker: MotionValidator, q0: np.ndarray, q1: np.ndarray, resolution: float) -> bool:
    return bool(checker.check_motion(q0, q1, resolution=resolution, check_start=False))


def reduce_vertices(
    path: np.ndarray,
    checker: MotionValidator,
    *,
    resolution: float = DEFAULT_RESOLUTION,
) -> tuple[np.ndarray, SmoothingStats]:
    """Greedily drop waypoints: from each kept waypoint, jump to the farthest later waypoint
    it can reach by a free straight motion. Never lengthens the path."""
    start = time.perf_counter()
    P = _as_path(path)
    _check_options(resolution, None)
    if len(P) <= 2:
        return P, _stats("reduce_vertices", P, P, 0, 0, 0, start)
    keep = [0]
    checks = 0
    i = 0
    while i < len(P) - 1:
        j = len(P) - 1
        while j > i + 1:
            checks += 1
            if _free(checker, P[i], P[j], resolution):
                break
            j -= 1
        keep.append(j)
        i = j
    out = P[keep]
    return out, _stats("reduce_vertices", P, out, checks, len(P) - len(out), checks, start)


def shortcut(
    path: np.ndarray,
    checker: MotionValidator,
    rng: np.random.Generator | int | None,
    *,
    max_iterations: int = 200,
    max_failures: int | None = None,
    time_limit: float | None = None,
    resolution: float = DEFAULT_RESOLUTION,
    min_gain: float = 1e-6,
) -> tuple[np.ndarray, SmoothingStats]:
    """Random shortcutting (see the module docstring).

    Each iteration picks two points uniformly by arc length along the path (on different
    segments), and replaces the path between them by the straight motion when that motion is
    free and at least ``min_gain`` rad shorter. Stops after ``max_iterations``, after
    ``max_failures`` iterations in a row without a change (default: ``max_iterations``), or
    after ``time_limit`` seconds.
    """
    start = time.perf_counter()
    P = _as_path(path)
    _check_options(resolution, time_limit)
    if max_iterations < 0:
        raise InputError(f"max_iterations must be >= 0, got {max_iterations!r}")
    generator = as_generator(rng)
    failures_allowed = max_iterations if max_failures is None else int(max_failures)
    accepted = checks = iterations = failures = 0
    current = P
    while iterations < max_iterations and failures < failures_allowed and len(current) > 2:
        if time_limit is not None and time.perf_counter() - start > time_limit:
            break
        iterations += 1
        seg = np.linalg.norm(np.diff(current, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        total = float(cum[-1])
        if total <= 0:
            break
        t1, t2 = np.sort(generator.uniform(0.0, total, 2))
        i1 = int(np.clip(np.searchsorted(cum, t1, side="right") - 1, 0, len(seg) - 1))
        i2 = int(np.clip(np.searchsorted(cum, t2, side="right") - 1, 0, len(seg) - 1))
        if i1 == i2:
            failures += 1
            continue
        a = current[i1] + (t1 - cum[i1]) / max(seg[i1], 1e-300) * (current[i1 + 1] - current[i1])
        b = current[i2] + (t2 - cum[i2]) / max(seg[i2], 1e-300) * (current[i2 + 1] - current[i2])
        old = t2 - t1
        new = float(np.linalg.norm(b - a))
        if old - new < min_gain:
            failures += 1
            continue
        checks += 1
        if not checker.check_motion(a, b, resolution=resolution, check_start=True):
            failures += 1
            continue
        pieces = [current[: i1 + 1]]
        if np.linalg.norm(a - current[i1]) > 1e-12:
            pieces.append(a[None, :])
        if np.linalg.norm(b - current[i2 + 1]) > 1e-12:
            pieces.append(b[None, :])
        pieces.append(current[i2 + 1 :])
        current = np.vstack(pieces)
        accepted += 1
        failures = 0
    return current, _stats("shortcut", P, current, iterations, accepted, checks, start)


def _drop_collinear(path: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
    """Remove waypoints that lie on the straight line between their neighbours (the path's
    shape does not change) and repeated waypoints."""
    if len(path) < 3:
        return path
    keep = [0]
    for k in range(1, len(path) - 1):
        prev = path[keep[-1]]
        via = np.linalg.norm(path[k] - prev) + np.linalg.norm(path[k + 1] - path[k])
        if via - np.linalg.norm(path[k + 1] - prev) > tolerance:
            keep.append(k)
    keep.append(len(path) - 1)
    return path[keep]


def smooth_bspline(
    path: np.ndarray,
    checker: MotionValidator,
    *,
    passes: int = 3,
    resolution: float = DEFAULT_RESOLUTION,
    max_waypoints: int = 2000,
) -> tuple[np.ndarray, SmoothingStats]:
    """Chaikin corner cutting, checked corner by corner (see the module docstring).

    In each pass, every interior waypoint ``P_i`` is replaced by the chord from the 3/4 point
    of the segment before it to the 1/4 point of the segment after it, when that chord's motion
    is free; otherwise the corner stays. Waypoints on straight stretches are dropped (the shape
    does not change). Stops after ``passes``, when no corner could be cut, or when a pass would
    exceed ``max_waypoints``. The result is never longer than the input.
    """
    start = time.perf_counter()
    P = _as_path(path)
    _check_options(resolution, None)
    if passes < 0:
        raise InputError(f"passes must be >= 0, got {passes!r}")
    current = _drop_collinear(P)
    accepted = checks = iterations = 0
    for _ in range(passes):
        if len(current) < 3 or 2 * len(current) > max_waypoints:
            break
        iterations += 1
        out = [current[0]]
        cut = 0
        for i in range(1, len(current) - 1):
            corner = current[i]
            before = 0.25 * current[i - 1] + 0.75 * corner
            after = 0.75 * corner + 0.25 * current[i + 1]
            out.append(before)
            checks += 1
            if _free(checker, before, after, resolution):
                cut += 1
            else:
                out.append(corner)
            out.append(after)
        out.append(current[-1])
        if cut == 0:
            break
        accepted += cut
        current = _drop_collinear(np.array(out))
    return current, _stats("smooth_bspline", P, current, iterations, accepted, checks, start)


def perturb(
    path: np.ndarray,
    checker: MotionValidator,
    rng: np.random.Generator | int | None,
    *,
    max_iterations: int = 200,
    step_size: float = 0.05,
    joints: Sequence[int] | np.ndarray | None = None,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    time_limit: float | None = None,
    resolution: float = DEFAULT_RESOLUTION,
) -> tuple[np.ndarray, SmoothingStats]:
    """Random waypoint perturbation (see the module docstring).

    Each iteration moves one random interior waypoint by a random vector of length up to
    ``step_size`` (rad) over ``joints`` (indices into ``q``; default: the joints that change
    somewhere along the path, so held joints stay held), clipped to ``lower``/``upper`` when
    given, and keeps it when the two neighbouring segments get shorter and are free.
    """
    start = time.perf_counter()
    P = _as_path(path)
    _check_options(resolution, time_limit)
    if not math.isfinite(step_size) or step_size <= 0:
        raise InputError(f"step_size must be a positive angle in rad, got {step_size!r}")
    generator = as_generator(rng)
    if joints is None:
        idx = np.flatnonzero(np.ptp(P, axis=0) > 0)
    else:
        idx = np.asarray(joints, dtype=np.intp)
    current = P.copy()
    accepted = checks = iterations = 0
    if len(current) < 3 or len(idx) == 0:
        return current, _stats("perturb", P, current, 0, 0, 0, start)
    while iterations < max_iterations:
        if time_limit is not None and time.perf_counter() - start > time_limit:
            break
        iterations += 1
        i = int(generator.integers(1, len(current) - 1))
        direction = generator.normal(size=len(idx))
        direction *= step_size * generator.uniform() ** (1.0 / len(idx)) / np.linalg.norm(direction)
        q = current[i].copy()
        q[idx] += direction
        if lower is not None or upper is not None:
            q = np.clip(
                q,
                -np.inf if lower is None else lower,
                np.inf if upper is None else upper,
            )
        old = np.linalg.norm(current[i] - current[i - 1]) + np.linalg.norm(
            current[i + 1] - current[i]
        )
        new = np.linalg.norm(q - current[i - 1]) + np.linalg.norm(current[i + 1] - q)
        if new >= old:
            continue
        checks += 1
        if not checker.check_motion(current[i - 1], q, resolution=resolution, check_start=False):
            continue
        checks += 1
        if not checker.check_motion(q, current[i + 1], resolution=resolution, check_start=False):
            continue
        current[i] = q
        accepted += 1
    return current, _stats("perturb", P, current, iterations, accepted, checks, start)


def simplify(
    path: np.ndarray,
    checker: MotionValidator,
    rng: np.random.Generator | int | None,
    *,
    shortcut_iterations: int = 100,
    smooth_passes: int = 2,
    time_limit: float | None = None,
    resolution: float = DEFAULT_RESOLUTION,
) -> tuple[np.ndarray, list[SmoothingStats]]:
    """A planner's path post-processing: :func:`reduce_vertices`, :func:`shortcut` (up to
    ``shortcut_iterations``), :func:`reduce_vertices` again, then :func:`smooth_bspline` with
    ``smooth_passes``. ``time_limit`` (s) bounds the shortcutting. Returns the path and each
    step's stats."""
    generator = as_generator(rng)
    stats = []
    current, s = reduce_vertices(path, checker, resolution=resolution)
    stats.append(s)
    current, s = shortcut(
        current, checker, generator, max_iterations=shortcut_iterations,
        max_failures=max(10, shortcut_iterations // 4), time_limit=time_limit,
        resolution=resolution,
    )  # fmt: skip
    stats.append(s)
    current, s = reduce_vertices(current, checker, resolution=resolution)
    stats.append(s)
    current, s = smooth_bspline(current, checker, passes=smooth_passes, resolution=resolution)
    stats.append(s)
    return current, stats
