"""A persistent pool of worker processes for the expensive stage work (motion planning calls).

One pool per size per process (:func:`worker_pool`), started once and kept until the process
exits: each worker imports the planning stack once, loads every robot it is given once and
warms its kernels (:func:`tamp.warmup.warm_up`; numba loads them from its disk cache), outside
any planning clock. Per job only small values travel: a :class:`MotionJob` (the solver, the
start joint vector, the goal, the group, the seed and the budget) and the id of its scene; a
scene travels once per worker as plain values (:func:`scene_to_value`) and is kept there under
its id.

Failures are values: a job that raises in the worker comes back as an error message; a worker
that dies (killed, a crash in a C++ binding) is reported for the job it ran, with its exit
code, and replaced by a fresh worker. Nothing here hangs: every wait also watches the
workers' process sentinels.

Workers are fresh interpreters (``python -m stages.worker_process``, see there), talking over
two pipes: no fork of a process that holds threads of numba, pinocchio or a viewer, and no
re-import of the caller's main script (what multiprocessing's ``spawn`` would do).
"""

from __future__ import annotations

import atexit
import contextlib
import itertools
import logging
import os
import pickle
import subprocess
import sys
from collections.abc import Hashable
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

import numpy as np

from tamp.core.scene import AttachedObject, Scene, WorldObject
from tamp.core.seeds import seeded_generator
from tamp.errors import InputError, TampError

__all__ = [
    "DEFAULT_PRIORITY",
    "PRIORITIES",
    "JobOutcome",
    "MotionJob",
    "WorkerPool",
    "configured_priority",
    "resolve_priority",
    "run_motion_job",
    "scene_from_value",
    "scene_to_value",
    "shutdown_worker_pools",
    "worker_pool",
]

logger = logging.getLogger(__name__)

#: Seconds a worker may take to start (import, load a robot, warm its kernels) before the pool
#: reports it as failed; a safety stop, not a limit planning depends on.
START_TIMEOUT_S = 600.0

#: The workers' scheduling priorities (:func:`stages.worker_process.lower_priority`):
#:
#: - ``"idle"``: the workers run on the CPU time the planning process and the machine's other
#:   programs leave free, and waking one never takes the planning process's core. The
#:   planning process is the run's critical path (it runs the scheduler, the stage code and
#:   every job it needs before a worker could start it); on a machine with fewer cores than
#:   workers plus one, a worker woken at normal priority takes its core. Measured on 2 cores
#:   with 2 workers (``tamp bench tasks --tasks pick_pour_place --workers 1,2 --repeat 5``,
#:   three alternations each): 2 workers took 0.66-0.71 of 1 worker's time at idle, 0.74-0.75
#:   at normal, 0.70-0.74 with SCHED_BATCH (no wake-up preemption, fair shares). A worker that
#:   gets no CPU time (every core busy with other programs) is noticed by
#:   :class:`stages.stage_jobs.StageJobs`, which then plans the rest of the run itself.
#: - ``"normal"``: the workers share the cores with the planning process as equals (with
#:   other programs busy, they still get their share).
#: - ``"auto"`` (the default): idle when the workers and the planning process are more than
#:   the machine's cores, else normal (then every process has a core of its own, and normal
#:   priority keeps the workers' share when other programs get busy).
#:
#: The environment variable ``TAMP_WORKER_PRIORITY`` chooses for the process-wide pools
#: (:func:`worker_pool`).
PRIORITIES = ("auto", "idle", "normal")
DEFAULT_PRIORITY = "auto"


def resolve_priority(priority: str, size: int, what: str = "a worker pool's priority") -> str:
    """``"idle"`` or ``"normal"`` for a pool of ``size`` workers (``"auto"`` resolved for this
    machine: see :data:`PRIORITIES`); InputError naming ``what`` for another value."""
    if priority not in PRIORITIES:
        raise InputError(f"{what} must be one of {', '.join(PRIORITIES)}, got {priority!r}")
    if priority != "auto":
        return priority
    return "idle" if size + 1 > (os.cpu_count() or 1) else "normal"


