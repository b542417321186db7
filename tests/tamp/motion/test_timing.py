"""Tests of time parameterisation under velocity and acceleration limits (tamp.motion.timing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose
from tamp.errors import InputError
from tamp.motion.timing import (
    SLOWER_THAN_STOPPING,
    _stopping_duration,
    time_parameterize,
    trapezoidal_trajectory,
)

DATA = Path(__file__).resolve().parent / "data"

#: Relative slack allowed on the limits for floating-point rounding.
TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def path(panda) -> np.ndarray:
    """Eight waypoints scattered around the ready pose (arm joints only)."""
    rng = np.random.default_rng(1)
    q0 = panda.named_pose("ready")
    rows = [q0]
    for _ in range(7):
        q = q0.copy()
        q[:7] += rng.uniform(-0.5, 0.5, 7)
        rows.append(panda.clip(q))
    return np.array(rows)


def _finite_differences(times: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Velocities between samples and accelerations at interior samples, from positions only."""
    h = np.diff(times)
    v = np.diff(q, axis=0) / h[:, None]
    a = 2.0 * np.diff(v, axis=0) / (h[:-1] + h[1:])[:, None]
    return v, a


def _assert_within_limits(traj, vmax, amax) -> None:
    v, a = _finite_differences(traj.times, traj.positions)
    assert (np.abs(v) <= vmax * (1 + TOLERANCE)).all()
    assert (np.abs(a) <= amax * (1 + TOLERANCE)).all()
    assert (np.abs(traj.velocities) <= vmax * (1 + TOLERANCE)).all()
    assert (np.abs(traj.accelerations) <= amax * (1 + TOLERANCE)).all()


def test_toppra_respects_the_limits_at_every_sample(panda, path) -> None:
    """Finite differences of the positions stay within the velocity and acceleration limits,
    and the trajectory starts and ends at rest on the path's ends."""
    result = time_parameterize(path, panda, dt=0.005)
    traj = result.trajectory

    assert "toppra" == result.method
    _assert_within_limits(traj, panda.max_velocity, panda.max_acceleration)
    np.testing.assert_allclose(path[0], traj.positions[0], atol=1e-9)
    np.testing.assert_allclose(path[-1], traj.positions[-1], atol=1e-9)
    assert [0.0] * panda.nq == traj.velocities[0].tolist()
    assert [0.0] * panda.nq == traj.velocities[-1].tolist()
    assert panda.joint_names == traj.joint_names
    assert np.diff(traj.times).max() <= 0.005 + 1e-12


def test_toppra_is_close_to_time_optimal(panda, path) -> None:
    """Some joint reaches its velocity or acceleration limit: the timing is not slack."""
    traj = time_parameterize(path, panda).trajectory

    v_ratio = (np.abs(traj.velocities) / panda.max_velocity).max()
    a_ratio = (np.abs(traj.accelerations) / panda.max_acceleration).max()

    assert max(v_ratio, a_ratio) > 0.95


def test_trapezoidal_passes_through_every_waypoint(panda, path) -> None:
    """The trapezoidal method follows the polyline exactly, stopping at every waypoint."""
    traj = time_parameterize(path, panda, method="trapezoidal").trajectory

    _assert_within_limits(traj, panda.max_velocity, panda.max_acceleration)
    for q in path:
        distance = np.linalg.norm(traj.positions - q, axis=1)
        k = int(np.argmin(distance))
        assert distance[k] < 1e-12
        assert np.abs(traj.velocities[k]).max() < 1e-12


def test_scaling_slows_the_trajectory_down(panda, path) -> None:
    """Half the velocity and acceleration limits: still within them, and slower."""
    fast = time_parameterize(path, panda).trajectory
    slow = time_parameterize(path, panda, velocity_scale=0.5, acceleration_scale=0.5).trajectory

    _assert_within_limits(slow, 0.5 * panda.max_velocity, 0.5 * panda.max_acceleration)
    assert slow.duration > fast.duration


