"""What the viewer draws over the scene: ghost robots, why a failure failed, shapes.

- :class:`GhostRobot`: a translucent copy of the robot (the convex hull of each visual part,
  which is also what the collision checker sees), posed at any joint vector; links can be
  painted in another colour. Used for a failure's failed state and for the solution compared
  with the one playing.
- :func:`failure_view` is the pure model of a failure's overlay (:class:`FailureView`): the
  ghost's joint vector (the failed state), the colliding pair read from the comment (robot
  links and scene objects, with label positions), the IK target frame, and for a Cartesian
  failure the achieved part of the straight line and the missing part.
- :class:`FailureOverlay` draws a :class:`FailureView` with viser: ghost, pair in red with
  names, target frame, achieved part green and missing part red.

Frames: every pose here is in the world frame W (metres); ``X_WF`` is frame F in W.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.core.transforms import pose_to_xyz_wxyz
from tamp.solution_file import SolutionFile, SolutionRecord
from web_viewer.inspector import colliding_pairs, failure_kind
from web_viewer.meshes import DETAIL, robot_visuals, shape_mesh
from web_viewer.playback import RobotPoser, Timeline, object_poses

__all__ = ["FailureOverlay", "FailureView", "GhostRobot", "add_shape", "failure_view"]

log = logging.getLogger(__name__)

RED = (230, 40, 40)
GREEN = (40, 180, 60)
#: the ghost of a failed state
FAILED_GHOST = (250, 150, 150)
#: the ghost of a compared solution
COMPARE_GHOST = (90, 140, 255)


def add_shape(
    scene: Any,
    node: str,
    obj: WorldObject,
    X_WO: np.ndarray,
    *,
    color: tuple[int, int, int],
    opacity: float | None = None,
    grow: float = 0.0,
) -> Any:
    """Add ``obj``'s shape at ``X_WO`` as a plain-coloured node (``grow``: metres added to
    every half extent, so a highlight shows around the object it covers)."""
    xyz, wxyz = pose_to_xyz_wxyz(X_WO)
    shape = obj.shape
    if isinstance(shape, Box):
        size = tuple(float(s) + 2.0 * grow for s in shape.size)
        return scene.add_box(
            node,
            color=color,
            dimensions=size,
            opacity=opacity,
            position=xyz,
            wxyz=wxyz,
            flat_shading=False,  # looks the same on a box; shares the other shapes' shader
        )
    if isinstance(shape, Cylinder):
        return scene.add_cylinder(
            node,
            radius=shape.radius + grow,
            height=shape.length + 2.0 * grow,
            color=color,
            opacity=opacity,
            position=xyz,
            wxyz=wxyz,
        )
    if isinstance(shape, Sphere):
        return scene.add_icosphere(
            node, radius=shape.radius + grow, color=color, opacity=opacity, position=xyz, wxyz=wxyz
        )
    assert isinstance(shape, Mesh)
    mesh = shape_mesh(shape)
    return scene.add_mesh_simple(
        node,
        np.asarray(mesh.vertices, dtype=np.float32),
        np.asarray(mesh.faces, dtype=np.uint32),
        color=color,
        opacity=opacity,
        position=xyz,
        wxyz=wxyz,
    )


class GhostRobot:
    """A translucent copy of ``robot`` under the scene node ``root``, hidden until
    :meth:`show`. Each visual part is drawn as its convex hull (light to send, and the shape
    the collision checker uses), made from the visual meshes at ``detail`` (see
    :func:`web_viewer.meshes.robot_visuals`)."""

    def __init__(
        self,
        server: Any,
        robot: Any,
        poser: RobotPoser,
        root: str,
        *,
        color: tuple[int, int, int],
        opacity: float = 0.35,
        detail: float = DETAIL,
    ) -> None:
        self.server = server
        self.robot = robot
        self.poser = poser
        self.root = root
        self.color = color
        self.opacity = opacity
        scene = server.scene
        self._frame = scene.add_frame(root, show_axes=False, visible=False)
        self._joints: dict[int, Any] = {}
        self._parts: list[tuple[str, Any]] = []  # (link name, mesh handle)
        geometry = {g.name: g for g in robot.visual_model.geometryObjects}
        for k, part in enumerate(robot_visuals(robot, detail=detail)):
            j = part.parent_joint
            if j not in self._joints:
                self._joints[j] = scene.add_frame(f"{root}/joint{j}", show_axes=False)
            g = geometry.get(part.name)
            link = robot.model.frames[g.parentFrame].name if g is not None else part.name
            hull = part.mesh.convex_hull
            xyz, wxyz = pose_to_xyz_wxyz(part.X_JG)
            handle = scene.add_mesh_simple(
                f"{root}/joint{j}/part{k}",
                np.asarray(hull.vertices, dtype=np.float32),
                np.asarray(hull.faces, dtype=np.uint32),
                color=color,
                opacity=opacity,
                position=xyz,
                wxyz=wxyz,
                cast_shadow=False,
                receive_shadow=False,
            )
            self._parts.append((link, handle))
        self._painted: dict[str, tuple[int, int, int]] = {}

    @property
    def links(self) -> set[str]:
        """The names of the links the ghost draws."""
        return {link for link, _ in self._parts}

    @property
    def visible(self) -> bool:
        return bool(self._frame.visible)

    def show(self, q: np.ndarray, paint: Mapping[str, tuple[int, int, int]] | None = None) -> None:
        """Pose the ghost at ``q`` and show it; links in ``paint`` get that colour (opaque
        enough to read), all others the ghost's own."""
        X_WJ = self.poser.joint_poses(q)
        for j, handle in self._joints.items():
            xyz, wxyz = pose_to_xyz_wxyz(X_WJ[j])
            handle.position = xyz
            handle.wxyz = wxyz
        paint = dict(paint or {})
        if paint != self._painted:
            for link, handle in self._parts:
                colour = paint.get(link)
                handle.color = self.color if colour is None else colour
                handle.opacity = self.opacity if colour is None else 0.85
            self._painted = paint
        self._frame.visible = True

    def hide(self) -> None:
        self._frame.visible = False

    def remove(self) -> None:
        self._frame.remove()


