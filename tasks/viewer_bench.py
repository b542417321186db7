"""``tamp bench viewer [--tasks a,b] [--files N] [--mesh-detail D] [--json]``: viewer speed, memory.

Solution files are planned first (``pick_pour_place`` and ``cluttered_pick`` by default; not
timed), then, with headless Chromium (Debian's ``chromium`` through playwright) as the client:

- ``page_ready_s``: from starting the server (``Viewer(...)``, the robot model already loaded)
  to the scene synced in the browser: the page loaded, its websocket connected, and a render
  request answered after every scene and panel message (:func:`web_viewer.browser.sync`). The
  first start in the process is the figure; ``page_ready_warm_s`` is the median of the next
  starts; ``page_ready_empty_viser_s`` the same for an empty viser server, the floor that the
  browser and the machine set (a baseline measured in the same run, the best of its starts).
  As the machine's load moves these, every start is reported (``page_ready_runs_s``,
  ``page_ready_empty_runs_s``) with the medians of all starts (``page_ready_median_s``,
  ``page_ready_empty_median_s``) and their ratio (``page_ready_over_empty``: how many empty
  pages one viewer start costs, which the load moves much less).
  ``page_ready_breakdown`` splits the first start into ``server_s`` (``Viewer(...)``: viser's
  server, the robot meshes, the scene and panel messages queued), ``page_s`` (the page and
  its scripts loaded), ``connect_s`` (the client bundle started and its websocket connected)
  and ``sync_s`` (the scene and panel received, parsed and rendered), and gives the CPU
  seconds that the browser's processes (``browser_cpu_s``) and the server
  (``server_cpu_s``) spent: on a shared machine wall-clock figures follow the load, CPU
  seconds much less. ``page_ready_empty_breakdown`` is the same for the empty server. The
  robot's meshes are converted and decimated into their disk cache before any clock
  (``mesh_cache_s``: 3-4 s the first time on a machine, then ~0), as kernels are compiled
  before a planning budget; reading them from that cache is in the figure.
- ``frame_update_ms``: server time of one playback frame (``Viewer.set_time``: forward
  kinematics, robot and object poses, time slider), the median over the frames of the best
  solution at 30 frames per second with the browser connected; ``frame_update_p95_ms`` too.
- ``rss_growth_mb``: the server process's resident memory after loading ``--files`` (100)
  solution files one after another in one server (``Viewer.load``, the browser connected and
  synced every 10 files) less the memory after the first, after a garbage collection each.

Targets (issue 19): ``page_ready_s`` <= 3, ``frame_update_ms`` <= 10, ``rss_growth_mb`` <= 20.
Where this lives: in the task layer, because it plans its solution files with the pipeline;
the viewer itself is ``web_viewer``.
"""

from __future__ import annotations

import argparse
import gc
import json
import logging
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["main", "measure_viewer"]

SPECS_DIR = Path(__file__).resolve().parent / "specs"
DEFAULT_TASKS = ("pick_pour_place", "cluttered_pick")
TARGETS = {"page_ready_s": 3.0, "frame_update_ms": 10.0, "rss_growth_mb": 20.0}


def _rss_mb() -> float:
    """The resident set size of this process (MB), from /proc."""
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def _plan_files(names: list[str], folder: Path) -> list[Path]:
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    out = []
    for name in names:
        spec = load_task_spec(SPECS_DIR / f"{name}.yaml")
        run = run_pipeline(spec, seed=0)
        out.append(run.write(folder / f"{name}.json"))
    return out


def _cpu_seconds() -> tuple[float, float]:
    """CPU seconds (user + system) used so far by this process and by all its descendants
    (the browser's processes), from /proc; (0, 0) where /proc is missing."""
    tick = os.sysconf("SC_CLK_TCK")
    parents: dict[int, int] = {}
    used: dict[int, float] = {}
    try:
        pids = [int(p) for p in os.listdir("/proc") if p.isdigit()]
    except OSError:
        return 0.0, 0.0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as stat:
                text = stat.read()
        except OSError:  # the process ended meanwhile
            continue
        fields = text[text.rindex(")") + 2 :].split()
        parents[pid] = int(fields[1])
        used[pid] = (int(fields[11]) + int(fields[12])) / tick
    me = os.getpid()
    children: dict[int, list[int]] = {}
    for pid, parent in parents.items():
        children.setdefault(parent, []).append(pid)
    below, todo = 0.0, list(children.get(me, []))
    while todo:
        pid = todo.pop()
        below += used.get(pid, 0.0)
        todo.extend(children.get(pid, []))
    return used.get(me, 0.0), below


class _Stopwatch:
    """Wall-clock laps (s) and the CPU seconds of the server and the browser since start."""

    def __init__(self) -> None:
        self.cpu0 = _cpu_seconds()
        self.t0 = self.last = time.perf_counter()
        self.laps: dict[str, float] = {}

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.laps[name] = now - self.last
        self.last = now

    def result(self) -> dict[str, float]:
        server, browser = _cpu_seconds()
        out = {"total_s": self.last - self.t0, **self.laps}
        out["server_cpu_s"] = server - self.cpu0[0]
        out["browser_cpu_s"] = browser - self.cpu0[1]
        return out


