"""Time parameterisation of a joint path under velocity and acceleration limits.

:func:`time_parameterize` turns a path (M, nq) into a :class:`~tamp.motion.trajectory.
JointTrajectory` that starts and ends at rest, with positions, velocities and accelerations at
every sample, and no joint ever faster than its velocity limit or accelerating harder than its
acceleration limit (limits in rad/s and rad/s², m/s and m/s² for prismatic joints; the robot's
by default, scaled by ``velocity_scale`` and ``acceleration_scale``). Two methods:

- ``"toppra"`` (default): the waypoints are joined by a cubic spline in the path's joint-space
  arc length and timed optimally along it by reachability analysis (Pham & Pham, "A New
  Approach to Time-Optimal Path Parameterization Based on Reachability Analysis", IEEE T-RO
  2018), with piecewise-constant path acceleration between grid points. The analysis is
  compiled (:mod:`tamp.motion.topp_kernels`): the same programmes as the ``toppra`` package,
  whose durations it matches to 1e-4 on random Panda paths, at ~1 ms a call instead of the
  package's 10-15 ms (measured here: 231 Cartesian paths of hanoi3 took 2.35 s with the
  package, 1.05 s in all now, the rest being sampling and checks). The spline passes through
  every waypoint but may bulge between them, so with a ``checker`` the spline is
  collision-checked, and if it collides the path is densified (the spline then hugs the
  polyline) and tried again, and finally the method falls back to ``"trapezoidal"``.
  A path of one straight segment (two waypoints, a gripper's move, a straight joint motion)
  is timed by its trapezoidal profile, which is the time-optimal timing of a straight line
  (the clamped spline's timing was 4-5 % slower on 30 random Panda segments).
- ``"trapezoidal"``: the exact polyline, each segment a rest-to-rest trapezoidal (or
  triangular) velocity profile, time-optimal for that segment; the robot stops at every
  waypoint. Slow for many waypoints, but always valid where the path is.

Limits hold between samples, not only at them: after toppra, the trajectory is checked at
four times the output rate, both by its analytic derivatives and by finite differences of the
output samples, and time is stretched uniformly by the smallest factor that brings every check
within the limits (stretching time by ``c`` divides velocities by ``c`` and accelerations by
``c²``).

A sanity bound: toppra's timing is refused when it takes more than twice as long as stopping at
every waypoint (:data:`SLOWER_THAN_STOPPING`). On some grids its reachability analysis returns
a path velocity close to zero at one grid point (measured: a 41-waypoint pour tilt of 2.1 rad,
timed at 194 s on a 105-point grid and at 0.85 s on 120 points); the grid is then refined once
(twice the points), and if that does not help, the trapezoidal timing is used.

``time_limit`` (s) bounds a call: a toppra attempt is not started when its predicted cost (its
grid size and, with a checker, the spline's check, at the rates measured in this process)
exceeds what is left, and the trapezoidal timing (cheap) is used instead. Without a time limit,
or with time to spare, the result does not depend on it.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory

__all__ = ["TimingResult", "time_parameterize", "trapezoidal_trajectory"]

log = logging.getLogger(__name__)

METHODS = ("toppra", "trapezoidal")

#: toppra's timing is refused when it is this many times slower than stopping at every waypoint
#: (see the module docstring).
SLOWER_THAN_STOPPING = 2.0


class _Rates:
    """What the steps of a toppra attempt cost in this process (s per grid point, s per checked
    spline state), for :func:`time_parameterize`'s ``time_limit``: exponential averages of the
    measured calls, starting from figures measured on this project's 2-core machine."""

    toppra_per_point = 2e-5
    check_per_state = 6e-5

    @classmethod
    def update(cls, name: str, seconds: float, units: int) -> None:
        if units > 0:
            old = getattr(cls, name)
            setattr(cls, name, 0.7 * old + 0.3 * seconds / units)


@dataclass(frozen=True)
class TimingResult:
    """A timed trajectory and how it was made.

    ``method`` is the method that produced it (``"toppra"`` or ``"trapezoidal"``, which may
    differ from the one asked for after a fallback); ``stretch`` the uniform time-stretch factor
    applied to meet the limits between grid points (1 = none); ``densified`` how many times the
    path was densified because the spline collided; ``collision_checked`` whether the timed
    path was checked against a checker; ``message`` says what happened; ``time_s`` is the
    computation time (s).
    """

    trajectory: JointTrajectory
    method: str
    stretch: float
    densified: int
    collision_checked: bool
    message: str
    time_s: float

    @property
    def duration(self) -> float:
        """Duration of the trajectory (s)."""
        return self.trajectory.duration


