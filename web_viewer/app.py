"""The viser application: a solution file in the browser, as an inspector.

:class:`Viewer` serves one :class:`~tamp.solution_file.SolutionFile` on ``127.0.0.1``: the robot
(its visual meshes, posed by forward kinematics), the scene objects (attached ones follow
their link), the markers (each kind with a toggle), and a control panel with:

- the task; the solutions and failures (pick one to play; a failure shows its comment, ends
  in the state where it failed and is drawn in 3D: a ghost robot at the failed state, the
  colliding pair in red with its names, an IK failure's target frame, a Cartesian failure's
  achieved part green and missing part red, see :mod:`web_viewer.overlays`);
- playback (play/pause, time slider, speed, loop);
- the stage inspector: choose a stage, see its own solutions and failures (cost, comment;
  sortable) and play any of them (:mod:`web_viewer.inspector`); the stage playing is marked in
  the stage tree;
- the markers by kind; a compared solution drawn as a blue ghost with both costs and
  durations; for a solution with a physics replay, its verdict and the simulated object poses
  and liquid (instead of or beside the planned ones, :mod:`web_viewer.physics`);
- for a file planned by the task pipeline, the symbolic plan; the stage tree with counts;
- while a task plans (``tamp plan --view``), its progress and a Stop button
  (:mod:`web_viewer.live` calls :meth:`Viewer.update` with each new snapshot).

What is shown at time t comes from :mod:`web_viewer.playback`; this module only turns it into
viser calls.

Example (``tamp view`` does this)::

    with Viewer(read_solution_file("out.json"), port=8080) as viewer:
        print(viewer.url)
        viewer.select(0)
        viewer.play()
        ...  # until the user is done
"""

from __future__ import annotations

import html
import logging
import math
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.core.transforms import pose_to_xyz_wxyz
from tamp.solution_file import Marker, SolutionFile, SolutionRecord, StageRecord
from web_viewer.inspector import (
    MARKER_CATEGORIES,
    SORT_KEYS,
    StageEntry,
    compare_markdown,
    entries_markdown,
    marker_category,
    sort_entries,
    stage_entries,
    stage_label,
    stage_tree_markdown,
)
from web_viewer.markers import MarkerLayer
from web_viewer.meshes import (
    DETAIL,
    glb_bytes,
    grid_meshes,
    part_glb,
    robot_visuals,
    shape_mesh,
)
from web_viewer.overlays import COMPARE_GHOST, FailureOverlay, GhostRobot, add_shape, failure_view
from web_viewer.physics import PhysicsRecord, physics_of
from web_viewer.playback import Frame, RobotPoser, Timeline, object_poses

__all__ = ["PHYSICS_MODES", "Viewer", "solution_label"]

log = logging.getLogger(__name__)

#: playback refresh rate (frames per second)
FPS = 30.0
#: where the camera starts (world frame, m) and what it looks at
CAMERA_POSITION = (1.75, -1.35, 1.15)
CAMERA_LOOK_AT = (0.4, 0.05, 0.3)
#: the floor's grid: its size, cell and section (m), centre (W, m) and line colours (RGB)
GROUND_SIZE = 3.0
GROUND_CELL = 0.1
GROUND_SECTION = 0.5
GROUND_CENTRE = (0.3, 0.0, 0.0)
GROUND_COLORS = ((215, 215, 215), (160, 160, 160))
#: where the objects of a solution with a physics replay come from
PHYSICS_MODES = ("planned", "simulated", "both")
#: colour of the simulated objects drawn beside the planned ones, and of the liquid
SIM_GHOST = (255, 150, 40)
LIQUID = (40, 110, 255)
#: the first entry of the inspector's dropdowns: nothing chosen
NO_STAGE = "(choose a stage)"
NO_ENTRY = "(choose one to show it)"
NO_COMPARE = "(none)"
#: the buttons' labels: a symbol in the text, not a viser icon (the first icon a process uses
#: costs ~0.15 s of reading viser's icon archive, on the first start's clock)
PLAY_LABEL = "▶ Play"
PAUSE_LABEL = "⏸ Pause"
STOP_LABEL = "■ Stop planning"


def _rgb(rgba: Iterable[float]) -> tuple[int, int, int]:
    r, g, b = list(rgba)[:3]
    return (round(r * 255), round(g * 255), round(b * 255))


