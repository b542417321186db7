"""Cost terms of paths and trajectories, for ranking stage solutions.

- :func:`joint_path_length` -- the joint-space length of a path (rad; m for prismatic joints);
- :func:`frame_path_length` -- how far a frame (the tool frame by default) travels (m) and turns
  (rad) along a path, with every segment followed in joint space;
- :func:`clearance` -- the smallest signed distance to collision along a path (m), with the
  pair of bodies and where on the path it occurs;
- :func:`duration` -- the duration of a timed trajectory (s).

Paths are (M, nq) arrays of full joint vectors; a segment is the straight joint-space motion
between two neighbouring waypoints.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.core.collision.signed_distance import distance_model_for
from tamp.core.kinematics import frame_poses_batch
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory

__all__ = [
    "Clearance",
    "FrameTravel",
    "clearance",
    "duration",
    "frame_path_length",
    "joint_path_length",
    "path_states",
]


def _as_path(path: np.ndarray, what: str = "path") -> np.ndarray:
    array = np.asarray(path, dtype=float)
    if array.ndim != 2 or array.shape[0] == 0:
        raise InputError(f"{what}: expected a (M, nq) array with M >= 1, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise InputError(f"{what}: non-finite values")
    return array


def joint_path_length(
    path: np.ndarray,
    *,
    joints: Sequence[int] | np.ndarray | None = None,
    weights: Sequence[float] | np.ndarray | None = None,
) -> float:
    """Sum over segments of the Euclidean joint-space step ``‖w ⊙ (q[k+1] − q[k])‖`` (rad).

    ``joints`` restricts the sum to some columns (indices into ``q``; all by default);
    ``weights`` (same length as the columns used) scales each joint.
    """
    P = _as_path(path)
    if joints is not None:
        P = P[:, np.asarray(joints, dtype=np.intp)]
    steps = np.diff(P, axis=0)
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        if w.shape != (P.shape[1],):
            raise InputError(f"path length weights: expected {P.shape[1]} values, got {w.shape}")
        steps = steps * w
    return float(np.linalg.norm(steps, axis=1).sum())


@dataclass(frozen=True)
class FrameTravel:
    """How far a frame moves along a path: ``translation`` (m, the length of the curve its
    origin follows) and ``rotation`` (rad, the summed turning angle)."""

    frame: str
    translation: float
    rotation: float


def frame_path_length(
    robot: RobotModel,
    path: np.ndarray,
    frame: str | None = None,
    *,
    max_joint_step: float = 0.01,
) -> FrameTravel:
    """The distance travelled (m) and angle turned (rad) by ``frame`` (the end effector's tool
    frame by default) along ``path``, each segment followed in joint space in steps of at most
    ``max_joint_step`` rad per joint."""
    P = robot.check_batch(_as_path(path), "path")
    if not math.isfinite(max_joint_step) or max_joint_step <= 0:
        raise InputError(f"max_joint_step must be a positive angle in rad, got {max_joint_step!r}")
    frame = frame or robot.end_effector().tool_frame.name
    if len(P) < 2:
        return FrameTravel(frame, 0.0, 0.0)
    states = [P[:1]]
    for k in range(len(P) - 1):
        n = max(1, math.ceil(float(np.abs(P[k + 1] - P[k]).max()) / max_joint_step))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        states.append(P[k] + t * (P[k + 1] - P[k]))
    X = frame_poses_batch(robot, np.concatenate(states), frame)
    translation = float(np.linalg.norm(np.diff(X[:, :3, 3], axis=0), axis=1).sum())
    R_rel = np.einsum("kji,kjl->kil", X[:-1, :3, :3], X[1:, :3, :3])
    cos = np.clip((np.trace(R_rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return FrameTravel(frame, translation, float(np.arccos(cos).sum()))


@dataclass(frozen=True)
class Clearance:
    """Smallest signed distance (m; negative = penetration) along a path, between the bodies
    ``name_a`` and ``name_b``, at joint vector ``q``, on segment ``segment`` (0-based; the
    state at waypoint k counts as segment k with ``fraction`` 0) at ``fraction`` of it.

    ``distance`` is ``inf`` (and the names empty) when nothing is within ``cutoff``.
    """

    distance: float
    name_a: str
    name_b: str
    q: np.ndarray | None
    segment: int
    fraction: float
    states: int

    @property
    def pair(self) -> tuple[str, str]:
        """The nearest pair's names."""
        return (self.name_a, self.name_b)