@dataclass(frozen=True, eq=False)
class FailureView:
    """What a failure's overlay shows (world frame, m): the ghost at ``q`` (the failed
    state, or for an IK failure a colliding IK solution at the target; None when the failure
    has neither) in ``scene``; the colliding ``pairs`` named in the
    comment, split into robot ``links`` and scene ``objects`` (name -> object and its pose);
    a label per named thing (text, position); the IK ``targets`` (4x4 poses); for a
    Cartesian failure the ``achieved`` path of the moving frame (K, 3) and the ``missing``
    part (2, 3) to where the straight line should have ended."""

    kind: str
    q: np.ndarray | None
    scene: Scene | None
    pairs: tuple[tuple[str, str], ...] = ()
    links: frozenset[str] = frozenset()
    objects: Mapping[str, tuple[WorldObject, np.ndarray]] = field(default_factory=dict)
    labels: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    targets: tuple[np.ndarray, ...] = ()
    achieved: np.ndarray | None = None
    missing: np.ndarray | None = None
    #: for an IK failure: ``q`` is an IK solution at the target (found without a collision
    #: check: one that collides), not the failed state
    ik_solution: bool = False


def _markers(record: SolutionRecord) -> list[Any]:
    """The markers of ``record`` and its segments, each once (a solution that is its own
    only segment carries the same markers twice)."""
    own = [] if any(s.solution == record.id for s in record.segments) else list(record.markers)
    return [*own, *(m for s in record.segments for m in s.markers)]


def _tool_frame(robot: Any) -> str | None:
    for ee in getattr(robot, "end_effectors", {}).values():
        return ee.tool_frame.name
    return None