def _limits(
    robot: RobotModel | None,
    values: Sequence[float] | np.ndarray | None,
    default: np.ndarray | None,
    scale: float,
    nq: int,
    what: str,
    names: Sequence[str],
    moving: np.ndarray,
) -> np.ndarray:
    if not math.isfinite(scale) or not 0 < scale <= 1:
        raise InputError(f"{what} scale must be in (0, 1], got {scale!r}")
    if values is None:
        if default is None:
            raise InputError(f"{what} limits are needed (no robot given)")
        limits = np.array(default, dtype=float)
    else:
        limits = np.asarray(values, dtype=float).reshape(-1)
        if limits.shape != (nq,):
            raise InputError(f"{what} limits: expected {nq} values, got {limits.shape}")
    for j in np.flatnonzero(moving).tolist():
        if not limits[j] > 0:
            raise InputError(
                f"{what} limit of joint {names[j]} must be positive, got {limits[j]!r}"
            )
        if not math.isfinite(limits[j]):
            raise InputError(
                f"joint {names[j]} has no finite {what} limit; give {what}_limits "
                f"(the robot config's {what}_limits)"
            )
    limits = limits * scale
    limits[~moving] = 1.0  # a joint that does not move cannot break its limit
    return limits


def trapezoidal_trajectory(
    path: np.ndarray,
    velocity_limits: np.ndarray,
    acceleration_limits: np.ndarray,
    *,
    dt: float = 0.01,
    joint_names: Sequence[str] = (),
) -> JointTrajectory:
    """The exact polyline ``path`` (M, n), stopping at every waypoint, each segment with the
    fastest rest-to-rest trapezoidal profile under the per-joint limits (rad/s, rad/s²).

    Samples every ``dt`` seconds within each segment and at every waypoint.
    """
    P = np.asarray(path, dtype=float)
    vmax = np.asarray(velocity_limits, dtype=float)
    amax = np.asarray(acceleration_limits, dtype=float)
    times, pos, vel, acc = [np.zeros(1)], [P[:1]], [np.zeros((1, P.shape[1]))], []
    acc.append(np.zeros((1, P.shape[1])))
    t0 = 0.0
    for k in range(len(P) - 1):
        delta = P[k + 1] - P[k]
        moving = np.abs(delta) > 0
        if not moving.any():
            continue
        V = float(np.min(vmax[moving] / np.abs(delta[moving])))  # path speed limit (1/s)
        A = float(np.min(amax[moving] / np.abs(delta[moving])))  # path acceleration limit
        if V * V / A >= 1.0:  # triangular: never reaches V
            ta = math.sqrt(1.0 / A)
            V = A * ta
            tc = 0.0
        else:
            ta = V / A
            tc = 1.0 / V - ta
        T = 2 * ta + tc
        n = max(2, math.ceil(T / dt))
        t = np.linspace(0.0, T, n + 1)[1:]
        u = np.where(
            t < ta,
            0.5 * A * t**2,
            np.where(t < ta + tc, 0.5 * A * ta**2 + V * (t - ta), 1.0 - 0.5 * A * (T - t) ** 2),
        )
        ud = np.where(t < ta, A * t, np.where(t < ta + tc, V, A * (T - t)))
        udd = np.where(t < ta, A, np.where(t < ta + tc, 0.0, -A))
        u[-1], ud[-1], udd[-1] = 1.0, 0.0, 0.0
        times.append(t0 + t)
        pos.append(P[k] + u[:, None] * delta)
        vel.append(ud[:, None] * delta)
        acc.append(udd[:, None] * delta)
        t0 += T
    return JointTrajectory(
        np.concatenate(times),
        np.concatenate(pos),
        np.concatenate(vel),
        np.concatenate(acc),
        tuple(joint_names),
    )


def _dedupe(path: np.ndarray) -> np.ndarray:
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-12])
    return path[keep]


def _densify(path: np.ndarray, pieces: int) -> np.ndarray:
    """Every segment cut into ``pieces`` equal parts."""
    out = [path[:1]]
    t = np.linspace(0.0, 1.0, pieces + 1)[1:, None]
    for k in range(len(path) - 1):
        out.append(path[k] + t * (path[k + 1] - path[k]))
    return np.concatenate(out)


def _arc(path: np.ndarray) -> np.ndarray:
    """Cumulative joint-space arc length at each waypoint (rad or m)."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])


def _grid_size(path: np.ndarray) -> int:
    """toppra's grid: at least 100 intervals, at most ~2 cm of joint-space arc each."""
    return int(min(2000, max(100, math.ceil(_arc(path)[-1] / 0.02))))


