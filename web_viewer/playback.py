"""What the viewer shows at time t: the pure model behind the playback controls.

A :class:`Timeline` plays one solution of a :class:`~tamp.solution_file.SolutionFile`: its segments
one after the other from t = 0 s, each trajectory for its duration, scene changes and single
states taking no time. :meth:`Timeline.frame_at` gives the :class:`Frame` shown at time ``t``:
the full joint vector and the scene.

Rules (docs/viewer.md):

- before a segment's trajectory reaches a joint, and for the joints a trajectory does not
  name, the joints keep the values of the segment's start state;
- a scene change at time ``t_k`` is in effect from ``t_k`` on (at ``t = t_k`` exactly, the
  new scene is shown), so an object attached at ``t_k`` follows its link from then on;
- a failure ends in the state where it failed: at its end (``t >= duration``; always, when
  it has no motion) the frame shows that state.

:func:`object_poses` gives every object's world pose for a frame (attached objects follow
their link); :class:`RobotPoser` computes link and visual-geometry poses by forward
kinematics (pinocchio). Nothing here talks to viser, so all of it is testable.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tamp.core.scene import Scene
from tamp.errors import InputError
from tamp.solution_file import Segment, SolutionFile, SolutionRecord

__all__ = ["Frame", "RobotPoser", "Timeline", "object_poses"]


@dataclass(frozen=True, eq=False)
class Frame:
    """What is shown at time ``t`` (s): the full joint vector ``q``, the index of the scene
    in the file's ``scenes`` and the scene itself, and the segment playing (None when the
    solution has no segments)."""

    t: float
    q: np.ndarray
    scene_index: int
    scene: Scene
    segment_index: int | None

    @property
    def segment_key(self) -> tuple[int | None, int]:
        """Changes exactly when the segment or the scene shown changes."""
        return (self.segment_index, self.scene_index)


class Timeline:
    """The playback of ``solution`` (a record or its index in ``file.solutions``)."""

    def __init__(self, file: SolutionFile, solution: SolutionRecord | int) -> None:
        if isinstance(solution, int):
            if not 0 <= solution < len(file.solutions):
                raise InputError(
                    f"solution index {solution} out of range: the file has "
                    f"{len(file.solutions)} solution(s)"
                )
            solution = file.solutions[solution]
        self.file = file
        self.solution = solution
        self.segments: tuple[Segment, ...] = solution.segments
        self.starts = solution.start_times()
        self.duration = solution.duration
        index = {name: i for i, name in enumerate(file.robot.joint_names)}
        q = np.array(file.initial_q, dtype=float)
        scene = 0
        self._before: list[tuple[np.ndarray, int]] = []
        self._after: list[tuple[np.ndarray, int]] = []
        self._columns: list[np.ndarray | None] = []
        for seg in self.segments:
            if seg.start is not None:
                q, scene = file.states[seg.start].q.copy(), file.states[seg.start].scene
            self._before.append((q, scene))
            if seg.trajectory is not None:
                cols = np.array([index[n] for n in seg.trajectory.joint_names], dtype=np.intp)
                self._columns.append(cols)
                q = q.copy()
                q[cols] = seg.trajectory.last()
            else:
                self._columns.append(None)
                if seg.end is not None:
                    q, scene = file.states[seg.end].q.copy(), file.states[seg.end].scene
            self._after.append((q, scene))
        self._end = (q, scene)
        if solution.failed and solution.failed_state is not None:
            st = file.states[solution.failed_state]
            self._end = (st.q.copy(), st.scene)
        self._failed_end = solution.failed and solution.failed_state is not None

    def clamp(self, t: float) -> float:
        """``t`` limited to [0, duration]."""
        return float(min(max(float(t), 0.0), self.duration))

    def segment_index_at(self, t: float) -> int | None:
        """Index of the segment playing at ``t``: the last one that starts at or before it."""
        if not self.segments:
            return None
        k = int(np.searchsorted(self.starts, self.clamp(t), side="right")) - 1
        return max(k, 0)

    def frame_at(self, t: float) -> Frame:
        """The :class:`Frame` shown at time ``t`` (s; clamped to [0, duration])."""
        t = self.clamp(t)
        k = self.segment_index_at(t)
        if k is None or (self._failed_end and t >= self.duration):
            q, scene = self._end
        else:
            seg = self.segments[k]
            cols = self._columns[k]
            if seg.trajectory is not None and cols is not None:
                q, scene = self._before[k]
                q = q.copy()
                q[cols] = seg.trajectory.position(t - float(self.starts[k]))
            else:
                q, scene = self._after[k]
        q = np.array(q, dtype=float)
        q.setflags(write=False)
        return Frame(t, q, scene, self.file.scenes[scene], k)

    def scene_changes(self) -> list[tuple[float, Segment]]:
        """The scene changes and when they happen (s)."""
        return [
            (float(t), s)
            for t, s in zip(self.starts, self.segments, strict=True)
            if s.kind == "scene_change"
        ]


class RobotPoser:
    """Forward kinematics for the viewer: world poses of pinocchio joints, frames and visual
    geometries at a joint vector ``q``. Thread-safe (one scratch ``Data``, locked)."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.model = robot.model
        self._data = self.model.createData()
        self._lock = threading.Lock()

    def joint_poses(self, q: np.ndarray) -> np.ndarray:
        """``X_WJ`` of every pinocchio joint (index 0 is the world), shape (njoints, 4, 4)."""
        import pinocchio as pin

        q = self.robot.check_q(q)
        with self._lock:
            pin.forwardKinematics(self.model, self._data, q)
            return np.array([M.homogeneous for M in self._data.oMi])

    def frame_pose(self, q: np.ndarray, frame: str) -> np.ndarray:
        """``X_WF`` of the link or frame ``frame`` (4x4, metres)."""
        import pinocchio as pin

        q = self.robot.check_q(q)
        fid = self.robot.frame_id(frame)
        with self._lock:
            pin.forwardKinematics(self.model, self._data, q)
            return np.array(pin.updateFramePlacement(self.model, self._data, fid).homogeneous)

    def visual_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """``X_WG`` of every visual geometry, by geometry name (``X_WJ(parent) @ placement``)."""
        X_WJ = self.joint_poses(q)
        return {
            g.name: X_WJ[g.parentJoint] @ g.placement.homogeneous
            for g in self.robot.visual_model.geometryObjects
        }


def object_poses(poser: RobotPoser, q: np.ndarray, scene: Scene) -> Mapping[str, np.ndarray]:
    """World pose ``X_WO`` of every object of ``scene`` at joint vector ``q``: a world object
    where it is, an attached object at ``X_WL(q) @ X_LO`` (it moves with its link)."""
    poses: dict[str, np.ndarray] = {o.name: np.array(o.X_WO) for o in scene}
    links: dict[str, np.ndarray] = {}
    for name, a in scene.attached.items():
        if a.link not in links:
            links[a.link] = poser.frame_pose(q, a.link)
        poses[name] = links[a.link] @ a.X_LO
    return poses
