"""The viewer in a real browser: headless Chromium (through playwright) renders the demo's
robot and scene, and the server stops without leaving threads behind."""

from __future__ import annotations

import shutil
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from web_viewer.app import Viewer
from web_viewer.playback import Timeline

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1280, "height": 800}
#: the control panel covers the right side; the 3D view is checked left of this column
SCENE_COLUMNS = 900

#: a safety stop for each wait on the browser (software WebGL on a loaded 2-core machine took
#: over 30 s to return one frame); the waits end as soon as what they wait for happens
SAFETY_S = 180.0


def _chromium() -> str:
    path = shutil.which("chromium")
    if path is None:
        pytest.skip("Chromium is not installed (no `chromium` on PATH): browser test skipped")
    return path


def _wait_for_client(viewer: Viewer, timeout: float = SAFETY_S):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        clients = viewer.server.get_clients()
        if clients:
            return next(iter(clients.values()))
        time.sleep(0.1)
    raise AssertionError(f"no browser connected to {viewer.url} within {timeout} s")


def _settled_screenshot(page, client, path: Path, timeout: float = SAFETY_S) -> np.ndarray:
    """A screenshot once the browser has caught up with the server (a render request is
    answered after every earlier message) and two screenshots in a row agree (meshes are
    decoded asynchronously)."""
    from PIL import Image

    client.get_render(64, 64, timeout=timeout)
    deadline = time.monotonic() + timeout
    previous = None
    while True:
        page.screenshot(path=str(path))
        image = np.asarray(Image.open(path).convert("RGB")).astype(int)
        if previous is not None and np.array_equal(previous, image):
            return image
        if time.monotonic() > deadline:
            return image
        previous = image
        time.sleep(0.5)


def _new_threads(before: set[threading.Thread], timeout: float = 10.0) -> list[str]:
    deadline = time.monotonic() + timeout
    while True:
        alive = [t for t in threading.enumerate() if t not in before and t.is_alive()]
        if not alive or time.monotonic() > deadline:
            return [t.name for t in alive]
        time.sleep(0.1)


def test_viewer_renders_robot_and_scene_in_chromium(demo, panda, tmp_path):
    """Chromium shows the scene (many non-background pixels, the bottle's blue) and the robot
    in its light colours (hiding it changes a large area, which was light grey), and the
    server stops without leaving threads behind."""
    executable = _chromium()
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    before = set(threading.enumerate())
    viewer = Viewer(demo, port=0, robot=panda)
    try:
        timeline = Timeline(demo, 0)
        t_lift = timeline.starts[-1] + 0.5 * timeline.segments[-1].duration
        viewer.set_time(t_lift)
        assert ["bottle"] == list(viewer.frame().scene.attached)
        with sync_api.sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
            browser = p.chromium.launch_persistent_context(
                profile,
                executable_path=executable,
                args=CHROMIUM_ARGS,
                headless=True,
                viewport=VIEWPORT,
            )
            try:
                page = browser.new_page()
                page.goto(viewer.url)
                client = _wait_for_client(viewer)
                shown = _settled_screenshot(page, client, tmp_path / "viewer.png")
                viewer.set_robot_visible(False)
                hidden = _settled_screenshot(page, client, tmp_path / "no_robot.png")
            finally:
                browser.close()
    finally:
        viewer.close()

    scene = shown[:, :SCENE_COLUMNS]
    background = (scene > 235).all(axis=2)
    robot_pixels = np.abs(scene - hidden[:, :SCENE_COLUMNS]).sum(axis=2) > 30
    robot = robot_pixels.mean()
    robot_brightness = float(np.median(scene[robot_pixels].mean(axis=1))) if robot else 0.0
    r, g, b = scene[..., 0], scene[..., 1], scene[..., 2]
    blue = ((b > r + 60) & (b > g + 30)).sum()
    assert (1.0 - background.mean()) > 0.15, "the 3D view is mostly blank"
    assert robot > 0.02, f"hiding the robot changed only {robot:.1%} of the view"
    assert robot_brightness > 150, f"the robot is drawn dark (median grey {robot_brightness:.0f})"
    assert blue > 300, f"only {blue} bottle-blue pixels"
    assert [] == _new_threads(before)


# ---------------------------------------------------------------- the viewer as an inspector


