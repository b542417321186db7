"""The base of every stage: :class:`Stage`, and what the tree check reports.

A stage's code says *what* it computes; the framework handles interfaces, costs, pruning,
statistics, time limits and introspection. The stage kinds live in :mod:`stages.compute`
(generators, propagators) and :mod:`stages.connector`; containers in :mod:`stages.container`
and :mod:`stages.parallel`.

Stopping: between any two compute calls the framework checks for a preempt request and the
task's deadline. A long compute should poll :meth:`Stage.should_stop` (or give
:meth:`Stage.time_left` to its solver) so that it returns promptly.

Steps that cannot be interrupted (building a collision checker, a Cartesian path) would still
run past the deadline when they start just before it; so, when the task has a deadline, a
compute call is not started when the *typical cost* of its kind (its stage's class and name,
measured in this process: :mod:`stages.step_costs`) exceeds the time left, and the plan stops
with TIMEOUT. This only acts when the budget is about to run out: with time to spare, what is
planned does not depend on it.
"""

from __future__ import annotations

import enum
import logging
import math
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from time import perf_counter
from typing import Any, Protocol

import numpy as np

from stages.cost_terms import CostTerm, CostTermLike, as_cost_term
from stages.flags import (
    READS_END,
    READS_START,
    UNKNOWN,
    WRITES_NEXT_START,
    WRITES_PREV_END,
    describe,
)
from stages.interface import (
    Interface,
    InterfaceState,
    _seq,
)
from stages.properties import PropertyMap
from stages.run_context import RunContext
from stages.solution import Solution, SubTrajectory
from stages.stage_jobs import MotionInputs, job_identity
from stages.step_costs import WINDOW, step_costs
from stages.worker_pool import MotionJob, run_motion_job
from tamp.errors import InputError, InternalError

__all__ = ["InitProblem", "Stage", "StageTreeError", "TaskStatus"]

logger = logging.getLogger(__name__)

INF = math.inf
_isfinite = math.isfinite
_PRUNED_KEY = (2, -1, INF, 0)

#: A call's duration counts for its kind's typical cost when it took less than this part of the
#: time it had (see stages.step_costs).
_NATURAL = 0.9


def typical_step_cost(stage: Stage) -> float:
    """The typical duration (s) of a compute call of ``stage``'s kind (see
    :mod:`stages.step_costs`); 0 when none was measured yet."""
    return step_costs.typical(stage._cost_kind, stage._durations)


def _learn_step_costs(stages: Iterable[Stage]) -> None:
    """Keep the durations of this run's compute calls for the next runs."""
    for stage in stages:
        if stage._durations:
            step_costs.learn(stage._cost_kind, stage._durations)


class TaskStatus(enum.Enum):
    """How a task's planning ended (why :meth:`Task.plan` stopped): enough solutions, the
    time ran out, nothing is left to compute, or it was preempted. The motion solvers have
    their own vocabulary, :class:`tamp.motion.status.MotionStatus`."""

    ENOUGH_SOLUTIONS = "enough_solutions"
    TIMEOUT = "timeout"
    EXHAUSTED = "exhausted"
    PREEMPTED = "preempted"


class _StopPlanning(Exception):  # noqa: N818 -- control flow, not an error
    """Raised inside a step to unwind to Task.plan when a stop condition holds."""

    def __init__(self, reason: TaskStatus) -> None:
        super().__init__(reason.value)
        self.reason = reason


@dataclass(frozen=True)
class InitProblem:
    """One problem found while checking the stage tree: the stage path and what is wrong."""

    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


class StageTreeError(InputError):
    """The stage tree cannot be planned; ``problems`` lists every problem found, each with the
    stage path."""

    def __init__(self, problems: Iterable[InitProblem]) -> None:
        self.problems: tuple[InitProblem, ...] = tuple(problems)
        n = len(self.problems)
        lines = "\n".join(f"  {p}" for p in self.problems)
        super().__init__(f"{n} problem{'s' if n != 1 else ''} in the stage tree:\n{lines}")


class _Parent(Protocol):
    """What a compute stage needs of its container (see stages.container.ContainerBase)."""

    _pruning: bool

    def _on_child_solution(self, solution: Solution) -> None: ...

    def _on_child_failure(
        self, child: Stage, start: InterfaceState[Any] | None, end: InterfaceState[Any] | None
    ) -> None: ...

    def _set_status(
        self,
        forward: bool,
        creator: Stage | None,
        source: InterfaceState[Any] | None,
        target: InterfaceState[Any],
        status: int,
    ) -> None: ...


