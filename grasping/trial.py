"""One stability trial of one grasp candidate in pybullet.

Each trial runs in its own pybullet client (DIRECT mode, no GUI, no shared state), so trials can
run side by side in one process or in many.

The protocol (times in simulated seconds, see :class:`TrialSettings`):

1. *Set up*: the object stands at ``X_WO`` (identity rotation: gravity acts along -z of O) on a
   fixed plane under its lowest point (only the object touches the plane, so that low grasps are
   judged on their hold; whether the arm can reach them is the motion stages' question). The hand
   floats free, held at the noisy grasp pose by a fixed constraint anchored at the tool frame G.
   pybullet anchors a constraint in the base's inertial (centre of mass) frame I, not its link
   frame H, so the anchor is ``X_IG = X_HI⁻¹ X_HG``. The fingers start at the candidate's opening.
2. *Approach*, only when the pose noise has put a finger into the object: the hand starts backed
   off along its approach axis until it is clear, and moves in at ``approach_speed``; a finger
   that brushes the object pushes it across the plane, as on a robot. A hand that intersects the
   object even there fails at once.
3. *Close*: both finger joints are driven (pybullet ignores ``<mimic>``) by velocity motors whose
   force is capped at the grasp force: they close at ``close_speed`` and then squeeze with the
   grasp force per finger; a gear constraint couples them as the hand's mechanism does. Closing
   ends when the fingers have stopped; a gripper that closes on nothing, or touches the object
   with one finger only, fails. Then the plane is removed: the fingers carry the object.
4. *Settle*, *lift* by ``lift_height``, *shake* (translations along x, y, z, then rotations about
   x, y, z through G, one smooth period each), *hold*.

The object's pose in the tool frame, ``X_GO``, is watched throughout: its change since the end of
closing is the slip (translation in m, rotation in rad). The trial holds if the largest slip stays
within ``slip_translation`` and ``slip_rotation``; it stops early as soon as the slip exceeds
``abort_factor`` times a threshold or the object loses contact with the fingers, since the outcome
is then clear. Score = 1 - (largest slip / threshold), the worse of the two, for a trial that
holds, and 0 otherwise.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from grasping._pose import pose_from_pybullet, pose_to_pybullet
from grasping.candidates import GraspCandidate, surface_points
from grasping.gripper import GripperModel
from grasping.objects import GraspObject, hull_of
from tamp.core.shapes import Box, Cylinder, Shape, Sphere
from tamp.core.transforms import invert, make_pose, rotation_about
from tamp.errors import InputError

__all__ = ["TrialResult", "TrialSettings", "perturb", "run_trial"]

logger = logging.getLogger(__name__)

#: Where the object stands in the trial world (m), on its plane; nothing else is there.
_P_WO = (0.0, 0.0, 1.0)
#: Penetration (m) at the start that counts as the hand intersecting the object.
_START_PENETRATION = 5e-4


@dataclass(frozen=True)
class TrialSettings:
    """How a candidate is tried. Times in s, lengths in m, angles in rad, forces in N.

    ``trials``: trials per candidate, each with its own pose noise. ``grasp_force``: per finger;
    ``None`` means the gripper's ``max_grasp_force``. ``noise_translation`` and
    ``noise_rotation``: standard deviation of the pose noise (per axis; about a random axis),
    clipped at ``noise_clip`` standard deviations. ``close_speed`` and ``approach_speed`` (mean)
    in m/s. The phases are described in the module docstring; a trial that holds lasts about
    2.5 s.

    ``linkage_sub_steps``: physics sub-steps per ``time_step`` for a linkage gripper. Its
    fingers hang on chains of light links (30-50 g) that carry the squeeze (tens of N); at one
    step of 1/240 s pybullet's iterative solver leaves the two sides' knuckles 0.02-0.04 rad
    apart and jittering, which walks the object out of the pads (0 of 52 xArm candidates held);
    four sub-steps keep them within 0.01 rad. A parallel gripper ignores it.
    """

    trials: int = 3
    time_step: float = 1.0 / 240.0
    solver_iterations: int = 50
    grasp_force: float | None = None
    close_speed: float = 0.1
    approach_speed: float = 0.2
    close_time: float = 0.6
    settle_time: float = 0.1
    lift_height: float = 0.05
    lift_time: float = 0.3
    shake_translation: float = 0.005
    shake_rotation: float = 0.07
    shake_period: float = 0.3
    hold_time: float = 0.1
    noise_translation: float = 0.0015
    noise_rotation: float = math.radians(1.5)
    noise_clip: float = 2.0
    slip_translation: float = 0.01
    slip_rotation: float = math.radians(10.0)
    abort_factor: float = 2.0
    hand_force: float = 2000.0
    linkage_sub_steps: int = 4

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise InputError(f"trial settings: trials must be at least 1, got {self.trials}")
        if self.grasp_force is not None and not self.grasp_force > 0:
            raise InputError(
                f"trial settings: grasp_force must be positive, got {self.grasp_force}"
            )
        if not self.time_step > 0:
            raise InputError(f"trial settings: time_step must be positive, got {self.time_step}")
        if self.linkage_sub_steps < 1:
            raise InputError(
                f"trial settings: linkage_sub_steps must be at least 1, got "
                f"{self.linkage_sub_steps}"
            )

    def force(self, gripper: GripperModel) -> float:
        """The grasp force per finger (N) for ``gripper``."""
        return gripper.max_force if self.grasp_force is None else float(self.grasp_force)

    def key(self, gripper: GripperModel) -> dict:
        """JSON-ready form for the database key (the force resolved for ``gripper``)."""
        data = {k: (round(v, 9) if isinstance(v, float) else v) for k, v in asdict(self).items()}
        data["grasp_force"] = round(self.force(gripper), 9)
        if not gripper.linkage:  # it does not apply: parallel grippers keep their keys
            del data["linkage_sub_steps"]
        return data


@dataclass(frozen=True)
class TrialResult:
    """The outcome of one trial.

    ``held``: the object stayed within the slip thresholds. ``slip_translation`` (m) and
    ``slip_rotation`` (rad): the largest change of ``X_GO`` after closing. ``score`` in [0, 1].
    ``reason``: what decided it (``held``, ``closed on nothing``, ``slipped during shake: ...``,
    ...). ``sim_time``: simulated seconds until the trial ended.
    """

    held: bool
    score: float
    slip_translation: float
    slip_rotation: float
    reason: str
    sim_time: float


def perturb(X_OG: np.ndarray, settings: TrialSettings, rng: np.random.Generator) -> np.ndarray:
    """``X_OG`` with small noise applied in G: a translation and a rotation about G's origin."""
    clip = settings.noise_clip
    dp = np.clip(rng.normal(0.0, 1.0, 3), -clip, clip) * settings.noise_translation
    axis = rng.normal(0.0, 1.0, 3)
    angle = float(np.clip(rng.normal(0.0, 1.0), -clip, clip)) * settings.noise_rotation
    noise = make_pose(dp.tolist(), R=rotation_about(axis.tolist(), angle))
    return X_OG @ noise


