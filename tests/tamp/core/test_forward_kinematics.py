"""Forward kinematics checked against an independent computation: pybullet on the same URDF."""

from __future__ import annotations

import numpy as np
import pybullet as pb

from tamp.core.kinematics import frame_jacobian, frame_pose, frame_poses_batch
from tamp.core.robot_model import RobotModel
from tamp.core.transforms import quat_xyzw_to_wxyz, rotation_from_quat_wxyz


def test_link_poses_match_pybullet_at_random_states(builtin_robot: RobotModel) -> None:
    """Every link's world pose agrees with pybullet's to 1e-6 at 200 random states (mimic
    joints at the values the model gives them)."""
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(
            str(builtin_robot.config.urdf),
            useFixedBase=True,
            physicsClientId=client,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
        )
        joints = {}
        links = {}
        for i in range(pb.getNumJoints(body, physicsClientId=client)):
            info = pb.getJointInfo(body, i, physicsClientId=client)
            joints[info[1].decode()] = i
            links[info[12].decode()] = i
        rng = np.random.default_rng(7)
        worst = 0.0
        for q in builtin_robot.sample_q(rng, size=200):
            for name, value in zip(builtin_robot.joint_names, q, strict=True):
                pb.resetJointState(body, joints[name], value, physicsClientId=client)
            for link, index in links.items():
                state = pb.getLinkState(
                    body, index, computeForwardKinematics=True, physicsClientId=client
                )
                p_pb = np.array(state[4])
                R_pb = rotation_from_quat_wxyz(quat_xyzw_to_wxyz(state[5]))
                X = frame_pose(builtin_robot, q, link)
                worst = max(worst, np.abs(X[:3, 3] - p_pb).max(), np.abs(X[:3, :3] - R_pb).max())
        assert worst < 1e-6
    finally:
        pb.disconnect(client)


def test_compiled_batch_matches_pinocchio(builtin_robot: RobotModel) -> None:
    """The compiled batch forward kinematics equals pinocchio's for the tool frame."""
    tool = builtin_robot.end_effector().tool_frame.name
    Q = builtin_robot.sample_q(np.random.default_rng(0), size=100)
    batch = frame_poses_batch(builtin_robot, Q, tool)
    for q, X in zip(Q, batch, strict=True):
        assert np.allclose(frame_pose(builtin_robot, q, tool), X, atol=1e-12)


def test_tool_frame_sits_between_the_fingertips(panda: RobotModel) -> None:
    """The tool frame is 0.1034 m along the hand's z axis."""
    q = panda.named_pose("ready")
    X_WH = frame_pose(panda, q, "panda_hand")
    X_WT = frame_pose(panda, q, "panda_tool")
    expected = X_WH[:3, 3] + 0.1034 * X_WH[:3, 2]
    assert np.allclose(expected, X_WT[:3, 3], atol=1e-12)


def test_world_aligned_jacobian_matches_finite_differences(panda: RobotModel) -> None:
    """The tool frame's linear Jacobian matches central differences of its position."""
    q = panda.named_pose("ready")
    J = frame_jacobian(panda, q, "panda_tool")
    h = 1e-6
    for i in range(7):
        dq = np.zeros(panda.nq)
        dq[i] = h
        dp = (
            frame_pose(panda, q + dq, "panda_tool")[:3, 3]
            - frame_pose(panda, q - dq, "panda_tool")[:3, 3]
        ) / (2 * h)
        assert np.allclose(dp, J[:3, i], atol=1e-6)