def _stopping_duration(path: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> float:
    """The duration (s) of :func:`trapezoidal_trajectory` of ``path``, without sampling it."""
    # (every segment's path speed and acceleration limits at once: the same quotients and
    # minima as segment by segment, and the same sum, in order)
    delta = np.abs(np.diff(path, axis=0))
    moving = delta > 0
    with np.errstate(divide="ignore"):
        V_all = np.where(moving, vmax / delta, np.inf).min(axis=1)
        A_all = np.where(moving, amax / delta, np.inf).min(axis=1)
    total = 0.0
    for V, A, any_moving in zip(
        V_all.tolist(), A_all.tolist(), moving.any(axis=1).tolist(), strict=True
    ):
        if any_moving:
            total += 2.0 * math.sqrt(1.0 / A) if V * V / A >= 1.0 else 1.0 / V + V / A
    return total


class _TimedSpline:
    """A spline path ``q(s)`` timed by a reachability profile: constant path acceleration
    ``u_i`` between grid points ``s_i``, where the squared path speed is ``x_i`` (the
    parameterisation toppra calls ``ParametrizeConstAccel``). ``self(t, order)`` gives the
    positions (order 0), velocities (1) or accelerations (2) at times ``t`` (s)."""

    def __init__(self, spline: Any, ss: np.ndarray, x: np.ndarray, u: np.ndarray) -> None:
        self.spline = spline
        self.ss = ss
        self.sd = np.sqrt(np.maximum(x, 0.0))
        self.u = u
        with np.errstate(divide="ignore"):  # a stop inside the path: infinite duration
            dts = 2.0 * np.diff(ss) / (self.sd[:-1] + self.sd[1:])
        self.t = np.concatenate([[0.0], np.cumsum(dts)])
        self.duration = float(self.t[-1])

    def __call__(self, times: np.ndarray, order: int = 0) -> np.ndarray:
        tau = np.clip(np.asarray(times, dtype=float), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.t, tau, side="right") - 1, 0, len(self.u) - 1)
        h = tau - self.t[i]
        s = np.clip(
            self.ss[i] + self.sd[i] * h + 0.5 * self.u[i] * h * h, self.ss[i], self.ss[i + 1]
        )
        if order == 0:
            return self.spline(s)
        sdot = np.maximum(self.sd[i] + self.u[i] * h, 0.0)[:, None]
        if order == 1:
            return self.spline(s, 1) * sdot
        return self.spline(s, 2) * sdot**2 + self.spline(s, 1) * self.u[i][:, None]


def _toppra(
    path: np.ndarray, vmax: np.ndarray, amax: np.ndarray, refine: int = 1
) -> _TimedSpline | None:
    """The time-optimal timing (TOPP-RA, compiled: :mod:`tamp.motion.topp_kernels`) of the
    clamped cubic spline through ``path`` in its joint-space arc length (its ``spline``); None
    when the limits cannot be met on the grid. ``refine`` multiplies the grid's size."""
    from scipy.interpolate import CubicSpline

    from tamp.motion.topp_kernels import reachability_profile

    t0 = time.perf_counter()
    ss = _arc(path)
    spline = CubicSpline(ss, path, bc_type="clamped")
    n_grid = _grid_size(path) * refine
    grid = np.unique(np.concatenate([np.linspace(0.0, ss[-1], n_grid + 1), ss]))
    moving = np.ptp(path, axis=0) > 0  # a still joint's spline is constant: no constraint
    try:
        x, u, ok = reachability_profile(
            grid,
            np.ascontiguousarray(spline(grid, 1)[:, moving]),
            np.ascontiguousarray(spline(grid, 2)[:, moving]),
            np.ascontiguousarray(vmax[moving], dtype=float),
            np.ascontiguousarray(amax[moving], dtype=float),
        )
    finally:
        _Rates.update("toppra_per_point", time.perf_counter() - t0, len(grid))
    if not ok or not np.isfinite(x).all():
        log.debug("the reachability analysis found no profile on %d grid points", len(grid))
        return None
    return _TimedSpline(spline, grid, x, u)


def _fine_states(spline: Any) -> np.ndarray:
    """The spline's states every 1 cm of joint-space arc, for its collision check."""
    ss = np.asarray(spline.x)
    return spline(np.linspace(0.0, ss[-1], max(2, math.ceil(ss[-1] / 0.01)) + 1))


