"""Cut a gripper out of a robot URDF: the subtree below the end effector's parent link.

The result is a small URDF (collision, inertial and contact elements only; no visuals, no
``<mimic>``, absolute mesh paths) that pybullet loads as a free-floating hand, plus the parsed
kinematic tree so that the finger geometry can be measured without a simulator. The tree keeps
what the ``<mimic>`` elements said (pybullet ignores them; the trials couple those joints with
gear constraints), and :meth:`GripperTree.link_poses` applies it.

Frames: every link frame L is the URDF link frame; a joint's origin is ``X_PJ`` (child joint
frame in the parent link frame); a collision element's origin is ``X_LC``. Units: metres.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tamp.core.transforms import pose_from_xyz_rpy, rotation_about
from tamp.errors import InputError

__all__ = ["CollisionGeometry", "GripperTree", "UrdfJoint", "extract_gripper"]


@dataclass(frozen=True)
class CollisionGeometry:
    """One collision element of a link: ``kind`` is ``mesh``, ``box``, ``cylinder`` or
    ``sphere``; ``X_LC`` its pose in the link frame; ``params`` the sizes (m) or the mesh scale;
    ``mesh`` the absolute mesh path for meshes."""

    kind: str
    X_LC: np.ndarray
    params: tuple[float, ...]
    mesh: str = ""


@dataclass(frozen=True)
class UrdfJoint:
    """A joint of the gripper tree: ``kind`` is ``fixed``, ``prismatic`` or ``revolute``;
    ``X_PJ`` the joint origin in the parent link frame; ``axis`` in the joint frame;
    ``mimic`` ``(joint, multiplier, offset)`` when the URDF makes it follow another joint."""

    name: str
    kind: str
    parent: str
    child: str
    X_PJ: np.ndarray
    axis: np.ndarray
    mimic: tuple[str, float, float] | None = None


@dataclass(frozen=True)
class GripperTree:
    """The gripper cut out of a URDF: the root link, links with their collision geometry, the
    joints, the lateral friction of each link's ``<contact>`` element (pybullet's default 0.5
    where absent), the standalone URDF text, and a hash of its geometry that does not depend on
    where the files are installed."""

    root: str
    links: dict[str, tuple[CollisionGeometry, ...]]
    joints: tuple[UrdfJoint, ...]
    friction: dict[str, float]
    urdf_text: str
    geometry_hash: str

    def mimic_values(self, q: dict[str, float]) -> dict[str, float]:
        """``q`` with every mimic joint that ``q`` leaves out set from the joint it follows
        (chains followed; a joint not in ``q`` and mimicking nothing is zero)."""
        values = dict(q)
        mimics = {j.name: j.mimic for j in self.joints if j.mimic is not None}
        for _ in range(len(mimics)):  # a chain of n mimic joints settles in n rounds
            for name, (leader, multiplier, offset) in mimics.items():
                if name not in q:
                    values[name] = multiplier * float(values.get(leader, 0.0)) + offset
        return values

    def link_poses(self, q: dict[str, float]) -> dict[str, np.ndarray]:
        """``X_RL`` of every link in the root link frame R, at joint values ``q`` (m or rad;
        mimic joints not in ``q`` follow their joints, other joints not in ``q`` are at
        zero)."""
        q = self.mimic_values(q)
        poses = {self.root: np.eye(4)}
        pending = list(self.joints)
        while pending:
            progressed = False
            for joint in list(pending):
                if joint.parent not in poses:
                    continue
                value = float(q.get(joint.name, 0.0))
                motion = np.eye(4)
                if joint.kind == "prismatic":
                    motion[:3, 3] = joint.axis * value
                elif joint.kind in ("revolute", "continuous"):
                    motion[:3, :3] = rotation_about(joint.axis.tolist(), value)
                poses[joint.child] = poses[joint.parent] @ joint.X_PJ @ motion
                pending.remove(joint)
                progressed = True
            if not progressed:  # cannot happen for a tree cut by extract_gripper
                break
        return poses

    def descendants(self, joint_name: str) -> set[str]:
        """Links moved by a joint: its child and everything below it."""
        start = next(j.child for j in self.joints if j.name == joint_name)
        found = {start}
        changed = True
        while changed:
            changed = False
            for joint in self.joints:
                if joint.parent in found and joint.child not in found:
                    found.add(joint.child)
                    changed = True
        return found


def _origin(element: ET.Element | None) -> np.ndarray:
    if element is None:
        return np.eye(4)
    xyz = [float(v) for v in element.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
    return pose_from_xyz_rpy(xyz, rpy)


def _resolve_mesh(filename: str, urdf: Path, package_dirs: tuple[Path, ...]) -> Path:
    """Absolute path of a URDF mesh reference (``package://...``, ``file://...`` or relative)."""
    candidates: list[Path] = []
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        parts = Path(rest).parts
        for folder in (*package_dirs, urdf.parent):
            candidates.append(folder / rest)
            if len(parts) > 1:  # package://PKG/rel with PKG the folder itself
                candidates.append(folder / Path(*parts[1:]))
                candidates.append(folder.parent / rest)
    elif filename.startswith("file://"):
        candidates.append(Path(filename[len("file://") :]))
    else:
        path = Path(filename)
        candidates.append(path if path.is_absolute() else urdf.parent / path)
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve()
    raise InputError(
        f"{urdf}: mesh {filename!r} not found (looked in {', '.join(map(str, candidates))})"
    )


def _read_collisions(
    link: ET.Element, urdf: Path, package_dirs: tuple[Path, ...]
) -> tuple[CollisionGeometry, ...]:
    found = []
    for collision in link.findall("collision"):
        geometry = collision.find("geometry")
        if geometry is None or len(geometry) == 0:
            continue
        shape = geometry[0]
        X_LC = _origin(collision.find("origin"))
        if shape.tag == "mesh":
            path = _resolve_mesh(shape.get("filename", ""), urdf, package_dirs)
            scale = tuple(float(v) for v in shape.get("scale", "1 1 1").split())
            found.append(CollisionGeometry("mesh", X_LC, scale, str(path)))
            shape.set("filename", str(path))
        elif shape.tag == "box":
            size = tuple(float(v) for v in shape.get("size", "0 0 0").split())
            found.append(CollisionGeometry("box", X_LC, size))
        elif shape.tag == "cylinder":
            params = (float(shape.get("radius", 0)), float(shape.get("length", 0)))
            found.append(CollisionGeometry("cylinder", X_LC, params))
        elif shape.tag == "sphere":
            found.append(CollisionGeometry("sphere", X_LC, (float(shape.get("radius", 0)),)))
    return tuple(found)


def _file_digest(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def extract_gripper(
    urdf: Path,
    package_dirs: tuple[Path, ...],
    root: str,
    links: tuple[str, ...] = (),
) -> GripperTree:
    """Cut the subtree below ``root`` out of ``urdf``.

    ``links`` restricts the subtree to those links (the end effector's links in the robot
    config); empty means every descendant of ``root``. Raises InputError naming the file when
    the URDF does not parse, the root link is missing, or a mesh file is not found.
    """
    try:
        tree = ET.parse(urdf)
    except (OSError, ET.ParseError) as error:
        raise InputError(f"{urdf}: cannot read the URDF: {error}") from None
    robot = tree.getroot()
    link_elements = {link.get("name", ""): link for link in robot.findall("link")}
    if root not in link_elements:
        raise InputError(f"{urdf}: no link named {root!r} (the end effector's parent link)")
    joint_elements = robot.findall("joint")

    keep = {root}
    changed = True
    while changed:
        changed = False
        for joint in joint_elements:
            parent = joint.find("parent")
            child = joint.find("child")
            if parent is None or child is None:
                continue
            p, c = parent.get("link", ""), child.get("link", "")
            if p in keep and c not in keep and (not links or c in links):
                keep.add(c)
                changed = True

    out = ET.Element("robot", {"name": f"{robot.get('name', 'robot')}_{root}_gripper"})
    collisions: dict[str, tuple[CollisionGeometry, ...]] = {}
    friction: dict[str, float] = {}
    for name in sorted(keep, key=lambda n: list(link_elements).index(n)):
        link = ET.fromstring(ET.tostring(link_elements[name]))
        for visual in link.findall("visual"):
            link.remove(visual)
        for collision in link.findall("collision"):  # materials are visual-only
            for material in collision.findall("material"):
                collision.remove(material)
        collisions[name] = _read_collisions(link, urdf, package_dirs)
        lateral = link.find("contact/lateral_friction")
        friction[name] = float(lateral.get("value", 0.5)) if lateral is not None else 0.5
        out.append(link)

    joints: list[UrdfJoint] = []
    for element in joint_elements:
        parent = element.find("parent")
        child = element.find("child")
        if parent is None or child is None:
            continue
        if parent.get("link") in keep and child.get("link") in keep:
            joint = ET.fromstring(ET.tostring(element))
            follows = None
            for mimic in joint.findall("mimic"):  # pybullet ignores it; the trial gears them
                try:
                    follows = (
                        mimic.get("joint", ""),
                        float(mimic.get("multiplier", "1")),
                        float(mimic.get("offset", "0")),
                    )
                except ValueError:
                    raise InputError(
                        f"{urdf}: joint {joint.get('name')!r}: <mimic> multiplier and offset "
                        "must be numbers"
                    ) from None
                joint.remove(mimic)
            axis_element = joint.find("axis")
            axis = np.array(
                [
                    float(v)
                    for v in (
                        axis_element.get("xyz", "1 0 0") if axis_element is not None else "1 0 0"
                    ).split()
                ]
            )
            joints.append(
                UrdfJoint(
                    name=joint.get("name", ""),
                    kind=joint.get("type", "fixed"),
                    parent=parent.get("link", ""),
                    child=child.get("link", ""),
                    X_PJ=_origin(joint.find("origin")),
                    axis=axis / max(float(np.linalg.norm(axis)), 1e-12),
                    mimic=follows,
                )
            )
            out.append(joint)

    ET.indent(out)
    urdf_text = ET.tostring(out, encoding="unicode")
    # The hash sees mesh contents, not mesh paths, so it is the same wherever pybullet lives.
    hashed = urdf_text
    for geometries in collisions.values():
        for geometry in geometries:
            if geometry.kind == "mesh":
                hashed = hashed.replace(geometry.mesh, _file_digest(geometry.mesh))
    return GripperTree(
        root=root,
        links=collisions,
        joints=tuple(joints),
        friction=friction,
        urdf_text=urdf_text,
        geometry_hash=hashlib.sha256(hashed.encode()).hexdigest(),
    )
