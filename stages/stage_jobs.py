"""Stage work as jobs: the motion-planning calls of stages, run in worker processes.

Every solver call of a stage goes through :meth:`stages.stage.Stage.plan_motion`, which makes
it a *job*: a pure function of values (the solver, the start joint vector and scene, the goal,
the group, a budget, and a seed). The seed is derived from the task's seed, the stage's id and
the job's inputs (:func:`job_identity`), not from the order in which a generator was drawn
from; so a job gives the same result wherever and whenever it runs.

With ``Task.plan(workers=1)`` (the default) a job runs at once, in the planning process: no
pool, nothing else changes. With ``workers=N > 1`` a :class:`StageJobs` runs them in a
:class:`~stages.worker_pool.WorkerPool` of N processes. The scheduler itself does not change:
it still takes one compute call after the other in MTC's order, and each stage still commits
its solutions in that order. What changes is that the jobs the scheduler will most likely
ask for next are already computing: whenever a worker is idle, :class:`StageJobs` looks at
the work waiting in the stages that plan motions (a connector's pending pairs, best first; a
propagator's enabled states, best first; the queue of a stage that keeps one, through its
``waiting_inputs(n)`` and ``compute_waiting(item)``: ComputeIK's targets), rank by rank
across the stages in tree order (the order a serial pass over the tree takes them), finds
out which job each would run (a *peek*: the stage's compute code runs up to its solver call,
which hands back the job instead of running it; a compute that would send something before
that is stopped before it changes anything), and gives the first new one to the idle worker.
When the scheduler reaches a job, its result is taken from there (waiting for it if it still
runs), or the job is submitted then.

Because a job is pure and the commit order is the serial one, the same seed gives the same
solutions for any N: the costs and trajectories are identical. (Time limits are the exception,
as for any planner: a job whose budget runs out is cut where the clock says. With budgets that
do not bind, the outcome does not depend on N.)

A worker that gets no CPU time while the scheduler waits for its job (at idle priority, with
every core busy with other programs: :data:`stages.worker_pool.PRIORITIES`) is noticed from
its process's CPU time (:data:`STARVED_AFTER_S`, :data:`STARVED_SHARE`): the scheduler runs the
job itself and the rest of the run as with one worker, and the next runs do not wait for the
workers until one delivers a job again.

A job that raises (in a worker, or here when the planning process runs it itself) and a worker
that dies become a failed solver result: the stage records a failure with the reason,
``worker error: ...``; a dead worker is replaced. (With ``workers=1`` an exception reaches the
caller, as it always did.)
"""

from __future__ import annotations

import hashlib
import logging
import pickle
from collections.abc import Iterator
from dataclasses import dataclass, fields, is_dataclass
from time import perf_counter, process_time
from typing import Any

import numpy as np

from stages.properties import PropertyMap
from stages.worker_pool import JobOutcome, MotionJob, WorkerPool, run_motion_job

__all__ = ["JobStats", "MotionInputs", "MotionReuse", "StageJobs", "job_identity"]

logger = logging.getLogger(__name__)

#: How many waiting inputs of each stage are looked at when a worker is idle.
LOOKAHEAD = 4


@dataclass(frozen=True)
class MotionInputs:
    """A solver call's inputs as bytes, made once per call for both of its keys (the job's,
    :func:`job_identity`, and the reuse's, :meth:`MotionReuse.key`): the group, the start
    joint vector, the scene's collision signature, and the goal with the solver's options."""

    group: str
    q: bytes
    scene: bytes
    goal_options: bytes

    @classmethod
    def of(
        cls, state: Any, goal: Any, group: str, options: tuple[tuple[str, Any], ...]
    ) -> MotionInputs:
        return cls(
            group,
            np.ascontiguousarray(state.q, dtype=float).tobytes(),
            state.scene.collision_signature_bytes(),
            _value_bytes((goal, options)),
        )