def failure_view(
    file: SolutionFile, record: SolutionRecord, robot: Any, poser: RobotPoser
) -> FailureView:
    """The overlay of failure ``record`` (see :class:`FailureView`)."""
    kind = failure_kind(file, record)
    q = scene = None
    if record.failed_state is not None:
        st = file.states[record.failed_state]
        q, scene = np.array(st.q), file.scenes[st.scene]
    pairs = tuple(colliding_pairs(record.comment))
    robot_links = {f.name for f in robot.model.frames}
    links: set[str] = set()
    objects: dict[str, tuple[WorldObject, np.ndarray]] = {}
    labels: list[tuple[str, tuple[float, float, float]]] = []
    poses = object_poses(poser, q, scene) if q is not None and scene is not None else {}
    for name in dict.fromkeys(n for pair in pairs for n in pair):
        if name in robot_links:
            links.add(name)
            if q is not None and kind != "ik":
                p = poser.frame_pose(q, name)[:3, 3]
                labels.append((name, (float(p[0]), float(p[1]), float(p[2]) + 0.04)))
        elif scene is not None and name in poses:
            obj = scene.object(name) if name not in scene.attached else scene.attached[name].source
            X = poses[name]
            objects[name] = (obj, X)
            top = float(X[2, 3]) + 0.5 * _height(obj) + 0.03
            labels.append((name, (float(X[0, 3]), float(X[1, 3]), top)))
    targets = tuple(
        np.asarray(m.data["X_WF"], dtype=float)
        for m in _markers(record)
        if kind == "ik" and m.kind == "frame" and "X_WF" in m.data
    )
    if kind == "ik":
        for X in targets:
            p = X[:3, 3]
            what = ", ".join(f"{a} - {b}" for a, b in pairs) if pairs else "unreachable"
            labels.append((f"IK target: {what}", (float(p[0]), float(p[1]), float(p[2]) + 0.05)))
    ik_solution = False
    if kind == "ik" and pairs and targets and q is not None:
        q_ik = _colliding_configuration(file, record, robot, targets[0], q)
        if q_ik is not None:  # show where the IK solutions collide, the pair's links red
            q, ik_solution = q_ik, True
            for link in sorted(links):
                p = poser.frame_pose(q, link)[:3, 3]
                labels.insert(0, (link, (float(p[0]), float(p[1]), float(p[2]) + 0.04)))
    achieved = missing = None
    if kind == "cartesian":
        achieved, missing = _cartesian_parts(file, record, robot, poser)
    return FailureView(
        kind=kind,
        q=q,
        scene=scene,
        pairs=pairs,
        links=frozenset(links),
        objects=objects,
        labels=tuple(labels),
        targets=targets,
        achieved=achieved,
        missing=missing,
        ik_solution=ik_solution,
    )


def _property(st: Any, name: str) -> Any:
    entry = st.properties.get(name)
    return entry.get("value") if isinstance(entry, Mapping) else entry


def _colliding_configuration(
    file: SolutionFile, record: SolutionRecord, robot: Any, X_WF: np.ndarray, q_seed: np.ndarray
) -> np.ndarray | None:
    """A joint vector that puts the IK frame of the failing stage at its target ``X_WF``,
    found without a collision check (so it is one of the colliding solutions the comment
    names), from ``q_seed`` with a fixed seed; None when the viewer cannot find one (the
    stage's IK frame is an attached object, the group is unknown, IK finds nothing)."""
    from tamp.core.kinematics import solve_ik
    from tamp.errors import InputError

    st = file.stages[record.stage]
    frame = _property(st, "ik_frame")
    names = {f.name for f in robot.model.frames}
    if not isinstance(frame, str) or frame not in names:
        frame = _tool_frame(robot)
    group = _property(st, "group")
    if not isinstance(group, str) or group not in robot.groups:
        group = "arm" if "arm" in robot.groups else next(iter(robot.groups), None)
    if frame is None or group is None:
        return None
    try:
        ik = solve_ik(robot, frame, X_WF, group=group, q_seed=q_seed, rng=0, max_attempts=20)
    except InputError as error:
        log.debug("no colliding IK configuration shown for %s: %s", st.path, error)
        return None
    return np.array(ik.solutions[0].q) if ik.solutions else None


def _height(obj: WorldObject) -> float:
    shape = obj.shape
    if isinstance(shape, Box):
        return float(shape.size[2])
    if isinstance(shape, Cylinder):
        return float(shape.length)
    if isinstance(shape, Sphere):
        return 2.0 * float(shape.radius)
    return 2.0 * float(shape.bounding_radius())