def _page_ready(path: Path, robot: Any, page: Any, detail: float) -> dict[str, float]:
    """One start of the viewer of ``path`` until the scene is synced in ``page``: the total
    and its parts (see the module docstring), in seconds."""
    from tamp.solution_file import read_solution_file
    from web_viewer.app import Viewer
    from web_viewer.browser import sync, wait_for_client

    file = read_solution_file(path)
    watch = _Stopwatch()
    viewer = Viewer(file, port=0, robot=robot, mesh_detail=detail)
    try:
        watch.lap("server_s")
        page.goto(viewer.url)
        watch.lap("page_s")
        client = wait_for_client(viewer)
        watch.lap("connect_s")
        sync(client)
        watch.lap("sync_s")
        return watch.result()
    finally:
        viewer.close()
        page.goto("about:blank")


def _page_ready_empty(page: Any) -> dict[str, float]:
    """The same start-to-synced time for an empty viser server: the floor that the browser
    and the machine set (the page's scripts, the websocket, one render), measured in the same
    run as a baseline."""
    import viser

    from web_viewer.browser import sync

    watch = _Stopwatch()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        watch.lap("server_s")
        page.goto(f"http://127.0.0.1:{server.get_port()}/")
        watch.lap("page_s")
        deadline = time.monotonic() + 60.0
        while not server.get_clients() and time.monotonic() < deadline:
            time.sleep(0.02)
        watch.lap("connect_s")
        sync(next(iter(server.get_clients().values())))
        watch.lap("sync_s")
        return watch.result()
    finally:
        server.stop()
        page.goto("about:blank")