def _xyz_wxyz(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return pose_to_xyz_wxyz(X)


def solution_label(
    file: SolutionFile, index: int, physics: Mapping[int, PhysicsRecord] | None = None
) -> str:
    """The text of solution ``index`` in the solutions list: rank and cost (and the physics
    verdict when ``physics`` has one for it), or the failing stage and the start of its
    comment."""
    sol = file.solutions[index]
    if not sol.failed:
        rank = sum(1 for s in file.solutions[: index + 1] if not s.failed)
        text = f"#{rank}  cost {sol.cost:.3g}  ({sol.duration:.2f} s)  [id {sol.id}]"
        record = physics_of(sol, physics or {})
        if record is not None:
            text += "  sim ✓" if record.ok else "  sim ✗"
        return text
    stage = file.stages[sol.stage].name
    comment = sol.comment.splitlines()[0] if sol.comment else "failed"
    if len(comment) > 48:
        comment = comment[:45] + "..."
    return f"✗ {stage}: {comment}  [id {sol.id}]"


def _task_markdown(file: SolutionFile) -> str:
    t = file.task
    lines = [f"**{html.escape(t.name)}**"]
    if t.description:
        lines.append(html.escape(t.description))
    facts = [f"robot `{file.robot.name}`"]
    if t.stop_reason:
        facts.append(f"stopped: {t.stop_reason}")
    if t.elapsed is not None:
        facts.append(f"{t.elapsed:.2f} s")
    if t.seed is not None:
        facts.append(f"seed {t.seed}")
    lines.append(", ".join(facts))
    lines.append(f"{len(file.successes)} solution(s), {len(file.failures)} failure(s)")
    if file.omitted_failures:
        lines.append(f"({file.omitted_failures} more failures not recorded)")
    if t.explanation:
        lines.append(f"*{html.escape(t.explanation)}*")
    return "\n\n".join(lines)


def _seconds(s: float) -> str:
    """A duration ``s`` (in seconds) as text: milliseconds below one second."""
    return f"{s * 1000.0:.3g} ms" if s < 1.0 else f"{s:.2f} s"


def _code(text: object) -> str:
    """``text`` as a markdown code span (shown literally, so not HTML-escaped)."""
    return "`" + str(text).replace("`", "'") + "`"


def _stage_subtree(file: SolutionFile, path: str) -> list[StageRecord]:
    """The stage at ``path`` and all stages below it (pre-order); empty if there is none.
    ``a/b`` is not below ``a/bc``: a path matches whole names only."""
    return [st for st in file.stages if st.path == path or st.path.startswith(path + "/")]


def _plan_markdown(file: SolutionFile, pipeline: Mapping[str, Any]) -> str:
    """The symbolic plan of ``pipeline``: how it was found, then one numbered line per
    action with its stage's solved and failed counts and compute time, and the summed
    counts of the stage's subtree (the stage and every stage below it)."""
    symbolic = pipeline.get("symbolic") or {}
    plan = symbolic.get("plan") or []
    head = f"{len(plan)} action(s)"
    if symbolic.get("algorithm"):
        head += f", found by {_code(symbolic['algorithm'])}"
    if symbolic.get("time_s") is not None:
        head += f" in {_seconds(float(symbolic['time_s']))}"
    if pipeline.get("spec_file"):
        name = str(pipeline["spec_file"]).replace("\\", "/").rsplit("/", 1)[-1]
        head += f" from {_code(name)}"
    lines = [head, ""]
    if not plan:
        lines.append("*empty plan: the goal holds in the initial state*")
    for number, step in enumerate(plan, start=1):
        args = ", ".join(str(a) for a in step.get("args", ()))
        call = _code(f"{step.get('action', '?')}({args})")
        index = step.get("index", number)
        path = str(step.get("stage_path", ""))
        subtree = _stage_subtree(file, path) if path else []
        own = next((st for st in subtree if st.path == path), None)
        if own is None:
            lines.append(f"{index}. {call}: *no stage in the tree*")
            continue
        solved = sum(st.solved for st in subtree)
        failed = sum(st.failed for st in subtree)
        lines.append(
            f"{index}. {call}: ✓ {own.solved} ✗ {own.failed}, {own.compute_time:.2f} s  \n"
            f"   subtree ({len(subtree)} stages): ✓ {solved} ✗ {failed}"
        )
    rounds = pipeline.get("rounds") or []
    if len(rounds) > 1:  # the geometric feedback planned again: every plan tried
        lines += ["", f"**{len(rounds)} symbolic plans tried**"]
        for number, entry in enumerate(rounds, start=1):
            outcome = "solved" if entry.get("outcome") == "solved" else "failed"
            steps = ", ".join(str(a) for a in entry.get("plan", ())) or "empty"
            lines.append(f"{number}. {outcome}: {_code(steps)}")
            for fact, reason in zip(
                entry.get("facts_added", ()), entry.get("reasons", ()), strict=False
            ):
                lines.append(f"   learned {_code(str(fact))}: {reason}")
    return "\n".join(lines)


def _facts_markdown(pipeline: Mapping[str, Any]) -> str:
    """The initial facts of ``pipeline``'s symbolic problem, one per line."""
    facts = (pipeline.get("symbolic") or {}).get("facts") or []
    if not facts:
        return "*no facts*"
    return "```\n" + "\n".join(str(f) for f in facts) + "\n```"


def _setup_markdown(pipeline: Mapping[str, Any]) -> str:
    """The setup times of ``pipeline`` (work done before planning, not in its budget):
    ``compile_s`` becomes "compile 2.22 s"."""
    setup = pipeline.get("setup") or {}
    parts = []
    for key, value in setup.items():
        if key.endswith("_s") and isinstance(value, int | float):
            parts.append(f"{key[:-2].replace('_', ' ')} {_seconds(float(value))}")
        else:
            parts.append(f"{key.replace('_', ' ')} {value}")
    if not parts:
        return "*no setup times*"
    return "setup (not in the planning budget): " + html.escape(", ".join(parts))


def _solution_markdown(file: SolutionFile, sol: SolutionRecord) -> str:
    stage = file.stages[sol.stage]
    if sol.failed:
        head = f"**Failure** of `{html.escape(stage.path)}`"
        comment = html.escape(sol.comment or "(no comment)").replace("\n", "  \n")
        body = [head, f"<span style='color:#c0392b'>{comment}</span>"]
        if sol.failed_state is not None:
            body.append(f"shows the state where it failed (state {sol.failed_state})")
    else:
        body = [f"**Solution** id {sol.id}: cost {sol.cost:.4g}, {sol.duration:.2f} s"]
        if sol.comment:
            body.append(html.escape(sol.comment))
    parts = [
        f"{i + 1}. {html.escape(s.stage_name)}: {s.kind.replace('_', ' ')}"
        + (f" ({s.duration:.2f} s)" if s.trajectory is not None else "")
        + (
            f" — {s.scene_change.action} {', '.join(s.scene_change.objects)}"
            if s.scene_change
            else ""
        )
        for i, s in enumerate(sol.segments)
    ]
    if parts:
        body.append("\n".join(parts))
    return "\n\n".join(body)


def _object_key(obj: WorldObject) -> tuple:
    shape = obj.shape
    if isinstance(shape, Box):
        s: tuple = ("box", *shape.size)
    elif isinstance(shape, Cylinder):
        s = ("cylinder", shape.radius, shape.length)
    elif isinstance(shape, Sphere):
        s = ("sphere", shape.radius)
    else:
        s = ("mesh", shape.path, *shape.scale)
    return (s, tuple(obj.color))


def _physics_markdown(record: PhysicsRecord | None) -> str:
    """The physics verdict of the solution shown: verdict, reasons, first drift, speed."""
    if record is None:
        return "*no physics replay for this solution*"
    colour = "#2b8a3e" if record.ok else "#c0392b"
    lines = [f"<span style='color:{colour}'>**{html.escape(record.summary())}**</span>"]
    for reason in record.reasons:
        lines.append(f"- {html.escape(reason)}")
    facts = []
    if record.sim_speed is not None:
        facts.append(f"simulated at {record.sim_speed:.3g}x real time")
    if record.track is not None:
        facts.append(
            f"track: {len(record.track.t)} samples over {record.track.duration:.2f} s, "
            f"{len(record.track.objects)} object(s), {len(record.track.liquid)} liquid(s)"
        )
    if facts:
        lines.append(", ".join(facts))
    return "\n\n".join(lines)


class Viewer:
    """Serve ``file`` with viser on ``host`` (127.0.0.1) and ``port`` (0: any free port; a busy
    port makes viser try the next ones).

    ``robot`` is the loaded robot model (default: loaded from the file's robot config, see
    :meth:`~tamp.solution_file.RobotInfo.load`); ``autoplay`` starts playing at once;
    ``environment_map`` turns on image-based lighting and ``shadows`` shadow casting (both
    look nicer with a GPU and cost seconds per frame in a software-rendering browser, so both
    are off by default). ``mesh_detail`` is the share of the robot meshes' triangles drawn, in
    (0, 1] (default :data:`web_viewer.meshes.DETAIL`; 1: the meshes as they are, see
    :func:`web_viewer.meshes.decimate`). ``physics`` maps solution ids to their physics replay (see
    :func:`web_viewer.physics.read_physics`). ``on_stop`` makes it a live view: a "Planning"
    panel with the planner's progress (:meth:`set_status`) and a Stop button that calls
    ``on_stop()``. The first solution is shown at t = 0. Call :meth:`close` (or use ``with``)
    to stop the server and the playback thread.
    """

    def __init__(
        self,
        file: SolutionFile,
        *,
        port: int = 8080,
        host: str = "127.0.0.1",
        robot: Any = None,
        autoplay: bool = False,
        environment_map: bool = False,
        shadows: bool = False,
        physics: Mapping[int, PhysicsRecord] | None = None,
        on_stop: Callable[[], None] | None = None,
        mesh_detail: float = DETAIL,
    ) -> None:
        import viser

        self.file = file
        self.physics: dict[int, PhysicsRecord] = dict(physics or {})
        self.robot = file.robot.load() if robot is None else robot
        self.mesh_detail = float(mesh_detail)
        visuals = robot_visuals(self.robot, detail=self.mesh_detail)  # before the server: checks
        self.poser = RobotPoser(self.robot)
        self._on_stop = on_stop
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._playing = False
        self._t = 0.0
        self._shown_key: tuple | None = None
        self._objects: dict[str, tuple[Any, tuple]] = {}
        self._shown_scene: int | None = None
        self._object_count = 0
        self._environment_map = environment_map
        self._shadows = shadows
        self._index: int | None = None
        self._playing_stage: int | None = None
        self._stage: int | None = None
        self._entries: list[StageEntry] = []
        self._compare: SolutionRecord | None = None
        self._compare_timeline: Timeline | None = None
        self._compare_ghost: GhostRobot | None = None
        self._physics_record: PhysicsRecord | None = None
        self._sim_objects: dict[str, Any] = {}
        self._liquid: dict[str, Any] = {}
        self._status = "planning..."
        self._quiet = False  # True while the viewer itself relabels its dropdowns
        self._running = on_stop is not None
        #: how many times each render step ran and its total time (s), for the benchmark
        self.render_count = 0
        self.render_seconds = 0.0

        self.server = viser.ViserServer(host=host, port=port, label="tamp viewer", verbose=False)
        self._markers = MarkerLayer(self.server)
        try:
            self._build_scene(visuals)
            self._failure = FailureOverlay(
                self.server, self.robot, self.poser, detail=self.mesh_detail
            )
            self._build_gui()
            self.select(0)
        except BaseException:
            self.server.stop()
            raise
        self._thread = threading.Thread(target=self._loop, name="tamp-viewer-playback", daemon=True)
        self._thread.start()
        if autoplay:
            self.play()
        log.info("viewer for %s on %s", file.source, self.url)

    # ------------------------------------------------------------------ public

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        """Where to point a browser."""
        return f"http://{self.server.get_host()}:{self.port}/"

    @property
    def time(self) -> float:
        """The playback time (s)."""
        return self._t

    @property
    def playing(self) -> bool:
        """Whether playback runs."""
        return self._playing

    @property
    def record(self) -> SolutionRecord:
        """The solution, failure or stage entry shown."""
        return self.timeline.solution

    @property
    def entries(self) -> list[StageEntry]:
        """The inspector's entries of the chosen stage, in the chosen order."""
        return list(self._entries)

    @property
    def failure_view(self):
        """What the failure overlay shows (a :class:`~web_viewer.overlays.FailureView`), or
        None when the record shown is not a failure."""
        return self._failure.view

    def select(self, index: int) -> None:
        """Show solution ``index`` of ``file.solutions`` from its start (a file without
        solutions shows its initial state)."""
        with self._lock:
            if self.file.solutions:
                record = self.file.solutions[index]
                label = self._labels[index]
                self._index = index
                if self._gui_solution.value != label:
                    self._gui_solution.value = label
            else:
                record = SolutionRecord(
                    id=0, stage=0, failed=False, cost=0.0, comment="", segments=()
                )
                self._index = None
            self.show_record(record)

    def show_record(self, record: SolutionRecord) -> None:
        """Show ``record`` (a solution or failure of the file, or a stage's entry) from its
        start: its trajectory, its markers, a failure's overlay, its physics replay."""
        with self._lock:
            self.timeline = Timeline(self.file, record)
            self._gui_details.content = _solution_markdown(self.file, record)
            # a round slider end (the time is clamped to the duration anyway)
            self._gui_time.max = max(math.ceil(self.timeline.duration * 100.0) / 100.0, 0.01)
            self._show_markers(record)
            if record.failed:
                self._failure.show(failure_view(self.file, record, self.robot, self.poser))
            else:
                self._failure.clear()
            self._show_physics(physics_of(record, self.physics) if not record.failed else None)
            self._refresh_compare()
            self._shown_key = None
            self._shown_scene = None
            self.set_time(0.0)

    def select_stage(self, stage: int | None) -> list[StageEntry]:
        """Choose ``stage`` (an id; None: none) in the inspector; returns its entries (its
        own solutions and failures that the file holds), in the chosen order."""
        with self._lock:
            label = NO_STAGE if stage is None else self._stage_labels[stage]
            self._stage = stage
            if self._gui_stage.value != label:
                self._gui_stage.value = label  # calls back into the refresh below
            self._refresh_entries()
            return list(self._entries)

    def sort_entries(self, key: str) -> None:
        """Order the inspector's entries by ``key`` (one of ``cost``, ``id``, ``duration``,
        ``comment``)."""
        if key not in SORT_KEYS:
            raise ValueError(f"unknown sort key {key!r}; use one of {', '.join(SORT_KEYS)}")
        self._gui_sort.value = key  # its callback refreshes the entries

    def show_entry(self, k: int) -> None:
        """Show entry ``k`` of the chosen stage's :attr:`entries`."""
        with self._lock:
            entry = self._entries[k]
            self._index = None
            self.pause()
            self.show_record(entry.record)
            if self._gui_entry.value != self._entry_labels[k]:
                self._gui_entry.value = self._entry_labels[k]  # its callback sees it is shown

    def set_marker_visible(self, category: str, visible: bool) -> None:
        """Show or hide the markers of ``category`` (one of
        :data:`~web_viewer.inspector.MARKER_CATEGORIES`)."""
        self._gui_markers[category].value = bool(visible)

    @property
    def marker_counts(self) -> dict[str, int]:
        """How many markers of each category the record shown draws."""
        return self._markers.counts

    def markers_visible(self, category: str) -> bool:
        """Whether the markers of ``category`` are drawn (False when there are none)."""
        return self._markers.visible(category)

    def compare(self, index: int | None) -> None:
        """Draw solution ``index`` of ``file.solutions`` as a ghost beside the one playing, at
        the same time (None: stop comparing)."""
        label = NO_COMPARE if index is None else self._labels[index]
        if self._gui_compare.value != label:
            self._gui_compare.value = label
        else:
            self._set_compare(index)

    def set_physics_mode(self, mode: str) -> None:
        """Where the objects come from for a solution with a physics replay: ``"planned"``,
        ``"simulated"`` (the replay's poses and liquid) or ``"both"`` (the replay's drawn
        beside the planned ones)."""
        if mode not in PHYSICS_MODES:
            raise ValueError(
                f"unknown physics mode {mode!r}; use one of {', '.join(PHYSICS_MODES)}"
            )
        if self._gui_physics is None:
            raise ValueError(f"{self.file.source}: no solution has a physics replay")
        self._gui_physics.value = mode

    @property
    def physics_mode(self) -> str:
        """Where the objects come from (see :meth:`set_physics_mode`); ``"planned"`` for a
        file without physics replays."""
        return "planned" if self._gui_physics is None else str(self._gui_physics.value)

    def set_time(self, t: float) -> None:
        """Show the frame at time ``t`` (s)."""
        with self._lock:
            self._t = self.timeline.clamp(t)
            if abs(self._gui_time.value - self._t) > 1e-9:
                self._gui_time.value = self._t  # calls _on_time, which renders
            else:
                self._render(self._t)

    def play(self) -> None:
        """Start (or restart at the end) playback."""
        with self._lock:
            if self._t >= self.timeline.duration:
                self.set_time(0.0)
            self._playing = True
            self._gui_play.label = PAUSE_LABEL

    def pause(self) -> None:
        """Stop playback where it is."""
        with self._lock:
            self._playing = False
            self._gui_play.label = PLAY_LABEL

    def set_robot_visible(self, visible: bool) -> None:
        """Show or hide the robot."""
        self._gui_robot.value = bool(visible)

    def frame(self) -> Frame:
        """The frame shown now."""
        return self.timeline.frame_at(self._t)

    def set_status(self, text: str, *, running: bool) -> None:
        """The live view's progress line; ``running=False`` disables the Stop button."""
        with self._lock:
            self._status = text
            self._running = running
            if self._gui_status is not None:
                self._gui_status.content = text
                self._gui_stop.disabled = not running

    def update(self, file: SolutionFile) -> None:
        """Show a newer snapshot of the same task (a live view): the counts, the solutions
        and failures, the inspector's list; what is playing keeps playing. For a file of
        another stage tree or robot use :meth:`load`."""
        with self._lock:
            same_tree = [s.path for s in file.stages] == [s.path for s in self.file.stages]
            if not same_tree or file.robot.joint_names != self.file.robot.joint_names:
                self.load(file)
                return
            shown = self.record.id if self._index is not None else None
            compared = None if self._compare is None else self._compare.id
            self.file = file
            self._gui_task.content = _task_markdown(file)
            index = next((i for i, s in enumerate(file.solutions) if s.id == shown), None)
            self._index = index
            self._set_solution_options(index)
            if shown is None and not self.record.segments and file.solutions:
                self.select(0)  # nothing was shown yet: the first solution found
            self._refresh_entries()
            index = next((i for i, s in enumerate(file.solutions) if s.id == compared), None)
            self._quiet = True  # new labels, same choice: no callback replays anything
            try:
                self._gui_compare.options = [NO_COMPARE, *self._labels]
                self._gui_compare.value = NO_COMPARE if index is None else self._labels[index]
            finally:
                self._quiet = False
            self._gui_tree.content = stage_tree_markdown(file, self._playing_stage)
            if self._gui_plan is not None and file.pipeline is not None:
                self._gui_plan.content = _plan_markdown(file, file.pipeline)

    def load(self, file: SolutionFile, physics: Mapping[int, PhysicsRecord] | None = None) -> None:
        """Show another solution file in the same server (the panel is built anew, the
        scene objects replaced); its robot must have the same joints."""
        with self._lock:
            if file.robot.joint_names != self.file.robot.joint_names:
                from tamp.errors import InputError

                raise InputError(
                    f"{file.source}: robot {file.robot.name!r} differs from the one shown "
                    f"({self.file.robot.name!r}); start another viewer"
                )
            self.pause()
            self.file = file
            self.physics = dict(physics or {})
            self._compare = self._compare_timeline = None
            if self._compare_ghost is not None:
                self._compare_ghost.hide()
            self._failure.clear()
            for handle, _ in self._objects.values():
                handle.remove()
            self._objects = {}
            self._shown_scene = None
            self._stage = None
            self._entries = []
            self._playing_stage = None
            self.server.gui.reset()
            self._build_gui()
            self.select(0)

    def close(self) -> None:
        """Stop the playback thread and the server."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        self.server.stop()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ scene

    def _build_scene(self, visuals: list[Any]) -> None:
        scene = self.server.scene
        scene.set_up_direction("+z")
        self.server.initial_camera.position = CAMERA_POSITION
        self.server.initial_camera.look_at = CAMERA_LOOK_AT
        self.server.initial_camera.fov = math.radians(45.0)
        if not self._environment_map:
            # no image-based lighting: a sky/ground light stands in for it
            scene.configure_environment_map(None)
            scene.add_light_hemisphere(
                "/lights/sky",
                sky_color=(255, 255, 255),
                ground_color=(150, 140, 130),
                intensity=1.6,
            )
        scene.configure_default_lights(enabled=True, cast_shadow=self._shadows)
        self._add_ground()
        # one node per visual part, posed in W at every frame (X_WG = X_WJ X_JG): no node per
        # joint, so half the robot's nodes and messages for the browser to handle
        self._robot_root = scene.add_frame("/robot", show_axes=False)
        self._part_nodes: list[tuple[int, np.ndarray, Any]] = []
        for k, part in enumerate(visuals):
            j = part.parent_joint
            xyz, wxyz = _xyz_wxyz(part.X_JG)  # posed by the first render (select(0))
            glb = part_glb(part, roughness=0.5)
            handle = scene.add_glb(f"/robot/visual{k}", glb, position=xyz, wxyz=wxyz)
            self._part_nodes.append((j, np.asarray(part.X_JG, dtype=float), handle))

    def _add_ground(self) -> None:
        """The floor's grid (GROUND_SIZE m square, cells of GROUND_CELL m, sections of
        GROUND_SECTION m, centred at GROUND_CENTRE in W). With shadows on, viser's grid, which
        shows them; else its lines as two unlit meshes, which cost a software-rendering
        browser only the pixels of the lines and no shader of their own (viser's grid shades
        every pixel of its plane with a lit shader)."""
        scene = self.server.scene
        if self._shadows:
            scene.add_grid(
                "/ground",
                width=GROUND_SIZE,
                height=GROUND_SIZE,
                cell_size=GROUND_CELL,
                section_size=GROUND_SECTION,
                position=GROUND_CENTRE,
                cell_color=GROUND_COLORS[0],
                section_color=GROUND_COLORS[1],
                shadow_opacity=0.2,
            )
            return
        scene.add_frame("/ground", show_axes=False, position=GROUND_CENTRE)
        meshes = grid_meshes(GROUND_SIZE, GROUND_SIZE, cell=GROUND_CELL, section=GROUND_SECTION)
        for name, mesh, colour in zip(("cells", "sections"), meshes, GROUND_COLORS, strict=True):
            rgba = (*(c / 255.0 for c in colour), 1.0)
            scene.add_glb(
                f"/ground/{name}",
                glb_bytes(mesh, rgba, unlit=True),
                cast_shadow=False,
                receive_shadow=False,
            )

    def _sync_objects(self, scene: Scene) -> None:
        """Make the object nodes match ``scene`` (add, replace, remove)."""
        wanted: dict[str, WorldObject] = {o.name: o for o in scene}
        wanted.update({name: a.source for name, a in scene.attached.items()})
        for name in list(self._objects):
            handle, key = self._objects[name]
            if name not in wanted or _object_key(wanted[name]) != key:
                handle.remove()
                del self._objects[name]
        for name, obj in wanted.items():
            if name not in self._objects:
                self._object_count += 1
                node = f"/objects/o{self._object_count}"
                self._objects[name] = (self._add_object(node, obj), _object_key(obj))

    def _add_object(self, node: str, obj: WorldObject) -> Any:
        scene = self.server.scene
        colour = _rgb(obj.color)
        opacity = None if obj.color[3] >= 1.0 else float(obj.color[3])
        shape = obj.shape
        if isinstance(shape, Box):
            # smooth shading looks the same on a box and shares the other shapes' shader
            return scene.add_box(
                node, color=colour, dimensions=shape.size, opacity=opacity, flat_shading=False
            )
        if isinstance(shape, Cylinder):
            return scene.add_cylinder(
                node, radius=shape.radius, height=shape.length, color=colour, opacity=opacity
            )
        if isinstance(shape, Sphere):
            return scene.add_icosphere(node, radius=shape.radius, color=colour, opacity=opacity)
        assert isinstance(shape, Mesh)
        return scene.add_glb(node, glb_bytes(shape_mesh(shape), obj.color))

    def _show_markers(self, sol: SolutionRecord) -> None:
        markers: list[tuple[int | None, Marker]] = []
        if all(seg.solution != sol.id for seg in sol.segments):
            markers.extend(
                (sol.stage, m) for m in sol.markers
            )  # else the solution is its own segment
        for seg in sol.segments:
            markers.extend((seg.stage, m) for m in seg.markers)
        visible = {c: bool(box.value) for c, box in self._gui_markers.items()}
        self._markers.show(
            [(marker_category(self.file, stage, m), m) for stage, m in markers], visible
        )

    def _show_physics(self, record: PhysicsRecord | None) -> None:
        """Prepare the nodes of a solution's physics replay: simulated copies of the tracked
        objects (for mode "both") and a point cloud per container's liquid."""
        for handle in [*self._sim_objects.values(), *self._liquid.values()]:
            handle.remove()
        self._sim_objects = {}
        self._liquid = {}
        self._physics_record = record
        if self._gui_physics_text is not None:
            self._gui_physics_text.content = _physics_markdown(record)
        track = None if record is None else record.track
        if track is None or not len(track.t):
            return
        scene = self.server.scene
        known: dict[str, WorldObject] = {}
        for s in self.file.scenes:
            known.update({o.name: o for o in s})
            known.update({n: a.source for n, a in s.attached.items()})
        poses = track.object_poses(0.0)
        for i, name in enumerate(sorted(track.objects)):
            if name in known:
                self._sim_objects[name] = add_shape(
                    scene,
                    f"/physics/object{i}",
                    known[name],
                    poses[name],
                    color=SIM_GHOST,
                    opacity=0.5,
                )
        for i, (name, spheres) in enumerate(sorted(track.liquid_at(0.0).items())):
            self._liquid[name] = scene.add_point_cloud(
                f"/physics/liquid{i}",
                np.asarray(spheres, dtype=np.float32),
                colors=LIQUID,
                point_size=0.012,
                point_shape="circle",
            )

    def _set_compare(self, index: int | None) -> None:
        with self._lock:
            if index is None:
                self._compare = None
            else:
                self._compare = self.file.solutions[index]
            self._refresh_compare()
            self._render(self._t)

    def _refresh_compare(self) -> None:
        if self._compare is None:
            self._compare_timeline = None
            if self._compare_ghost is not None:
                self._compare_ghost.hide()
            self._gui_compare_text.content = "*choose a solution to draw as a blue ghost*"
            return
        self._compare_timeline = Timeline(self.file, self._compare)
        if self._compare_ghost is None:
            self._compare_ghost = GhostRobot(
                self.server,
                self.robot,
                self.poser,
                "/compare_ghost",
                color=COMPARE_GHOST,
                detail=self.mesh_detail,
            )
        self._gui_compare_text.content = compare_markdown(self.file, self.record, self._compare)

    def _render(self, t: float) -> None:
        start = time.perf_counter()
        frame = self.timeline.frame_at(t)
        with self.server.atomic():
            X_WJ = self.poser.joint_poses(frame.q)
            for j, X_JG, handle in self._part_nodes:
                xyz, wxyz = _xyz_wxyz(X_WJ[j] @ X_JG)
                handle.position = xyz
                handle.wxyz = wxyz
            changed = frame.scene_index != self._shown_scene
            if changed:
                self._sync_objects(frame.scene)
                self._shown_scene = frame.scene_index
            track = None if self._physics_record is None else self._physics_record.track
            mode = self.physics_mode if track is not None else "planned"
            simulated = track.object_poses(t) if track is not None and len(track.t) else {}
            for name, X_WO in object_poses(self.poser, frame.q, frame.scene).items():
                if mode == "simulated" and name in simulated:
                    X_WO = simulated[name]
                elif not changed and name not in frame.scene.attached and mode != "simulated":
                    continue  # world objects move only when the scene changes
                handle = self._objects[name][0]
                xyz, wxyz = _xyz_wxyz(X_WO)
                handle.position = xyz
                handle.wxyz = wxyz
            for name, handle in self._sim_objects.items():
                handle.visible = mode == "both"
                if mode == "both":
                    xyz, wxyz = _xyz_wxyz(simulated[name])
                    handle.position = xyz
                    handle.wxyz = wxyz
            if self._liquid:
                liquid = track.liquid_at(t) if mode != "planned" else {}
                for name, handle in self._liquid.items():
                    handle.visible = mode != "planned"
                    if name in liquid:
                        handle.points = np.asarray(liquid[name], dtype=np.float32)
            if self._compare_timeline is not None and self._compare_ghost is not None:
                other = self._compare_timeline.frame_at(t)
                self._compare_ghost.show(other.q)
        if frame.segment_key != self._shown_key:
            self._shown_key = frame.segment_key
            self._gui_now.content = self._now_text(frame)
            stage = None
            if frame.segment_index is not None:
                stage = self.timeline.segments[frame.segment_index].stage
            if stage != self._playing_stage:
                self._playing_stage = stage
                self._gui_tree.content = stage_tree_markdown(self.file, stage)
        self.render_count += 1
        self.render_seconds += time.perf_counter() - start

    def _now_text(self, frame: Frame) -> str:
        sol = self.timeline.solution
        if frame.segment_index is None:
            return "*no segments*"
        seg = self.timeline.segments[frame.segment_index]
        count = len(self.timeline.segments)
        name = html.escape(seg.stage_name)
        text = f"segment {frame.segment_index + 1}/{count}: **{name}**"
        if seg.scene_change is not None:
            text += f" ({seg.scene_change.action} {', '.join(seg.scene_change.objects)})"
        if frame.scene.attached:
            text += "  \nholding: " + ", ".join(frame.scene.attached)
        if sol.failed and frame.t >= self.timeline.duration:
            text += "  \n<span style='color:#c0392b'>failed here</span>"
        return text

    # ------------------------------------------------------------------ GUI

    def _set_solution_options(self, index: int | None = None) -> None:
        """New labels for the solutions dropdown, showing solution ``index`` as chosen (None:
        the current choice if it is still there, else the first); no callback runs."""
        self._labels = [
            solution_label(self.file, i, self.physics) for i in range(len(self.file.solutions))
        ]
        options = self._labels or ["(none)"]
        if index is not None:
            wanted = options[index]
        else:
            wanted = self._gui_solution.value if self._gui_solution.value in options else options[0]
        self._quiet = True
        try:
            self._gui_solution.options = options
            self._gui_solution.value = wanted
        finally:
            self._quiet = False

    def _refresh_entries(self) -> None:
        """The inspector's table and dropdown for the chosen stage, in the chosen order."""
        if self._stage is None:
            self._entries = []
            self._gui_entries.content = "*choose a stage to list its solutions and failures*"
        else:
            self._entries = sort_entries(
                stage_entries(self.file, self._stage), str(self._gui_sort.value)
            )
            self._gui_entries.content = entries_markdown(self.file, self._stage, self._entries)
        self._entry_labels = [e.label(self.file) for e in self._entries]
        self._gui_entry.options = [NO_ENTRY, *self._entry_labels]
        if self._gui_entry.value not in self._gui_entry.options:
            self._gui_entry.value = NO_ENTRY

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="medium", show_share_button=False, show_logo=False)
        self._gui_status: Any = None
        self._gui_stop: Any = None
        if self._on_stop is not None:
            with gui.add_folder("Planning"):
                self._gui_status = gui.add_markdown(self._status)
                self._gui_stop = gui.add_button(STOP_LABEL, color="red")
                self._gui_stop.disabled = not self._running
        with gui.add_folder("Task"):
            self._gui_task = gui.add_markdown(_task_markdown(self.file))
        with gui.add_folder("Solutions"):
            self._gui_solution = gui.add_dropdown("Show", ["(none)"], initial_value="(none)")
            self._set_solution_options()
            self._gui_details = gui.add_markdown("")
        with gui.add_folder("Playback"):
            self._gui_play = gui.add_button(PLAY_LABEL)
            self._gui_time = gui.add_slider(
                "Time (s)", min=0.0, max=1.0, step=0.01, initial_value=0.0
            )
            self._gui_speed = gui.add_slider("Speed", min=0.1, max=4.0, step=0.1, initial_value=1.0)
            self._gui_loop = gui.add_checkbox("Loop", initial_value=True)
            self._gui_robot = gui.add_checkbox("Show robot", initial_value=True)
            self._gui_now = gui.add_markdown("")
        # handles of the symbolic-plan panel; None for a file without a pipeline section
        self._gui_plan: Any = None
        self._gui_facts: Any = None
        self._gui_setup: Any = None
        pipeline = self.file.pipeline
        if pipeline is not None:
            with gui.add_folder("Symbolic plan"):
                self._gui_plan = gui.add_markdown(_plan_markdown(self.file, pipeline))
                facts = (pipeline.get("symbolic") or {}).get("facts") or []
                with gui.add_folder(f"Initial facts ({len(facts)})", expand_by_default=False):
                    self._gui_facts = gui.add_markdown(_facts_markdown(pipeline))
                self._gui_setup = gui.add_markdown(_setup_markdown(pipeline))
        self._stage_labels = [stage_label(self.file, st) for st in self.file.stages]
        with gui.add_folder("Stage inspector"):
            self._gui_stage = gui.add_dropdown(
                "Stage", [NO_STAGE, *self._stage_labels], initial_value=NO_STAGE
            )
            self._gui_sort = gui.add_dropdown("Sort by", list(SORT_KEYS), initial_value="cost")
            self._gui_entries = gui.add_markdown("")
            self._gui_entry = gui.add_dropdown("Entry", [NO_ENTRY], initial_value=NO_ENTRY)
        self._refresh_entries()
        with gui.add_folder("Stage tree"):
            self._gui_tree = gui.add_markdown(stage_tree_markdown(self.file, self._playing_stage))
        with gui.add_folder("Markers"):
            self._gui_markers = {
                c: gui.add_checkbox(c, initial_value=True) for c in MARKER_CATEGORIES
            }
        with gui.add_folder("Compare"):
            self._gui_compare = gui.add_dropdown(
                "Ghost of", [NO_COMPARE, *self._labels], initial_value=NO_COMPARE
            )
            self._gui_compare_text = gui.add_markdown("")
        self._gui_physics: Any = None
        self._gui_physics_text: Any = None
        if self.physics:  # only for a file with a physics replay
            with gui.add_folder("Physics replay"):
                self._gui_physics = gui.add_dropdown(
                    "Objects", list(PHYSICS_MODES), initial_value="simulated"
                )
                self._gui_physics_text = gui.add_markdown("")
        self._connect_gui()

    def _connect_gui(self) -> None:
        if self._gui_stop is not None:

            @self._gui_stop.on_click
            def _(_event) -> None:
                if self._on_stop is not None and self._running:
                    self.set_status("stopping...", running=False)
                    self._on_stop()

        @self._gui_solution.on_update
        def _(_event) -> None:
            if self._quiet:
                return
            label = self._gui_solution.value
            if label in self._labels and self._labels.index(label) != self._index:
                self.pause()
                self.select(self._labels.index(label))

        @self._gui_play.on_click
        def _(_event) -> None:
            if self._playing:
                self.pause()
            else:
                self.play()

        @self._gui_time.on_update
        def _(_event) -> None:
            with self._lock:
                self._t = self.timeline.clamp(self._gui_time.value)
                self._render(self._t)

        @self._gui_robot.on_update
        def _(_event) -> None:
            self._robot_root.visible = bool(self._gui_robot.value)

        @self._gui_stage.on_update
        def _(_event) -> None:
            with self._lock:
                value = self._gui_stage.value
                stage = self._stage_labels.index(value) if value in self._stage_labels else None
                if stage != self._stage:
                    self._stage = stage
                    self._refresh_entries()

        @self._gui_sort.on_update
        def _(_event) -> None:
            with self._lock:
                self._refresh_entries()

        @self._gui_entry.on_update
        def _(_event) -> None:
            with self._lock:
                value = self._gui_entry.value
                if value in self._entry_labels:
                    k = self._entry_labels.index(value)
                    if self.record is not self._entries[k].record:
                        self.show_entry(k)

        for category, box in self._gui_markers.items():

            def toggle(_event, category: str = category, box: Any = box) -> None:
                self._markers.set_visible(category, bool(box.value))

            box.on_update(toggle)

        @self._gui_compare.on_update
        def _(_event) -> None:
            if self._quiet:
                return
            value = self._gui_compare.value
            index = self._labels.index(value) if value in self._labels else None
            current = None if self._compare is None else self._compare.id
            wanted = None if index is None else self.file.solutions[index].id
            if wanted != current:
                self._set_compare(index)

        if self._gui_physics is not None:

            @self._gui_physics.on_update
            def _(_event) -> None:
                with self._lock:
                    self._shown_scene = None  # pose every object again
                    self._render(self._t)

    def _loop(self) -> None:
        last = time.perf_counter()
        while not self._stop.wait(1.0 / FPS):
            now = time.perf_counter()
            dt, last = now - last, now
            if not self._playing or not hasattr(self, "timeline"):
                continue
            try:
                with self._lock:
                    duration = self.timeline.duration
                    t = self._t + dt * float(self._gui_speed.value)
                    at_end = t >= duration and not (self._gui_loop.value and duration > 0)
                    if t >= duration:
                        t = duration if at_end else 0.0
                    # the time first, then the pause: a reader that sees playback stopped
                    # (``playing`` is read without the lock) sees it at its end
                    self.set_time(t)
                    if at_end:
                        self.pause()
            except Exception:  # keep the viewer alive; the log says what broke
                log.exception("playback step failed")