def _cartesian_parts(
    file: SolutionFile, record: SolutionRecord, robot: Any, poser: RobotPoser
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The achieved part of a straight-line motion (the tool frame's path over the failure's
    trajectory, carried to the arrow's start) and the missing part (from where it stopped to
    the arrow's end). None, None without an arrow marker."""
    arrow = next((m for m in _markers(record) if m.kind == "arrow" and "start" in m.data), None)
    if arrow is None:
        return None, None
    start = np.asarray(arrow.data["start"], dtype=float)
    end = np.asarray(arrow.data["end"], dtype=float)
    tool = _tool_frame(robot)
    path = [start]
    traj = next((s for s in record.segments if s.trajectory is not None), None)
    if tool is not None and traj is not None and len(traj.trajectory.times) > 1:
        timeline = Timeline(file, record)
        k = record.segments.index(traj)
        t0 = float(timeline.starts[k])
        times = (
            t0 + np.asarray(traj.trajectory.times, dtype=float) - float(traj.trajectory.times[0])
        )
        p = np.array([poser.frame_pose(timeline.frame_at(t).q, tool)[:3, 3] for t in times])
        path = list(start + (p - p[0]))
    achieved = np.array(path)
    missing = np.array([achieved[-1], end])
    return achieved, missing


class FailureOverlay:
    """Draws a :class:`FailureView` under the scene node ``/failure``; :meth:`clear` removes
    all of it (the ghost is kept, hidden, for the next failure)."""

    def __init__(
        self, server: Any, robot: Any, poser: RobotPoser, *, detail: float = DETAIL
    ) -> None:
        self.server = server
        self.robot = robot
        self.poser = poser
        self.detail = detail
        self._ghost: GhostRobot | None = None
        self._handles: list[Any] = []
        self.view: FailureView | None = None

    @property
    def ghost(self) -> GhostRobot:
        if self._ghost is None:
            self._ghost = GhostRobot(
                self.server,
                self.robot,
                self.poser,
                "/failure_ghost",
                color=FAILED_GHOST,
                detail=self.detail,
            )
        return self._ghost

    def clear(self) -> None:
        for handle in self._handles:
            handle.remove()
        self._handles = []
        if self._ghost is not None:
            self._ghost.hide()
        self.view = None

    def show(self, view: FailureView) -> None:
        """Draw ``view``: the ghost at the failed state (robot links of the pair in red),
        the pair's objects in red, a label per name, the IK targets, the Cartesian parts."""
        self.clear()
        self.view = view
        scene = self.server.scene
        if view.q is not None:
            paint = (
                {}
                if view.kind == "ik" and not view.ik_solution
                else {link: RED for link in view.links}
            )
            self.ghost.show(view.q, paint)
        for i, (obj, X) in enumerate(view.objects.values()):
            self._handles.append(
                add_shape(scene, f"/failure/object{i}", obj, X, color=RED, opacity=0.8, grow=0.004)
            )
        for i, (text, xyz) in enumerate(view.labels):
            self._handles.append(scene.add_label(f"/failure/label{i}", text, position=xyz))
        for i, X in enumerate(view.targets):
            xyz, wxyz = pose_to_xyz_wxyz(X)
            self._handles.append(
                scene.add_frame(
                    f"/failure/target{i}",
                    axes_length=0.1,
                    axes_radius=0.006,
                    position=xyz,
                    wxyz=wxyz,
                )
            )
        if view.achieved is not None and len(view.achieved) > 1:
            self._handles.append(_polyline(scene, "/failure/achieved", view.achieved, GREEN))
        if view.missing is not None and np.linalg.norm(view.missing[1] - view.missing[0]) > 1e-4:
            self._handles.append(_polyline(scene, "/failure/missing", view.missing, RED))


def _polyline(
    scene: Any, node: str, points: Iterable[np.ndarray], colour: tuple[int, int, int]
) -> Any:
    p = np.asarray(list(points), dtype=np.float32)
    segments = np.stack([p[:-1], p[1:]], axis=1)  # (K-1, 2, 3)
    return scene.add_line_segments(node, segments, colors=colour, thickness=0.008)