def _smooth_wave(tau: float) -> float:
    """One period of ``sin(2πτ) - ½ sin(4πτ)``: zero position, velocity and acceleration at both
    ends, peak about 1.3."""
    return math.sin(2.0 * math.pi * tau) - 0.5 * math.sin(4.0 * math.pi * tau)


def _smoothstep(tau: float) -> float:
    tau = min(1.0, max(0.0, tau))
    return tau * tau * (3.0 - 2.0 * tau)


class _World:
    """One pybullet client with the object and the floating hand; closed by :meth:`close`."""

    def __init__(
        self,
        gripper: GripperModel,
        obj: GraspObject,
        X_OG: np.ndarray,
        opening: float,
        settings: TrialSettings,
    ) -> None:
        from grasping._bullet import apply_finger_contact, connect_direct, gear_fingers, pybullet

        self.pb = pybullet
        self.client = connect_direct()
        cid = self.client
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=settings.time_step,
            numSolverIterations=settings.solver_iterations,
            numSubSteps=settings.linkage_sub_steps if gripper.linkage else 0,
            physicsClientId=cid,
        )
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        self.X_WO0 = make_pose(_P_WO)
        self.X_OG = X_OG
        self.shape = obj.shape
        self.opening = opening
        self.object, self.X_IO = self._create_object(obj)
        self.X_HG = gripper.pose_HG
        X_WG = self.X_WO0 @ X_OG
        X_WH = X_WG @ np.linalg.inv(self.X_HG)
        position, quat_xyzw = pose_to_pybullet(X_WH)
        self.hand = pybullet.loadURDF(
            str(gripper.urdf_file()), position, quat_xyzw, physicsClientId=cid
        )
        info = pybullet.getDynamicsInfo(self.hand, -1, physicsClientId=cid)
        X_HI = pose_from_pybullet(info[3], info[4])
        self.X_IG = np.linalg.inv(X_HI) @ self.X_HG
        self.X_IG_pb = pose_to_pybullet(self.X_IG)
        self.X_IO_pb = pose_to_pybullet(self.X_IO)

        names = {
            pybullet.getJointInfo(self.hand, j, physicsClientId=cid)[1].decode(): j
            for j in range(pybullet.getNumJoints(self.hand, physicsClientId=cid))
        }
        self.fingers = [names[name] for name in gripper.joint_names]  # the driven joints
        # the finger links (a link's index is its parent joint's)
        link_index = {
            pybullet.getJointInfo(self.hand, j, physicsClientId=cid)[12].decode(): j
            for j in range(pybullet.getNumJoints(self.hand, physicsClientId=cid))
        }
        self.finger_links = [link_index[link] for link, _ in gripper.fingers]
        apply_finger_contact(self.hand, self.finger_links, gripper.contact, client=cid)
        self.closed = gripper.closed
        values = gripper.tree.mimic_values(
            dict(zip(gripper.joint_names, gripper.joint_values(opening), strict=True))
        )
        for name, joint in names.items():
            if name in values:
                pybullet.resetJointState(self.hand, joint, values[name], physicsClientId=cid)
            # Switch off the default velocity motor; the close phase sets its own.
            pybullet.setJointMotorControl2(
                self.hand, joint, pybullet.VELOCITY_CONTROL, force=0.0, physicsClientId=cid
            )
        # A linkage: its mimic joints follow the driven joints (pybullet ignores <mimic>).
        self.mimics = [
            (names[leader], names[joint], m, b) for joint, leader, m, b in gripper.mimic_joints
        ]
        self.hand_force = settings.hand_force
        # How the grasp force (N per finger) and closing speed (m/s per finger) map onto the
        # driven joints: one to one for prismatic fingers; for a linkage by the virtual work of
        # the width, at the opening (its motor moves both fingers).
        if gripper.linkage or gripper.given_widths:
            travel = np.abs(np.subtract(gripper.open, gripper.closed))
            rate = gripper.width_rate(opening) / np.maximum(travel, 1e-9)  # m of width per rad
            self.force_scale = [float(r) / len(travel) for r in rate]
            self.speed_scale = [2.0 / max(float(r), 1e-6) for r in rate]
        else:
            self.force_scale = [1.0] * len(self.fingers)
            self.speed_scale = [1.0] * len(self.fingers)
        # pybullet ignores <mimic>: couple every finger to the first with a gear constraint, as
        # the hand's mechanism does, so that the squeezed object cannot push both fingers
        # sideways together (each motor alone only caps its own force).
        gear_fingers(
            self.hand,
            self.fingers,
            gripper.open,
            gripper.closed,
            max_force=settings.hand_force,
            client=cid,
        )
        p_IG, quat_IG_xyzw = pose_to_pybullet(self.X_IG)
        p_WG, quat_WG_xyzw = pose_to_pybullet(X_WG)
        self.constraint = pybullet.createConstraint(
            self.hand,
            -1,
            -1,
            -1,
            pybullet.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            parentFramePosition=p_IG,
            childFramePosition=p_WG,
            parentFrameOrientation=quat_IG_xyzw,
            childFrameOrientation=quat_WG_xyzw,
            physicsClientId=cid,
        )
        pybullet.changeConstraint(
            self.constraint, maxForce=settings.hand_force, physicsClientId=cid
        )
        # The object stands on a support until the fingers have closed (gravity along -z of O).
        self.support = self.add_support()

    def _create_object(self, obj: GraspObject) -> tuple[int, np.ndarray]:
        pb, cid = self.pb, self.client
        shape = obj.shape
        X_OI = np.eye(4)  # inertial frame of the object in O
        inertia = None
        if isinstance(shape, Box):
            collision = pb.createCollisionShape(
                pb.GEOM_BOX, halfExtents=[s / 2.0 for s in shape.size], physicsClientId=cid
            )
        elif isinstance(shape, Cylinder):
            collision = pb.createCollisionShape(
                pb.GEOM_CYLINDER, radius=shape.radius, height=shape.length, physicsClientId=cid
            )
        elif isinstance(shape, Sphere):
            collision = pb.createCollisionShape(
                pb.GEOM_SPHERE, radius=shape.radius, physicsClientId=cid
            )
        else:
            import trimesh

            vertices, faces = hull_of(shape)
            hull = trimesh.Trimesh(vertices, faces, process=False)
            hull.density = obj.mass / hull.volume
            com = np.asarray(hull.center_mass)
            moments, axes = trimesh.inertia.principal_axis(hull.moment_inertia)
            R = np.asarray(axes).T  # columns: principal axes in O
            if np.linalg.det(R) < 0:
                R[:, 2] *= -1.0
            X_OI = make_pose(com.tolist(), R=R)
            inertia = [float(max(m, 1e-9)) for m in moments]
            # Vertices are given in the link frame, which we keep equal to O.
            collision = pb.createCollisionShape(
                pb.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=cid
            )
        p_OI, quat_OI_xyzw = pose_to_pybullet(X_OI)
        position, quat_xyzw = pose_to_pybullet(self.X_WO0)
        body = pb.createMultiBody(
            baseMass=obj.mass,
            baseCollisionShapeIndex=collision,
            basePosition=position,
            baseOrientation=quat_xyzw,
            baseInertialFramePosition=p_OI,
            baseInertialFrameOrientation=quat_OI_xyzw,
            physicsClientId=cid,
        )
        pb.changeDynamics(
            body,
            -1,
            lateralFriction=obj.friction,
            spinningFriction=0.0,
            rollingFriction=0.0,
            physicsClientId=cid,
        )
        if inertia is not None:
            pb.changeDynamics(body, -1, localInertiaDiagonal=inertia, physicsClientId=cid)
        return body, np.linalg.inv(X_OI)

    def close(self) -> None:
        self.pb.disconnect(physicsClientId=self.client)

    # The hot loop works in pybullet's (position, quat_xyzw) pairs with pybullet's own
    # transform functions: converting to matrices every step would cost more than the physics.

    def tool_pose(self) -> tuple[Sequence[float], Sequence[float]]:
        """``X_WG`` as (position, quat_xyzw), from the hand base's inertial frame I."""
        pb = self.pb
        position, quat_xyzw = pb.getBasePositionAndOrientation(
            self.hand, physicsClientId=self.client
        )
        return pb.multiplyTransforms(position, quat_xyzw, *self.X_IG_pb)

    def object_in_tool(self) -> tuple[Sequence[float], Sequence[float]]:
        """``X_GO`` as (position, quat_xyzw); pybullet reports the object's inertial frame I, so
        ``X_WO = X_WI X_IO``."""
        pb = self.pb
        position, quat_xyzw = pb.getBasePositionAndOrientation(
            self.object, physicsClientId=self.client
        )
        p_WO, quat_WO_xyzw = pb.multiplyTransforms(position, quat_xyzw, *self.X_IO_pb)
        p_GW, quat_GW_xyzw = pb.invertTransform(*self.tool_pose())
        return pb.multiplyTransforms(p_GW, quat_GW_xyzw, p_WO, quat_WO_xyzw)

    def add_support(self) -> int:
        """A fixed plane just under the object that the hand does not collide with."""
        pb, cid = self.pb, self.client
        lowest = float(surface_points(self.shape)[:, 2].min()) + float(self.X_WO0[2, 3])
        half = [1.0, 1.0, 0.01]
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        plane = pb.createMultiBody(
            0.0, shape, basePosition=[0.0, 0.0, lowest - half[2] - 1e-4], physicsClientId=cid
        )
        for link in [-1, *range(pb.getNumJoints(self.hand, physicsClientId=cid))]:
            pb.setCollisionFilterPair(self.hand, plane, link, -1, 0, physicsClientId=cid)
        return plane

    def place_hand(self, X_WG: np.ndarray) -> None:
        """Put the hand (at rest) with its tool frame at ``X_WG``, and hold it there."""
        X_WI = X_WG @ np.linalg.inv(self.X_IG)
        position, quat_xyzw = pose_to_pybullet(X_WI)
        self.pb.resetBasePositionAndOrientation(
            self.hand, position, quat_xyzw, physicsClientId=self.client
        )
        self.move_hand(*pose_to_pybullet(X_WG))

    def move_hand(self, p_WG: Sequence[float], quat_WG_xyzw: Sequence[float]) -> None:
        """Move the constraint's target (the tool frame's pose) to ``X_WG``."""
        self.pb.changeConstraint(
            self.constraint,
            jointChildPivot=p_WG,
            jointChildFrameOrientation=quat_WG_xyzw,
            physicsClientId=self.client,
        )

    def penetration(self) -> float:
        """Deepest penetration (m, >= 0) between hand and object."""
        points = self.pb.getClosestPoints(self.hand, self.object, 0.0, physicsClientId=self.client)
        return max((-p[8] for p in points), default=0.0)

    def finger_contacts(self) -> list[bool]:
        """Whether each finger link touches the object."""
        return [
            bool(
                self.pb.getContactPoints(
                    self.hand, self.object, linkIndexA=link, physicsClientId=self.client
                )
            )
            for link in self.finger_links
        ]

    def finger_positions(self) -> list[float]:
        """The gripper joints' values (m)."""
        states = self.pb.getJointStates(self.hand, self.fingers, physicsClientId=self.client)
        return [s[0] for s in states]

    def step(self) -> None:
        """One physics step; the mimic joints first get their leaders' targets."""
        if self.mimics:
            pb, cid = self.pb, self.client
            leaders = pb.getJointStates(self.hand, [m[0] for m in self.mimics], physicsClientId=cid)
            pairs = list(zip(self.mimics, leaders, strict=True))
            pb.setJointMotorControlArray(
                self.hand,
                [m[1] for m in self.mimics],
                pb.POSITION_CONTROL,
                targetPositions=[m * state[0] + b for (_, _, m, b), state in pairs],
                targetVelocities=[m * state[1] for (_, _, m, _), state in pairs],
                forces=[self.hand_force] * len(self.mimics),
                positionGains=[1.0] * len(self.mimics),
                velocityGains=[1.0] * len(self.mimics),
                physicsClientId=cid,
            )
        self.pb.stepSimulation(physicsClientId=self.client)