@dataclass(frozen=True)
class MotionJob:
    """One solver call as values: ``solver.plan(RobotState(scene, q, joint_names), goal,
    group=group, checker=checker_for(robot, scene), budget=budget,
    rng=numpy.random.default_rng(seed), **options)``.

    ``robot`` is the robot config's path (the worker loads it with
    :func:`tamp.core.robot_model.load_robot`); ``q`` the full start joint vector (rad or m);
    ``budget`` in seconds; ``options`` extra keyword arguments of the solver (sorted pairs).
    """

    robot: str
    solver: Any
    q: np.ndarray
    joint_names: tuple[str, ...] | None
    goal: Any
    group: str
    budget: float
    seed: int
    options: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class JobOutcome:
    """What came back for a job: ``result`` (the solver's SolverResult) or ``error`` (why
    there is none: the worker's exception, or that the worker died)."""

    job_id: int
    result: Any = None
    error: str | None = None
    #: CPU seconds the worker spent on the job
    cpu_s: float = 0.0


def run_motion_job(job: MotionJob, robot: Any, scene: Scene) -> Any:
    """Run ``job`` here (in a worker or in the planning process): the same call either way."""
    from tamp.core.collision import checker_for
    from tamp.core.state import RobotState

    state = RobotState(scene, job.q, job.joint_names)
    return job.solver.plan(
        state,
        job.goal,
        group=job.group,
        checker=checker_for(robot, scene),
        budget=job.budget,
        rng=seeded_generator(job.seed),  # (default_rng's stream, in a quarter of the time)
        **dict(job.options),
    )


# ------------------------------------------------------------------------------ scene values


def _object_value(obj: WorldObject) -> tuple:
    return (
        obj.name,
        obj.shape,
        np.array(obj.X_WO),
        obj.color,
        obj.movable,
        obj.mass,
        obj.friction,
        obj.role,
        dict(obj.properties),
    )


def _object_from(value: tuple) -> WorldObject:
    name, shape, X_WO, color, movable, mass, friction, role, properties = value
    return WorldObject(name, shape, X_WO, color, movable, mass, friction, role, properties)


def scene_to_value(scene: Scene) -> tuple:
    """A scene as plain, picklable values (exact: poses are copied bit for bit)."""
    return (
        [_object_value(o) for o in scene.objects.values()],
        [
            (_object_value(a.source), a.link, np.array(a.X_LO), a.touch_links)
            for a in scene.attached.values()
        ],
        sorted(tuple(sorted(p)) for p in scene.allowed),
    )


def scene_from_value(value: tuple) -> Scene:
    """Inverse of :func:`scene_to_value`."""
    objects, attached, allowed = value
    return Scene(
        [_object_from(o) for o in objects],
        [AttachedObject(_object_from(s), link, X, touch) for s, link, X, touch in attached],
        [tuple(p) for p in allowed],
    )


# ------------------------------------------------------------------------------ the pool


@dataclass
class _Worker:
    index: int
    process: subprocess.Popen[bytes]
    #: what the pool sends on, and what it reads (EOF when the worker is gone)
    out: Connection
    conn: Connection
    #: the job it runs (None: idle)
    job: int | None = None
    scenes: set[int] = field(default_factory=set)