def _value_bytes(value: Any) -> bytes:
    """``value`` (a goal and the solver's options) as bytes that do not depend on where its
    classes live: a dataclass by its class name and fields, an array by its dtype, shape and
    bytes, tuples and lists item by item, numbers and strings by ``repr``. (Pickled bytes
    name the module, so moving a class would change every job's seed.) Anything else is
    pickled."""
    kind = type(value)
    if kind in _PLAIN or value is None:  # (the common kinds first, by their exact type)
        return repr(value).encode()
    if kind is tuple or kind is list:
        return b"T(" + b",".join([_value_bytes(v) for v in value]) + b")"
    if kind is np.ndarray:
        return _array_bytes(value)
    names = _FIELDS.get(kind)
    if names is None and is_dataclass(value) and not isinstance(value, type):
        names = _FIELDS[kind] = (kind.__name__, tuple(f.name for f in fields(value)))
    if names is not None:
        parts = [names[0].encode()]
        parts += [_value_bytes(getattr(value, name)) for name in names[1]]
        return b"D(" + b",".join(parts) + b")"
    # subclasses of those kinds (numpy's scalars are floats and ints): as their base kind
    if isinstance(value, np.ndarray):
        return _array_bytes(value)
    if isinstance(value, tuple | list):
        return b"T(" + b",".join([_value_bytes(v) for v in value]) + b")"
    if isinstance(value, bool | int | float | str):
        return repr(value).encode()
    return pickle.dumps(value, protocol=5)


def _array_bytes(value: np.ndarray) -> bytes:
    array = np.ascontiguousarray(value)
    return b"A" + f"{array.dtype.str}{array.shape}".encode() + array.tobytes()


#: the exact types :func:`_value_bytes` writes by ``repr`` (a subclass goes the long way)
_PLAIN = frozenset((bool, int, float, str))
#: per dataclass: its name and its fields' names, in order
_FIELDS: dict[type, tuple[str, tuple[str, ...]]] = {}


def job_identity(task_seed: int, stage_id: int, inputs: MotionInputs) -> tuple[bytes, int]:
    """The key of a job (equal for equal inputs of one stage in one run) and its seed (a
    non-negative 63-bit integer): both from the task's seed, the stage id and the call's
    inputs (the start joint vector, the scene's collision signature, the goal, the group and
    the solver's options)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(f"{task_seed}:{stage_id}:{inputs.group}:".encode())
    h.update(inputs.q)
    h.update(inputs.scene)
    h.update(inputs.goal_options)
    key = h.digest()
    return key, int.from_bytes(key[:8], "little") >> 1


class MotionReuse:
    """Successful motion-planning results kept across planning runs of different stage trees
    (the pipeline's feedback rounds): a stage that asks for the same motion as a stage of an
    earlier run (the same path in the tree, the same solver and options, start joint vector,
    scene, goal and group) gets that run's result instead of planning it again. When a new
    symbolic plan shares its first actions with a plan that failed, the stages of those actions
    have the same paths and inputs, so their motions are not solved again.

    Only successes are kept: a failure may come from its budget, and a later run may have more.
    A result is the same object in both runs (stages do not change a result they receive). The
    key holds no seed and no stage id: the inputs alone decide what the motion is, so a run that
    reuses gives what it would have planned itself up to the solver's random draws (the same
    draws, as the seed comes from the same inputs, when the stage trees agree before it)."""

    def __init__(self) -> None:
        self._results: dict[bytes, Any] = {}
        #: results handed out again, and results kept
        self.hits = 0
        self.kept = 0

    @staticmethod
    def key(path: str, solver: Any, inputs: MotionInputs) -> bytes:
        """The key of a motion: the stage's path, the solver (its class and settings) and the
        call's inputs."""
        h = hashlib.blake2b(digest_size=20)
        h.update(f"{path}:{inputs.group}:".encode())
        h.update(pickle.dumps(solver, protocol=5))
        h.update(inputs.goal_options)
        h.update(inputs.q)
        h.update(inputs.scene)
        return h.digest()

    def get(self, key: bytes) -> Any:
        """The kept result for ``key``, or None."""
        found = self._results.get(key)
        if found is not None:
            self.hits += 1
        return found

    def keep(self, key: bytes, result: Any) -> None:
        """Keep ``result`` under ``key`` when it is a success."""
        if result and key not in self._results:
            self._results[key] = result
            self.kept += 1


class _Captured(BaseException):
    """Raised by plan_motion while peeking: the job the stage would run."""

    def __init__(self, key: bytes, job: MotionJob, scene: Any) -> None:
        super().__init__("captured")
        self.key, self.job, self.scene = key, job, scene


class _NotAJob(BaseException):
    """Raised while peeking when the stage would record a solution before any solver call."""