class _TaskLike(Protocol):
    """What a stage needs of the task it belongs to (see stages.task.Task)."""

    #: the run's seed, deadline and preemption (stages.run_context.RunContext)
    run: RunContext
    #: the same object (the framework's hot paths read it without the property call)
    _run: RunContext
    #: the run's worker pool side (stages.stage_jobs.StageJobs), None without workers
    _jobs: Any
    #: every solution and failure of the run, in order of creation (``id`` = position + 1)
    _all: list[Solution]


def _as_state(value: Any, stage: Stage, what: str) -> InterfaceState[Any]:
    """An unused InterfaceState from ``value`` (an InterfaceState or a bare robot state)."""
    if isinstance(value, InterfaceState):
        if value.owner is not None or value.incoming or value.outgoing:
            raise InputError(
                f"stage {stage.path!r} sent as {what} an interface state that is already in use; "
                "send a new InterfaceState"
            )
        return value
    return InterfaceState(value)


def _as_solution(value: Any, stage: Stage) -> Solution:
    if isinstance(value, Solution):
        if value.creator is not None:
            raise InputError(f"stage {stage.path!r} sent a solution that was already sent")
        return value
    if isinstance(value, int | float) and not isinstance(value, bool):
        return SubTrajectory(cost=value)
    raise InputError(
        f"stage {stage.path!r} sent {type(value).__name__}; expected a SubTrajectory or a cost"
    )


def _cost_of(solution: Solution) -> float:
    return solution.cost


def _attach(
    solution: Solution, start: InterfaceState[Any], end: InterfaceState[Any], parent: Any
) -> None:
    """Link ``solution`` to its states, both of which existed before; ``parent`` is the
    creator's container (chains through ``end`` change: see ``ContainerBase._chain_epoch``)."""
    solution.start = start
    start.outgoing.append(solution)
    solution.end = end
    end.incoming.append(solution)
    if parent is not None:
        parent._chain_epoch += 1