def measure_viewer(
    paths: list[Path],
    *,
    files: int = 100,
    starts: int = 5,
    empty_starts: int = 3,
    mesh_detail: float | None = None,
) -> dict[str, Any]:
    """The figures (see the module docstring) for the solution files ``paths`` (the first is
    the one started and played; ``files`` loads cycle through all of them); ``starts`` viewer
    starts and ``empty_starts`` empty-server starts are timed. ``mesh_detail`` is the share of
    the robot meshes' triangles drawn (None: the viewer's default)."""
    import viser  # noqa: F401  (imported before any clock: not part of a server start)

    from tamp.solution_file import read_solution_file
    from web_viewer.app import Viewer
    from web_viewer.browser import open_browser, sync, wait_for_client
    from web_viewer.meshes import DETAIL, warm_mesh_cache
    from web_viewer.physics import read_physics

    detail = DETAIL if mesh_detail is None else float(mesh_detail)
    first = read_solution_file(paths[0])
    robot = first.robot.load()
    figures: dict[str, Any] = {}
    # setup, before any clock: the robot's meshes converted and decimated once per machine
    figures["mesh_cache_s"] = warm_mesh_cache(robot, detail=detail)
    with open_browser() as page:
        empty = [_page_ready_empty(page) for _ in range(max(1, empty_starts))]
        best = min(empty, key=lambda e: e["total_s"])
        figures["page_ready_empty_viser_s"] = best["total_s"]
        figures["page_ready_empty_runs_s"] = [e["total_s"] for e in empty]
        figures["page_ready_empty_median_s"] = statistics.median(e["total_s"] for e in empty)
        figures["page_ready_empty_breakdown"] = best
        runs = [_page_ready(paths[0], robot, page, detail) for _ in range(max(1, starts))]
        ready = [r["total_s"] for r in runs]
        figures["page_ready_s"] = ready[0]
        figures["page_ready_warm_s"] = statistics.median(ready[1:]) if len(ready) > 1 else ready[0]
        figures["page_ready_runs_s"] = ready
        figures["page_ready_median_s"] = statistics.median(ready)
        figures["page_ready_over_empty"] = (
            figures["page_ready_median_s"] / figures["page_ready_empty_median_s"]
        )
        figures["page_ready_breakdown"] = runs[0]
        figures["page_ready_browser_cpu_s"] = [r["browser_cpu_s"] for r in runs]

        viewer = Viewer(first, port=0, robot=robot, mesh_detail=detail)
        try:
            page.goto(viewer.url)
            client = wait_for_client(viewer)
            sync(client)
            viewer.select(0)
            duration = viewer.timeline.duration
            times = [k / 30.0 for k in range(int(duration * 30.0) + 1)]
            frame_ms = []
            for t in times:
                t0 = time.perf_counter()
                viewer.set_time(t)
                frame_ms.append((time.perf_counter() - t0) * 1000.0)
            sync(client)
            frame_ms.sort()
            figures["frame_update_ms"] = statistics.median(frame_ms)
            figures["frame_update_p95_ms"] = frame_ms[int(0.95 * (len(frame_ms) - 1))]
            figures["frames"] = len(frame_ms)

            with tempfile.TemporaryDirectory() as folder:
                copies = []
                for k in range(files):  # distinct files, as a user opens one after another
                    source = paths[k % len(paths)]
                    data = json.loads(source.read_text(encoding="utf-8"))
                    data["task"]["name"] = f"{data['task']['name']} #{k + 1}"
                    copy = Path(folder) / f"file{k + 1:03d}.json"
                    copy.write_text(json.dumps(data), encoding="utf-8")
                    copies.append(copy)
                load_s = []
                rss0 = None
                for k, copy in enumerate(copies):
                    t0 = time.perf_counter()
                    viewer.load(read_solution_file(copy), read_physics(copy))
                    load_s.append(time.perf_counter() - t0)
                    if k == 0 or (k + 1) % 10 == 0:
                        sync(client)
                    if k == 0:
                        gc.collect()
                        rss0 = _rss_mb()
                sync(client)
                gc.collect()
                rss1 = _rss_mb()
            assert rss0 is not None
            figures["rss_after_first_mb"] = rss0
            figures["rss_after_last_mb"] = rss1
            figures["rss_growth_mb"] = rss1 - rss0
            figures["files_loaded"] = files
            figures["load_file_ms"] = statistics.median(load_s) * 1000.0
        finally:
            viewer.close()
    figures["mesh_detail"] = detail
    figures["targets"] = TARGETS
    figures["met"] = {k: figures[k] <= v for k, v in TARGETS.items()}
    return figures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tamp bench viewer", description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(DEFAULT_TASKS), help="comma-separated specs")
    parser.add_argument("--file", type=Path, action="append", help="use this solution file")
    parser.add_argument("--files", type=int, default=100, help="files to load in one server")
    parser.add_argument(
        "--mesh-detail",
        type=float,
        default=None,
        help="share of the robot meshes' triangles drawn, in (0, 1] (default: the viewer's)",
    )
    parser.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = parser.parse_args(argv)
    if args.files < 1:
        parser.error(f"--files must be >= 1, got {args.files}")
    if args.mesh_detail is not None and not 0.0 < args.mesh_detail <= 1.0:
        parser.error(f"--mesh-detail must be in (0, 1], got {args.mesh_detail}")
    logging.getLogger().setLevel(logging.WARNING)
    from web_viewer.browser import chromium_path

    if chromium_path() is None:
        print("tamp bench viewer: Chromium is not installed (no `chromium` on PATH)")
        return 2
    with tempfile.TemporaryDirectory() as folder:
        if args.file:
            paths = list(args.file)
        else:
            names = [n.strip() for n in args.tasks.split(",") if n.strip()]
            known = sorted(p.stem for p in SPECS_DIR.glob("*.yaml"))
            unknown = [n for n in names if n not in known]
            if unknown:
                print(f"tamp bench viewer: unknown task(s) {', '.join(unknown)}")
                print(f"known: {', '.join(known)}")
                return 2
            t0 = time.perf_counter()
            paths = _plan_files(names, Path(folder))
            spent = time.perf_counter() - t0
            print(f"planned {len(paths)} solution file(s) in {spent:.1f} s (not timed)")
        f = measure_viewer(paths, files=args.files, mesh_detail=args.mesh_detail)
    print(
        f"page ready {f['page_ready_s']:.2f} s (first start; next starts "
        f"{f['page_ready_warm_s']:.2f} s; an empty viser page "
        f"{f['page_ready_empty_viser_s']:.2f} s), frame update {f['frame_update_ms']:.2f} ms "
        f"(p95 {f['frame_update_p95_ms']:.2f} ms, {f['frames']} frames), RSS growth "
        f"{f['rss_growth_mb']:.1f} MB over {f['files_loaded']} files "
        f"({f['rss_after_first_mb']:.0f} -> {f['rss_after_last_mb']:.0f} MB, "
        f"{f['load_file_ms']:.0f} ms per load)"
    )
    print(
        "  starts: "
        + ", ".join(f"{t:.2f}" for t in f["page_ready_runs_s"])
        + f" s (median {f['page_ready_median_s']:.2f} s); empty page: "
        + ", ".join(f"{t:.2f}" for t in f["page_ready_empty_runs_s"])
        + f" s (median {f['page_ready_empty_median_s']:.2f} s); ratio of the medians "
        + f"{f['page_ready_over_empty']:.2f}"
    )
    for name, key in (
        ("first start", "page_ready_breakdown"),
        ("empty", "page_ready_empty_breakdown"),
    ):
        b = f[key]
        print(
            f"  {name}: {b['total_s']:.2f} s = server {b['server_s']:.2f} + page "
            f"{b['page_s']:.2f} + connect {b['connect_s']:.2f} + sync {b['sync_s']:.2f} s; "
            f"CPU: browser {b['browser_cpu_s']:.2f} s, server {b['server_cpu_s']:.2f} s"
        )
    print(
        "targets: "
        + ", ".join(
            f"{k} <= {v:g} {'met' if f['met'][k] else 'NOT met'}" for k, v in TARGETS.items()
        )
    )
    if args.json:
        print(json.dumps(f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