def _slip(
    pb: Any,
    X_GO0: tuple[Sequence[float], Sequence[float]],
    X_GO: tuple[Sequence[float], Sequence[float]],
) -> tuple[float, float]:
    """Translation (m) and rotation (rad) between two (position, quat_xyzw) poses."""
    translation = math.dist(X_GO0[0], X_GO[0])
    w = abs(pb.getDifferenceQuaternion(X_GO0[1], X_GO[1])[3])
    return translation, 2.0 * math.acos(min(1.0, w))


def run_trial(
    gripper: GripperModel,
    obj: GraspObject,
    candidate: GraspCandidate,
    settings: TrialSettings,
    rng: np.random.Generator | int,
    *,
    noise: bool = True,
) -> TrialResult:
    """Try ``candidate`` once, with pose noise drawn from ``rng`` (a Generator or a seed; no
    noise when ``noise`` is false). Deterministic for a given seed."""
    generator = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    X_OG = perturb(candidate.X_OG, settings, generator) if noise else candidate.X_OG
    world = _World(gripper, obj, X_OG, candidate.opening, settings)
    try:
        return _run(world, gripper, settings)
    finally:
        world.close()


def _hand_targets(
    settings: TrialSettings, X_WG0: tuple[Sequence[float], Sequence[float]]
) -> list[tuple[str, list[tuple[tuple[float, float, float], Sequence[float]]]]]:
    """The hand's target poses (position, quat_xyzw), one per step, phase by phase."""
    from grasping._bullet import pybullet as pb

    dt = settings.time_step
    p0, quat0_xyzw = X_WG0
    lift = settings.lift_height

    def at(dz: float, dx: float = 0.0, dy: float = 0.0, axis: int = -1, angle: float = 0.0):
        position = (p0[0] + dx, p0[1] + dy, p0[2] + dz)
        if axis < 0 or angle == 0.0:
            return position, quat0_xyzw
        half = angle / 2.0
        quat_shake_xyzw = [0.0, 0.0, 0.0, math.cos(half)]
        quat_shake_xyzw[axis] = math.sin(half)
        return position, pb.multiplyTransforms((0, 0, 0), quat_shake_xyzw, (0, 0, 0), quat0_xyzw)[1]

    def steps(duration: float) -> list[float]:
        n = max(1, round(duration / dt))
        return [(i + 1) / n for i in range(n)]

    phases = [("settle", [at(0.0) for _ in steps(settings.settle_time)])]
    phases.append(("lift", [at(lift * _smoothstep(tau)) for tau in steps(settings.lift_time)]))
    amplitude = settings.shake_translation
    for axis in range(3):
        targets = []
        for tau in steps(settings.shake_period):
            shift = [0.0, 0.0, 0.0]
            shift[axis] = amplitude * _smooth_wave(tau)
            targets.append(at(lift + shift[2], shift[0], shift[1]))
        phases.append(("shake", targets))
    for axis in range(3):
        targets = [
            at(lift, axis=axis, angle=settings.shake_rotation * _smooth_wave(tau))
            for tau in steps(settings.shake_period)
        ]
        phases.append(("shake", targets))
    phases.append(("hold", [at(lift) for _ in steps(settings.hold_time)]))
    return phases


