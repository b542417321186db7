"""Rigid transforms as laws: round trips and identities."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tamp.core.transforms import (
    as_pose,
    compose,
    invert,
    make_pose,
    pose_to_xyz_wxyz,
    quat_wxyz_from_rotation,
    quat_wxyz_to_xyzw,
    quat_xyzw_to_wxyz,
    rotation_about,
    rotation_from_quat_wxyz,
    rotation_from_rpy,
    rotation_to_rpy,
    rotations_about,
)
from tamp.errors import InputError

finite = st.floats(-10, 10, allow_nan=False)
quats = st.tuples(finite, finite, finite, finite).filter(lambda q: np.linalg.norm(q) > 1e-3)
points = st.tuples(finite, finite, finite)


@settings(max_examples=200, deadline=None)
@given(quats, points)
def test_pose_round_trips_through_position_and_quaternion(q, p) -> None:
    """make_pose(pose_to_xyz_wxyz(X)) == X."""
    X = make_pose(p, q)
    xyz, wxyz = pose_to_xyz_wxyz(X)
    assert np.allclose(X, make_pose(xyz, wxyz), atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(quats, points, quats, points)
def test_compose_and_invert(q1, p1, q2, p2) -> None:
    """X @ inv(X) == I and inv(A @ B) == inv(B) @ inv(A)."""
    A, B = make_pose(p1, q1), make_pose(p2, q2)
    assert np.allclose(compose(A, invert(A)), np.eye(4), atol=1e-9)
    assert np.allclose(invert(A @ B), invert(B) @ invert(A), atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(quats)
def test_quaternion_matrix_round_trip(q) -> None:
    """A quaternion gives the same rotation back, and the order conversions invert."""
    R = rotation_from_quat_wxyz(q)
    assert np.allclose(R, rotation_from_quat_wxyz(quat_wxyz_from_rotation(R)), atol=1e-9)
    assert np.allclose(q, quat_xyzw_to_wxyz(quat_wxyz_to_xyzw(q)))


@settings(max_examples=200, deadline=None)
@given(st.floats(-3, 3), st.floats(-1.5, 1.5), st.floats(-3, 3))
def test_rpy_round_trip(roll, pitch, yaw) -> None:
    """URDF roll-pitch-yaw survives matrix and back."""
    R = rotation_from_rpy((roll, pitch, yaw))
    assert np.allclose(R, rotation_from_rpy(rotation_to_rpy(R)), atol=1e-9)


@pytest.mark.parametrize("scale", [1e-3, 1e200, 1e300, 1.7e308 / 2])
def test_a_quaternion_of_any_length_gives_its_rotation(scale) -> None:
    """wxyz (1, 1, 0, 0) times a finite scale is 90 degrees about x, however large: the norm
    is taken after dividing by the largest component (it overflowed to inf, and the rotation
    became the identity)."""
    with np.errstate(all="raise"):  # no overflow on the way
        R = rotation_from_quat_wxyz([scale, scale, 0.0, 0.0])

    assert np.allclose([[1, 0, 0], [0, 0, -1], [0, 1, 0]], R, atol=1e-12)


@pytest.mark.parametrize(
    "quat",
    [[0, 0, 0, 0], [1e-10, 0, 0, 0], [math.nan, 0, 0, 1], [math.inf, 0, 0, 0], [1, 0, 0]],
    ids=["zero", "nearly zero", "NaN", "infinite", "three numbers"],
)
def test_a_quaternion_that_is_no_rotation_is_refused(quat) -> None:
    """Zero, nearly zero, non-finite and wrongly sized quaternions are InputErrors."""
    with pytest.raises(InputError, match=r"^quaternion \(w, x, y, z\): "):
        rotation_from_quat_wxyz(quat)


def test_a_huge_rotation_axis_is_normalised() -> None:
    """rotation_about scales its axis the same way: (1e300, 1e300, 0) is the axis (1, 1, 0)."""
    assert np.allclose(rotation_about((1, 1, 0), 0.7), rotation_about((1e300, 1e300, 0), 0.7))
    with pytest.raises(InputError, match="non-zero length"):
        rotation_about((0, 0, 0), 0.7)


@settings(max_examples=100, deadline=None)
@given(points, st.lists(st.floats(-7, 7, allow_nan=False), min_size=1, max_size=8))
def test_rotations_about_are_rotation_about_for_every_angle(axis, angles) -> None:
    """The batched rotations are the single ones, angle by angle."""
    if np.linalg.norm(axis) < 1e-3:
        return
    R = rotations_about(axis, angles)
    assert R.shape == (len(angles), 3, 3)
    for k, angle in enumerate(angles):
        assert np.allclose(R[k], rotation_about(axis, angle), atol=1e-15)
    with pytest.raises(InputError, match="non-zero length"):
        rotations_about((0, 0, 0), angles)


@settings(max_examples=100, deadline=None)
@given(quats, points)
def test_as_pose_takes_every_rigid_pose_and_copies_it(q, p) -> None:
    X = make_pose(p, q)
    Y = as_pose(X)
    assert np.array_equal(X, Y) and Y is not X


def _with(X: np.ndarray, index: tuple[int, int], value: float) -> np.ndarray:
    Y = X.copy()
    Y[index] = value
    return Y


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (np.eye(3), "expected a 4x4 pose, got shape"),
        ([["a"] * 4] * 4, "expected a 4x4 array of numbers"),
        (_with(np.eye(4), (1, 3), math.nan), "non-finite"),
        (_with(np.eye(4), (2, 2), math.inf), "non-finite"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation matrix"),  # a reflection
        (_with(np.eye(4), (0, 1), 1e-5), "not a rotation matrix"),  # not orthonormal
        (np.diag([1.0, 1.0, 1.0, 2.0]), "last row"),
        (_with(np.eye(4), (3, 0), 1e-9), "last row"),
    ],
)
def test_as_pose_refuses_what_is_no_rigid_pose_naming_it(value, message) -> None:
    with pytest.raises(InputError, match=f"^goal: .*{message}"):
        as_pose(value, "goal")


def test_as_pose_keeps_its_tolerances() -> None:
    """Rotation entries off by 1e-7 (float noise of composed poses) pass; 1e-5 does not."""
    as_pose(_with(np.eye(4), (0, 1), 1e-7))
    as_pose(_with(np.eye(4), (3, 0), 1e-13))