class WorkerPool:
    """``size`` worker processes that run :class:`MotionJob` values (see the module docstring).

    Use :func:`worker_pool` for the process-wide pool of a size; ``close()`` ends the workers.
    """

    def __init__(self, size: int, *, priority: str = DEFAULT_PRIORITY) -> None:
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise InputError(f"a worker pool needs a positive number of workers, got {size!r}")
        self.size = size
        #: ``"idle"`` or ``"normal"`` (see :data:`PRIORITIES`)
        self.priority = resolve_priority(priority, size)
        self._robots: list[str] = []
        self._scene_ids: dict[Hashable, int] = {}
        self._scene_values: dict[int, tuple] = {}
        self._ids = itertools.count(1)
        #: workers replaced after they died (for reports)
        self.deaths = 0
        #: set by the scheduler when a worker got no CPU time while it waited (see
        #: :class:`stages.stage_jobs.StageJobs`: the next runs do not wait for the workers
        #: until one delivers a result in time)
        self.starved = False
        self._workers = [self._start(i) for i in range(size)]

    # ------------------------------------------------------------------ lifecycle
    def _start(self, index: int) -> _Worker:
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        env = dict(os.environ)
        # the child imports what this process can (a test's solver class, a worktree's code)
        env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
        process = subprocess.Popen(
            [sys.executable, "-m", "stages.worker_process", str(to_child_r), str(from_child_w)],
            pass_fds=(to_child_r, from_child_w),
            stdin=subprocess.DEVNULL,
            env=env,
        )
        os.close(to_child_r)
        os.close(from_child_w)
        out = Connection(to_child_w, readable=False)
        conn = Connection(from_child_r, writable=False)
        worker = _Worker(index, process, out, conn)
        if self.priority != "normal":  # (set by the worker before its first job)
            with contextlib.suppress(OSError, ValueError):  # a dead worker: reported by its job
                out.send(("priority", self.priority))
        for key in self._robots:
            self._load_robot(worker, key)
        return worker

    def _load_robot(self, worker: _Worker, key: str) -> None:
        try:
            worker.out.send(("robot", key))
            if not worker.conn.poll(START_TIMEOUT_S):
                raise TampError(f"no answer in {START_TIMEOUT_S:g} s")
            _, _, error = worker.conn.recv()
        except (EOFError, OSError, TampError) as why:
            code = worker.process.poll()
            raise TampError(
                f"stage worker {worker.index} did not start (robot {key}): "
                + (str(why) or "no answer" if code is None else f"it exited with code {code}")
            ) from None
        if error is not None:
            raise TampError(f"stage worker {worker.index} cannot load robot {key}: {error}")

    def ensure_robot(self, config_path: str) -> None:
        """Load the robot of ``config_path`` in every worker and warm its kernels (once; this
        is setup, to do before a planning clock starts)."""
        if config_path in self._robots:
            return
        for worker in self._workers:
            self._load_robot(worker, config_path)
        self._robots.append(config_path)

    def close(self) -> None:
        """Stop the workers."""
        for w in self._workers:
            with contextlib.suppress(OSError, ValueError):  # a dead worker needs no stop
                w.out.send(("stop",))
        for w in self._workers:
            try:
                w.process.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                # (a worker at idle priority on a machine whose every core is busy may not
                # get the CPU time to stop, nor soon to die: it is killed and left to go)
                w.process.kill()
                with contextlib.suppress(subprocess.TimeoutExpired):
                    w.process.wait(timeout=1.0)
            w.out.close()
            w.conn.close()
        self._workers = []

    @property
    def pids(self) -> list[int]:
        """The workers' process ids."""
        return [int(w.process.pid) for w in self._workers]

    # ------------------------------------------------------------------ jobs
    def idle(self) -> int:
        """How many workers have no job."""
        return sum(1 for w in self._workers if w.job is None)

    def busy(self) -> int:
        """How many workers run a job."""
        return self.size - self.idle()

    def worker_cpu_s(self, job_id: int) -> float | None:
        """The CPU seconds used so far by the process of the worker that runs job ``job_id``
        (all of its jobs, from the system's process table); None when no worker runs it or
        the system does not tell (only Linux's ``/proc`` is read)."""
        worker = next((w for w in self._workers if w.job == job_id), None)
        if worker is None:
            return None
        return _process_cpu_s(worker.process.pid)

    def process_cpu_s(self) -> float | None:
        """The CPU seconds used so far by all the workers' processes (jobs, messages, and
        what else a worker does: the figure to set against the jobs' own), in clock ticks
        (10 ms on Linux); None where the system does not tell."""
        total = 0.0
        for w in self._workers:
            cpu = _process_cpu_s(w.process.pid)
            if cpu is None:
                return None
            total += cpu
        return total

    def submit(self, job: MotionJob, scene: Scene) -> int:
        """Give ``job`` to an idle worker (there must be one: see :meth:`idle`); returns the
        job's id, which its :class:`JobOutcome` carries."""
        worker = next((w for w in self._workers if w.job is None), None)
        if worker is None:
            raise TampError("no idle stage worker (wait for an outcome first)")
        if job.robot not in self._robots:
            self.ensure_robot(job.robot)
        signature = scene.collision_signature()
        scene_id = self._scene_ids.get(signature)
        if scene_id is None:
            scene_id = self._scene_ids[signature] = len(self._scene_ids) + 1
            self._scene_values[scene_id] = scene_to_value(scene)
        job_id = next(self._ids)
        worker.job = job_id
        try:
            if scene_id not in worker.scenes:
                worker.out.send(("scene", scene_id, self._scene_values[scene_id]))
                worker.scenes.add(scene_id)
            # (plain pickle: multiprocessing's ForkingPickler, which send() uses, copies its
            # dispatch table per message, 12 us of a 30 us job; recv() reads either)
            worker.out.send_bytes(pickle.dumps(("job", job_id, job, scene_id), protocol=5))
        except (OSError, ValueError):
            pass  # the worker died: wait() reports it for this job
        return job_id

    def wait(self, timeout: float | None = None) -> list[JobOutcome]:
        """Block until at least one running job has an outcome (or ``timeout`` s passed; None:
        no limit) and return every outcome available. A worker that died gives an error
        outcome for its job and is replaced."""
        running = [w for w in self._workers if w.job is not None]
        if not running:
            return []
        # (a worker that dies closes its end of the pipe: its connection is ready, with EOF)
        ready = set(wait([w.conn for w in running], timeout=timeout))
        outcomes = []
        for w in running:
            if w.conn not in ready:
                continue
            try:
                kind, job_id, payload, cpu = w.conn.recv()
            except (EOFError, OSError):
                outcomes.append(self._replace_dead(w))
                continue
            w.job = None
            if kind == "done":
                outcomes.append(JobOutcome(job_id, result=payload, cpu_s=cpu))
            else:
                outcomes.append(JobOutcome(job_id, error=str(payload), cpu_s=cpu))
        return outcomes

    def _replace_dead(self, worker: _Worker) -> JobOutcome:
        job_id = worker.job
        try:
            code = worker.process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:  # its pipe broke but it lives on: end it
            worker.process.kill()
            code = worker.process.wait(timeout=5.0)
        pid = worker.process.pid
        worker.out.close()
        worker.conn.close()
        self.deaths += 1
        why = f"stage worker {worker.index} (pid {pid}) died (exit code {code}) running this job"
        logger.warning("%s; starting a new one", why)
        fresh = self._start(worker.index)
        self._workers[self._workers.index(worker)] = fresh
        assert job_id is not None
        return JobOutcome(job_id, error=why)