class _PeekTask:
    """The task as a peeking stage sees it: the same, except that storing a solution stops
    the peek (a BaseException: stage code that catches errors does not swallow it)."""

    __slots__ = ("_task",)

    def __init__(self, task: Any) -> None:
        object.__setattr__(self, "_task", task)

    @property
    def _all(self) -> list[Any]:
        raise _NotAJob

    def __getattr__(self, name: str) -> Any:
        return getattr(self._task, name)


@dataclass
class JobStats:
    """What the jobs of one planning run did."""

    workers: int
    #: jobs given to workers
    submitted: int = 0
    #: jobs whose results a stage used
    used: int = 0
    #: jobs a stage asked for before any worker had started them: run in the planning process
    local: int = 0
    #: seconds spent on those (wall clock, and CPU)
    local_s: float = 0.0
    local_cpu_s: float = 0.0
    #: seconds the planning process waited for a worker's job
    wait_s: float = 0.0
    #: CPU seconds the workers spent on this run's jobs (used or not)
    worker_cpu_s: float = 0.0
    #: CPU seconds the planning process spent looking ahead (the peeks and the submissions)
    #: and collecting the workers' results: work a run with one worker does not do
    lookahead_cpu_s: float = 0.0
    collect_cpu_s: float = 0.0
    #: jobs that raised in a worker (recorded as failures of their stage)
    errors: int = 0
    #: workers that died during the run (replaced)
    worker_deaths: int = 0
    #: 1 when the run found a worker starved of CPU time and planned on here (see
    #: :class:`StageJobs`)
    starved: int = 0

    def to_dict(self) -> dict[str, float]:
        """Plain data."""
        return dict(self.__dict__)


#: While the scheduler waits for a worker's job, it looks this often (s) whether the worker is
#: getting CPU time ...
STARVATION_CHECK_S = 0.05
#: ... and a worker that got less than :data:`STARVED_SHARE` of a core over a window of this
#: long (s) counts as starved. A worker at idle priority (:data:`stages.worker_pool.PRIORITIES`)
#: gets next to nothing while every core is busy with processes of normal priority (with two
#: busy loops on the 2-core machine, a pick_pour_place benchmark with idle workers had not
#: finished after 300 s before the scheduler watched for this); one that computes a long job
#: is not starved however long it takes. (The system counts CPU time in ticks of 10 ms: a
#: window of 0.1 s sees a worker's share in steps of a tenth.)
STARVED_AFTER_S = 0.1
STARVED_SHARE = 0.25


class _StarvationWatch:
    """Whether the worker running job ``job_id`` is starved of CPU time while the scheduler
    waits for it (from ``t0``, perf_counter time): its process's CPU seconds against the wall
    clock, over windows of :data:`STARVED_AFTER_S` from the first look (a wait shorter than
    :data:`STARVATION_CHECK_S`, most of them, reads nothing)."""

    def __init__(self, pool: WorkerPool, job_id: int | None, t0: float) -> None:
        self.pool, self.job_id = pool, job_id
        self.t0 = t0
        self.t_mark = 0.0
        self.cpu_mark: float | None = None
        self.share = 1.0
        self.waited = 0.0

    def starved(self) -> bool:
        now = perf_counter()
        self.waited = now - self.t0
        if self.job_id is None:
            return False
        if self.cpu_mark is None:  # the first look: the window starts here
            self.cpu_mark, self.t_mark = self.pool.worker_cpu_s(self.job_id), now
            return False
        if now - self.t_mark < STARVED_AFTER_S:
            return False
        cpu = self.pool.worker_cpu_s(self.job_id)
        if cpu is None:
            return False
        self.share = (cpu - self.cpu_mark) / (now - self.t_mark)
        self.t_mark, self.cpu_mark = now, cpu
        return self.share < STARVED_SHARE


