"""The robot model: a URDF plus its robot config, as pinocchio models with convex collision hulls.

:class:`RobotModel` holds

- the pinocchio ``Model`` (immutable by convention; pass ``Data`` scratch objects around),
- the collision ``GeometryModel`` with every link mesh replaced by its convex hull (a hull is
  faster for GJK, and a solid hull catches a link that is wholly inside an obstacle, which a
  mesh surface misses), and the visual ``GeometryModel``,
- the joint groups, end effectors (with their tool frames added to the model), named poses,
  limits (position, velocity, acceleration), joints held fixed, and the link pairs that
  self-collision checking skips.

The full joint vector ``q`` has one entry per joint of the URDF in pinocchio's order
(:attr:`RobotModel.joint_names`). Only revolute and prismatic joints are supported; anything else
is refused with its name. Fixed-base robots only.

Mimic joints (URDF ``<mimic joint="J" multiplier="m" offset="b"/>``, the linkages of most real
grippers) are one degree of freedom with the joint they follow: ``q[mimic] = m * q[J] + b``
always. They keep their entry in ``q`` (the compiled kinematics and collision kernels, pinocchio's
FK and the solution file see the full configuration), but nothing chooses their values: every
joint vector that enters the model (:meth:`RobotModel.check_q`, :meth:`RobotModel.check_batch`)
has them recomputed from their leaders, sampling draws the leaders only, a group that holds a
leader also moves its mimic joints (so group motions, which interpolate or blend joint vectors,
keep the relation), and their velocity and acceleration limits are the leader's times ``|m|``.
Pinocchio 4.1 can build a reduced model itself (``buildModelFromUrdf(..., mimic=True)``); the
kernels index ``q`` per joint, so the reduction is done here instead.

Frames follow the monogram convention (``X_WL`` is link L in world W); the robot's root is the
world frame.
"""

from __future__ import annotations

import functools
import logging
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tamp.core.robot_config import (
    EndEffectorConfig,
    RobotConfig,
    load_robot_config,
    robot_config_path,
)
from tamp.core.shapes import check_solid
from tamp.core.transforms import pose_from_xyz_rpy
from tamp.errors import InputError