def _sample_stretched(trajectory, duration: float, c: float, dt: float) -> tuple[np.ndarray, ...]:
    """Samples every ``dt`` of ``trajectory`` slowed down by ``c``: times (K,), q, q̇, q̈."""
    total = duration * c
    n = max(1, math.ceil(total / dt - 1e-9))
    t = np.linspace(0.0, total, n + 1)
    tau = np.clip(t / c, 0.0, duration)
    q = np.asarray(trajectory(tau))
    qd = np.asarray(trajectory(tau, 1)) / c
    qdd = np.asarray(trajectory(tau, 2)) / (c * c)
    return t, q, qd, qdd


def _stretched_samples(
    trajectory, duration: float, vmax: np.ndarray, amax: np.ndarray, dt: float
) -> tuple[float, tuple[np.ndarray, ...]]:
    """The smallest time-stretch factor ``c`` that puts velocities and accelerations within
    the limits, and the samples every ``dt`` of the trajectory slowed down by it
    (:func:`_sample_stretched`: times, q, q̇, q̈; the last set the search checked, so that
    they are not computed twice). Checked analytically at ``dt / 4`` and at the ``dt``
    samples themselves (the values the trajectory records: the path acceleration jumps at
    toppra's grid points, and a sample can fall on the higher side of a jump that the finer
    points missed), and by finite differences of the samples."""
    fine = np.linspace(0.0, duration, max(2, math.ceil(4 * duration / dt)) + 1)
    v = np.abs(np.asarray(trajectory(fine, 1))) / vmax
    a = np.abs(np.asarray(trajectory(fine, 2))) / amax
    c = max(1.0, float(v.max()), math.sqrt(float(a.max())))
    for _ in range(5):
        samples = _sample_stretched(trajectory, duration, c, dt)
        t, q, qd, qdd = samples
        ratio = max(float((np.abs(qd) / vmax).max()), math.sqrt(float((np.abs(qdd) / amax).max())))
        if len(t) >= 3:
            h = np.diff(t)
            vf = np.diff(q, axis=0) / h[:, None]
            af = 2 * np.diff(vf, axis=0) / (h[:-1] + h[1:])[:, None]
            ratio = max(
                ratio,
                float((np.abs(vf) / vmax).max()),
                math.sqrt(float((np.abs(af) / amax).max())),
            )
        if ratio <= 1.0:
            return c, samples
        c *= ratio * (1 + 1e-9)
    return c, _sample_stretched(trajectory, duration, c, dt)


def _fits(path: np.ndarray, checker: Any, deadline: float, *, refine: int = 1) -> bool:
    """Whether a toppra attempt on ``path`` (and, with ``checker``, the spline's check) is
    predicted to end before ``deadline`` (perf_counter time)."""
    n_grid = _grid_size(path) * refine + len(path)
    cost = n_grid * _Rates.toppra_per_point + 1e-3  # (+ sampling the result, about 1 ms)
    if checker is not None:
        cost += (math.ceil(_arc(path)[-1] / 0.01) + 1) * _Rates.check_per_state
    return time.perf_counter() + cost <= deadline