class StageJobs:
    """The jobs of one planning run with a pool (see the module docstring)."""

    def __init__(self, pool: WorkerPool, stages: list[Any], *, lookahead: int = LOOKAHEAD):
        self.pool = pool
        self.stages = stages
        self.lookahead = lookahead
        self.peeking = False
        self.stats = JobStats(pool.size)
        self._deaths0 = pool.deaths
        self._done: dict[bytes, JobOutcome] = {}
        self._inflight: dict[int, bytes] = {}
        self._inflight_keys: set[bytes] = set()
        #: keys whose results a stage took (a speculation does not run them again)
        self._used: set[bytes] = set()
        self._peeked: dict[tuple[Any, ...], _Captured | None] = {}
        #: set when a worker got no CPU time while the scheduler waited for it (every core
        #: busy with other programs, the workers at idle priority): from then on, this run
        #: submits nothing more and runs every job it needs here. ``pool.starved`` stays set
        #: for the next runs, which submit jobs but do not wait for them (a job still running
        #: is run here too) until a worker delivers one: then the workers get CPU time again.
        self.starved = False

    # ------------------------------------------------------------------ the stage's call
    def result(self, stage: Any, key: bytes, job: MotionJob, robot: Any, scene: Any) -> Any:
        """The solver result of ``job``: computed by a worker when one has started it, else
        here (while the workers compute the jobs that come after it); while peeking, hand the
        job back to the peek instead."""
        if self.peeking:
            raise _Captured(key, job, scene)
        if key not in self._done:
            waits = key in self._inflight_keys and not (self.starved or self.pool.starved)
            if not (waits and self._wait_for(key)):
                return self._run_here(key, job, robot, scene)
        else:
            self.prefetch()
        outcome = self._done.pop(key)
        self._used.add(key)
        self.stats.used += 1
        if outcome.error is not None:
            return self._failed(job, outcome.error)
        return outcome.result

    def _wait_for(self, key: bytes) -> bool:
        """Wait for the outcome of ``key``'s job, running in a worker (giving idle workers
        jobs meanwhile); False when the worker is starved of CPU time (see :attr:`starved`)."""
        self.prefetch()
        t0 = perf_counter()
        watch = _StarvationWatch(self.pool, self._job_id(key), t0)
        try:
            while key not in self._done:
                self._collect(timeout=STARVATION_CHECK_S)
                if key in self._done:
                    break
                self.prefetch()
                if watch.starved():
                    self.starved = self.pool.starved = True
                    self.stats.starved += 1
                    logger.info(
                        "a stage worker got %.0f %% of a core in %.2f s of waiting for it: the "
                        "rest of this run is planned in this process",
                        100 * watch.share,
                        watch.waited,
                    )
                    return False
            return True
        finally:
            self.stats.wait_s += perf_counter() - t0

    def _run_here(self, key: bytes, job: MotionJob, robot: Any, scene: Any) -> Any:
        """Run ``job`` in the planning process (while the workers compute what comes after
        it); a worker's outcome for it that comes later is not used."""
        self.stats.local += 1
        self._used.add(key)
        self.prefetch()
        t0 = perf_counter()
        c0 = process_time()
        try:
            result = run_motion_job(job, robot, scene)
        except Exception as error:  # as a worker reports it (see the module docstring)
            result = self._failed(job, f"{type(error).__name__}: {error}")
            self.stats.errors += 1
        self.stats.local_s += perf_counter() - t0
        self.stats.local_cpu_s += process_time() - c0
        self._collect(timeout=0.0)
        return result

    def _job_id(self, key: bytes) -> int | None:
        return next((i for i, k in self._inflight.items() if k == key), None)

    @staticmethod
    def _failed(job: MotionJob, why: str) -> Any:
        failure = getattr(job.solver, "failure", None)
        if failure is not None:  # a solver whose results are not motions says how it fails
            return failure(f"worker error: {why}")
        from stages.solvers import SolverResult
        from tamp.motion.status import MotionStatus

        q = np.asarray(job.q, dtype=float)[None, :]
        return SolverResult(False, None, q, f"worker error: {why}", status=MotionStatus.ERROR)

    def close(self) -> JobStats:
        """End of the run: forget its jobs (workers still running one finish it; its outcome
        is dropped by the next run) and return the statistics."""
        self.stats.worker_deaths = self.pool.deaths - self._deaths0
        self._done.clear()
        self._peeked.clear()
        return self.stats

    # ------------------------------------------------------------------ the pool
    def _submit(self, key: bytes, job: MotionJob, scene: Any) -> None:
        job_id = self.pool.submit(job, scene)
        self._inflight[job_id] = key
        self._inflight_keys.add(key)
        self.stats.submitted += 1

    def _collect(self, timeout: float | None = None) -> None:
        c0 = process_time()
        try:
            self._collect_outcomes(timeout)
        finally:
            self.stats.collect_cpu_s += process_time() - c0

    def _collect_outcomes(self, timeout: float | None) -> None:
        """Take every outcome the workers have (waiting up to ``timeout`` s for one)."""
        for outcome in self.pool.wait(timeout):
            self.pool.starved = False  # a worker delivered (this run's job or not): CPU again
            key = self._inflight.pop(outcome.job_id, None)
            if key is None:
                continue  # a job of an earlier run
            self._inflight_keys.discard(key)
            self.stats.worker_cpu_s += outcome.cpu_s
            if outcome.error is not None:
                self.stats.errors += 1
                logger.warning("stage job failed in a worker: %s", outcome.error)
            self._done[key] = outcome

    # ------------------------------------------------------------------ speculation
    def prefetch(self) -> None:
        """Give every idle worker the best waiting job that is not started yet (see the module
        docstring)."""
        if self.starved:
            return
        free = self.pool.idle()
        if free <= 0:
            return
        c0 = process_time()
        try:
            self._give_jobs(free)
        finally:
            self.stats.lookahead_cpu_s += process_time() - c0

    def _give_jobs(self, free: int) -> None:
        """Peek the waiting inputs in order and submit the first ``free`` new jobs."""
        for stage, a, b, forward in self._candidates():
            cap = self._peek(stage, a, b, forward)
            if cap is None:
                continue
            key = cap.key
            if key in self._done or key in self._inflight_keys or key in self._used:
                continue
            self._submit(key, cap.job, cap.scene)
            free -= 1
            if free <= 0:
                return

    def _candidates(self) -> Iterator[tuple[Any, Any, Any, bool | None]]:
        lists = [items for stage in self.stages if (items := self._inputs_of(stage))]
        for rank in range(self.lookahead):
            for items in lists:
                if rank < len(items):
                    yield items[rank]

    def _inputs_of(self, stage: Any) -> list[tuple[Any, Any, Any, bool | None]]:
        if stage._budget is not None and stage.compute_time >= stage._budget:
            return []
        n = self.lookahead
        waiting = getattr(stage, "waiting_inputs", None)
        if waiting is not None:  # a stage with a queue of its own (ComputeIK's child solutions)
            return [(stage, item, None, None) for item in waiting(n)]
        pending = getattr(stage, "pending", None)
        if pending is not None:  # a connector: its pairs, best first, both states enabled
            out = []
            for a, b in pending:
                if a._key[0] != 0 or b._key[0] != 0 or len(out) >= n:
                    break
                out.append((stage, a, b, True))
            return out
        out = []
        for iface, forward in ((stage.starts, True), (stage.ends, False)):
            if iface is None:
                continue
            for s in iface.states():
                if s._key[0] != 0 or len(out) >= n:
                    break
                out.append((stage, s, None, forward))
        return out

    def _peek(self, stage: Any, a: Any, b: Any, forward: bool | None) -> _Captured | None:
        """The job ``stage`` would run for input ``a`` (and ``b``, a connector's end; with
        ``forward`` None, ``a`` is an item of the stage's own queue), found by running its
        compute code up to its solver call; None when it would run none."""
        k = (stage, a, b, forward)
        if k in self._peeked:
            return self._peeked[k]
        cap: _Captured | None = None
        task = stage._task
        props = stage._interface_props
        saved = [p.from_interface for p in props]
        # (a stage's compute may draw from its own random stream before its solver call: the
        # look must leave the stream where it was, or the real call would draw other numbers)
        rng = stage._rng
        rng_state = None if rng is None else rng.bit_generator.state
        stage._task = _PeekTask(task)
        self.peeking = True
        try:
            if forward is None:  # (the stage reads its queued item's properties itself)
                stage.compute_waiting(a)
            else:
                if props:
                    PropertyMap.init_from_interface(props, a.properties)
                if b is not None:
                    stage.compute(a, b)
                elif forward:
                    stage.compute_forward(a)
                else:
                    stage.compute_backward(a)
        except _Captured as captured:
            cap = captured
        except _NotAJob:
            cap = None
        except Exception:  # the real compute call meets (and reports) the same problem
            cap = None
        finally:
            self.peeking = False
            stage._task = task
            for p, v in zip(props, saved, strict=True):
                p.from_interface = v
            if rng is None:
                stage._rng = None  # (made by the look: the real call makes the same afresh)
            else:
                rng.bit_generator.state = rng_state
        self._peeked[k] = cap
        return cap