def test_the_timed_path_is_collision_checked(panda) -> None:
    """With a checker, the timed positions of a path around a pillar are collision-free."""
    pillar = WorldObject("pillar", Box((0.08, 0.08, 0.6)), make_pose([0.33, 0.0, 0.3]))
    checker = CollisionChecker(panda, Scene([pillar]))
    q0, via, q1 = panda.named_pose("ready"), panda.named_pose("ready"), panda.named_pose("ready")
    q0[0], q1[0] = -0.9, 0.9
    via[:7] = (0.28, -1.83, -1.06, -1.29, 0.84, 2.62, -0.05)
    path = np.array([q0, via, q1])
    assert checker.check_path(path)

    result = time_parameterize(path, panda, checker=checker)

    assert result.collision_checked
    assert checker.check_path(result.trajectory.positions)


class _RejectingChecker:
    """A checker that calls every motion colliding (to drive the fallback)."""

    calls = 0

    def check_path(self, path, *, resolution=0.01):
        self.calls += 1
        return False


def test_a_colliding_spline_falls_back_to_trapezoidal(panda, path) -> None:
    """When the spline always collides, the exact polyline timing is used."""
    checker = _RejectingChecker()

    result = time_parameterize(path, panda, checker=checker, max_densify=2)

    assert "trapezoidal" == result.method
    assert 3 == checker.calls
    assert "collides" in result.message


def test_a_single_state_has_zero_duration(panda) -> None:
    """A path of one state is a trajectory of one sample at rest."""
    q = panda.named_pose("ready")

    traj = time_parameterize(q[None, :], panda).trajectory

    assert 0.0 == traj.duration
    assert 1 == traj.num_samples


@pytest.mark.parametrize(
    "kwargs",
    [
        {"velocity_limits": np.zeros(9)},
        {"acceleration_limits": -np.ones(9)},
        {"velocity_limits": np.ones(3)},
        {"velocity_scale": 0.0},
        {"acceleration_scale": 1.5},
        {"dt": 0.0},
        {"method": "magic"},
        {"time_limit": 0.0},
        {"time_limit": -1.0},
        {"time_limit": float("nan")},
    ],
)
def test_bad_limits_raise_input_error(panda, path, kwargs) -> None:
    """Zero or negative limits, wrong sizes, bad scales, dt or method raise InputError."""
    with pytest.raises(InputError):
        time_parameterize(path, panda, **kwargs)


def test_zero_limit_names_the_joint(panda, path) -> None:
    """The error for a zero velocity limit names the joint."""
    limits = panda.max_velocity.copy()
    limits[2] = 0.0
    with pytest.raises(InputError, match="panda_joint3"):
        time_parameterize(path, panda, velocity_limits=limits)


def test_a_time_limit_too_short_for_toppra_uses_trapezoidal_segments(panda, path) -> None:
    """With (almost) no time left, toppra is not tried: the exact polyline's timing, within
    the limits, and the message says why."""
    result = time_parameterize(path, panda, time_limit=1e-6)

    assert "trapezoidal" == result.method
    assert "no time left" in result.message
    _assert_within_limits(result.trajectory, panda.max_velocity, panda.max_acceleration)


def test_a_time_limit_with_time_to_spare_changes_nothing(panda, path) -> None:
    """A generous time limit gives the same trajectory as none."""
    free = time_parameterize(path, panda).trajectory
    limited = time_parameterize(path, panda, time_limit=600.0).trajectory

    np.testing.assert_array_equal(free.times, limited.times)
    np.testing.assert_array_equal(free.positions, limited.positions)


def test_the_stopping_duration_is_the_trapezoidal_one(panda, path) -> None:
    """The duration used for the sanity bound is that of the trapezoidal timing."""
    vmax, amax = panda.max_velocity, panda.max_acceleration
    expected = trapezoidal_trajectory(path, vmax, amax).duration

    assert abs(expected - _stopping_duration(path, vmax, amax)) < 1e-9


