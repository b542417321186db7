"""The Task: the root of a stage tree, and planning.

``Task`` is a serial container whose children are the top-level stages. :meth:`Task.plan`
starts a fresh planning run: it resets every stage, checks the whole tree once (all problems
are reported together in one :class:`~stages.stage.StageTreeError`), then repeats *steps* (one
compute pass over the tree) until enough solutions are found, the time budget is spent, the
search is exhausted, or :meth:`Task.preempt` was called (from any thread). The stop conditions
are checked before every stage's compute call, so a stop takes effect as soon as the running
compute call returns; a compute call that polls :meth:`~stages.stage.Stage.should_stop` returns
within its polling interval.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from time import perf_counter
from typing import Any

from stages.compute import Generator, MonitoringGenerator
from stages.container import SerialContainer
from stages.explain import FailureExplanation, explain_failure
from stages.flags import GENERATE
from stages.interface import Interface
from stages.introspection import default_state_encoder, task_to_dict
from stages.run_context import RunContext
from stages.solution import Solution
from stages.stage import (
    InitProblem,
    Stage,
    StageTreeError,
    TaskStatus,
    _learn_step_costs,
    _StopPlanning,
)
from stages.stage_jobs import JobStats, MotionReuse, StageJobs
from tamp.core.gc_pause import pause_gc as _pause_gc
from tamp.errors import InputError

__all__ = ["Task", "TaskResult", "TaskStatus"]

logger = logging.getLogger(__name__)


class _NoPause:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


@dataclass(frozen=True)
class TaskResult:
    """The outcome of :meth:`Task.plan`: truthy when at least one solution was found.
    ``reason``: why planning stopped."""

    reason: TaskStatus
    #: the task's solutions, cheapest first
    solutions: tuple[Solution, ...]
    #: number of steps (compute passes over the tree)
    steps: int
    #: wall-clock time of the planning loop, in seconds
    elapsed: float
    #: why there is no solution (None when there is one)
    explanation: FailureExplanation | None
    #: what the worker processes did (``workers > 1``; see stages.stage_jobs.JobStats)
    jobs: JobStats | None = None

    def __bool__(self) -> bool:
        return bool(self.solutions)

    @property
    def costs(self) -> list[float]:
        """The solutions' costs, cheapest first."""
        return [s.cost for s in self.solutions]

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-ready)."""
        return {
            "reason": self.reason.value,
            "solutions": [s.id for s in self.solutions],
            "steps": self.steps,
            "elapsed": self.elapsed,
            "explanation": None if self.explanation is None else self.explanation.to_dict(),
        }


class Task(SerialContainer):
    """The root of a stage tree. ``Task("pick", stage1, stage2, ..., pruning=True)``."""

    kind = "task"

    def __init__(self, name: str = "task", *stages: Stage, **options: Any) -> None:
        super().__init__(name, **options)
        for s in stages:
            self.add(s)
        self._run = RunContext()
        #: the run's jobs in worker processes (plan(workers > 1)), else None
        self._jobs: StageJobs | None = None
        #: motions kept across runs (plan(reuse=...)), else None
        self._reuse: MotionReuse | None = None
        #: every solution and failure of the run; stages append theirs (see Stage._store)
        self._all: list[Solution] = []
        self._task_callbacks: list[Callable[[Solution], None]] = []
        self._step_callbacks: list[Callable[[Task], None]] = []
        self._last: TaskResult | None = None

    # ------------------------------------------------------------------ public
    @property
    def run(self) -> RunContext:
        """The planning run's seed, deadline and preemption, as the stages read them (see
        :mod:`stages.run_context`)."""
        return self._run

    @property
    def all_solutions(self) -> Sequence[Solution]:
        """Every solution and failure of every stage in the last run, in order of creation
        (``solution.id`` is its position + 1)."""
        return tuple(self._all)

    @property
    def last_result(self) -> TaskResult | None:
        """The result of the last :meth:`plan`, or None."""
        return self._last

    def add_solution_listener(self, callback: Callable[[Solution], None]) -> None:
        """Call ``callback(solution)`` for every new (successful) task solution, as it is found."""
        self._task_callbacks.append(callback)

    def add_step_listener(self, callback: Callable[[Task], None]) -> None:
        """Call ``callback(task)`` after every planning step (for live display)."""
        self._step_callbacks.append(callback)

    def preempt(self) -> None:
        """Ask a running (or the next) :meth:`plan` to stop; safe to call from another thread.
        The request is cleared when that plan returns."""
        self.run.request_preempt()

    def check(self) -> None:
        """Reset and check the whole stage tree; raises StageTreeError listing every problem."""
        self._prepare(self.run.seed)

    def plan(
        self,
        max_solutions: int | None = None,
        *,
        timeout: float | None = None,
        seed: int = 0,
        pause_gc: bool = True,
        workers: int = 1,
        reuse: MotionReuse | None = None,
    ) -> TaskResult:
        """Plan from scratch.

        ``max_solutions``: stop after this many task solutions (None: search until exhausted);
        ``timeout``: wall-clock budget in seconds (None: none); ``seed``: seeds every stage's
        ``rng`` (a run is reproducible from the tree and the seed); ``pause_gc``: pause Python's
        cyclic garbage collector while planning (see docs/stages.md; it halves the framework's
        own overhead); ``workers``: processes that run the stages' motion planning (1: none,
        all of it here; N > 1: a pool of N, started once per process and kept, see
        stages.stage_jobs: the same seed gives the same solutions for any N); ``reuse``: a
        :class:`~stages.stage_jobs.MotionReuse` kept across runs of different trees, whose
        successful motions a stage with the same path and inputs takes instead of planning
        them again (the pipeline's feedback rounds pass one). Raises
        StageTreeError for a tree that cannot be planned, InputError for bad arguments.
        """
        if max_solutions is not None and (
            isinstance(max_solutions, bool)
            or not isinstance(max_solutions, int)
            or max_solutions < 1
        ):
            raise InputError(
                f"max_solutions must be a positive integer or None, got {max_solutions!r}"
            )
        if timeout is not None and (
            isinstance(timeout, bool) or not isinstance(timeout, int | float) or not timeout >= 0
        ):
            raise InputError(f"timeout must be a number of seconds >= 0 or None, got {timeout!r}")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {seed!r}")
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError(f"workers must be a positive integer, got {workers!r}")
        # (a planning run builds one large web of states and solutions that point at each
        # other; the collector would traverse all of it again and again: about half the
        # framework's own time in the stage benchmark)
        self._reuse = reuse
        try:
            with _pause_gc() if pause_gc else _NoPause():
                return self._plan(max_solutions, timeout, seed, workers)
        finally:
            self._reuse = None

    def _plan(
        self, max_solutions: int | None, timeout: float | None, seed: int, workers: int
    ) -> TaskResult:
        steps = 0
        t0 = perf_counter()
        jobs: JobStats | None = None
        try:
            self._prepare(seed)
            if workers > 1:  # setup, before the clock: the pool and its robots
                self._jobs = self._start_jobs(workers)
            t0 = perf_counter()
            self.run.deadline = math.inf if timeout is None else t0 + float(timeout)
            while True:
                if max_solutions is not None and len(self._solutions) >= max_solutions:
                    reason = TaskStatus.ENOUGH_SOLUTIONS
                    break
                if not self._can_compute():
                    reason = TaskStatus.EXHAUSTED
                    break
                if self.run.preempt_requested:
                    reason = TaskStatus.PREEMPTED
                    break
                if perf_counter() >= self.run.deadline:
                    reason = TaskStatus.TIMEOUT
                    break
                if self._jobs is not None:
                    self._jobs.prefetch()  # idle workers start on the best waiting jobs
                try:
                    self._run_compute()
                except _StopPlanning as stop:
                    reason = stop.reason
                    break
                steps += 1
                for cb in self._step_callbacks:
                    cb(self)
        finally:
            self.run.end()
            if self._jobs is not None:
                jobs = self._jobs.close()
                self._jobs = None
            _learn_step_costs(s for s in self.walk() if s._leaf)
        elapsed = perf_counter() - t0
        explanation = None if self.solutions else self.explain_failure()
        self._last = TaskResult(reason, tuple(self.solutions), steps, elapsed, explanation, jobs)
        if jobs is not None:
            logger.info("task %r: jobs in %d workers: %s", self.name, workers, jobs.to_dict())
        if explanation is not None:
            logger.info("task %r: no solution (%s): %s", self.name, reason.value, explanation)
        return self._last

    def explain_failure(self) -> FailureExplanation:
        """The first failing stage on the critical path, its failure comments, and the pairs
        connectors dropped as incompatible."""
        return explain_failure(self)

    def to_dict(
        self,
        *,
        state_encoder: Callable[[Any], Any] | None = default_state_encoder,
        include_states: bool = True,
    ) -> dict[str, Any]:
        """Introspection data of the last run (see stages.introspection.task_to_dict)."""
        return task_to_dict(self, state_encoder=state_encoder, include_states=include_states)

    # ------------------------------------------------------------------ framework
    def _start_jobs(self, workers: int) -> StageJobs | None:
        """The run's jobs on the process-wide pool of ``workers`` processes, every robot of the
        stages that plan motions loaded there; None when no stage plans motions."""
        from stages.worker_pool import worker_pool

        stages = [s for s in self.walk() if getattr(s, "plans_motion", False)]
        if not stages:
            return None
        robots: dict[str, None] = {}
        for s in stages:
            robot = s.motion_robot()
            source = getattr(getattr(robot, "config", None), "source", None)
            if source is None:
                raise InputError(
                    f"stage {s.path!r}: planning with workers needs a robot loaded from a robot "
                    "config file (tamp.core.robot_model.load_robot)"
                )
            robots[str(source)] = None
        pool = worker_pool(workers)
        for key in robots:
            pool.ensure_robot(key)
        return StageJobs(pool, stages)

    def _new_solution(self, solution: Solution) -> None:
        super()._new_solution(solution)
        if not solution.is_failure:
            for cb in self._task_callbacks:
                cb(solution)

    def _prepare(self, seed: int) -> None:
        self.reset()
        self.run.seed = seed
        self._all = []
        self._last = None
        problems: list[InitProblem] = []
        stages = list(self.walk())
        for i, stage in enumerate(stages):
            stage._setup(self, i, problems)
        for stage in stages:
            if isinstance(stage, MonitoringGenerator):
                stage._check_monitored_in(self, problems)
        if self._children and not any(isinstance(s, Generator) for s in stages):
            problems.append(
                InitProblem(self.path, "the task has no generator: no stage creates states")
            )
        # the outside world of the task: it receives the task's solutions' end states
        self.prev_ends = Interface()
        self.next_starts = Interface()
        n = len(problems)
        self._resolve_interface(GENERATE, problems)
        if len(problems) == n:
            self._validate(problems)
        if problems:
            raise StageTreeError(_unique(problems))


def _unique(problems: Iterable[InitProblem]) -> list[InitProblem]:
    seen: set[tuple[str, str]] = set()
    out = []
    for p in problems:
        key = (p.path, p.message)
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out
