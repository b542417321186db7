"""A task in the viewer while it plans (``tamp plan TASK.yaml --view``).

:class:`LiveView` watches a :class:`~stages.task.Task`: :meth:`LiveView.watch` (called with
each stage tree before it is planned) registers a step listener; after a planning step, at
most every ``min_interval`` seconds, it takes a snapshot of the task as a solution-file
document (:func:`stages.record.solution_document`, in the planning thread, between steps, so
the snapshot is consistent) and shows it (:meth:`web_viewer.app.Viewer.update`): the stage
tree's counts, the solutions and failures found so far. The first snapshot starts the server.
The page's Stop button calls :meth:`LiveView.stop`, which preempts the task
(:meth:`~stages.task.Task.preempt`, safe from any thread) and every task watched after it.
:meth:`LiveView.finish` shows the file that was written at the end.

Cost: a snapshot takes a few milliseconds to tens of milliseconds of the planning thread
(it grows with the failures recorded); ``min_interval`` (0.25 s) bounds its share.
"""

from __future__ import annotations

import logging
import threading
import time
import webbrowser
from pathlib import Path
from typing import Any

from stages.record import solution_document
from tamp.solution_file import SolutionFile, parse_solution_document, read_solution_file
from web_viewer.physics import read_physics

__all__ = ["LiveView"]

log = logging.getLogger(__name__)


class LiveView:
    """Serve the tasks handed to :meth:`watch` while they plan, on ``127.0.0.1:port``.

    ``robot`` is the task's :class:`~tamp.core.robot_model.RobotModel`; ``open_browser``
    opens the page when the server starts; ``min_interval`` (s) is the least time between
    two snapshots; ``on_start(url)`` is called once the server listens.
    """

    def __init__(
        self,
        robot: Any,
        *,
        port: int = 8080,
        open_browser: bool = False,
        min_interval: float = 0.25,
        on_start: Any = None,
    ) -> None:
        self.robot = robot
        self.port = port
        self.open_browser = open_browser
        self.min_interval = float(min_interval)
        self.on_start = on_start
        self.viewer: Any = None
        self.snapshots = 0
        self._task: Any = None
        self._start: Any = None
        self._last = -float("inf")
        self._t0 = time.perf_counter()
        self._stopped = threading.Event()
        self._lock = threading.Lock()

    # ------------------------------------------------------------------ planning side

    @property
    def stopped(self) -> bool:
        """Whether Stop was pressed (or :meth:`stop` called)."""
        return self._stopped.is_set()

    @property
    def url(self) -> str | None:
        return None if self.viewer is None else self.viewer.url

    def watch(self, task: Any, start: Any) -> None:
        """Show ``task`` (about to plan from the robot state ``start``) and follow its
        planning steps. A task watched after Stop is preempted before it starts."""
        with self._lock:
            self._task, self._start = task, start
            self._t0 = time.perf_counter()
        task.add_step_listener(self._on_step)
        task.check()  # numbers the stages (plan() does it again), so a snapshot can be taken
        self.refresh()
        if self.stopped:
            task.preempt()

    def refresh(self) -> SolutionFile:
        """Take a snapshot of the watched task now and show it; returns the snapshot."""
        with self._lock:
            task, start = self._task, self._start
        doc = solution_document(task, None, self.robot, start)
        file = parse_solution_document(doc, f"{task.name} (planning)")
        self._last = time.perf_counter()
        self.snapshots += 1
        self._show(file, self._progress(task, file))
        return file

    def _on_step(self, task: Any) -> None:
        if task is self._task and time.perf_counter() - self._last >= self.min_interval:
            try:
                self.refresh()
            except Exception:  # a broken snapshot must not end the planning
                log.exception("live view: snapshot failed")

    def _progress(self, task: Any, file: SolutionFile) -> str:
        elapsed = time.perf_counter() - self._t0
        state = "stopping" if self.stopped else "planning"
        return (
            f"**{state}** `{task.name}`: {len(file.successes)} solution(s), "
            f"{len(file.failures)} failure(s) after {elapsed:.1f} s"
        )

    def _show(self, file: SolutionFile, status: str) -> None:
        if self.viewer is None:
            from web_viewer.app import Viewer

            self.viewer = Viewer(file, port=self.port, robot=self.robot, on_stop=self.stop)
            self.viewer.set_status(status, running=not self.stopped)
            if self.on_start is not None:
                self.on_start(self.viewer.url)
            if self.open_browser:
                webbrowser.open(self.viewer.url)
            return
        self.viewer.update(file)
        self.viewer.set_status(status, running=not self.stopped)

    # ------------------------------------------------------------------ page side

    def stop(self) -> None:
        """Stop planning: preempt the task now planning and any watched later."""
        self._stopped.set()
        task = self._task
        if task is not None:
            task.preempt()
        log.info("live view: planning stopped from the page")

    # ------------------------------------------------------------------ the end

    def finish(
        self, path: str | Path | None = None, *, reason: str = "", play: bool = True
    ) -> None:
        """Planning ended (``reason``): show the solution file at ``path`` (the one written,
        with everything the run recorded), or a last snapshot without one."""
        if path is not None:
            file = read_solution_file(path)
            if self.viewer is None:
                self._show(file, "")
            else:
                self.viewer.load(file, read_physics(path))
        elif self._task is not None:
            self.refresh()
        if self.viewer is None:
            return
        done = f"**done**: {reason}" if reason else "**done**"
        if self.stopped:
            done += " (stopped from the page)"
        self.viewer.set_status(done, running=False)
        if play and self.viewer.file.successes:
            self.viewer.select(0)
            self.viewer.play()

    def serve(self, stop: threading.Event | None = None) -> None:
        """Serve until Ctrl-C (or until ``stop`` is set)."""
        waiter = stop if stop is not None else threading.Event()
        try:
            while not waiter.wait(0.5):
                pass
        except KeyboardInterrupt:
            pass

    def close(self) -> None:
        if self.viewer is not None:
            self.viewer.close()
