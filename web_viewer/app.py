"""The viser application: a solution file in the browser.

:class:`Viewer` serves one :class:`~stages.record.SolutionFile` on ``127.0.0.1``: the robot
(its visual meshes, posed by forward kinematics), the scene objects (attached ones follow
their link), markers, and a control panel with the task, the stage tree (solved and failed
counts, compute time per stage), the solutions and failures (pick one to play; a failure
shows its comment and ends in the state where it failed), playback controls (play/pause,
time slider, speed, loop) and, for a file planned by the task pipeline (one with a
``pipeline`` section), the symbolic plan: each action with the counts of its stage subtree,
the initial facts and the setup times. What is shown at time t comes from
:mod:`web_viewer.playback`; this module only turns it into viser calls.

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
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from stages.record import SolutionFile, SolutionRecord, StageRecord
from stages.trajectory import Marker
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.core.transforms import pose_to_xyz_wxyz
from web_viewer.meshes import glb_bytes, robot_visuals, shape_mesh
from web_viewer.playback import Frame, RobotPoser, Timeline, object_poses

__all__ = ["Viewer", "solution_label"]

log = logging.getLogger(__name__)

#: playback refresh rate (frames per second)
FPS = 30.0
#: where the camera starts (world frame, m) and what it looks at
CAMERA_POSITION = (1.75, -1.35, 1.15)
CAMERA_LOOK_AT = (0.4, 0.05, 0.3)


def viser_icon(name: str) -> Any:
    """The viser icon ``name`` (such as ``"PLAYER_PLAY"``)."""
    import viser

    return getattr(viser.Icon, name)


def _rgb(rgba: Iterable[float]) -> tuple[int, int, int]:
    r, g, b = list(rgba)[:3]
    return (round(r * 255), round(g * 255), round(b * 255))


def _xyz_wxyz(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return pose_to_xyz_wxyz(X)


def solution_label(file: SolutionFile, index: int) -> str:
    """The text of solution ``index`` in the solutions list: rank and cost, or the failing
    stage and the start of its comment."""
    sol = file.solutions[index]
    if not sol.failed:
        rank = sum(1 for s in file.solutions[: index + 1] if not s.failed)
        return f"#{rank}  cost {sol.cost:.3g}  ({sol.duration:.2f} s)  [id {sol.id}]"
    stage = file.stages[sol.stage].name
    comment = sol.comment.splitlines()[0] if sol.comment else "failed"
    if len(comment) > 48:
        comment = comment[:45] + "..."
    return f"✗ {stage}: {comment}  [id {sol.id}]"


def _stage_tree_markdown(file: SolutionFile) -> str:
    depth = {0: 0}
    rows = ["| stage | ✓ | ✗ | time (s) |", "|:--|--:|--:|--:|"]
    for st in file.stages:
        if st.parent is not None:
            depth[st.id] = depth[st.parent] + 1
        indent = "&nbsp;&nbsp;&nbsp;" * depth[st.id]
        name = html.escape(st.name).replace("|", "\\|")
        rows.append(f"| {indent}{name} | {st.solved} | {st.failed} | {st.compute_time:.2f} |")
    return "\n".join(rows)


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


class Viewer:
    """Serve ``file`` with viser on ``host`` (127.0.0.1) and ``port`` (0: any free port; a busy
    port makes viser try the next ones).

    ``robot`` is the loaded robot model (default: loaded from the file's robot config, see
    :meth:`~stages.record.RobotInfo.load`); ``autoplay`` starts playing at once;
    ``environment_map`` turns on image-based lighting and ``shadows`` shadow casting (both
    look nicer with a GPU and cost seconds per frame in a software-rendering browser, so both
    are off by default). The first solution is shown at t = 0. Call :meth:`close` (or use
    ``with``) to stop the server and the playback thread.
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
    ) -> None:
        import viser

        self.file = file
        self.robot = file.robot.load() if robot is None else robot
        self.poser = RobotPoser(self.robot)
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._playing = False
        self._t = 0.0
        self._shown_key: tuple | None = None
        self._objects: dict[str, tuple[Any, tuple]] = {}
        self._markers: list[Any] = []
        self._shown_scene: int | None = None
        self._object_count = 0
        self._environment_map = environment_map
        self._shadows = shadows

        self.server = viser.ViserServer(host=host, port=port, label="tamp viewer", verbose=False)
        try:
            self._build_scene()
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

    def select(self, index: int) -> None:
        """Show solution ``index`` of ``file.solutions`` from its start (a file without
        solutions shows its initial state)."""
        with self._lock:
            if self.file.solutions:
                self.timeline = Timeline(self.file, index)
                label = self._labels[index]
                if self._gui_solution.value != label:
                    self._gui_solution.value = label
            else:
                empty = SolutionRecord(
                    id=0, stage=0, failed=False, cost=0.0, comment="", segments=()
                )
                self.timeline = Timeline(self.file, empty)
            self._index = index
            self._gui_details.content = _solution_markdown(self.file, self.timeline.solution)
            # a round slider end (the time is clamped to the duration anyway)
            self._gui_time.max = max(math.ceil(self.timeline.duration * 100.0) / 100.0, 0.01)
            self._show_markers(self.timeline.solution)
            self._shown_key = None
            self.set_time(0.0)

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
            self._gui_play.label = "Pause"
            self._gui_play.icon = viser_icon("PLAYER_PAUSE")

    def pause(self) -> None:
        """Stop playback where it is."""
        with self._lock:
            self._playing = False
            self._gui_play.label = "Play"
            self._gui_play.icon = viser_icon("PLAYER_PLAY")

    def set_robot_visible(self, visible: bool) -> None:
        """Show or hide the robot."""
        self._gui_robot.value = bool(visible)

    def frame(self) -> Frame:
        """The frame shown now."""
        return self.timeline.frame_at(self._t)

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

    def _build_scene(self) -> None:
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
        scene.add_grid(
            "/ground",
            width=3.0,
            height=3.0,
            cell_size=0.1,
            section_size=0.5,
            position=(0.3, 0.0, 0.0),
            cell_color=(215, 215, 215),
            section_color=(160, 160, 160),
            shadow_opacity=0.2,
        )
        scene.add_frame("/robot", show_axes=False)
        self._joint_nodes: dict[int, Any] = {}
        for k, part in enumerate(robot_visuals(self.robot)):
            j = part.parent_joint
            if j not in self._joint_nodes:
                self._joint_nodes[j] = scene.add_frame(f"/robot/joint{j}", show_axes=False)
            xyz, wxyz = _xyz_wxyz(part.X_JG)
            glb = glb_bytes(part.mesh, part.rgba, roughness=0.5)
            scene.add_glb(f"/robot/joint{j}/visual{k}", glb, position=xyz, wxyz=wxyz)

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
            return scene.add_box(node, color=colour, dimensions=shape.size, opacity=opacity)
        if isinstance(shape, Cylinder):
            return scene.add_cylinder(
                node, radius=shape.radius, height=shape.length, color=colour, opacity=opacity
            )
        if isinstance(shape, Sphere):
            return scene.add_icosphere(node, radius=shape.radius, color=colour, opacity=opacity)
        assert isinstance(shape, Mesh)
        return scene.add_glb(node, glb_bytes(shape_mesh(shape), obj.color))

    def _show_markers(self, sol: SolutionRecord) -> None:
        for handle in self._markers:
            handle.remove()
        self._markers = []
        markers: list[Marker] = []
        if all(seg.solution != sol.id for seg in sol.segments):
            markers.extend(sol.markers)  # else the solution is its own (only) segment
        for seg in sol.segments:
            markers.extend(seg.markers)
        for i, m in enumerate(markers):
            handle = self._add_marker(f"/markers/m{i}", m)
            if handle is not None:
                self._markers.append(handle)

    def _add_marker(self, node: str, marker: Marker) -> Any:
        scene = self.server.scene
        data = marker.data
        try:
            if marker.kind == "frame" and "X_WF" in data:
                xyz, wxyz = _xyz_wxyz(np.asarray(data["X_WF"], dtype=float))
                return scene.add_frame(
                    node, axes_length=0.06, axes_radius=0.003, position=xyz, wxyz=wxyz
                )
            if marker.kind == "point" and "xyz" in data:
                return scene.add_icosphere(
                    node, radius=0.01, color=(230, 60, 60), position=tuple(data["xyz"])
                )
            if marker.kind == "text" and "xyz" in data:
                text = str(data.get("text", marker.name))
                return scene.add_label(node, text, position=tuple(data["xyz"]))
        except (TypeError, ValueError) as error:
            log.warning("marker %r (%s) not shown: %s", marker.name, marker.kind, error)
        return None

    def _render(self, t: float) -> None:
        frame = self.timeline.frame_at(t)
        with self.server.atomic():
            X_WJ = self.poser.joint_poses(frame.q)
            for j, handle in self._joint_nodes.items():
                xyz, wxyz = _xyz_wxyz(X_WJ[j])
                handle.position = xyz
                handle.wxyz = wxyz
            changed = frame.scene_index != self._shown_scene
            if changed:
                self._sync_objects(frame.scene)
                self._shown_scene = frame.scene_index
            for name, X_WO in object_poses(self.poser, frame.q, frame.scene).items():
                if not changed and name not in frame.scene.attached:
                    continue  # world objects move only when the scene changes
                handle = self._objects[name][0]
                xyz, wxyz = _xyz_wxyz(X_WO)
                handle.position = xyz
                handle.wxyz = wxyz
        if frame.segment_key != self._shown_key:
            self._shown_key = frame.segment_key
            self._gui_now.content = self._now_text(frame)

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

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="medium", show_share_button=False, show_logo=False)
        with gui.add_folder("Task"):
            gui.add_markdown(_task_markdown(self.file))
        self._labels = [solution_label(self.file, i) for i in range(len(self.file.solutions))]
        with gui.add_folder("Solutions"):
            self._gui_solution = gui.add_dropdown(
                "Show", self._labels or ["(none)"], initial_value=(self._labels or ["(none)"])[0]
            )
            self._gui_details = gui.add_markdown("")
        with gui.add_folder("Playback"):
            self._gui_play = gui.add_button("Play", icon=viser_icon("PLAYER_PLAY"))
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
        with gui.add_folder("Stage tree"):
            gui.add_markdown(_stage_tree_markdown(self.file))

        @self._gui_solution.on_update
        def _(_event) -> None:
            label = self._gui_solution.value
            if label in self._labels and self._labels.index(label) != getattr(self, "_index", None):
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
            for handle in self._joint_nodes.values():
                handle.visible = bool(self._gui_robot.value)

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
                    if t >= duration:
                        if self._gui_loop.value and duration > 0:
                            t = 0.0
                        else:
                            t = duration
                            self.pause()
                    self.set_time(t)
            except Exception:  # keep the viewer alive; the log says what broke
                log.exception("playback step failed")
