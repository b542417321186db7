"""The two-finger gripper model: geometry for candidate generation and a URDF for the trials.

A :class:`GripperModel` is built from a robot config's end effector (``load_gripper("panda")``
for the Panda hand): the hand is cut out of the robot's URDF (the links below the end effector's
parent link), and its finger geometry is measured from the collision geometry that pybullet
uses (convex hulls of the meshes).

Frames: G is the end effector's tool frame (for the Panda ``panda_tool``, between the fingertip
pads), H the end effector's parent link (``panda_hand``). In G, ``approach_G`` is the direction
in which the hand moves towards the object and ``closing_G`` the axis along which the fingers
close; ``lateral_G = approach_G x closing_G`` completes the triad. Widths are distances between
the inner faces of the fingers along ``closing_G`` (m); forces are per finger (N).

Supported: two-finger grippers whose gripper joints (and the URDF ``<mimic>`` joints that follow
them) move a finger to each side of the closing axis:

- parallel jaws with prismatic fingers (the Panda hand), the width linear in the joint values;
- linkages: revolute joints with mimic joints (the xArm gripper, Robotiq-style four-bars), one
  motor moving both fingers. The width is measured from the finger geometry at a table of
  joint values between ``closed`` and ``open`` and interpolated (:meth:`GripperModel.joint_values`).

A finger is a moving link whose frame moves along the closing axis when the gripper closes (a
four-bar's finger; its knuckles turn about their own frames, so they do not count): its inner
face is the pad. Every other link (the palm, the knuckles) is the palm, measured open like the
fingers.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import logging
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from grasping._urdf import GripperTree, extract_gripper
from tamp.core.robot_config import RobotConfig, load_robot_config
from tamp.core.transforms import pose_from_xyz_rpy
from tamp.errors import InputError

__all__ = ["GripperGeometry", "GripperModel", "load_gripper"]

logger = logging.getLogger(__name__)

#: Vertices within this distance (m) of a finger's innermost point belong to its pad.
_PAD_TOLERANCE = 1e-3


def _hull_points(tree: GripperTree, link: str) -> np.ndarray:
    """Points (N, 3) in the link frame whose convex hull is the link's collision geometry."""
    import trimesh

    from tamp.core.shapes import load_mesh_vertices

    points = []
    for geometry in tree.links.get(link, ()):
        if geometry.kind == "mesh":
            vertices = load_mesh_vertices(geometry.mesh) * np.asarray(geometry.params)
            # qhull refuses flat sets; then the raw vertices bound the same hull
            with contextlib.suppress(Exception):
                vertices = np.asarray(trimesh.convex.convex_hull(vertices).vertices)
        elif geometry.kind == "box":
            half = np.asarray(geometry.params) / 2.0
            vertices = np.array(
                [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
            )
            vertices = vertices * half
        elif geometry.kind == "cylinder":
            radius, length = geometry.params
            angles = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
            ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
            vertices = np.vstack(
                [np.column_stack([ring, np.full(24, z)]) for z in (-length / 2, length / 2)]
            )
        else:  # sphere
            radius = geometry.params[0]
            vertices = np.vstack([np.eye(3) * radius, -np.eye(3) * radius])
        X = geometry.X_LC
        points.append(vertices @ X[:3, :3].T + X[:3, 3])
    return np.vstack(points) if points else np.zeros((0, 3))


@dataclass(frozen=True)
class GripperGeometry:
    """The fingers and palm of a gripper, measured in the triad (approach, closing, lateral) of
    its tool frame G; lengths in m.

    - ``width_open``, ``width_closed``: distance between the pads when open and closed.
    - ``pad_approach``: (min, max) of the pads along ``approach_G``, measured from G's origin.
    - ``pad_lateral``: half the pad extent along ``lateral_G``.
    - ``palm_approach``: the palm's front (largest coordinate along ``approach_G``); anything
      beyond it along the approach axis is clear of the palm.
    - ``finger_thickness``: thickness of a finger behind its pad, along ``closing_G``.
    - ``finger_approach``: (min, max) of the fingers along ``approach_G`` (base to tip).
    - ``finger_lateral``: half the fingers' extent along ``lateral_G``.
    - ``palm_box``: (min, max) corners of the palm's bounding box, 6-tuple in triad coordinates.
    """

    width_open: float
    width_closed: float
    pad_approach: tuple[float, float]
    pad_lateral: float
    palm_approach: float
    finger_thickness: float
    finger_approach: tuple[float, float]
    finger_lateral: float
    palm_box: tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class GripperModel:
    """A parallel gripper, from its URDF and robot config.

    Attributes (frames as in the module docstring; lengths in m, forces in N):

    - ``name``: ``"ROBOT/END_EFFECTOR"``, e.g. ``"panda/hand"``.
    - ``geometry_hash``: hash of the hand's URDF geometry and the end-effector config; part of
      every grasp-database key.
    - ``urdf_text``: the hand-only URDF (absolute mesh paths) that the trials load.
    - ``base_link``: the URDF root of the hand (the end effector's parent link, H).
    - ``tool_frame``: the name of G in the robot model (``panda_tool``).
    - ``joint_names``, ``open``, ``closed``: the gripper joints and their values (m).
    - ``X_HG``: the tool frame in the hand's base link, as a 16-tuple (row-major 4x4).
    - ``approach_G``, ``closing_G``: unit axes in G.
    - ``max_force``: default grasp force per finger (N).
    - ``finger_friction``: lateral friction coefficient of the finger pads (pybullet multiplies
      it with the object's).
    - ``fingers``: the finger links, each with the side of the closing axis it opens towards.

    The finger geometry (:attr:`geometry`, and its fields as attributes: ``width_open``,
    ``pad_approach``, ...) is measured from the collision meshes on first use, so that reading
    grasps from the database needs no mesh loading.
    """

    name: str
    geometry_hash: str
    urdf_text: str
    base_link: str
    tool_frame: str
    joint_names: tuple[str, ...]
    open: tuple[float, ...]
    closed: tuple[float, ...]
    X_HG: tuple[float, ...]
    approach_G: tuple[float, float, float]
    closing_G: tuple[float, float, float]
    max_force: float
    finger_friction: float
    fingers: tuple[tuple[str, int], ...]
    tree: GripperTree = field(compare=False, repr=False)
    joint_kinds: tuple[str, ...] = ()
    mimic_joints: tuple[tuple[str, str, float, float], ...] = ()
    """``(joint, leader, multiplier, offset)``: the hand's joints that follow another
    (URDF ``<mimic>``) and are not gripper joints themselves; the trials couple them."""
    finger_contact: tuple[tuple[str, float], ...] = ()
    """The end effector's ``finger_contact`` (robot config) as sorted ``(key, value)`` pairs."""
    given_widths: tuple[tuple[float, ...], ...] = ()
    """The end effector's ``width_table``: ``(width, joint values...)`` rows, widths (m)
    increasing; empty when the width is measured from the finger geometry."""

    @property
    def contact(self) -> dict[str, float]:
        """The pads' contact parameters for pybullet (``finger_contact``), as a dict."""
        return dict(self.finger_contact)

    @property
    def linkage(self) -> bool:
        """Whether the fingers are moved by revolute joints (the width is not linear in the
        joint values)."""
        return any(kind != "prismatic" for kind in self.joint_kinds)

    @functools.cached_property
    def width_table(self) -> tuple[np.ndarray, np.ndarray]:
        """``(s, width)``: pad distance (m) at the blend ``s`` in [0, 1] from closed (0) to
        open (1) of the gripper joint values, sampled at 41 points (a linkage only)."""
        s = np.linspace(0.0, 1.0, 41)
        widths = np.array([_width_at(self, self._blend(v)) for v in s])
        return s, widths

    def _blend(self, s: float) -> dict[str, float]:
        return {
            n: c + s * (o - c)
            for n, o, c in zip(self.joint_names, self.open, self.closed, strict=True)
        }

    @functools.cached_property
    def link_points(self) -> dict[str, np.ndarray]:
        """Per link, the points (N, 3) in its frame whose hull is its collision geometry
        (computed once: the width table measures the fingers at 41 openings, and a hull per
        link and opening took 9 s for the xArm's seven links)."""
        return {link: _hull_points(self.tree, link) for link in self.tree.links}

    @functools.cached_property
    def palm_hulls(self) -> tuple[np.ndarray, ...]:
        """The palm's links (every link but the fingers), open, as convex hulls: one (F, 4)
        array of facet planes ``n . x <= b`` (rows ``n_approach, n_closing, n_lateral, b``) in
        triad coordinates per link."""
        import trimesh

        pts = _triad_points(self, dict(zip(self.joint_names, self.open, strict=True)))
        fingers = {link for link, _ in self.fingers}
        hulls = []
        for link, points in pts.items():
            if link in fingers or len(points) < 4:
                continue
            hull = trimesh.convex.convex_hull(points)
            normals = np.asarray(hull.face_normals)
            offsets = np.einsum("ij,ij->i", normals, np.asarray(hull.triangles_center))
            hulls.append(np.column_stack([normals, offsets]))
        return tuple(hulls)

    @functools.cached_property
    def _palm_extents(self) -> dict[float, np.ndarray]:
        """:meth:`_palm_extent` per margin, filled on first use."""
        return {}

    def _palm_extent(self, margin: float) -> np.ndarray:
        """(H, 5) rows ``closing min, closing max, lateral min, lateral max, approach max``
        (m, triad coordinates) of each palm hull grown by ``margin`` (its facet planes moved
        out by it): a line along the approach axis through a point outside the first four's
        rectangle misses the hull, and no point of it lies beyond the fifth. Five linear
        programs per hull (scipy's HiGHS), once per margin; a program that fails leaves its
        bound infinite (nothing is then skipped)."""
        key = float(margin)
        if key not in self._palm_extents:
            from scipy.optimize import linprog

            rows = []
            for planes in self.palm_hulls:
                A, b = planes[:, :3], planes[:, 3] + margin
                row = []
                for axis, sign in ((1, 1.0), (1, -1.0), (2, 1.0), (2, -1.0), (0, -1.0)):
                    # sign 1: the least value along the axis, -1: the largest
                    c = np.zeros(3)
                    c[axis] = sign
                    res = linprog(c, A_ub=A, b_ub=b, bounds=[(None, None)] * 3, method="highs")
                    row.append(sign * res.fun if res.status == 0 else -sign * np.inf)
                rows.append(row)
            self._palm_extents[key] = np.asarray(rows, dtype=float).reshape(-1, 5)
        return self._palm_extents[key]

    def palm_reach(self, margin: float) -> float:
        """The largest approach coordinate (m, triad coordinates) of any point of the palm
        grown by ``margin``: no line's :meth:`palm_front` lies beyond it (to the programs'
        tolerance, 1e-7 m); ``-inf`` for a hand without palm hulls."""
        extent = self._palm_extent(margin)
        return float(extent[:, 4].max()) if len(extent) else -np.inf

    def palm_front(self, closing: np.ndarray, lateral: np.ndarray, margin: float) -> np.ndarray:
        """For points at (``closing``, ``lateral``) (arrays, m, triad coordinates): the
        largest approach coordinate of the palm grown by ``margin`` (m) on that line, or
        ``-inf`` where the line misses it. A linkage's palm is not a box: its knuckles reach
        between the fingers, so candidates check it line by line.

        Only the points inside a hull's extent (:meth:`_palm_extent`, widened by 1 um for the
        programs' tolerance) are tested against its facets: for the xArm6's bottle, 52
        candidates of about 4,000 surface points each against 4 hulls of hundreds of facets
        took 14 s, nearly all of it on lines that miss the palm."""
        closing, lateral = np.asarray(closing, dtype=float), np.asarray(lateral, dtype=float)
        front = np.full(len(closing), -np.inf)
        tol = 1e-6
        for planes, (c_lo, c_hi, l_lo, l_hi, _) in zip(
            self.palm_hulls, self._palm_extent(margin), strict=True
        ):
            near = (closing >= c_lo - tol) & (closing <= c_hi + tol)
            near &= (lateral >= l_lo - tol) & (lateral <= l_hi + tol)
            sel = np.flatnonzero(near)
            if not len(sel):
                continue
            n_a, rest = planes[:, 0], planes[:, 3] + margin
            rest = (
                rest[None, :]
                - np.outer(closing[sel], planes[:, 1])
                - np.outer(lateral[sel], planes[:, 2])
            )
            up, down = n_a > 1e-9, n_a < -1e-9
            top = np.min(rest[:, up] / n_a[up], axis=1) if up.any() else np.full(len(sel), np.inf)
            bottom = (
                np.max(rest[:, down] / n_a[down], axis=1)
                if down.any()
                else np.full(len(sel), -np.inf)
            )
            flat = ~(up | down)  # facets along the approach axis bound the line's reach
            inside = np.all(rest[:, flat] >= 0.0, axis=1) if flat.any() else True
            hit = (top >= bottom) & inside
            front[sel] = np.where(hit, np.maximum(front[sel], top), front[sel])
        return front

    def _given_blends(self) -> tuple[np.ndarray, np.ndarray]:
        """``(s, width)`` of the rows of ``width_table``: ``s`` the blend of the first joint
        between closed (0) and open (1)."""
        rows = np.asarray(self.given_widths, dtype=float)
        span = self.open[0] - self.closed[0]
        s = (rows[:, 1] - self.closed[0]) / span if span else np.linspace(0.0, 1.0, len(rows))
        return s, rows[:, 0]

    def width_rate(self, width: float) -> float:
        """``|d width / d s|`` (m per unit blend) at ``width``: with the travel of each gripper
        joint (``open - closed``) it converts a finger speed and force into the joint's."""
        if self.given_widths:
            s, widths = self._given_blends()
            k = int(np.clip(np.searchsorted(widths, width), 1, len(s) - 1))
            return float(abs(widths[k] - widths[k - 1]) / max(abs(s[k] - s[k - 1]), 1e-12))
        if not self.linkage:
            return self.width_open - self.width_closed
        s, widths = self.width_table
        k = int(np.clip(np.searchsorted(widths, width), 1, len(s) - 1))
        return float(abs(widths[k] - widths[k - 1]) / (s[k] - s[k - 1]))

    @functools.cached_property
    def geometry(self) -> GripperGeometry:
        """The measured finger and palm geometry (computed once)."""
        return _measure(self)

    @property
    def width_open(self) -> float:
        """Distance between the pads when open (m)."""
        return self.geometry.width_open

    @property
    def width_closed(self) -> float:
        """Distance between the pads when closed (m)."""
        return self.geometry.width_closed

    @property
    def pad_approach(self) -> tuple[float, float]:
        """(min, max) of the pads along ``approach_G`` from G's origin (m)."""
        return self.geometry.pad_approach

    @property
    def pad_lateral(self) -> float:
        """Half the pad extent along ``lateral_G`` (m)."""
        return self.geometry.pad_lateral

    @property
    def palm_approach(self) -> float:
        """The palm's front along ``approach_G`` from G's origin (m)."""
        return self.geometry.palm_approach

    @property
    def finger_thickness(self) -> float:
        """Thickness of a finger behind its pad, along ``closing_G`` (m)."""
        return self.geometry.finger_thickness

    @property
    def finger_approach(self) -> tuple[float, float]:
        """(min, max) of the fingers along ``approach_G`` (m)."""
        return self.geometry.finger_approach

    @property
    def finger_lateral(self) -> float:
        """Half the fingers' extent along ``lateral_G`` (m)."""
        return self.geometry.finger_lateral

    @property
    def palm_box(self) -> tuple[float, float, float, float, float, float]:
        """(min, max) corners of the palm's bounding box in triad coordinates (m)."""
        return self.geometry.palm_box

    @property
    def lateral_G(self) -> tuple[float, float, float]:
        """``approach_G x closing_G``, the third axis of the gripper triad in G."""
        v = np.cross(self.approach_G, self.closing_G)
        return (float(v[0]), float(v[1]), float(v[2]))

    @property
    def pose_HG(self) -> np.ndarray:
        """``X_HG`` as a 4x4 matrix."""
        return np.asarray(self.X_HG, dtype=float).reshape(4, 4)

    @property
    def R_G_triad(self) -> np.ndarray:
        """Columns ``approach_G, closing_G, lateral_G``: maps triad coordinates to G."""
        return np.column_stack([self.approach_G, self.closing_G, self.lateral_G])

    def joint_values(self, width: float) -> tuple[float, ...]:
        """Gripper joint values (m or rad) that put the pads ``width`` (m) apart; ``width`` is
        clipped to the gripper's span. A gripper with a ``width_table`` reads them from it
        (linear between its rows)."""
        if self.given_widths:
            rows = np.asarray(self.given_widths, dtype=float)
            return tuple(
                float(np.interp(float(width), rows[:, 0], rows[:, 1 + j]))
                for j in range(len(self.joint_names))
            )
        if self.linkage:
            s_table, widths = self.width_table  # widths grow with s: the gripper opens
            s = float(np.interp(float(width), widths, s_table))
        else:
            span = self.width_open - self.width_closed
            s = (float(width) - self.width_closed) / span if span > 0 else 1.0
            s = min(1.0, max(0.0, s))
        return tuple(c + s * (o - c) for o, c in zip(self.open, self.closed, strict=True))

    def width_at(self, values: Sequence[float]) -> float:
        """The pad distance (m) at gripper joint values ``values`` (m or rad; the first joint
        decides for a linkage or a ``width_table``)."""
        if not (self.linkage or self.given_widths):
            span = self.open[0] - self.closed[0]
            s = (float(values[0]) - self.closed[0]) / span if span else 1.0
            return self.width_closed + s * (self.width_open - self.width_closed)
        s_table, widths = self._given_blends() if self.given_widths else self.width_table
        span = self.open[0] - self.closed[0]
        s = (float(values[0]) - self.closed[0]) / span if span else 1.0
        order = np.argsort(s_table)
        return float(np.interp(s, s_table[order], widths[order]))

    def joint_efforts(self, force: float, values: Sequence[float]) -> tuple[float, ...]:
        """The effort of each gripper joint (N for a prismatic joint, N m for a revolute one)
        that squeezes with ``force`` (N per finger) at joint values ``values``: the force
        itself for parallel jaws; for a linkage or a ``width_table`` by the virtual work of the
        width, ``force * |d width / d q| / joints`` (its joints move both fingers)."""
        if not (self.linkage or self.given_widths):
            return tuple(float(force) for _ in self.joint_names)
        rate = self.width_rate(self.width_at(values))  # m of width per unit blend
        travel = np.maximum(np.abs(np.subtract(self.open, self.closed)), 1e-9)
        return tuple(float(force) * rate / float(t) / len(travel) for t in travel)

    def urdf_file(self) -> Path:
        """Path of the hand-only URDF, written once per content into the temp folder."""
        return _write_urdf(self.urdf_text, self.geometry_hash)


@functools.lru_cache(maxsize=16)
def _write_urdf(text: str, digest: str) -> Path:
    folder = Path(tempfile.gettempdir()) / f"tamp-grasping-{os.getuid()}"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"gripper-{digest[:16]}.urdf"
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text(text, encoding="utf-8")
        partial.replace(path)  # atomic: concurrent workers never see half a file
    return path


def _gripper_from_config(config: RobotConfig, end_effector: str) -> GripperModel:
    if end_effector not in config.end_effectors:
        known = ", ".join(config.end_effectors) or "none"
        raise InputError(
            f"{config.source}: robot {config.name!r} has no end effector {end_effector!r}; "
            f"end effectors: {known}"
        )
    ee = config.end_effectors[end_effector]
    tree = extract_gripper(config.urdf, config.package_dirs, ee.parent_link, ee.links)
    joints = {j.name: j for j in tree.joints}
    for name in ee.gripper_joints:
        if name not in joints:
            raise InputError(
                f"{config.source}: gripper joint {name!r} of end effector {end_effector!r} is not "
                f"below link {ee.parent_link!r} in {config.urdf}"
            )
        if joints[name].kind not in ("prismatic", "revolute", "continuous"):
            raise InputError(
                f"{config.source}: gripper joint {name!r} is {joints[name].kind}; grasp synthesis "
                "needs prismatic or revolute gripper joints"
            )
    # The joints that follow a gripper joint (URDF <mimic>) move fingers too.
    mimic_joints = tuple(
        (j.name, *j.mimic)
        for j in tree.joints
        if j.mimic is not None and j.name not in ee.gripper_joints
    )
    driven = (*ee.gripper_joints, *(m[0] for m in mimic_joints))

    X_HG = pose_from_xyz_rpy(ee.tool_frame.xyz, ee.tool_frame.rpy)
    approach = np.asarray(ee.approach_axis, dtype=float)
    closing = np.asarray(ee.closing_axis, dtype=float)
    if abs(float(approach @ closing)) > 1e-6:
        raise InputError(
            f"{config.source}: end effector {end_effector!r}: approach_axis and closing_axis must "
            "be perpendicular"
        )

    # Which links are fingers, and to which side they open: from the link frames alone.
    q_open = dict(zip(ee.gripper_joints, ee.open, strict=True))
    q_closed = dict(zip(ee.gripper_joints, ee.closed, strict=True))
    poses_open, poses_closed = tree.link_poses(q_open), tree.link_poses(q_closed)
    closing_H = X_HG[:3, :3] @ closing
    fingers: dict[str, int] = {}
    for name in driven:
        for link in tree.descendants(name):
            shift = float((poses_open[link][:3, 3] - poses_closed[link][:3, 3]) @ closing_H)
            if abs(shift) > 1e-9 and tree.links.get(link):
                fingers[link] = 1 if shift > 0 else -1
    if not any(side > 0 for side in fingers.values()) or not any(
        side < 0 for side in fingers.values()
    ):
        raise InputError(
            f"{config.source}: end effector {end_effector!r}: its gripper joints must move fingers "
            "to both sides of the closing axis (a two-finger gripper)"
        )

    # The end-effector config and the geometry define the gripper: hash both.
    described: dict = {
        "tool_frame": [ee.tool_frame.xyz, ee.tool_frame.rpy],
        "joints": ee.gripper_joints,
        "open": ee.open,
        "closed": ee.closed,
        "approach": ee.approach_axis,
        "closing": ee.closing_axis,
        "force": ee.max_grasp_force,
    }
    # (each only when given, so that the keys of the grippers without stay as they were)
    if mimic_joints:
        described["mimic"] = mimic_joints
    if ee.finger_contact:
        described["finger_contact"] = ee.finger_contact
    if ee.width_table:
        described["width_table"] = ee.width_table
    config_text = json.dumps(described, sort_keys=True)
    digest = hashlib.sha256((tree.geometry_hash + config_text).encode()).hexdigest()
    return GripperModel(
        name=f"{config.name}/{end_effector}",
        geometry_hash=digest,
        urdf_text=tree.urdf_text,
        base_link=tree.root,
        tool_frame=ee.tool_frame.name,
        joint_names=ee.gripper_joints,
        open=ee.open,
        closed=ee.closed,
        X_HG=tuple(float(v) for v in X_HG.ravel()),
        approach_G=tuple(float(v) for v in approach),  # type: ignore[arg-type]
        closing_G=tuple(float(v) for v in closing),  # type: ignore[arg-type]
        max_force=float(ee.max_grasp_force),
        finger_friction=float(min(tree.friction[link] for link in fingers)),
        fingers=tuple(fingers.items()),
        tree=tree,
        joint_kinds=tuple(joints[name].kind for name in ee.gripper_joints),
        mimic_joints=mimic_joints,
        finger_contact=tuple(sorted(ee.finger_contact.items())),
        given_widths=ee.width_table,
    )


def _triad_points(gripper: GripperModel, q: dict[str, float]) -> dict[str, np.ndarray]:
    """Hull points of every link at gripper joint values ``q``, in triad coordinates
    (approach, closing, lateral) of G."""
    tree = gripper.tree
    X_GH = np.linalg.inv(gripper.pose_HG)
    triad = gripper.R_G_triad
    poses = tree.link_poses(q)
    out = {}
    for link in tree.links:
        X_GL = X_GH @ poses[link]
        pts = gripper.link_points[link]
        out[link] = (pts @ X_GL[:3, :3].T + X_GL[:3, 3]) @ triad
    return out


def _pad_width(gripper: GripperModel, pts: dict[str, np.ndarray]) -> float:
    """Distance (m) between the innermost points of the fingers on either side."""
    inner_plus = min(float(pts[link][:, 1].min()) for link, side in gripper.fingers if side > 0)
    inner_minus = max(float(pts[link][:, 1].max()) for link, side in gripper.fingers if side < 0)
    return inner_plus - inner_minus


def _width_at(gripper: GripperModel, q: dict[str, float]) -> float:
    """The pad distance (m) at gripper joint values ``q``."""
    return _pad_width(gripper, _triad_points(gripper, q))


def _measure(gripper: GripperModel) -> GripperGeometry:
    """Measure the fingers and palm from the collision geometry pybullet uses (hulls)."""
    tree = gripper.tree
    open_pts = _triad_points(gripper, dict(zip(gripper.joint_names, gripper.open, strict=True)))
    closed_pts = _triad_points(gripper, dict(zip(gripper.joint_names, gripper.closed, strict=True)))
    plus = [link for link, side in gripper.fingers if side > 0]
    minus = [link for link, side in gripper.fingers if side < 0]
    width = functools.partial(_pad_width, gripper)

    pad_points = []
    thickness = []
    for link in plus:
        pts = open_pts[link]
        inner = pts[:, 1].min()
        pad_points.append(pts[pts[:, 1] < inner + _PAD_TOLERANCE])
        thickness.append(float(pts[:, 1].max() - inner))
    for link in minus:
        pts = open_pts[link]
        inner = pts[:, 1].max()
        pad_points.append(pts[pts[:, 1] > inner - _PAD_TOLERANCE])
        thickness.append(float(inner - pts[:, 1].min()))
    pads = np.vstack(pad_points)
    finger_links = {link for link, _ in gripper.fingers}
    fingers = np.vstack([open_pts[link] for link in finger_links])
    # The palm: every other link (a linkage's knuckles too), open.
    palm = np.vstack(
        [open_pts[link] for link in tree.links if link not in finger_links and len(open_pts[link])]
    )
    return GripperGeometry(
        width_open=width(open_pts),
        width_closed=width(closed_pts),
        pad_approach=(float(pads[:, 0].min()), float(pads[:, 0].max())),
        pad_lateral=float(min(-pads[:, 2].min(), pads[:, 2].max())),
        palm_approach=float(palm[:, 0].max()),
        finger_thickness=float(max(thickness)),
        finger_approach=(float(fingers[:, 0].min()), float(fingers[:, 0].max())),
        finger_lateral=float(np.abs(fingers[:, 2]).max()),
        palm_box=(
            *(float(v) for v in palm.min(axis=0)),
            *(float(v) for v in palm.max(axis=0)),
        ),  # type: ignore[arg-type]
    )


@functools.lru_cache(maxsize=8)
def _cached_gripper(config_path: str, end_effector: str) -> GripperModel:
    return _gripper_from_config(load_robot_config(config_path), end_effector)


def load_gripper(
    robot: str | Path | RobotConfig = "panda", end_effector: str = "hand"
) -> GripperModel:
    """The gripper of a robot config (a built-in name such as ``"panda"``, a config file, or a
    loaded :class:`~tamp.core.robot_config.RobotConfig`) and one of its end effectors.

    Raises InputError naming the config when the end effector is unknown, its joints are not
    prismatic fingers below its parent link, or a mesh is missing.
    """
    if isinstance(robot, RobotConfig):
        return _gripper_from_config(robot, end_effector)
    return _cached_gripper(str(robot), end_effector)