def time_parameterize(
    path: np.ndarray,
    robot: RobotModel | None = None,
    *,
    velocity_limits: Sequence[float] | np.ndarray | None = None,
    acceleration_limits: Sequence[float] | np.ndarray | None = None,
    velocity_scale: float = 1.0,
    acceleration_scale: float = 1.0,
    dt: float = 0.01,
    method: str = "toppra",
    checker: CollisionChecker | None = None,
    resolution: float = DEFAULT_RESOLUTION,
    max_densify: int = 2,
    joint_names: Sequence[str] | None = None,
    time_limit: float | None = None,
) -> TimingResult:
    """Time a joint path (M, nq) under velocity and acceleration limits; see the module
    docstring.

    Limits default to ``robot.max_velocity`` and ``robot.max_acceleration``; give
    ``velocity_limits`` / ``acceleration_limits`` (one per column) to override, and
    ``velocity_scale`` / ``acceleration_scale`` in (0, 1] to slow down. ``dt`` (s) is the
    output sample spacing. With ``checker``, the timed path is collision-checked at
    ``resolution`` (m) and a colliding spline is densified up to ``max_densify`` times before
    falling back to ``"trapezoidal"``. ``time_limit`` (s, None: none) bounds the call: toppra
    is not tried when its predicted cost exceeds what is left (see the module docstring).
    Raises InputError for bad input (zero or negative limits of a moving joint, a non-positive
    ``dt`` or ``time_limit``, an unknown method).
    """
    start = time.perf_counter()
    if time_limit is not None and (
        isinstance(time_limit, bool)
        or not isinstance(time_limit, int | float | np.number)
        or math.isnan(time_limit)
        or time_limit <= 0
    ):
        raise InputError(f"time_limit must be a positive time in seconds, got {time_limit!r}")
    deadline = math.inf if time_limit is None else start + float(time_limit)
    P = np.array(path, dtype=float)
    if P.ndim != 2 or P.shape[0] == 0 or not np.isfinite(P).all():
        raise InputError(f"path: expected a finite (M, nq) array, M >= 1, got shape {P.shape}")
    nq = P.shape[1]
    if robot is not None:
        P = robot.check_batch(P, "path")
    if method not in METHODS:
        raise InputError(f"unknown timing method {method!r}; expected one of {METHODS}")
    if not math.isfinite(dt) or dt <= 0:
        raise InputError(f"dt must be a positive time in seconds, got {dt!r}")
    if not math.isfinite(resolution) or resolution <= 0:
        raise InputError(f"resolution must be a positive length in metres, got {resolution!r}")
    if joint_names is None:
        names: tuple[str, ...] = robot.joint_names if robot is not None else ()
    else:
        names = tuple(joint_names)
    label = list(names) if names else [f"#{j}" for j in range(nq)]
    P = _dedupe(P)
    moving = np.ptp(P, axis=0) > 0
    vmax = _limits(
        robot, velocity_limits, None if robot is None else robot.max_velocity,
        velocity_scale, nq, "velocity", label, moving,
    )  # fmt: skip
    amax = _limits(
        robot, acceleration_limits, None if robot is None else robot.max_acceleration,
        acceleration_scale, nq, "acceleration", label, moving,
    )  # fmt: skip

    def done(traj: JointTrajectory, used: str, stretch: float, dens: int, msg: str):
        return TimingResult(
            traj,
            used,
            stretch,
            dens,
            checker is not None and used == "toppra",
            msg,
            time.perf_counter() - start,
        )

    if len(P) == 1:
        traj = JointTrajectory(np.zeros(1), P, np.zeros_like(P), np.zeros_like(P), names)
        return done(traj, method, 1.0, 0, "a single state: zero duration")
    if method == "toppra" and len(P) == 2:
        # one straight segment: the rest-to-rest trapezoidal profile is the time-optimal
        # timing of it (bang-coast-bang at the path's limits), exactly on the checked line
        traj = trapezoidal_trajectory(P, vmax, amax, dt=dt, joint_names=names)
        return done(traj, "trapezoidal", 1.0, 0, "one straight segment: time-optimal profile")
    if method == "toppra":
        candidate = P
        for densified in range(max_densify + 1):
            if deadline != math.inf and not _fits(candidate, checker, deadline):
                message = "no time left for toppra; used trapezoidal segments"
                break
            trajectory = _toppra(candidate, vmax, amax)
            if trajectory is None:
                message = "toppra failed; used trapezoidal segments"
                break
            duration = trajectory.duration
            stopping = _stopping_duration(candidate, vmax, amax)
            if duration > SLOWER_THAN_STOPPING * stopping:
                # a near-zero velocity at one grid point (see the module docstring): refine once
                refined = None
                if deadline == math.inf or _fits(candidate, None, deadline, refine=2):
                    refined = _toppra(candidate, vmax, amax, refine=2)
                if refined is not None:
                    trajectory = refined
                    duration = trajectory.duration
                if duration > SLOWER_THAN_STOPPING * stopping:
                    message = (
                        f"toppra's timing ({duration:.3g} s) is slower than stopping at every "
                        f"waypoint ({stopping:.3g} s); used trapezoidal segments"
                    )
                    break
            c, (t, q, qd, qdd) = _stretched_samples(trajectory, duration, vmax, amax, dt)
            q[0], q[-1] = P[0], P[-1]
            qd[0] = qd[-1] = 0.0
            traj = JointTrajectory(t, q, qd, qdd, names)
            if checker is None:
                return done(traj, "toppra", c, densified, "toppra")
            fine = _fine_states(trajectory.spline)
            t_check = time.perf_counter()
            free = checker.check_path(fine, resolution=resolution)
            _Rates.update("check_per_state", time.perf_counter() - t_check, len(fine))
            if free:
                return done(traj, "toppra", c, densified, "toppra; spline collision-free")
            candidate = _densify(P, 4 ** (densified + 1))
            log.debug("spline collides; densifying the path (%d)", densified + 1)
        else:
            message = "the spline collides even on a densified path; used trapezoidal segments"
    else:
        message = "trapezoidal"
    traj = trapezoidal_trajectory(P, vmax, amax, dt=dt, joint_names=names)
    return done(traj, "trapezoidal", 1.0, 0, message)