class Stage:
    """Base of every stage: name, parent, properties, cost term, solutions and failures,
    statistics and the stop conditions.

    Options (also available as properties of the same name):

    - ``timeout``: time limit per compute call, in seconds (None: none). Compute code sees it
      through :meth:`should_stop` / :meth:`time_left`.
    - ``budget``: cumulative compute time over a whole planning run, in seconds (None: none).
      A stage whose budget is spent computes no more.
    - ``forwarded_properties``: names of interface-state properties copied from each input
      state to the state it leads to (unless the stage set them on the new state itself).
    - ``cost_term``: a :class:`~stages.cost_terms.CostTerm`, a function of a sub-trajectory, or
      a constant; None keeps the costs the stage's code gives.
    """

    # Slots for the framework's own attributes (a subclass keeps a __dict__ for its own): a
    # stage has over 30 attributes, and CPython 3.11 stops sharing the keys of instance dicts
    # that large, so every attribute access in the framework's hot paths went through a
    # dictionary lookup (about 8 % of the stage benchmark's time).
    __slots__ = (
        "__dict__",
        "__weakref__",
        "_budget",
        "_call_deadline",
        "_call_start",
        "_cost_kind",
        "_cost_term",
        "_durations",
        "_forwarded",
        "_interface_props",
        "_rng",
        "_solution_callbacks",
        "_solutions",
        "_sorted_solutions",
        "_task",
        "_timeout",
        "compute_time",
        "ends",
        "failures",
        "id",
        "name",
        "next_starts",
        "num_failures",
        "parent",
        "prev_ends",
        "properties",
        "runs",
        "starts",
    )

    kind = "stage"
    _required = UNKNOWN
    #: whether this stage computes itself (containers run their children: their own calls are
    #: not steps of a kind)
    _leaf = True
    #: whether this stage's compute calls plan through :meth:`plan_motion` (with workers, the
    #: task looks at its waiting inputs to start their jobs ahead; see stages.stage_jobs)
    plans_motion = False
    #: whether a failure of this stage may prune (a Merger's failed combination does not: the
    #: next combination may succeed)
    _failures_prune = True

    def __init__(
        self,
        name: str,
        *,
        cost_term: CostTermLike = None,
        timeout: float | None = None,
        budget: float | None = None,
        forwarded_properties: Iterable[str] = (),
    ) -> None:
        if not isinstance(name, str) or not name or "/" in name:
            raise InputError(f"a stage name must be a non-empty string without '/', got {name!r}")
        self.name = name
        self.parent: Any = None  # a container (stages.container.ContainerBase) or None
        self.properties = PropertyMap(owner=name)
        p = self.properties
        p.declare(
            "timeout",
            type=float,
            default=None,
            description="time limit per compute call (s); None: no limit",
        )
        p.declare(
            "budget",
            type=float,
            default=None,
            description="cumulative compute time per planning run (s); None: no limit",
        )
        p.declare(
            "forwarded_properties",
            type=(tuple, list, set, frozenset),
            default=(),
            description="interface-state properties copied from input to output states",
        )
        if timeout is not None:
            p["timeout"] = timeout
        if budget is not None:
            p["budget"] = budget
        fwd = tuple(forwarded_properties)
        if fwd:
            p["forwarded_properties"] = fwd
        self._cost_term: CostTerm | None = as_cost_term(cost_term)
        #: pull interfaces: states this stage reads (filled by its neighbours)
        self.starts: Interface | None = None
        self.ends: Interface | None = None
        #: push interfaces: where this stage writes states (set by the parent)
        self.prev_ends: Interface | None = None
        self.next_starts: Interface | None = None
        # successful solutions in order of creation (``solutions`` sorts them when read)
        self._solutions: list[Solution] = []
        self._sorted_solutions: list[Solution] | None = []
        #: failed attempts, in the order they happened
        self.failures: list[Solution] = []
        self.num_failures = 0
        #: total compute time of this planning run, in seconds (containers include children)
        self.compute_time = 0.0
        #: number of compute calls in this planning run
        self.runs = 0
        #: pre-order index in the task's stage tree (0 = the task); -1 before planning
        self.id = -1
        self._task: _TaskLike | None = None
        self._solution_callbacks: list[Callable[[Solution], None]] = []
        self._timeout: float | None = None
        self._budget: float | None = None
        self._forwarded: tuple[str, ...] = ()
        self._interface_props: tuple[Any, ...] = ()
        self._call_start = 0.0
        self._call_deadline = INF
        self._rng: np.random.Generator | None = None
        #: the kind of this stage's compute calls, and this run's natural durations of them (s)
        self._cost_kind: tuple[str, str] = (type(self).__qualname__, name)
        self._durations: deque[float] = deque(maxlen=WINDOW)

    # ------------------------------------------------------------------ tree
    @property
    def solutions(self) -> list[Solution]:
        """The successful solutions, cheapest first (equal costs in order of creation). Sorted
        when read after a change, not at every new solution (a container keeps thousands);
        treat the list as read-only."""
        ordered = self._sorted_solutions
        if ordered is None:
            ordered = self._sorted_solutions = sorted(self._solutions, key=_cost_of)
        return ordered

    @property
    def path(self) -> str:
        """Names from the root to this stage, joined by '/'."""
        names = []
        s: Stage | None = self
        while s is not None:
            names.append(s.name)
            s = s.parent
        return "/".join(reversed(names))

    @property
    def required_interface(self) -> int:
        """Interface flags (stages.flags) this stage needs; UNKNOWN until resolved."""
        return self._required

    @property
    def interface_flags(self) -> int:
        """Interface flags actually configured (which interfaces exist)."""
        f = 0
        if self.starts is not None:
            f |= READS_START
        if self.ends is not None:
            f |= READS_END
        if self.prev_ends is not None:
            f |= WRITES_PREV_END
        if self.next_starts is not None:
            f |= WRITES_NEXT_START
        return f

    def set_property(self, name: str, value: Any) -> None:
        """Set a declared property by hand (it wins over inherited and interface values)."""
        self.properties[name] = value

    def set_cost_term(self, term: CostTermLike) -> None:
        """Replace the cost term (see the class docstring)."""
        self._cost_term = as_cost_term(term)

    @property
    def cost_term(self) -> CostTerm | None:
        """The cost term, or None (keep the costs the stage's code gives)."""
        return self._cost_term

    def add_solution_callback(self, callback: Callable[[Solution], None]) -> Callable[..., None]:
        """Call ``callback(solution)`` for every new solution *and failure* of this stage;
        returns the callback, to pass to :meth:`remove_solution_callback`."""
        self._solution_callbacks.append(callback)
        return callback

    def remove_solution_callback(self, callback: Callable[..., None]) -> None:
        """Undo :meth:`add_solution_callback`."""
        self._solution_callbacks.remove(callback)

    # ------------------------------------------------------------------ time and randomness
    @property
    def run(self) -> RunContext:
        """The planning run this stage computes in: its task's
        :class:`~stages.run_context.RunContext` (seed, deadline, preemption); a stage outside
        a task sees an empty one."""
        task = self._task
        return RunContext() if task is None else task.run

    @property
    def rng(self) -> np.random.Generator:
        """This stage's random generator, seeded from the task's seed and the stage id, so a run
        is reproducible and one stage's draws do not shift another's."""
        if self._rng is None:
            seed = 0 if self._task is None else self._task.run.seed
            self._rng = np.random.default_rng([seed, max(self.id, 0)])
        return self._rng

    def time_left(self) -> float:
        """Seconds this compute call may still take: the nearest of the task's deadline, the
        per-call timeouts and the budgets of this stage and its ancestors; 0 once a preempt
        was requested."""
        task = self._task
        if task is None:
            return INF
        run = task.run
        if run.preempt_requested:
            return 0.0
        now = perf_counter()
        left = run.deadline - now
        s: Stage | None = self
        while s is not None:
            left = min(left, s._call_deadline - now)
            if s._budget is not None:
                left = min(left, s._budget - s.compute_time - (now - s._call_start))
            s = s.parent
        return max(left, 0.0)

    def should_stop(self) -> bool:
        """Whether this compute call should return now (preempted, or out of time)."""
        return self.time_left() <= 0.0

    def plan_motion(
        self, solver: Any, state: Any, goal: Any, *, group: str, robot: Any, **options: Any
    ) -> Any:
        """``solver.plan(state, goal, group=group, checker=..., budget=..., rng=...,
        **options)`` as a job (see :mod:`stages.stage_jobs`): the checker is the (cached) one of
        ``robot`` (a RobotModel) and ``state.scene``, the budget this call's
        :meth:`time_left` (s), the random generator seeded from the task's seed, this stage
        and the call's inputs. Run here, or in the run's worker processes when the task plans
        with ``workers > 1``; the result (a :class:`~stages.solvers.SolverResult`) is the same.
        A job that fails in a worker gives a failed result whose message says why."""
        task = self._task
        opts = tuple(sorted(options.items()))
        inputs = MotionInputs.of(state, goal, group, opts)
        key, seed = job_identity(0 if task is None else task.run.seed, self.id, inputs)
        source = getattr(robot.config, "source", None)
        job = MotionJob(
            "" if source is None else str(source),
            solver,
            state.q,
            state.joint_names,
            goal,
            group,
            self.time_left(),
            seed,
            opts,
        )
        reuse = getattr(task, "_reuse", None)
        if reuse is not None:
            reuse_key = reuse.key(self.path, solver, inputs)
            found = reuse.get(reuse_key)
            if found is not None:
                return found
        jobs = getattr(task, "_jobs", None)
        if jobs is None:
            result = run_motion_job(job, robot, state.scene)
        else:
            result = jobs.result(self, key, job, robot, state.scene)
        if reuse is not None:
            reuse.keep(reuse_key, result)
        return result

    def motion_robot(self) -> Any:
        """The robot model (tamp.core.robot_model.RobotModel) whose motions this stage plans
        through :meth:`plan_motion`, once planning started; None for a stage that plans none.
        The task loads it in its worker processes before the clock starts."""
        return None

    # ------------------------------------------------------------------ hooks for subclasses
    def init(self) -> None:
        """Called once per planning run, before interfaces are checked, after properties were
        inherited. Raise InputError for a bad configuration: it is reported with the others."""

    def reset(self) -> None:
        """Forget everything of the previous planning run. Extend it (call super) to reset
        state of your own."""
        self._solutions = []
        self._sorted_solutions = []
        self.failures = []
        self.num_failures = 0
        self.compute_time = 0.0
        self.runs = 0
        self._rng = None
        self._call_start = 0.0
        self._call_deadline = INF
        self._durations = deque(maxlen=WINDOW)
        self.starts = None
        self.ends = None
        self.prev_ends = None
        self.next_starts = None
        self.properties.reset()

    # ------------------------------------------------------------------ framework: setup
    def _setup(self, task: _TaskLike, stage_id: int, problems: list[InitProblem]) -> None:
        """Per-run initialisation: ids, inherited properties, cached options, user init()."""
        self._task = task
        self.id = stage_id
        self.properties._rename(self.path)
        try:
            if self.parent is not None:
                self.properties.init_from_parent(self.parent.properties)
            p = self.properties
            self._timeout = p["timeout"]
            self._budget = p["budget"]
            for what, v in (("timeout", self._timeout), ("budget", self._budget)):
                if v is not None and not v >= 0.0:
                    raise InputError(f"{what} must be >= 0 s, got {v}")
            fwd = p["forwarded_properties"]
            if isinstance(fwd, str) or not all(isinstance(n, str) for n in fwd):
                raise InputError("forwarded_properties must be a collection of names")
            self._forwarded = tuple(fwd)
            self._interface_props = p.interface_props()
            self.init()
        except InputError as e:
            problems.append(InitProblem(self.path, str(e)))

    def _resolve_interface(self, expected: int, problems: list[InitProblem]) -> None:
        """Adapt to the interface the parent expects (only propagators and containers adapt)."""

    def _validate(self, problems: list[InitProblem]) -> None:
        """After resolution: the interfaces this stage needs must exist."""
        required = self.required_interface
        actual = self.interface_flags
        if required & actual != required:
            problems.append(
                InitProblem(
                    self.path,
                    f"its interface is {describe(actual)} but it needs {describe(required)}",
                )
            )

    # ------------------------------------------------------------------ framework: computing
    def _budget_ok(self) -> bool:
        return self._budget is None or self.compute_time < self._budget

    def _can_compute(self) -> bool:
        raise NotImplementedError

    def _compute(self) -> None:
        raise NotImplementedError

    def _run_compute(self) -> None:
        """One compute call, after checking the task's stop conditions and, with a deadline
        ahead, whether the typical cost of this kind of step fits in the time left (see the
        module docstring). Containers override it (they are not steps of a kind)."""
        task = self._task
        if task is None:
            raise InternalError(f"stage {self.path!r} computes outside a task")
        run = task._run  # (the run context's fields, not its properties: every step is here)
        if run._preempt:
            raise _StopPlanning(TaskStatus.PREEMPTED)
        t0 = perf_counter()
        deadline = run.deadline
        if deadline != INF and (t0 >= deadline or t0 + typical_step_cost(self) > deadline):
            raise _StopPlanning(TaskStatus.TIMEOUT)
        self._call_start = t0
        timeout = self._timeout
        budget = self._budget
        if timeout is None and budget is None:  # (the common case: only the task's deadline)
            self._call_deadline = INF
            try:
                self._compute()
            finally:
                dt = perf_counter() - t0
                self.compute_time += dt
                self.runs += 1
                # a call the deadline may have cut short does not count for the typical cost
                if dt < _NATURAL * (deadline - t0) and not run._preempt:
                    self._durations.append(dt)
            return
        self._call_deadline = INF if timeout is None else t0 + timeout
        try:
            self._compute()
        finally:
            dt = perf_counter() - t0
            # a call a limit may have cut short does not count for the typical cost
            limit = deadline - t0
            if timeout is not None and timeout < limit:
                limit = timeout
            if budget is not None and budget - self.compute_time < limit:
                limit = budget - self.compute_time
            natural = dt < _NATURAL * limit
            self.compute_time += dt
            self.runs += 1
            if natural and not run._preempt:
                self._durations.append(dt)

    # ------------------------------------------------------------------ framework: solutions
    def _compute_cost(
        self, solution: Solution, start: InterfaceState[Any], end: InterfaceState[Any]
    ) -> None:
        term = self._cost_term
        if term is None or not _isfinite(solution.cost):
            return
        # the term may look at the end states and the creator: set them for the call only
        solution.start, solution.end, solution.creator = start, end, self
        try:
            cost, comment = term(solution)
        finally:
            solution.start = solution.end = solution.creator = None
        if math.isnan(cost):
            raise InputError(f"the cost term of stage {self.path!r} returned NaN")
        solution.cost = cost
        if comment:
            solution.comment = f"{solution.comment} ({comment})" if solution.comment else comment

    def _store(
        self,
        solution: Solution,
        start: InterfaceState[Any] | None,
        end: InterfaceState[Any] | None,
    ) -> None:
        """Register the solution with this stage (and the task); report failures to the parent."""
        solution.creator = self
        registry = self._task._all  # type: ignore[union-attr]
        registry.append(solution)
        solution.id = len(registry)
        if _isfinite(solution.cost):
            self._solutions.append(solution)
            self._sorted_solutions = None
        else:
            self.num_failures += 1
            self.failures.append(solution)
            if self.parent is not None and self._failures_prune:
                self.parent._on_child_failure(self, start, end)

    def _new_solution(self, solution: Solution) -> None:
        if self._solution_callbacks:
            for cb in self._solution_callbacks:
                cb(solution)
        parent = self.parent
        if parent is not None and _isfinite(solution.cost):
            parent._on_child_solution(solution)

    def _forward_properties(self, source: InterfaceState[Any], dest: InterfaceState[Any]) -> None:
        src = source.properties
        dst = dest.properties
        for name in self._forwarded:
            if name in src and name not in dst:
                dst[name] = src[name]

    def _spawn(self, start: InterfaceState[Any], end: InterfaceState[Any], sol: Solution) -> None:
        prev_ends, next_starts = self.prev_ends, self.next_starts
        if prev_ends is None or next_starts is None:
            raise InputError(f"stage {self.path!r} cannot spawn: it does not write both sides")
        if self._cost_term is not None:
            self._compute_cost(sol, start, end)
        self._store(sol, None, None)
        sol.start = start
        start.outgoing.append(sol)
        sol.end = end
        end.incoming.append(sol)  # both states are new: no chain changes
        if _isfinite(sol.cost):
            prev_ends.add(start)
            next_starts.add(end)
        else:
            start._key = end._key = _PRUNED_KEY
        if self._solution_callbacks:  # (_new_solution, inlined: compute stages only)
            for cb in self._solution_callbacks:
                cb(sol)
        if _isfinite(sol.cost) and self.parent is not None:
            self.parent._on_child_solution(sol)

    def _send_forward(
        self, start: InterfaceState[Any], end: InterfaceState[Any], sol: Solution
    ) -> None:
        next_starts = self.next_starts
        if next_starts is None:
            raise InputError(f"stage {self.path!r} cannot send forward: it does not write its end")
        if self._cost_term is not None:
            self._compute_cost(sol, start, end)
        ok = _isfinite(sol.cost)
        if ok:  # (_store, inlined for a success: every propagation is one)
            sol.creator = self
            registry = self._task._all  # type: ignore[union-attr]
            registry.append(sol)
            sol.id = len(registry)
            self._solutions.append(sol)
            self._sorted_solutions = None
        else:
            self._store(sol, start, None)
        if self._forwarded:
            self._forward_properties(start, end)
        sol.start = start
        start.outgoing.append(sol)
        sol.end = end
        end.incoming.append(sol)  # a new end: no chain back changes
        if ok:
            if type(next_starts) is Interface and next_starts.notify is None:
                # (Interface.add, inlined: a container's pending interface, where every
                # solution of a child inside a parallel container ends)
                if end.owner is not None:
                    raise InternalError("an interface state can be added to only one interface")
                end._key = (0, -1, sol.cost, next(_seq))
                next_starts._states.append(end)
                end.owner = next_starts
            else:
                next_starts.add(end)
        else:
            end._key = _PRUNED_KEY
        if self._solution_callbacks:  # (_new_solution, inlined: compute stages only)
            for cb in self._solution_callbacks:
                cb(sol)
        if ok and self.parent is not None:
            self.parent._on_child_solution(sol)

    def _send_backward(
        self, start: InterfaceState[Any], end: InterfaceState[Any], sol: Solution
    ) -> None:
        prev_ends = self.prev_ends
        if prev_ends is None:
            raise InputError(
                f"stage {self.path!r} cannot send backward: it does not write its start"
            )
        if self._cost_term is not None:
            self._compute_cost(sol, start, end)
        self._store(sol, None, end)
        if self._forwarded:
            self._forward_properties(end, start)
        _attach(sol, start, end, self.parent)  # the end existed: chains back through it grow
        if _isfinite(sol.cost):
            prev_ends.add(start)
        else:
            start._key = _PRUNED_KEY
        if self._solution_callbacks:  # (_new_solution, inlined: compute stages only)
            for cb in self._solution_callbacks:
                cb(sol)
        if _isfinite(sol.cost) and self.parent is not None:
            self.parent._on_child_solution(sol)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.path!r}>"
