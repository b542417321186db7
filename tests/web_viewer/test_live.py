"""The live view without a browser: snapshots of a task while it plans, their counts growing,
and Stop preempting the planning (and a task planned after it)."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from stages.stage import TaskStatus
from tasks.pipeline import run_pipeline
from tasks.spec import load_task_spec
from web_viewer.live import LiveView

SPEC = Path(__file__).resolve().parents[2] / "tasks" / "specs" / "pick_place.yaml"


@pytest.fixture(scope="module")
def spec():
    return load_task_spec(SPEC)


def test_snapshots_follow_the_planning_and_stop_preempts(spec):
    """With a snapshot after every step, the viewer's task counts never shrink and end at
    the task's own; after the third solution Stop preempts the run (asked for 50)."""
    live = LiveView(spec.robot, port=0, min_interval=0.0)
    counts: list[tuple[int, int]] = []

    def follow(task) -> None:
        file = live.viewer.file
        counts.append((len(file.successes), len(file.failures)))
        if len(task.solutions) >= 3 and not live.stopped:
            live.stop()

    def watch(task, start) -> None:
        live.watch(task, start)
        task.add_step_listener(follow)

    try:
        run = run_pipeline(spec, solutions=50, timeout=300.0, seed=0, on_task=watch)
        final = live.refresh()
        status = live.viewer._gui_status.content
    finally:
        live.close()

    assert TaskStatus.PREEMPTED == run.result.reason
    assert 3 == len(run.result.solutions)
    assert all(a <= b for a, b in itertools.pairwise(counts)), counts
    assert 3 == len(final.successes)
    assert live.snapshots >= len(counts)
    assert "stopping" in status


def test_a_task_watched_after_stop_does_not_plan(spec):
    """Stop before the (next) task is watched: that task is preempted before its first step."""
    live = LiveView(spec.robot, port=0)
    live.stop()
    try:
        run = run_pipeline(spec, solutions=5, timeout=300.0, seed=0, on_task=live.watch)
    finally:
        live.close()

    assert TaskStatus.PREEMPTED == run.result.reason
    assert 0 == run.result.steps