def _approach_distance(gripper: GripperModel, shape: Shape, X_OG: np.ndarray) -> float:
    """How far (m) to back the hand off along its approach axis from ``X_OG`` so that neither
    the fingers nor the palm touch the object (with a 5 mm margin)."""
    margin = 0.005
    X_GO = invert(X_OG)
    coords = (surface_points(shape) @ X_GO[:3, :3].T + X_GO[:3, 3]) @ gripper.R_G_triad
    box = gripper.palm_box  # (approach, closing, lateral) minimum, then maximum
    reach = gripper.width_open / 2.0 + gripper.finger_thickness
    lo = np.minimum([box[1], box[2]], [-reach, -gripper.finger_lateral]) - margin
    hi = np.maximum([box[4], box[5]], [reach, gripper.finger_lateral]) + margin
    near = np.all((coords[:, 1:] >= lo) & (coords[:, 1:] <= hi), axis=1)
    if not near.any():
        return 0.0
    return max(0.0, gripper.finger_approach[1] - float(coords[near, 0].min()) + margin)


def _run(world: _World, gripper: GripperModel, settings: TrialSettings) -> TrialResult:
    pb, cid, dt = world.pb, world.client, settings.time_step
    force = settings.force(gripper)
    t = 0.0
    if world.penetration() > _START_PENETRATION:
        # The pose noise put a finger into the object. Approach along the approach axis from
        # where the hand is clear, as a robot does; a brushing finger pushes the object, which
        # the support's friction resists.
        X_WG = world.X_WO0 @ world.X_OG
        approach_W = X_WG[:3, :3] @ np.asarray(gripper.approach_G)
        distance = _approach_distance(gripper, world.shape, world.X_OG)
        X_WG_pre = X_WG.copy()
        X_WG_pre[:3, 3] -= distance * approach_W
        world.place_hand(X_WG_pre)
        if distance == 0.0 or world.penetration() > _START_PENETRATION:
            return TrialResult(
                False, 0.0, 0.0, 0.0, "hand intersects the object at the pre-grasp pose", 0.0
            )
        for joint, scale in zip(world.fingers, world.force_scale, strict=True):
            pb.setJointMotorControl2(  # the fingers hold their opening while approaching
                world.hand,
                joint,
                pb.VELOCITY_CONTROL,
                targetVelocity=0.0,
                force=force * scale,
                physicsClientId=cid,
            )
        steps = max(1, round(distance / settings.approach_speed / dt))
        quat_xyzw = pose_to_pybullet(X_WG)[1]
        for i in range(steps):
            p_WG = X_WG_pre[:3, 3] + _smoothstep((i + 1) / steps) * distance * approach_W
            world.move_hand(p_WG.tolist(), quat_xyzw)
            world.step()
            t += dt

    # Close: velocity motors whose force is capped at the grasp force close the fingers and then
    # squeeze with that force once the object stops them.
    closed = world.closed
    for joint, q_closed, q_start, force_scale, speed_scale in zip(
        world.fingers,
        closed,
        world.finger_positions(),
        world.force_scale,
        world.speed_scale,
        strict=True,
    ):
        sign = 1.0 if q_closed > q_start else -1.0
        pb.setJointMotorControl2(
            world.hand,
            joint,
            pb.VELOCITY_CONTROL,
            targetVelocity=sign * settings.close_speed * speed_scale,
            force=force * force_scale,
            physicsClientId=cid,
        )
    still = 0
    for _ in range(max(1, round(settings.close_time / dt))):
        world.step()
        t += dt
        states = pb.getJointStates(world.hand, world.fingers, physicsClientId=cid)
        if all(abs(s[0] - c) < 2e-4 for s, c in zip(states, closed, strict=True)):
            return TrialResult(False, 0.0, 0.0, 0.0, "closed on nothing", t)
        still = still + 1 if t > 0.02 and all(abs(s[1]) < 2e-3 for s in states) else 0
        if still >= 10:
            break
    contacts = world.finger_contacts()
    if not all(contacts):
        reason = "closed on nothing" if not any(contacts) else "only one finger touches the object"
        return TrialResult(False, 0.0, 0.0, 0.0, reason, t)

    X_GO0 = world.object_in_tool()
    phases = _hand_targets(settings, world.tool_pose())
    pb.removeBody(world.support, physicsClientId=cid)  # from here the fingers carry the object
    thr_p, thr_r = settings.slip_translation, settings.slip_rotation
    abort_p, abort_r = settings.abort_factor * thr_p, settings.abort_factor * thr_r
    worst_p = worst_r = 0.0
    for name, targets in phases:
        last = len(targets) - 1
        for i, (p_WG, quat_WG_xyzw) in enumerate(targets):
            pb.changeConstraint(
                world.constraint,
                jointChildPivot=p_WG,
                jointChildFrameOrientation=quat_WG_xyzw,
                physicsClientId=cid,
            )
            world.step()
            t += dt
            if i % 4 == 3 or i == last:
                slip_p, slip_r = _slip(pb, X_GO0, world.object_in_tool())
                worst_p, worst_r = max(worst_p, slip_p), max(worst_r, slip_r)
                if worst_p > abort_p or worst_r > abort_r:
                    reason = (
                        f"slipped during {name}: {worst_p * 1000:.1f} mm, "
                        f"{math.degrees(worst_r):.1f} deg"
                    )
                    return TrialResult(False, 0.0, worst_p, worst_r, reason, t)
        if not any(world.finger_contacts()):
            return TrialResult(False, 0.0, worst_p, worst_r, f"dropped during {name}", t)

    if worst_p > thr_p or worst_r > thr_r:
        reason = f"slipped {worst_p * 1000:.1f} mm, {math.degrees(worst_r):.1f} deg"
        return TrialResult(False, 0.0, worst_p, worst_r, reason, t)
    score = 1.0 - max(worst_p / thr_p, worst_r / thr_r)
    return TrialResult(True, float(score), worst_p, worst_r, "held", t)
