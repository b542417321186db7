"""The timed joint trajectory: what a time parameterisation returns and a solution stores.

A :class:`JointTrajectory` is a frozen value: sample times ``times`` (K,) in seconds from the
trajectory's start, and at every sample the joint ``positions`` (K, n) (rad for revolute joints,
m for prismatic ones), ``velocities`` (K, n) (rad/s, m/s) and ``accelerations`` (K, n)
(rad/s², m/s²) of the joints named by ``joint_names`` (usually the robot's full joint vector, in
:attr:`RobotModel.joint_names` order). Velocities and accelerations may be absent for an untimed
path that was only given times.

Between samples the trajectory is interpolated: positions by cubic Hermite interpolation of the
positions and velocities when velocities are present (so the interpolant is C¹ and matches the
stored velocities), linearly otherwise; velocities by the Hermite derivative; accelerations
linearly between the stored samples. Outside ``[0, duration]`` the first or last sample is held
(at rest when velocities are present and zero there).

The JSON form (:meth:`JointTrajectory.to_dict`) uses the keys ``joint_names``, ``times``,
``positions``, ``velocities``, ``accelerations`` (the last two omitted when absent), the same keys
as :class:`stages.trajectory.JointTrajectory`.

The algebra of trajectories: :func:`reverse_trajectory` (run backwards), :func:`hold_trajectory`
(stand still), :func:`concatenate_trajectories` (one after the other) and
:func:`merge_trajectories` (at the same time, on disjoint joints).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp.errors import InputError

__all__ = [
    "JointTrajectory",
    "concatenate_trajectories",
    "hold_trajectory",
    "merge_trajectories",
    "reverse_trajectory",
]


def _frozen(value: Any, what: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"joint trajectory {what}: not an array of numbers") from None
    if shape is not None and array.shape != shape:
        raise InputError(f"joint trajectory {what}: expected shape {shape}, got {array.shape}")
    if not np.isfinite(array).all():
        raise InputError(f"joint trajectory {what}: non-finite values")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """A timed joint trajectory (see the module docstring for units and interpolation).

    ``times`` (K,) s, strictly increasing, starting at 0 (K >= 1); ``positions`` (K, n);
    ``velocities`` and ``accelerations`` (K, n) or None; ``joint_names`` (n,). Arrays are
    copied and made read-only. Raises InputError for inconsistent shapes or bad times.
    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        times = _frozen(self.times, "times")
        if times.ndim != 1 or times.size == 0:
            raise InputError(
                f"joint trajectory times: expected shape (K,), K >= 1, got {times.shape}"
            )
        if abs(times[0]) > 1e-12:
            raise InputError(f"joint trajectory times must start at 0 s, got {times[0]!r}")
        if times.size > 1 and not (np.diff(times) > 0).all():
            raise InputError("joint trajectory times must be strictly increasing")
        positions = _frozen(self.positions, "positions")
        if positions.ndim != 2 or positions.shape[0] != times.size:
            raise InputError(
                f"joint trajectory positions: expected shape ({times.size}, n), got "
                f"{positions.shape}"
            )
        names = tuple(str(n) for n in self.joint_names)
        if names and len(names) != positions.shape[1]:
            raise InputError(
                f"joint trajectory: {len(names)} joint names for {positions.shape[1]} columns"
            )
        if len(set(names)) != len(names):
            raise InputError(f"joint trajectory names a joint twice: {list(names)}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "joint_names", names)
        for what in ("velocities", "accelerations"):
            value = getattr(self, what)
            if value is not None:
                object.__setattr__(self, what, _frozen(value, what, positions.shape))

    # ------------------------------------------------------------------ properties

    @property
    def duration(self) -> float:
        """Time of the last sample (s)."""
        return float(self.times[-1])

    @property
    def num_samples(self) -> int:
        """Number of samples K."""
        return int(self.times.size)

    @property
    def num_joints(self) -> int:
        """Number of joints n (columns)."""
        return int(self.positions.shape[1])

    @property
    def num_waypoints(self) -> int:
        """Number of samples K (the stage framework's name for it)."""
        return int(self.times.size)

    def first(self) -> np.ndarray:
        """Positions at the first sample, shape (n,)."""
        return self.positions[0]

    def last(self) -> np.ndarray:
        """Positions at the last sample, shape (n,)."""
        return self.positions[-1]

    def path_length(self, weights: Mapping[str, float] | None = None) -> float:
        """Sum over samples of the weighted Euclidean joint-space step (rad or m).

        ``weights`` maps joint names to weights; joints not named count with weight 0 when
        ``weights`` is given, with weight 1 otherwise.
        """
        if self.times.size < 2:
            return 0.0
        w = np.ones(self.num_joints)
        if weights is not None:
            w = np.array([float(weights.get(n, 0.0)) for n in self.joint_names])
        steps = np.diff(self.positions, axis=0) * w
        return float(np.linalg.norm(steps, axis=1).sum())

    @property
    def is_timed(self) -> bool:
        """Whether velocities and accelerations are stored."""
        return self.velocities is not None and self.accelerations is not None

    # ------------------------------------------------------------------ sampling

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Interval index i, interval length h and local parameter u in [0, 1] for times t."""
        if self.times.size == 1:
            zeros = np.zeros(t.shape, dtype=np.intp)
            return zeros, np.ones(t.shape), np.zeros(t.shape)
        tc = np.clip(t, 0.0, self.duration)
        i = np.clip(np.searchsorted(self.times, tc, side="right") - 1, 0, self.times.size - 2)
        h = self.times[i + 1] - self.times[i]
        return i, h, (tc - self.times[i]) / h

    def _check_t(self, t: float | Sequence[float] | np.ndarray) -> np.ndarray:
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        if tt.ndim != 1 or not np.isfinite(tt).all():
            raise InputError(f"joint trajectory sample time(s) must be finite, got {t!r}")
        return tt

    def sample(
        self, t: float | Sequence[float] | np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities and accelerations at time(s) ``t`` (s).

        Each is (n,) for a scalar ``t`` and (len(t), n) otherwise. Without stored velocities the
        positions are linear in time and velocities are the slopes; without accelerations they
        are the derivative of the interpolant (zero for linear interpolation). Outside the time
        span the end sample is held with zero velocity and acceleration.
        """
        tt = self._check_t(t)
        i, h, u = self._locate(tt)
        P = self.positions
        if self.times.size == 1:
            q = np.repeat(P[:1], tt.size, axis=0)
            v = np.zeros_like(q)
            a = np.zeros_like(q)
        else:
            p0, p1 = P[i], P[i + 1]
            hh, uu = h[:, None], u[:, None]
            if self.velocities is not None:
                v0, v1 = self.velocities[i] * hh, self.velocities[i + 1] * hh
                u2, u3 = uu * uu, uu * uu * uu
                q = (
                    (2 * u3 - 3 * u2 + 1) * p0
                    + (u3 - 2 * u2 + uu) * v0
                    + (-2 * u3 + 3 * u2) * p1
                    + (u3 - u2) * v1
                )
                v = (
                    (6 * u2 - 6 * uu) * p0
                    + (3 * u2 - 4 * uu + 1) * v0
                    + (-6 * u2 + 6 * uu) * p1
                    + (3 * u2 - 2 * uu) * v1
                ) / hh
                a_hermite = (
                    (12 * uu - 6) * p0 + (6 * uu - 4) * v0 + (-12 * uu + 6) * p1 + (6 * uu - 2) * v1
                ) / (hh * hh)
            else:
                q = p0 + uu * (p1 - p0)
                v = (p1 - p0) / hh
                a_hermite = np.zeros_like(q)
            if self.accelerations is not None:
                a = self.accelerations[i] + uu * (self.accelerations[i + 1] - self.accelerations[i])
            else:
                a = a_hermite
            outside = (tt < 0.0) | (tt > self.duration)
            if outside.any():
                v[outside] = 0.0
                a[outside] = 0.0
        if np.ndim(t) == 0:
            return q[0], v[0], a[0]
        return q, v, a

    def position(self, t: float | Sequence[float] | np.ndarray) -> np.ndarray:
        """Positions at time(s) ``t`` (s); see :meth:`sample`."""
        return self.sample(t)[0]

    def resampled(self, dt: float) -> JointTrajectory:
        """The trajectory sampled every ``dt`` seconds (and at its end), with positions,
        velocities and accelerations from :meth:`sample`."""
        if not np.isfinite(dt) or dt <= 0:
            raise InputError(f"resampling step must be a positive time in seconds, got {dt!r}")
        count = max(1, int(np.ceil(self.duration / dt - 1e-9)))
        times = np.linspace(0.0, self.duration, count + 1) if self.duration > 0 else np.zeros(1)
        q, v, a = self.sample(times)
        return JointTrajectory(times, q, v, a, self.joint_names)

    # ------------------------------------------------------------------ construction, JSON

    @classmethod
    def from_path(
        cls,
        path: np.ndarray,
        times: Sequence[float] | np.ndarray,
        joint_names: Sequence[str] = (),
    ) -> JointTrajectory:
        """An untimed path (M, n) with sample times (M,) s; no velocities or accelerations."""
        return cls(np.asarray(times, dtype=float), path, None, None, tuple(joint_names))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``joint_names``, ``times``, ``positions`` and, when present,
        ``velocities`` and ``accelerations`` (nested lists of floats)."""
        out: dict[str, Any] = {
            "joint_names": list(self.joint_names),
            "times": self.times.tolist(),
            "positions": self.positions.tolist(),
        }
        if self.velocities is not None:
            out["velocities"] = self.velocities.tolist()
        if self.accelerations is not None:
            out["accelerations"] = self.accelerations.tolist()
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> JointTrajectory:
        """Inverse of :meth:`to_dict`; raises InputError naming a missing or bad key."""
        if not isinstance(data, Mapping):
            raise InputError(f"joint trajectory data must be a mapping, got {type(data).__name__}")
        for key in ("times", "positions"):
            if key not in data:
                raise InputError(f"joint trajectory data lacks the key {key!r}")
        return cls(
            times=data["times"],
            positions=data["positions"],
            velocities=data.get("velocities"),
            accelerations=data.get("accelerations"),
            joint_names=tuple(data.get("joint_names", ())),
        )

    def __repr__(self) -> str:
        return (
            f"JointTrajectory({self.num_samples} samples, {self.num_joints} joints, "
            f"{self.duration:.3f} s)"
        )


# ---------------------------------------------------------------------------------- algebra


def reverse_trajectory(traj: JointTrajectory) -> JointTrajectory:
    """The same motion run backwards in time: positions reversed, velocities negated,
    accelerations kept (a rest-to-rest trajectory stays within the same limits)."""
    T = traj.duration
    times = (T - traj.times[::-1]).copy()
    times[0] = 0.0
    return JointTrajectory(
        times=times,
        positions=traj.positions[::-1],
        velocities=None if traj.velocities is None else -traj.velocities[::-1],
        accelerations=None if traj.accelerations is None else traj.accelerations[::-1],
        joint_names=traj.joint_names,
    )


def hold_trajectory(
    joint_names: Sequence[str], positions: np.ndarray, duration: float
) -> JointTrajectory:
    """Standing still at ``positions`` (n,) for ``duration`` s (two samples, at rest)."""
    if not isinstance(duration, int | float) or not math.isfinite(duration) or duration <= 0:
        raise InputError(f"hold duration must be a positive time in seconds, got {duration!r}")
    duration = float(duration)
    p = np.asarray(positions, dtype=float).reshape(1, -1)
    P = np.repeat(p, 2, axis=0)
    return JointTrajectory(
        times=np.array([0.0, duration]),
        positions=P,
        velocities=np.zeros_like(P),
        accelerations=np.zeros_like(P),
        joint_names=tuple(joint_names),
    )


def concatenate_trajectories(
    trajectories: Sequence[JointTrajectory], full_names: Sequence[str], start: np.ndarray
) -> JointTrajectory:
    """One trajectory that runs ``trajectories`` one after the other.

    Its joints are the union of theirs (in ``full_names`` order, e.g. the robot's joint names);
    a joint a trajectory does not move keeps the value it had (from ``start``, the full joint
    vector at the beginning, and the trajectories before). The first sample of each later
    trajectory, which repeats where the previous one ended, is dropped; velocities and
    accelerations are kept when every part has them (zero for joints a part holds).
    """
    if not trajectories:
        raise InputError("concatenate_trajectories needs at least one trajectory")
    full_names = tuple(full_names)
    index = {n: i for i, n in enumerate(full_names)}
    used = sorted({index[n] for t in trajectories for n in t.joint_names})
    names = tuple(full_names[i] for i in used)
    col = {full_names[i]: k for k, i in enumerate(used)}
    current = np.asarray(start, dtype=float)[used].copy()
    timed_all = all(t.velocities is not None and t.accelerations is not None for t in trajectories)
    times: list[np.ndarray] = []
    pos: list[np.ndarray] = []
    vel: list[np.ndarray] = []
    acc: list[np.ndarray] = []
    t0 = 0.0
    for k, traj in enumerate(trajectories):
        cols = [col[n] for n in traj.joint_names]
        P = np.repeat(current[None, :], traj.num_samples, axis=0)
        P[:, cols] = traj.positions
        V = np.zeros_like(P)
        A = np.zeros_like(P)
        if timed_all:
            V[:, cols] = traj.velocities  # type: ignore[index]
            A[:, cols] = traj.accelerations  # type: ignore[index]
        first = 0 if k == 0 else 1
        times.append(t0 + traj.times[first:])
        pos.append(P[first:])
        vel.append(V[first:])
        acc.append(A[first:])
        t0 += traj.duration
        current = P[-1].copy()
    T = np.concatenate(times)
    keep = np.concatenate([[True], np.diff(T) > 1e-12])  # zero-length parts add no sample
    return JointTrajectory(
        times=T[keep],
        positions=np.concatenate(pos)[keep],
        velocities=np.concatenate(vel)[keep] if timed_all else None,
        accelerations=np.concatenate(acc)[keep] if timed_all else None,
        joint_names=names,
    )


def merge_trajectories(trajectories: Sequence[JointTrajectory]) -> JointTrajectory:
    """One trajectory that runs the given ones at the same time.

    The joints are the union of the joint names (in order of appearance), which must be
    disjoint; the time grid is the union of all time stamps (each trajectory's time counts from
    the common start). Positions are linearly interpolated onto the grid, and a trajectory that
    has finished (or not yet begun) holds its last (first) position. Velocities and
    accelerations are kept only when every trajectory has them: interpolated inside a
    trajectory's time span and zero outside it.

    Raises InputError for overlapping joints or an empty list.
    """
    if not trajectories:
        raise InputError("merge_trajectories needs at least one trajectory")
    seen: dict[str, int] = {}
    overlap: list[str] = []
    for k, traj in enumerate(trajectories):
        for name in traj.joint_names:
            if name in seen and name not in overlap:
                overlap.append(name)
            seen.setdefault(name, k)
    if overlap:
        raise InputError(f"cannot merge trajectories: overlapping joints {', '.join(overlap)}")
    if len(trajectories) == 1:
        return trajectories[0]
    grid = np.unique(np.concatenate([t.times for t in trajectories]))
    with_vel = all(t.velocities is not None for t in trajectories)
    with_acc = all(t.accelerations is not None for t in trajectories)
    names: list[str] = []
    pos: list[np.ndarray] = []
    vel: list[np.ndarray] = []
    acc: list[np.ndarray] = []
    for traj in trajectories:
        inside = (grid >= traj.times[0]) & (grid <= traj.times[-1])
        for j, name in enumerate(traj.joint_names):
            names.append(name)
            pos.append(np.interp(grid, traj.times, traj.positions[:, j]))
            if with_vel and traj.velocities is not None:
                vel.append(
                    np.where(inside, np.interp(grid, traj.times, traj.velocities[:, j]), 0.0)
                )
            if with_acc and traj.accelerations is not None:
                a = np.interp(grid, traj.times, traj.accelerations[:, j])
                acc.append(np.where(inside, a, 0.0))
    return JointTrajectory(
        times=grid,
        positions=np.column_stack(pos),
        velocities=np.column_stack(vel) if with_vel else None,
        accelerations=np.column_stack(acc) if with_acc else None,
        joint_names=tuple(names),
    )