def _image(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _screenshot(page, client, path: Path) -> np.ndarray:
    """A screenshot once the browser has applied every message sent so far and the picture
    is steady (meshes decode asynchronously)."""
    return _settled_screenshot(page, client, path)


def _until(condition, what: str, timeout: float = SAFETY_S) -> None:
    """Wait (bounded) for a server-side effect of a click in the page."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} did not happen within {timeout} s")
        time.sleep(0.05)


def _choose(page, dropdown: str, option: str) -> None:
    """Open the panel's dropdown labelled ``dropdown`` and click ``option``."""
    page.get_by_role("combobox", name=dropdown).click()
    page.get_by_role("option", name=option, exact=True).click()


def _red(image: np.ndarray) -> np.ndarray:
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (r > 170) & (g < 90) & (b < 90)


def _project(points_W: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixel (u, v) of world points seen from the viewer's initial camera (pinhole, vertical
    field of view 45 degrees, +z up)."""
    from web_viewer.app import CAMERA_LOOK_AT, CAMERA_POSITION

    c, target = np.array(CAMERA_POSITION), np.array(CAMERA_LOOK_AT)
    forward = (target - c) / np.linalg.norm(target - c)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    f = 0.5 * height / np.tan(np.radians(22.5))
    d = np.asarray(points_W, dtype=float) - c
    x, y, z = d @ right, d @ up, d @ forward
    return np.column_stack([0.5 * width + f * x / z, 0.5 * height - f * y / z])


def test_a_click_on_a_stage_lists_its_failures_and_shows_the_red_pair(demo, panda, tmp_path):
    """In the page: choosing the side grasp in the stage inspector lists its failure with
    the comment; choosing that failure draws the colliding pair in red (many more red pixels
    than the solution before) with the names as labels. Screenshots: solution.png,
    failure_red_pair.png."""
    _chromium()
    pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    from web_viewer.browser import open_browser

    side = next(s for s in demo.stages if s.name == "side grasp")
    viewer = Viewer(demo, port=0, robot=panda)
    try:
        with open_browser(viewport=VIEWPORT) as page:
            page.goto(viewer.url)
            client = _wait_for_client(viewer)
            before = _screenshot(page, client, tmp_path / "solution.png")

            _choose(page, "Stage", viewer._stage_labels[side.id])
            page.get_by_text("in collision: panda_hand - wall", exact=False).first.wait_for()
            listed = viewer._gui_entries.content
            _choose(page, "Entry", viewer._entry_labels[0])
            _until(lambda: viewer.record.failed, "showing the failure")
            after = _screenshot(page, client, tmp_path / "failure_red_pair.png")
            labels = {text for text, _ in viewer.failure_view.labels}  # drawn in WebGL, not DOM
    finally:
        viewer.close()

    red_before = _red(before[:, :SCENE_COLUMNS]).mean()
    red_after = _red(after[:, :SCENE_COLUMNS]).mean()
    assert "✗" in listed and "panda_link4 - table" in listed
    assert red_after > red_before + 0.02, f"red: {red_before:.1%} before, {red_after:.1%} after"
    assert {"panda_hand", "panda_link4", "wall", "table"} <= labels


def test_a_marker_toggle_changes_the_screenshot_where_the_marker_is(demo, panda, tmp_path):
    """Unticking "Cartesian arrows" in the page changes a small part of the picture, and that
    part is where the arrows are drawn (their projection into the view)."""
    _chromium()
    pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    from web_viewer.browser import open_browser

    viewer = Viewer(demo, port=0, robot=panda)
    arrows = [m for s in demo.solutions[0].segments for m in s.markers if m.kind == "arrow"]
    try:
        with open_browser(viewport=VIEWPORT) as page:
            page.goto(viewer.url)
            client = _wait_for_client(viewer)
            shown = _screenshot(page, client, tmp_path / "markers_on.png")
            page.get_by_role("checkbox", name="Cartesian arrows").click()
            _until(lambda: not viewer._gui_markers["Cartesian arrows"].value, "the toggle")
            hidden = _screenshot(page, client, tmp_path / "markers_off.png")
    finally:
        viewer.close()

    changed = np.abs(shown - hidden).sum(axis=2) > 60
    changed[:, SCENE_COLUMNS:] = False  # the panel's checkbox itself changes too
    rows, cols = np.nonzero(changed)
    ends = np.array([[m.data["start"], m.data["end"]] for m in arrows]).reshape(-1, 3)
    uv = _project(ends, VIEWPORT["width"], VIEWPORT["height"])
    assert 0 < changed.mean() < 0.02, f"{changed.mean():.2%} of the view changed"
    box = (cols.min() - 15, rows.min() - 15, cols.max() + 15, rows.max() + 15)
    inside = [(box[0] <= u <= box[2]) and (box[1] <= v <= box[3]) for u, v in uv]
    assert all(inside), f"arrow ends at {uv.round().tolist()} outside the changed box {box}"


def test_a_live_plan_shows_counts_that_grow_and_stops_from_the_page(panda, tmp_path):
    """``tamp plan --view``'s live view, driven in the page: while pick_place plans (asked
    for 50 solutions), three snapshots whose counts grow each show up in the page (the task
    panel's "N solution(s), M failure(s)"), then the page's Stop button preempts planning."""
    _chromium()
    pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    from stages.stage import TaskStatus
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec
    from web_viewer.browser import open_browser
    from web_viewer.live import LiveView

    spec = load_task_spec(Path(__file__).resolve().parents[2] / "tasks/specs/pick_place.yaml")
    live = LiveView(spec.robot, port=0, min_interval=0.0)
    seen: list[tuple[int, int]] = []
    with open_browser(viewport=VIEWPORT) as page:
        state: dict = {}

        def follow(task) -> None:
            if live.stopped or len(seen) > 3:
                return
            total = len(task.solutions) + sum(s.num_failures for s in task.walk())
            if total <= state.get("total", -1):
                return
            state["total"] = total
            file = live.refresh()
            counts = (len(file.successes), len(file.failures))
            page.get_by_text(f"{counts[0]} solution(s), {counts[1]} failure(s)").first.wait_for()
            page.screenshot(path=str(tmp_path / f"live{len(seen)}.png"))
            seen.append(counts)
            if len(seen) == 3:
                page.get_by_role("button", name="Stop planning").click()
                _until(lambda: live.stopped, "the Stop click reaching the server")

        def watch(task, start) -> None:
            live.watch(task, start)
            if "client" not in state:
                page.goto(live.url)
                state["client"] = _wait_for_client(live.viewer)
            task.add_step_listener(follow)

        try:
            run = run_pipeline(spec, solutions=50, timeout=300.0, seed=0, on_task=watch)
            live.finish(reason=run.result.reason.value, play=False)
            page.get_by_text("done", exact=False).first.wait_for()
            page.screenshot(path=str(tmp_path / "live_done.png"))
        finally:
            live.close()

    totals = [n + m for n, m in seen]
    assert 3 == len(seen)
    assert sorted(set(totals)) == totals, f"counts did not grow: {seen}"
    assert TaskStatus.PREEMPTED == run.result.reason
    assert len(run.result.solutions) < 50