def test_a_pour_tilt_toppra_once_timed_at_194_s_takes_under_a_second(panda) -> None:
    """On toppra's default grid this captured 41-waypoint tilt (2.1 rad of joint arc) got a
    path velocity near zero at one grid point and a 194 s timing; the timing is refused as
    slower than stopping at every waypoint and the refined grid gives 0.8 s."""
    tilt = np.loadtxt(DATA / "pour_tilt_path.txt")

    result = time_parameterize(tilt, panda)
    stopping = _stopping_duration(tilt, panda.max_velocity, panda.max_acceleration)

    assert "toppra" == result.method
    assert result.duration < 1.0
    assert result.duration <= SLOWER_THAN_STOPPING * stopping
    _assert_within_limits(result.trajectory, panda.max_velocity, panda.max_acceleration)


def test_the_recorded_accelerations_stay_within_the_limits_at_every_sample(panda) -> None:
    """On this captured transfer the path acceleration jumped, at one of toppra's grid points,
    onto a sample that the finer check points missed: the trajectory recorded 2 % over joint 1's
    limit there. Every recorded velocity and acceleration is within the limits."""
    transfer = np.loadtxt(DATA / "transfer_path.txt")

    traj = time_parameterize(transfer, panda, dt=0.02).trajectory

    assert (np.abs(traj.accelerations) <= panda.max_acceleration * (1 + TOLERANCE)).all()
    assert (np.abs(traj.velocities) <= panda.max_velocity * (1 + TOLERANCE)).all()


def _package_duration(path: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> float:
    """The duration the ``toppra`` package gives the same spline on the same grid, after the
    same stretch to the limits: the reference of the compiled analysis."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    from tamp.motion.timing import _arc, _grid_size, _stretched_samples

    ss = _arc(path)
    spline = toppra.SplineInterpolator(ss, path, bc_type="clamped")
    grid = np.unique(np.concatenate([np.linspace(0, ss[-1], _grid_size(path) + 1), ss]))
    constraints = [
        toppra.constraint.JointVelocityConstraint(vmax),
        toppra.constraint.JointAccelerationConstraint(amax),
    ]
    instance = toppra.algorithm.TOPPRA(
        constraints, spline, gridpoints=grid, parametrizer="ParametrizeConstAccel"
    )
    trajectory = instance.compute_trajectory(0.0, 0.0)
    duration = float(trajectory.path_interval[1])
    return duration * _stretched_samples(trajectory, duration, vmax, amax, 0.01)[0]


def test_the_compiled_analysis_matches_the_toppra_package(panda) -> None:
    """On 12 random arm paths of 3-14 waypoints the compiled reachability analysis gives the
    package's durations (to 0.1 %), within the limits at every sample."""
    rng = np.random.default_rng(1)
    vmax, amax = panda.max_velocity, panda.max_acceleration
    for _ in range(12):
        steps = rng.normal(0.0, 0.15, (int(rng.integers(3, 15)), panda.nq))
        steps[:, 7:] = 0.0
        start = rng.uniform(panda.lower, panda.upper)
        path = np.clip(start + np.cumsum(steps, axis=0), panda.lower, panda.upper)
        result = time_parameterize(path, panda)
        assert "toppra" == result.method
        reference = _package_duration(panda.check_batch(path, "path"), vmax, amax)
        assert abs(result.trajectory.duration - reference) <= 1e-3 * reference + 0.011
        _assert_within_limits(result.trajectory, vmax, amax)


def test_one_straight_segment_gets_the_time_optimal_trapezoid(panda) -> None:
    """Two waypoints: the trapezoidal profile, exactly on the line, no slower than the
    spline's timing."""
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[:7] += np.array([0.4, -0.3, 0.2, 0.5, -0.1, 0.3, 0.6])
    path = np.stack([q0, q1])
    result = time_parameterize(path, panda)
    assert "trapezoidal" == result.method
    traj = result.trajectory
    along = (traj.positions - q0) @ (q1 - q0) / np.dot(q1 - q0, q1 - q0)
    assert np.allclose(traj.positions, q0 + along[:, None] * (q1 - q0), atol=1e-12)
    _assert_within_limits(traj, panda.max_velocity, panda.max_acceleration)
    dense = np.linspace(q0, q1, 12)  # the same line as 11 segments: the spline's timing
    assert traj.duration <= time_parameterize(dense, panda).trajectory.duration + 1e-9