__all__ = ["JointInfo", "Mimic", "RobotModel", "load_robot"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Mimic:
    """A joint that follows ``joint``: its value is ``multiplier * q[joint] + offset``
    (rad or m)."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class JointInfo:
    """One joint of ``q``: its index, type, limits (rad or m; per second; per second squared),
    the link it moves, and for a mimic joint the joint it follows."""

    name: str
    index: int
    kind: str  # "revolute" or "prismatic"
    lower: float
    upper: float
    max_velocity: float
    max_acceleration: float
    child_link: str
    mimic: Mimic | None = None


def _urdf_mimics(urdf: Path) -> dict[str, Mimic]:
    """``{joint: Mimic}`` for every URDF joint with a ``<mimic>`` element."""
    root = ET.parse(urdf).getroot()
    mimics = {}
    for joint in root.iter("joint"):
        element = joint.find("mimic")
        if element is None:
            continue
        name = joint.get("name", "")
        try:
            multiplier = float(element.get("multiplier", "1"))
            offset = float(element.get("offset", "0"))
        except ValueError:
            raise InputError(
                f"URDF {urdf}: joint {name!r}: <mimic> multiplier and offset must be numbers"
            ) from None
        leader = element.get("joint", "")
        if not leader:
            raise InputError(f"URDF {urdf}: joint {name!r}: <mimic> names no joint")
        mimics[name] = Mimic(leader, multiplier, offset)
    return mimics


def _resolve_mesh(filename: str, urdf: Path, package_dirs: Sequence[Path]) -> Path | None:
    """Where pinocchio will find a URDF mesh reference, or None when nowhere."""
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        candidates = [Path(d) / rest for d in package_dirs]
        # ROS convention package://PKG/rel, where PKG is a folder named like the package.
        head, _, tail = rest.partition("/")
        candidates += [Path(d) / tail for d in package_dirs if Path(d).name == head]
        candidates += [Path(d).parent / rest for d in package_dirs]
    elif filename.startswith("file://"):
        candidates = [Path(filename[len("file://") :])]
    else:
        path = Path(filename)
        candidates = [path if path.is_absolute() else urdf.parent / path]
    return next((c for c in candidates if c.is_file()), None)


def _check_urdf_meshes(urdf: Path, package_dirs: Sequence[Path]) -> None:
    """Raise InputError naming the link and file of every mesh that cannot be found."""
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as error:
        raise InputError(f"URDF {urdf} is not valid XML: {error}") from None
    missing = []
    for link in root.iter("link"):
        for mesh in link.iter("mesh"):
            filename = mesh.get("filename", "")
            if _resolve_mesh(filename, urdf, package_dirs) is None:
                missing.append(f"link {link.get('name')!r}: {filename}")
    if missing:
        dirs = ", ".join(str(d) for d in package_dirs)
        raise InputError(
            f"URDF {urdf}: mesh file(s) not found (searched {dirs}): " + "; ".join(missing)
        )


class RobotModel:
    """A robot built from a URDF and a robot config; see the module docstring.

    Build with :func:`load_robot` (``load_robot("panda")`` for the built-in Panda).
    """

    def __init__(self, config: RobotConfig) -> None:
        import pinocchio as pin

        self.config = config
        self.name = config.name
        urdf = config.urdf
        if not urdf.is_file():
            raise InputError(f"URDF file not found: {urdf}")
        _check_urdf_meshes(urdf, config.package_dirs)
        try:
            model = pin.buildModelFromUrdf(str(urdf))
        except Exception as error:  # pinocchio raises plain exceptions for parse failures
            raise InputError(f"URDF {urdf} does not load: {error}") from None
        package_dirs = [str(d) for d in config.package_dirs]

        # Joints: revolute and prismatic only, one coordinate each.
        joints: list[JointInfo] = []
        self._joint_kinds: list[str] = []
        child_of_joint = self._child_links(urdf)
        for j in range(1, model.njoints):
            joint_model = model.joints[j]
            short = joint_model.shortname()
            if joint_model.nq != 1 or joint_model.nv != 1:
                raise InputError(
                    f"URDF {urdf}: joint {model.names[j]!r} ({short}) is not supported; "
                    "only revolute and prismatic joints are (a continuous joint can be "
                    "written as revolute with limits)"
                )
            kind = (
                "prismatic"
                if "Prismatic" in short or short.startswith("JointModelP")
                else "revolute"
            )
            self._joint_kinds.append(kind)
        self._model_joint_names = [model.names[j] for j in range(1, model.njoints)]
        self.joint_names: tuple[str, ...] = tuple(self._model_joint_names)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        # per frame name: its pinocchio id, (kernel joint, X_JF) and chain mask, found once
        self._frame_ids: dict[str, int] = {}
        self._frames_in_joint: dict[str, tuple[int, np.ndarray]] = {}
        self._chain_masks: dict[str, np.ndarray] = {}
        self.nq = model.nq

        lower = np.array(model.lowerPositionLimit, dtype=float)
        upper = np.array(model.upperPositionLimit, dtype=float)
        for joint, (lo, hi) in config.position_limits.items():
            i = self.joint_index(joint, where=f"{config.source.name} (position_limits)")
            lower[i], upper[i] = lo, hi
        model.lowerPositionLimit = lower
        model.upperPositionLimit = upper
        velocity = np.array(model.velocityLimit, dtype=float)
        acceleration = np.full(self.nq, np.inf)
        for joint, value in config.velocity_limits.items():
            velocity[self.joint_index(joint, where=f"{config.source.name} (velocity_limits)")] = (
                value
            )
        for joint, value in config.acceleration_limits.items():
            i = self.joint_index(joint, where=f"{config.source.name} (acceleration_limits)")
            acceleration[i] = value
        for i, name in enumerate(self.joint_names):
            if not np.isfinite(lower[i]) or not np.isfinite(upper[i]) or lower[i] >= upper[i]:
                raise InputError(
                    f"joint {name!r} has no usable position limits ({lower[i]}, {upper[i]}); "
                    f"give them under position_limits in {config.source}"
                )
        self.mimics = self._read_mimics(urdf, config)
        for name, mimic in self.mimics.items():
            i, k = self._index[name], self._index[mimic.joint]
            velocity[i] = velocity[k] * abs(mimic.multiplier)
            acceleration[i] = acceleration[k] * abs(mimic.multiplier)
        # (i, k, m, b): q[i] = m * q[k] + b for every mimic joint i (leaders are never mimics)
        self._mimic_list = [
            (self._index[name], self._index[m.joint], float(m.multiplier), float(m.offset))
            for name, m in self.mimics.items()
        ]
        self.lower = lower
        self.upper = upper
        self.max_velocity = velocity
        self.max_acceleration = acceleration
        for i, name in enumerate(self.joint_names):
            joints.append(
                JointInfo(
                    name=name,
                    index=i,
                    kind=self._joint_kinds[i],
                    lower=float(lower[i]),
                    upper=float(upper[i]),
                    max_velocity=float(velocity[i]),
                    max_acceleration=float(acceleration[i]),
                    child_link=child_of_joint.get(name, ""),
                    mimic=self.mimics.get(name),
                )
            )
        self.joints: tuple[JointInfo, ...] = tuple(joints)
        #: Indices in ``q`` of the joints that are degrees of freedom (all but mimic joints).
        self.independent_indices = np.array(
            [i for i, n in enumerate(self.joint_names) if n not in self.mimics], dtype=np.intp
        )
        self.independent_indices.setflags(write=False)
        self.dof = len(self.independent_indices)

        # Tool frames of the end effectors, as operational frames.
        for ee in config.end_effectors.values():
            parent = self._frame_id_in(
                model, ee.parent_link, f"end_effectors.{ee.name}.parent_link"
            )
            frame = model.frames[parent]
            X_PT = pose_from_xyz_rpy(ee.tool_frame.xyz, ee.tool_frame.rpy)
            placement = frame.placement * pin.SE3(X_PT[:3, :3], X_PT[:3, 3])
            model.addFrame(
                pin.Frame(
                    ee.tool_frame.name,
                    frame.parentJoint,
                    parent,
                    placement,
                    pin.FrameType.OP_FRAME,
                )
            )
        self.model = model
        self.data = model.createData()

        try:
            self.collision_model = pin.buildGeomFromUrdf(
                model, str(urdf), pin.COLLISION, package_dirs=package_dirs
            )
            self.visual_model = pin.buildGeomFromUrdf(
                model, str(urdf), pin.VISUAL, package_dirs=package_dirs
            )
        except Exception as error:
            raise InputError(f"URDF {urdf}: geometry does not load: {error}") from None
        self._convexify(self.collision_model)

        # Links: every body frame; the link of each collision geometry.
        self.link_names: tuple[str, ...] = tuple(
            f.name for f in model.frames if f.type == pin.FrameType.BODY
        )
        self.geometry_links: tuple[str, ...] = tuple(
            model.frames[g.parentFrame].name for g in self.collision_model.geometryObjects
        )

        # Groups, end effectors, named poses, fixed joints: names checked against the URDF.
        src = config.source.name
        self.groups: dict[str, tuple[str, ...]] = {}
        self._group_indices: dict[str, np.ndarray] = {}
        for group, names in config.groups.items():
            idx = [self.joint_index(n, where=f"{src} (groups.{group})") for n in names]
            followers = [
                self._index[m]
                for m, mimic in self.mimics.items()
                if mimic.joint in names and self._index[m] not in idx
            ]
            self.groups[group] = tuple(names)
            self._group_indices[group] = np.array(idx + followers, dtype=np.intp)
        self.default_group = config.default_group
        if self.default_group not in self.groups:
            raise InputError(
                f"{src} (default_group): unknown group {self.default_group!r}; groups: "
                f"{', '.join(self.groups)}"
            )
        self.end_effectors: dict[str, EndEffectorConfig] = dict(config.end_effectors)
        for ee in self.end_effectors.values():
            for joint in ee.gripper_joints:
                self.joint_index(joint, where=f"{src} (end_effectors.{ee.name}.gripper_joints)")
            for key in ("open", "closed"):
                values = dict(zip(ee.gripper_joints, getattr(ee, key), strict=True))
                self._check_mimic_values(values, f"{src} (end_effectors.{ee.name}.{key})")
            for link in ee.links:
                self.check_link(link, where=f"{src} (end_effectors.{ee.name}.links)")
        self.fixed_joints = dict(config.fixed_joints)
        for joint in self.fixed_joints:
            self.joint_index(joint, where=f"{src} (fixed_joints)")
            if joint in self.mimics:
                raise InputError(
                    f"{src} (fixed_joints): joint {joint!r} follows {self.mimics[joint].joint!r} "
                    "(URDF <mimic>); fix the joint it follows"
                )
        self.named_poses: dict[str, np.ndarray] = {}
        for pose, values in config.named_poses.items():
            self._check_mimic_values(values, f"{src} (named_poses.{pose})")
            self.named_poses[pose] = self.q_from_dict(
                values, base=self.neutral(), where=f"{src} (named_poses.{pose})"
            )
        for pair in config.disabled_collisions:
            self.check_link(pair.link_a, where=f"{src} (disabled collisions)")
            self.check_link(pair.link_b, where=f"{src} (disabled collisions)")
        self.disabled_pairs: frozenset[frozenset[str]] = config.disabled_pairs
        log.debug(
            "loaded robot %s: %d joints, %d collision geometries",
            self.name,
            self.nq,
            len(self.collision_model.geometryObjects),
        )

    # ------------------------------------------------------------------ construction helpers

    @staticmethod
    def _child_links(urdf: Path) -> dict[str, str]:
        root = ET.parse(urdf).getroot()
        return {
            j.get("name", ""): (
                j.find("child").get("link", "") if j.find("child") is not None else ""
            )
            for j in root.iter("joint")
        }

    def _read_mimics(self, urdf: Path, config: RobotConfig) -> dict[str, Mimic]:
        """The URDF's mimic joints, checked: each follows a joint of the model that is not
        itself a mimic joint (chains are resolved to their first leader)."""
        mimics = _urdf_mimics(urdf)
        for name, mimic in list(mimics.items()):
            if name not in self._index:
                del mimics[name]  # a fixed joint with <mimic>: nothing to follow
                continue
            seen = {name}
            while mimic.joint in mimics:  # a chain: follow it to the first leader
                if mimic.joint in seen:
                    raise InputError(f"URDF {urdf}: the <mimic> joints of {name!r} form a loop")
                seen.add(mimic.joint)
                up = mimics[mimic.joint]
                mimic = Mimic(
                    up.joint,
                    mimic.multiplier * up.multiplier,
                    mimic.multiplier * up.offset + mimic.offset,
                )
            if mimic.joint not in self._index:
                raise InputError(
                    f"URDF {urdf}: joint {name!r} mimics {mimic.joint!r}, which is not a "
                    "revolute or prismatic joint of the robot"
                )
            mimics[name] = mimic
        return mimics

    def _check_mimic_values(self, values: Mapping[str, float], where: str) -> None:
        """InputError when ``values`` gives a mimic joint a value its leader contradicts."""
        for name, value in values.items():
            mimic = self.mimics.get(name)
            if mimic is None or mimic.joint not in values:
                continue
            expected = mimic.multiplier * float(values[mimic.joint]) + mimic.offset
            if abs(float(value) - expected) > 1e-9:
                raise InputError(
                    f"{where}: joint {name!r} follows {mimic.joint!r} (URDF <mimic>, "
                    f"{mimic.multiplier:g} * {mimic.joint} {mimic.offset:+g}), so it is "
                    f"{expected:g} there, not {float(value):g}"
                )

    @staticmethod
    def _frame_id_in(model, name: str, where: str) -> int:
        if not model.existFrame(name):
            names = sorted({f.name for f in model.frames})
            raise InputError(f"{where}: unknown link or frame {name!r}; known: {', '.join(names)}")
        return int(model.getFrameId(name))

    @staticmethod
    def _convexify(geometry_model) -> None:
        """Replace every mesh by its convex hull (coal's buildConvexHull, which runs qhull)."""
        import coal

        for geometry in geometry_model.geometryObjects:
            shape = geometry.geometry
            if isinstance(shape, coal.BVHModelBase):
                if geometry.meshPath:  # qhull crashes the process on flat meshes: check first
                    from tamp.core.shapes import load_mesh_vertices

                    vertices = load_mesh_vertices(geometry.meshPath) * np.asarray(
                        geometry.meshScale
                    )
                    check_solid(vertices, f"collision mesh of {geometry.name!r}")
                shape.buildConvexHull(True, "Qt")
                geometry.geometry = shape.convex

    # ------------------------------------------------------------------ names and vectors

    def joint_index(self, name: str, *, where: str = "") -> int:
        """Index of joint ``name`` in ``q``; raises InputError listing the joints."""
        try:
            return self._index[name]
        except KeyError:
            prefix = f"{where}: " if where else ""
            raise InputError(
                f"{prefix}unknown joint {name!r} of robot {self.name!r}; joints: "
                f"{', '.join(self.joint_names)}"
            ) from None

    def check_link(self, name: str, *, where: str = "") -> str:
        """Return ``name`` if it is a link of the robot; raise InputError otherwise."""
        if name not in self.link_names:
            prefix = f"{where}: " if where else ""
            raise InputError(
                f"{prefix}unknown link {name!r} of robot {self.name!r}; links: "
                f"{', '.join(self.link_names)}"
            )
        return name

    def frame_id(self, name: str) -> int:
        """Pinocchio frame id of a link, joint or added frame; raises InputError listing them.

        Remembered per name (the model's frames are fixed once it is built): pinocchio's
        ``existFrame`` and ``getFrameId`` search the frames by name on every call (4.7 us on
        the Panda's tool frame, against 0.5 remembered), and the stages ask for a few frames
        hundreds of times a run."""
        found = self._frame_ids.get(name)
        if found is None:
            found = self._frame_id_in(self.model, name, f"robot {self.name!r}")
            self._frame_ids[name] = found
        return found

    def group_indices(self, group: str) -> np.ndarray:
        """Indices in ``q`` of the joints of ``group``; raises InputError for an unknown group."""
        try:
            return self._group_indices[group]
        except KeyError:
            raise InputError(
                f"unknown joint group {group!r} of robot {self.name!r}; groups: "
                f"{', '.join(self.groups)}"
            ) from None

    def end_effector(self, name: str | None = None) -> EndEffectorConfig:
        """An end effector by name; the only one when ``name`` is None."""
        if name is None:
            if len(self.end_effectors) != 1:
                raise InputError(
                    f"robot {self.name!r} has {len(self.end_effectors)} end effectors; name one: "
                    f"{', '.join(self.end_effectors)}"
                )
            return next(iter(self.end_effectors.values()))
        try:
            return self.end_effectors[name]
        except KeyError:
            raise InputError(
                f"unknown end effector {name!r} of robot {self.name!r}; end effectors: "
                f"{', '.join(self.end_effectors)}"
            ) from None

    def neutral(self) -> np.ndarray:
        """A reference configuration: zero clamped to the limits, with fixed joints applied and
        mimic joints following."""
        q = np.clip(np.zeros(self.nq), self.lower, self.upper)
        for joint, value in self.fixed_joints.items():
            q[self._index[joint]] = value
        return self.apply_mimic(q)

    def named_pose(self, name: str) -> np.ndarray:
        """A named configuration (``ready``) as a full joint vector (a copy)."""
        try:
            return self.named_poses[name].copy()
        except KeyError:
            raise InputError(
                f"unknown named pose {name!r} of robot {self.name!r}; named poses: "
                f"{', '.join(self.named_poses) or '(none)'}"
            ) from None

    def q_from_dict(
        self, values: Mapping[str, float], *, base: np.ndarray | None = None, where: str = ""
    ) -> np.ndarray:
        """Full joint vector from ``{joint name: value}``, other joints from ``base``."""
        q = self.neutral() if base is None else self.check_q(base).copy()
        for joint, value in values.items():
            q[self.joint_index(joint, where=where)] = float(value)
        return self.apply_mimic(q)

    def q_to_dict(self, q: np.ndarray) -> dict[str, float]:
        """``{joint name: value}`` of a full joint vector."""
        q = self.check_q(q)
        return {name: float(q[i]) for i, name in enumerate(self.joint_names)}

    def apply_mimic(self, q: np.ndarray) -> np.ndarray:
        """``q`` (one vector or an (N, nq) batch) with every mimic joint set from the joint it
        follows; ``q`` itself when the robot has no mimic joints or they already agree, else a
        copy."""
        if not self._mimic_list:
            return q
        copied = False
        if q.ndim == 1:  # the common case, a few scalars: a loop beats fancy indexing (~3 us)
            for i, k, m, b in self._mimic_list:
                value = m * q[k] + b
                if q[i] != value:
                    if not copied:
                        q, copied = q.copy(), True
                    q[i] = value
            return q
        # a batch, column by column as above (fancy indexing and array_equal took 21 us for
        # two rows, this 5)
        for i, k, m, b in self._mimic_list:
            values = q[..., k] * m + b
            if not (q[..., i] == values).all():
                if not copied:
                    q, copied = q.copy(), True
                q[..., i] = values
        return q

    def check_q(self, q: Sequence[float] | np.ndarray, what: str = "joint vector") -> np.ndarray:
        """Validate a full joint vector (length ``nq``, finite) before it reaches C++ code.

        Returns it as a contiguous float array, with the mimic joints set from the joints they
        follow (a copy when that changed a value); raises InputError saying what is wrong.
        """
        try:
            array = np.ascontiguousarray(q, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{what}: expected {self.nq} numbers, got {q!r:.80}") from None
        if array.shape == (self.nq,) and np.isfinite(array.sum()):
            return self.apply_mimic(array) if self._mimic_list else array
        if array.shape != (self.nq,):
            raise InputError(
                f"{what}: robot {self.name!r} has {self.nq} joints "
                f"({', '.join(self.joint_names)}), got an array of shape {array.shape}"
            )
        if not np.isfinite(array).all():
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(array))]
            raise InputError(f"{what}: non-finite value for joint(s) {', '.join(bad)}")
        return array

    def check_batch(self, Q: np.ndarray, what: str = "joint vectors") -> np.ndarray:
        """Validate an (N, nq) array of joint vectors."""
        try:
            array = np.ascontiguousarray(Q, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{what}: expected an (N, {self.nq}) array of numbers") from None
        if array.ndim != 2 or array.shape[1] != self.nq:
            raise InputError(
                f"{what}: expected an array of shape (N, {self.nq}), got {array.shape}"
            )
        if not np.isfinite(array).all():
            raise InputError(f"{what}: non-finite values")
        return self.apply_mimic(array)

    def within_limits(self, q: np.ndarray, tolerance: float = 0.0) -> bool:
        """Whether every joint is within its position limits (``tolerance`` in rad or m)."""
        q = self.check_q(q)
        return bool(np.all(q >= self.lower - tolerance) and np.all(q <= self.upper + tolerance))

    def clip(self, q: np.ndarray) -> np.ndarray:
        """``q`` clamped to the position limits."""
        return np.clip(self.check_q(q), self.lower, self.upper)

    def sample_q(
        self,
        rng: np.random.Generator,
        *,
        group: str | None = None,
        base: np.ndarray | None = None,
        size: int | None = None,
    ) -> np.ndarray:
        """Uniform random configuration(s) within limits.

        With ``group``, only that group's joints are sampled and the others come from ``base``
        (the neutral configuration by default). Fixed joints keep their values; mimic joints
        follow the joints they mimic (their draws, kept so that a seed gives the other joints the
        values it always gave, are overwritten).
        ``size`` gives an (size, nq) array instead of one vector.
        """
        base_q = self.neutral() if base is None else self.check_q(base)
        idx = np.arange(self.nq) if group is None else self.group_indices(group)
        fixed = [self._index[j] for j in self.fixed_joints]
        idx = np.array([i for i in idx if i not in fixed], dtype=np.intp)
        count = 1 if size is None else int(size)
        Q = np.tile(base_q, (count, 1))
        Q[:, idx] = rng.uniform(self.lower[idx], self.upper[idx], size=(count, len(idx)))
        Q = self.apply_mimic(Q)
        return Q[0] if size is None else Q

    @functools.cached_property
    def joint_axes_local(self) -> np.ndarray:
        """(nq, 6) motion subspace of each joint in its own frame: (linear, angular)."""
        import pinocchio as pin

        data = self.model.createData()
        pin.forwardKinematics(self.model, data, self.neutral())
        return np.array(
            [np.asarray(data.joints[j].S).reshape(6) for j in range(1, self.model.njoints)]
        )

    @functools.cached_property
    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The kinematic tree for the compiled kernels: ``(j_parent, j_place, j_axis, j_kind)``.

        Joint ``j`` (0-based, the index of its value in ``q``) has parent joint ``j_parent[j]``
        (-1 = the world), placement ``j_place[j]`` (4x4) in its parent joint's frame, axis
        ``j_axis[j]`` in its own frame, and kind 0 (revolute) or 1 (prismatic).
        """
        model = self.model
        n = model.njoints - 1
        axes = self.joint_axes_local
        j_kind = np.array([0 if k == "revolute" else 1 for k in self._joint_kinds], dtype=np.int64)
        j_axis = np.array([axes[j, 3:] if j_kind[j] == 0 else axes[j, :3] for j in range(n)])
        arrays = (
            np.array([model.parents[j] - 1 for j in range(1, n + 1)], dtype=np.int64),
            np.ascontiguousarray(
                [model.jointPlacements[j].homogeneous for j in range(1, n + 1)], dtype=float
            ),
            np.ascontiguousarray(j_axis, dtype=float),
            j_kind,
        )
        for a in arrays:
            a.setflags(write=False)
        return arrays

    def frame_in_joint(self, frame: str) -> tuple[int, np.ndarray]:
        """``(joint, X_JF)``: the kernel joint index that carries ``frame`` (-1 for the world)
        and the frame's pose in that joint's frame (a new array each call)."""
        joint, X_JF = self._frame_in_joint(frame)
        return joint, X_JF.copy()

    def _frame_in_joint(self, frame: str) -> tuple[int, np.ndarray]:
        found = self._frames_in_joint.get(frame)
        if found is None:
            f = self.model.frames[self.frame_id(frame)]
            X_JF = np.array(f.placement.homogeneous)
            X_JF.setflags(write=False)
            found = self._frames_in_joint[frame] = (int(f.parentJoint) - 1, X_JF)
        return found

    def chain_mask(self, frame: str) -> np.ndarray:
        """(nq,) bool: the joints whose motion moves ``frame`` (a new array each call)."""
        mask = self._chain_masks.get(frame)
        if mask is None:
            joint, _ = self._frame_in_joint(frame)
            j_parent = self.kernel_arrays[0]
            mask = np.zeros(self.nq, dtype=bool)
            while joint >= 0:
                mask[joint] = True
                joint = int(j_parent[joint])
            mask.setflags(write=False)
            self._chain_masks[frame] = mask
        return mask.copy()

    def __repr__(self) -> str:
        return f"RobotModel({self.name!r}, nq={self.nq}, groups={list(self.groups)})"


@functools.lru_cache(maxsize=16)
def _load_robot_cached(key: str) -> RobotModel:
    return RobotModel(load_robot_config(key))


def load_robot(
    path_or_name: str | Path = "panda", *, cached: bool = True, where: str | None = None
) -> RobotModel:
    """Load a robot from a robot config file, or a built-in robot by name (``"panda"``).

    Models are cached per config path (a model is read-only by convention); pass
    ``cached=False`` for a private copy. ``where`` (``task.yaml:5 (robot)``) names the place
    that asked for the robot: an unknown built-in name or a missing config file is reported
    there.
    """
    # The config's absolute path: the cache key, and an unknown name reported at ``where``.
    key = str(robot_config_path(path_or_name, where=where))
    return _load_robot_cached(key) if cached else RobotModel(load_robot_config(key))
