"""Sampling-based motion planning: the problem, the result, and one facade over every planner.

The three parts are separate, as in OMPL: validity (a :class:`~tamp.core.collision
.CollisionChecker`), the question (:class:`PlanningProblem`: start, one or many goals, the joint
group, a time budget, a seed, the planner and its options), and the algorithm (a planner from
:data:`PLANNERS`: OMPL's through :mod:`tamp.motion.ompl_adapter`, EST and BiEST from
:mod:`tamp.motion.est`). :func:`plan` wires them:

1. check the input (sizes, finite values, the group, the planner and its options);
2. report an unusable start or goal as a status, naming the colliding pair;
3. try the straight line to each goal; otherwise run the planner until it solves or the time
   budget is spent;
4. simplify the path, every change checked continuously, and report the length before and
   after: the compiled shortcutter (:mod:`tamp.motion.compiled_shortcut`) for the compiled
   RRT-Connect's paths, OMPL's PathSimplifier (vertex reduction and shortcuts) for the other
   planners';
5. certify the path continuously, replacing a stretch that fails by a detour planned with
   continuous checks.

Paths are (M, nq) arrays of full joint vectors: the group's joints move, the others keep the
start's values. Every edge of a returned path has been checked so that no robot point moves more
than ``resolution`` metres between checked states. The result's status is truthy only for an
exact solution.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.core.gc_pause import pause_gc
from tamp.core.seeds import seeded_generator
from tamp.errors import InputError
from tamp.motion import compiled_shortcut, est, ompl_adapter, rrt_connect
from tamp.motion.group_space import (
    BackendResult,
    GroupSpace,
    MotionStatus,
    positive_number,
    straight_line,
)
from tamp.motion.metrics import make_metric

__all__ = [
    "NONDETERMINISTIC",
    "OPTIMIZING",
    "PLANNERS",
    "REGISTRY",
    "SIMPLIFIERS",
    "Backend",
    "GroupSpace",
    "MotionStatus",
    "PlanResult",
    "PlanStats",
    "PlannerSpec",
    "PlanningProblem",
    "plan",
    "planner_options",
    "planner_spec",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PlanningProblem:
    """A motion-planning request.

    ``start`` is a full joint vector; each goal is a full joint vector or the group's values
    alone (the other joints then come from ``start``). ``time_limit`` is in seconds; ``seed``
    makes the run reproducible. ``resolution`` (m): no robot point moves more than this between
    two checked states of an edge. ``metric`` is ``"l2"``, ``"weighted_l2"`` (with ``weights``)
    or ``"l1"``. ``mode`` is ``"first"`` (stop at the first solution) or ``"anytime"`` (the
    optimising planners improve it until the budget is spent). ``options`` are the planner's
    own settings (see :func:`tamp.motion.ompl_adapter.planner_options`). With ``certify`` (the
    default) the returned path is checked continuously, every edge at every point (see
    :meth:`~tamp.core.collision.CollisionChecker.check_motion`); an edge that fails is replaced
    by a detour between its ends planned with continuous checks, and when that fails too the
    problem is planned again with continuous checks throughout, in the time left.

    ``simplifier`` chooses how ``simplify`` shortens the path: ``"auto"`` (the default) the
    compiled shortcutter for ``rrt_connect`` and OMPL's PathSimplifier for the other planners,
    ``"shortcut"`` the compiled shortcutter for every planner, ``"ompl"`` OMPL's. The compiled
    shortcutter does a fixed amount of work (see
    :data:`tamp.motion.compiled_shortcut.SHORTCUT_DEFAULTS`); ``simplify_time`` (s) bounds
    OMPL's. Either falls back to OMPL's where the checker has no compiled exact geometry.
    """

    checker: CollisionChecker
    start: np.ndarray
    goals: Sequence[np.ndarray]
    group: str | None = None  # None: the robot config's default_group
    planner: str = "rrt_connect"
    time_limit: float = 5.0
    seed: int = 0
    options: Mapping[str, Any] = field(default_factory=dict)
    resolution: float = DEFAULT_RESOLUTION
    metric: str = "l2"
    weights: Sequence[float] | None = None
    mode: str = "first"
    simplify: bool = True
    simplify_time: float = 0.25
    simplifier: str = "auto"
    direct_connection: bool = True
    certify: bool = True


@dataclass(frozen=True)
class PlanStats:
    """Figures of one planning run: times (s; ``planning_time`` includes the final path's
    continuous certification, ``certify_time``, but not ``simplify_time``, which includes the
    simplified path's certification), collision checks, tree or roadmap size, the path length in
    the problem's metric before and after simplification, and whether the path is certified."""

    planner: str
    planning_time: float = 0.0
    simplify_time: float = 0.0
    state_checks: int = 0
    motion_checks: int = 0
    exact_pair_checks: int = 0
    tree_size: int = 0
    length_before: float = math.nan
    length_after: float = math.nan
    certified: bool = False
    certify_time: float = 0.0


@dataclass(frozen=True)
class PlanResult:
    """Outcome: ``status``; ``path`` (M, nq) for exact and approximate solutions; which goal
    was reached; statistics; a message that says why when there is no solution."""

    status: MotionStatus
    path: np.ndarray | None
    goal_index: int | None
    stats: PlanStats
    message: str = ""

    def __bool__(self) -> bool:
        return bool(self.status)


class Backend(Protocol):
    """A planner's entry point, as :func:`plan` calls it: plan in ``space`` from ``x_start`` to
    any of ``x_goals`` (group vectors, all valid) within ``time_limit`` seconds, drawing from
    ``rng`` (seeded by ``seed``); ``name`` is the planner's registry name, ``options`` its
    validated options, ``mode`` ``"first"`` or ``"best"``. A backend that
    :attr:`~PlannerSpec.tries_line` also takes ``direct: bool``."""

    def __call__(
        self,
        space: GroupSpace,
        x_start: np.ndarray,
        x_goals: list[np.ndarray],
        *,
        name: str,
        time_limit: float,
        seed: int,
        rng: np.random.Generator,
        options: dict[str, Any],
        mode: str,
    ) -> BackendResult: ...


@dataclass(frozen=True)
class PlannerSpec:
    """One planner of the registry: its name, its backend and what it declares.

    ``optimizing``: it optimises path length, so ``mode`` matters; ``deterministic``: the same
    problem and seed give the same path; ``tries_line``: the backend tries the straight lines to
    the goals itself (``direct=``, in its compiled call) instead of :func:`plan`.
    ``options_of(name)`` lists the options it takes (asked once, on first use: OMPL's classes
    are asked for their setters)."""

    name: str
    solve: Backend
    options_of: Callable[[str], frozenset[str]]
    optimizing: bool = False
    deterministic: bool = True
    tries_line: bool = False

    @property
    def options(self) -> frozenset[str]:
        """The option names the planner accepts."""
        return _options(self.name)


def _fixed(options: frozenset[str]) -> Callable[[str], frozenset[str]]:
    """``options_of`` for a planner whose options are a constant set."""
    return lambda _name: options


def _registry() -> dict[str, PlannerSpec]:
    """Every planner, in the order :data:`PLANNERS` lists them: the compiled RRT-Connect,
    OMPL's (as :data:`tamp.motion.ompl_adapter.OMPL_PLANNERS` declares them), EST and BiEST."""
    specs = [
        PlannerSpec("rrt_connect", rrt_connect.solve, _fixed(rrt_connect.OPTIONS), tries_line=True)
    ]
    for name, ompl_planner in ompl_adapter.OMPL_PLANNERS.items():
        specs.append(
            PlannerSpec(
                name,
                ompl_adapter.solve,
                ompl_adapter.planner_options,
                optimizing=ompl_planner.optimizing,
                deterministic=ompl_planner.deterministic,
            )
        )
    specs.append(PlannerSpec("est", est.solve_est, _fixed(est.EST_OPTIONS)))
    specs.append(PlannerSpec("biest", est.solve_biest, _fixed(est.EST_OPTIONS)))
    return {spec.name: spec for spec in specs}


#: The typed planner registry: name -> :class:`PlannerSpec`.
REGISTRY: Mapping[str, PlannerSpec] = MappingProxyType(_registry())

#: Planner names accepted by :func:`plan`.
PLANNERS: tuple[str, ...] = tuple(REGISTRY)
#: Planners that optimise path length (``mode`` matters for them).
OPTIMIZING: frozenset[str] = frozenset(n for n, spec in REGISTRY.items() if spec.optimizing)
#: Planners whose path the same seed does not fix (OMPL's PRM and PRM* grow the roadmap in a
#: second thread).
NONDETERMINISTIC: frozenset[str] = frozenset(
    n for n, spec in REGISTRY.items() if not spec.deterministic
)
#: Planners whose backend tries the straight lines itself (``direct=``), in its compiled call
_LINE_IN_BACKEND: frozenset[str] = frozenset(n for n, spec in REGISTRY.items() if spec.tries_line)

#: How :func:`plan` may simplify a path (see :class:`PlanningProblem`).
SIMPLIFIERS: tuple[str, ...] = ("auto", "shortcut", "ompl")


def planner_spec(name: str) -> PlannerSpec:
    """The registry's entry of planner ``name``; InputError naming the planners otherwise."""
    spec = REGISTRY.get(name) if isinstance(name, str) else None
    if spec is None:
        raise InputError(f"unknown planner {name!r}; planners: {', '.join(PLANNERS)}")
    return spec


@functools.cache
def _options(name: str) -> frozenset[str]:
    """Planner ``name``'s options, asked once (asking OMPL's classes for their setters took
    about 0.1 ms per plan)."""
    return REGISTRY[name].options_of(name)


def planner_options(name: str) -> frozenset[str]:
    """The options planner ``name`` (one of :data:`PLANNERS`) accepts."""
    return planner_spec(name).options


def planning_indices(robot, group: str) -> np.ndarray:
    """Indices in ``q`` of the joints a planner may move: the group's, minus the joints the
    robot config holds fixed."""
    indices = robot.group_indices(group)
    fixed = {robot.joint_index(j) for j in robot.fixed_joints}
    kept = np.array([i for i in indices if i not in fixed], dtype=np.intp)
    if len(kept) == 0:
        raise InputError(f"group {group!r} has no joint that is not held fixed")
    return kept


def _goal_vectors(
    problem: PlanningProblem, group: str, robot, indices: np.ndarray, start: np.ndarray
) -> list[np.ndarray]:
    """``problem``'s goals as validated full joint vectors (the joints outside ``group``, whose
    ``indices`` these are, from ``start``)."""
    goals = []
    held = None  # the joints outside the group (made when a full goal needs them)
    if isinstance(problem.goals, str | bytes) or not isinstance(
        problem.goals, Sequence | np.ndarray
    ):
        raise InputError(f"goals must be a list of joint vectors, got {problem.goals!r:.80}")
    for k, goal in enumerate(problem.goals):
        try:
            g = np.asarray(goal, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InputError(
                f"goal {k}: expected a joint vector of numbers, got {goal!r:.80}"
            ) from None
        if g.shape == (len(indices),) and len(indices) != robot.nq:
            if not np.isfinite(g).all():
                raise InputError(f"goal {k} has non-finite values")
            q = start.copy()
            q[indices] = g
        else:
            q = robot.check_q(g, f"goal {k}")  # (finite values, or an error naming the joint)
            if held is None:
                # (Python ints and floats: np.setdiff1d took 0.1 ms of every plan, a mask and
                # array tests 25 us, this 3)
                in_group = set(indices.tolist())
                held = [i for i in range(robot.nq) if i not in in_group]
                start_values = start.tolist()
            values = q.tolist()
            moved = [robot.joint_names[i] for i in held if abs(values[i] - start_values[i]) > 1e-9]
            if moved:
                raise InputError(
                    f"goal {k} changes joint(s) {', '.join(moved)}, which are not in group "
                    f"{group!r}; the group cannot reach it"
                )
        goals.append(q)
    if not goals:
        raise InputError("a planning problem needs at least one goal")
    return goals


def _describe_invalid(checker: CollisionChecker, space: GroupSpace, q: np.ndarray) -> str:
    x = q[space.indices]
    if (x < space.lower - 1e-12).any() or (x > space.upper + 1e-12).any():
        names = [
            checker.robot.joint_names[space.indices[i]]
            for i in np.flatnonzero((x < space.lower - 1e-12) | (x > space.upper + 1e-12))
        ]
        return f"outside the joint limits of {', '.join(names)}"
    violation = checker.limit_violation(q)  # a joint outside the group (a held finger)
    if violation:
        return violation
    pair = checker.first_colliding_pair(q)
    return f"in collision: {pair[0]} - {pair[1]}" if pair else "invalid"


def plan(problem: PlanningProblem) -> PlanResult:
    """Solve ``problem``; see the module docstring. Misuse raises InputError; outcomes are
    statuses. Python's cyclic garbage collector is paused meanwhile (a full collection in a
    large process took up to 120 ms, inside 10 ms plans: see tamp.core.gc_pause)."""
    with pause_gc():
        return _plan(problem)


def _plan(problem: PlanningProblem) -> PlanResult:
    checker = problem.checker
    robot = checker.robot
    spec = planner_spec(problem.planner)
    backend, allowed = spec.solve, spec.options
    if not isinstance(problem.options, Mapping):
        raise InputError(
            f"options must be a mapping of option names to values, got {problem.options!r}"
        )
    unknown = set(problem.options) - allowed
    if unknown:
        raise InputError(
            f"planner {problem.planner!r} has no option(s) {', '.join(sorted(unknown))}; "
            f"options: {', '.join(sorted(allowed)) or '(none)'}"
        )
    if not positive_number(problem.time_limit):
        raise InputError(
            f"time_limit must be a positive number of seconds, got {problem.time_limit!r}"
        )
    if not positive_number(problem.resolution):
        raise InputError(
            f"resolution must be a positive length in metres, got {problem.resolution!r}"
        )
    if not positive_number(problem.simplify_time):
        raise InputError(
            f"simplify_time must be a positive number of seconds, got {problem.simplify_time!r}"
        )
    if problem.simplifier not in SIMPLIFIERS:
        raise InputError(
            f"simplifier must be one of {', '.join(SIMPLIFIERS)}, got {problem.simplifier!r}"
        )
    if (
        isinstance(problem.seed, bool)
        or not isinstance(problem.seed, int | np.integer)
        or problem.seed < 0
    ):
        raise InputError(f"seed must be an integer >= 0, got {problem.seed!r}")
    if problem.mode not in ("first", "anytime"):
        raise InputError(f"mode must be 'first' or 'anytime', got {problem.mode!r}")
    # (a name, not a copy of the problem: dataclasses.replace took 20-35 us of a plan)
    group = robot.default_group if problem.group is None else problem.group
    indices = planning_indices(robot, group)
    start = robot.check_q(problem.start, "start")
    goals = _goal_vectors(problem, group, robot, indices, start)
    metric = make_metric(problem.metric, len(indices), problem.weights)
    space = GroupSpace(
        checker=checker,
        indices=indices,
        base=start.copy(),
        lower=robot.lower[indices].copy(),
        upper=robot.upper[indices].copy(),
        metric=metric,
        resolution=float(problem.resolution),
    )
    checks_before = (
        checker.stats.state_checks,
        checker.stats.motion_checks,
        checker.stats.exact_pair_checks,
    )
    t0 = time.perf_counter()

    def stats(**kw: Any) -> PlanStats:
        return PlanStats(
            planner=problem.planner,
            state_checks=checker.stats.state_checks - checks_before[0],
            motion_checks=checker.stats.motion_checks - checks_before[1],
            exact_pair_checks=checker.stats.exact_pair_checks - checks_before[2],
            **kw,
        )

    # (start and goals are validated full vectors: no second validation; one batched check)
    valid = space.valid_full_rows(np.array([start, *goals]))
    if not valid[0]:
        return PlanResult(
            MotionStatus.INVALID_START,
            None,
            None,
            stats(planning_time=time.perf_counter() - t0),
            f"start {_describe_invalid(checker, space, start)}",
        )
    valid_goals: list[int] = []
    reasons = []
    for k, goal in enumerate(goals):
        if valid[k + 1]:
            valid_goals.append(k)
        else:
            reasons.append(f"goal {k} {_describe_invalid(checker, space, goal)}")
    if not valid_goals:
        return PlanResult(
            MotionStatus.INVALID_GOAL,
            None,
            None,
            stats(planning_time=time.perf_counter() - t0),
            "; ".join(reasons),
        )
    x_start = start[indices].copy()
    x_goals = [goals[k][indices].copy() for k in valid_goals]
    attempt = _attempt(problem, backend, space, x_start, x_goals, problem.time_limit)
    certified = False
    t_certify = time.perf_counter()
    if problem.certify and attempt.status is MotionStatus.SUCCESS:
        certified = attempt.certified or space.certify(attempt.path)
        if not certified:
            deadline = t0 + problem.time_limit
            repaired = _repair(problem, backend, space, attempt.path, deadline)
            if repaired is not None:
                attempt = dataclasses.replace(
                    attempt, path=repaired, length_after=metric.path_length(repaired)
                )
                certified = True
        if not certified:
            log.info(
                "an edge missed a collision between checked states and could not be replanned "
                "alone; planning again with continuous motion checks"
            )
            left = problem.time_limit - (time.perf_counter() - t0)
            continuous = dataclasses.replace(space, continuous=True)
            again = _attempt(problem, backend, continuous, x_start, x_goals, max(left, 0.1))
            again = dataclasses.replace(
                again,
                simplify_time=attempt.simplify_time + again.simplify_time,
                length_before=again.length_before,
            )
            attempt = again
            certified = attempt.status is MotionStatus.SUCCESS  # every check was continuous
    certify_time = time.perf_counter() - t_certify
    planning_time = time.perf_counter() - t0 - attempt.simplify_time
    if attempt.path is None:
        return PlanResult(
            attempt.status,
            None,
            None,
            stats(planning_time=planning_time, tree_size=attempt.tree_size),
            attempt.message,
        )
    full = np.empty((len(attempt.path), len(start)))
    full[:] = start
    full[:, indices] = attempt.path
    return PlanResult(
        attempt.status,
        full,
        valid_goals[attempt.goal] if attempt.status is MotionStatus.SUCCESS else None,
        stats(
            planning_time=planning_time,
            simplify_time=attempt.simplify_time,
            tree_size=attempt.tree_size,
            length_before=attempt.length_before,
            length_after=attempt.length_after,
            certified=certified,
            certify_time=certify_time,
        ),
        attempt.message,
    )


@dataclass(frozen=True)
class _Attempt:
    status: MotionStatus
    path: np.ndarray | None
    goal: int
    tree_size: int
    simplify_time: float
    length_before: float
    length_after: float
    message: str
    certified: bool = False  # every edge already checked continuously


def _repair(
    problem: PlanningProblem,
    backend: Backend,
    space: GroupSpace,
    path: np.ndarray,
    deadline: float,
) -> np.ndarray | None:
    """Replace each stretch of ``path`` (group vectors) that fails the continuous check by a
    detour between the stretch's ends planned with continuous checks; the rest of the path
    stays. Returns the new path, every edge of it free continuously, or None when a stretch
    cannot be replanned in the time left (the caller then plans the whole problem again).

    An edge fails when the robot passes within the contact tolerance of something between the
    discrete check's states, or ends at a vertex that close to something; such vertices are
    dropped, so a stretch runs from the last vertex before the failure that keeps the
    tolerance to the first one after it. A local detour is far cheaper than a new plan."""
    continuous = dataclasses.replace(space, continuous=True)
    n = len(path)
    # a vertex is usable when it keeps the contact tolerance (a zero-length continuous motion)
    usable = [continuous.motion_free(x, x) for x in path]
    if not (usable[0] and usable[-1]):
        return None  # the start or the goal itself is within the contact tolerance
    pieces = [path[:1]]
    k = 0
    while k < n - 1:
        j = k + 1
        if usable[j] and continuous.certified_free(path[k], path[j]):
            pieces.append(path[j : j + 1])
            k = j
            continue
        while not usable[j]:
            j += 1  # the goal is usable, so this stops
        left = deadline - time.perf_counter()
        if left <= 0.0:
            return None
        detour = _detour(problem, backend, continuous, path[k], path[j], left, k)
        if detour is None:
            return None
        log.debug("vertices %d..%d replanned with continuous checks: %d states", k, j, len(detour))
        pieces.append(detour[1:])
        k = j
    return np.vstack(pieces)


def _detour(
    problem: PlanningProblem,
    backend: Backend,
    continuous: GroupSpace,
    a: np.ndarray,
    b: np.ndarray,
    time_limit: float,
    salt: int,
) -> np.ndarray | None:
    """A path from ``a`` to ``b`` planned in ``continuous`` (continuous motion checks) with
    exactly those ends, or None."""
    seed = problem.seed + salt + 1
    sub = backend(
        continuous,
        a,
        [b],
        name=problem.planner,
        time_limit=time_limit,
        seed=seed,
        rng=np.random.default_rng(seed),
        options=dict(problem.options),
        mode="first",
    )
    if sub.status is not MotionStatus.SUCCESS or sub.path is None or len(sub.path) < 2:
        return None
    detour = np.array(sub.path, dtype=float)
    detour, _, ok_start = _pin_start(continuous, detour, a)
    detour, _, ok_goal = _pin_goal(continuous, detour, b)
    return detour if ok_start and ok_goal else None


def _pin_start(
    space: GroupSpace, path: np.ndarray, start: np.ndarray
) -> tuple[np.ndarray, bool, bool]:
    """``path`` (group vectors) starting exactly at ``start``: ``(path, changed, ok)``, where
    ``ok`` says the first edge is free when the start had to be set (in place)."""
    if (path[0] == start).all():  # (np.array_equal: 5 us more)
        return path, False, True
    path[0] = start
    return path, True, len(path) < 2 or space.motion_free(start, path[1])


def _pin_goal(
    space: GroupSpace, path: np.ndarray, goal: np.ndarray
) -> tuple[np.ndarray, bool, bool]:
    """``path`` ending exactly at ``goal``: its last state set to it when they are the same
    state up to the goal threshold (1e-9), else ``goal`` appended; ``(path, changed, ok)`` with
    ``ok`` saying the changed last edge is free."""
    end = path[-1]
    if (end == goal).all():
        return path, False, True
    if space.metric.distance(end, goal) <= 1e-9 and len(path) > 1:
        path[-1] = goal
        return path, True, space.motion_free(path[-2], goal)
    return np.vstack([path, goal]), True, space.motion_free(end, goal)


def _attempt(
    problem: PlanningProblem,
    backend: Backend,
    space: GroupSpace,
    x_start: np.ndarray,
    x_goals: list[np.ndarray],
    time_limit: float,
) -> _Attempt:
    """One planning run in ``space``: the straight line, else the planner; then simplification
    and exact ends."""
    t_entry = time.perf_counter()
    metric = space.metric
    result: BackendResult | None = None
    rng: np.random.Generator | None = None
    own_line = problem.planner in _LINE_IN_BACKEND
    if problem.direct_connection and not own_line:
        result = straight_line(space, x_start, x_goals)
    if result is None:
        # (the generator default_rng builds, made in a quarter of its time)
        rng = seeded_generator(problem.seed)
        kwargs = {"direct": problem.direct_connection} if own_line else {}
        result = backend(
            space,
            x_start,
            x_goals,
            name=problem.planner,
            time_limit=time_limit,
            seed=problem.seed,
            rng=rng,
            options=dict(problem.options),
            mode=problem.mode,
            **kwargs,
        )
    if result.path is None or result.status not in (MotionStatus.SUCCESS, MotionStatus.APPROXIMATE):
        return _Attempt(
            result.status,
            None,
            -1,
            result.tree_size,
            0.0,
            math.nan,
            math.nan,
            result.message or f"{problem.planner} found no path in {time_limit:g} s",
        )
    path_x = np.asarray(result.path, dtype=float)
    length_before = metric.path_length(path_x)
    shorten = problem.simplify and len(path_x) > 2 and result.status is MotionStatus.SUCCESS
    compiled = shorten and _compiled_simplifier(problem, space)
    if result.proven is not None and not compiled:
        # the edges certification (and OMPL's simplifier) need not check again; the compiled
        # shortcutter takes the flags themselves
        space.record_proven(path_x, result.proven)
    t1 = time.perf_counter()
    simplified = certified = False
    length_after = length_before
    if shorten:
        if compiled:
            # the planner's generator goes on (after the samples the planner took: the same
            # seed, the same draws); a second generator cost 15 us of a plan
            if rng is None:
                rng = seeded_generator(problem.seed)
            short = compiled_shortcut.shortcut_path(space, path_x, rng, proven=result.proven)
            simplified, certified = True, short.certified
            path_x, length_after = short.path, short.length
        else:
            # within what is left of the time limit too (the call's budget bounds it all)
            left = time_limit - (t1 - t_entry)
            budget = min(problem.simplify_time, max(left, 1e-3))
            new = ompl_adapter.simplify_path(space, path_x, budget, problem.seed)
            simplified = new is not path_x  # a simplified path has been checked continuously
            certified = simplified
            if simplified:
                path_x, length_after = new, metric.path_length(new)
    simplify_time = time.perf_counter() - t1
    # which goal the path ends at
    end = path_x[-1]
    goal_k = 0 if len(x_goals) == 1 else int(np.argmin([metric.distance(end, g) for g in x_goals]))
    status = result.status
    # Planners stop within a threshold of the goal, and a weighted metric's scaling rounds the
    # ends: make both exact (the start for every status), checking any edge that changes.
    ends_changed = False
    if status is MotionStatus.SUCCESS:
        path_x, ends_changed, ok = _pin_goal(space, path_x, x_goals[goal_k])
        if not ok:
            status = MotionStatus.APPROXIMATE
    path_x, changed, ok = _pin_start(space, path_x, x_start)
    ends_changed = ends_changed or changed
    if not ok:
        status = MotionStatus.APPROXIMATE
    return _Attempt(
        status,
        path_x,
        goal_k,
        result.tree_size,
        simplify_time,
        length_before,
        metric.path_length(path_x) if ends_changed else length_after,
        result.message,
        certified=certified and not ends_changed,
    )


def _compiled_simplifier(problem: PlanningProblem, space: GroupSpace) -> bool:
    """Whether ``problem``'s path is shortened by the compiled shortcutter (else OMPL's)."""
    if problem.simplifier == "ompl" or not compiled_shortcut.available(space):
        return False
    return problem.simplifier == "shortcut" or problem.planner == "rrt_connect"