def _process_cpu_s(pid: int) -> float | None:
    """CPU seconds (user and system) of process ``pid`` from Linux's ``/proc``; None where it
    cannot be read."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
        # the fields after the command name (in parentheses, which may hold spaces): utime
        # and stime are the 14th and 15th of the line, in clock ticks
        fields = stat[stat.rindex(b")") + 2 :].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


_POOLS: dict[tuple[int, str], WorkerPool] = {}


def configured_priority(size: int) -> str:
    """The priority (``"idle"`` or ``"normal"``) of the process-wide pool of ``size`` workers:
    the environment variable ``TAMP_WORKER_PRIORITY``, else :data:`DEFAULT_PRIORITY`,
    resolved for this machine."""
    priority = os.environ.get("TAMP_WORKER_PRIORITY") or DEFAULT_PRIORITY
    return resolve_priority(priority, size, "TAMP_WORKER_PRIORITY")


def worker_pool(size: int, priority: str | None = None) -> WorkerPool:
    """The process-wide pool of ``size`` workers at ``priority`` (started at the first call;
    None: :func:`configured_priority`)."""
    priority = configured_priority(size) if priority is None else resolve_priority(priority, size)
    pool = _POOLS.get((size, priority))
    if pool is None:
        pool = _POOLS[size, priority] = WorkerPool(size, priority=priority)
        logger.info("started %d stage worker(s) at %s priority: pids %s", size, priority, pool.pids)
    return pool


def shutdown_worker_pools() -> None:
    """Stop every pool of this process (also done at exit)."""
    for pool in list(_POOLS.values()):
        pool.close()
    _POOLS.clear()


def _at_exit() -> None:
    if os.getpid() == _OWNER:
        shutdown_worker_pools()


_OWNER = os.getpid()
atexit.register(_at_exit)