def path_states(
    checker: CollisionChecker, path: np.ndarray, resolution: float = DEFAULT_RESOLUTION
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The states along ``path`` spaced so that no robot point moves more than ``resolution``
    metres between neighbours, with each state's segment index and fraction along it.

    Returns ``(Q, segment, fraction)``: (S, nq), (S,), (S,).
    """
    P = checker.robot.check_batch(_as_path(path), "path")
    if len(P) == 1:
        return P.copy(), np.zeros(1, dtype=np.intp), np.zeros(1)
    chunks, segs, fracs = [], [], []
    for k in range(len(P) - 1):
        Q = checker.motion_states(P[k], P[k + 1], resolution)
        n = len(Q) - 1
        last = k == len(P) - 2
        take = slice(0, n + 1) if last else slice(0, n)
        chunks.append(Q[take])
        f = np.linspace(0.0, 1.0, n + 1)[take]
        segs.append(np.full(len(f), k, dtype=np.intp))
        fracs.append(f)
    segment = np.concatenate(segs)
    fraction = np.concatenate(fracs)
    # The last waypoint belongs to the last segment at fraction 1.
    return np.concatenate(chunks), segment, fraction


def clearance(
    path: np.ndarray,
    checker: CollisionChecker,
    *,
    resolution: float = DEFAULT_RESOLUTION,
    include_self: bool = True,
    cutoff: float = math.inf,
) -> Clearance:
    """The smallest signed distance to collision along ``path`` (M, nq), with the pair.

    The path is sampled so that no robot point moves more than ``resolution`` (m) between
    samples. ``include_self=False`` counts only distances to world objects. ``cutoff`` (m)
    stops looking beyond that distance (the result is then ``inf``), which is faster when only
    "is the clearance at least c?" matters. Distances come from coal through
    :mod:`tamp.core.collision.signed_distance` (minus the checker's padding).
    """
    Q, segment, fraction = path_states(checker, path, resolution)
    model = distance_model_for(checker)
    best = None
    best_d = cutoff
    best_s = -1
    if not math.isfinite(cutoff):
        # A first estimate from the waypoints lets the bounds of the other states stay cheap.
        for s in [*np.flatnonzero(fraction == 0.0).tolist(), len(Q) - 1]:
            found = model.min_distance(Q[s], include_self=include_self)
            if found is not None and found.distance < best_d:
                best, best_d, best_s = found, found.distance, s
    bounds = model.lower_bounds(Q, best_d)
    if not include_self:
        bounds[:, model.is_self] = np.inf
    # Branch and bound over every (state, pair) at once, lowest bound first.
    states, pairs = np.nonzero(bounds < best_d)
    order = np.argsort(bounds[states, pairs], kind="stable")
    for s, k in zip(states[order].tolist(), pairs[order].tolist(), strict=True):
        if bounds[s, k] >= best_d:
            break
        found = model.pair_distance(Q[s], k)
        if found.distance < best_d:
            best, best_d, best_s = found, found.distance, s
    if best is None:
        return Clearance(math.inf, "", "", None, -1, 0.0, len(Q))
    return Clearance(
        best.distance,
        best.name_a,
        best.name_b,
        Q[best_s].copy(),
        int(segment[best_s]),
        float(fraction[best_s]),
        len(Q),
    )


def duration(trajectory: JointTrajectory) -> float:
    """Duration (s) of a timed trajectory."""
    if not isinstance(trajectory, JointTrajectory):
        raise InputError(f"duration needs a JointTrajectory, got {type(trajectory).__name__}")
    return trajectory.duration
