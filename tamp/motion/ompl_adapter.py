"""OMPL's planners (the ``ompl`` 2.x Python bindings) behind the project's planning interface.

OMPL's camelCase names stay in this file. The planners see a real-vector space of the group's
joints; validity comes from our checker through a Python state validity checker, and motions
through a Python :class:`MotionValidator` that checks a whole edge in one compiled call
(:meth:`CollisionChecker.motion_is_free`), with the workspace resolution of the problem
(OMPL's own validator would discretise in joint space).

Notes on the 2.0.1 wheel, measured: ``planner.params()`` fails, so options go through the typed
setters (:func:`planner_options` lists them per planner); RRT*, BIT* and PRM* keep optimising
until the time runs out unless the objective's cost threshold is set, so ``mode="first"`` sets an
infinite threshold and stops at the first exact solution; OMPL's random seed is global, so runs
are reproducible one at a time (:func:`solve` sets it before building each planner).
"""

from __future__ import annotations

import atexit
import dataclasses
import gc
import logging
import math
import os
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from tamp.errors import InputError
from tamp.motion.group_space import BackendResult, GroupSpace, MotionStatus
from tamp.motion.metrics import make_metric

__all__ = [
    "OMPL_PLANNERS",
    "PLANNER_NAMES",
    "OmplPlanner",
    "OmplSpace",
    "planner_options",
    "simplify_path",
    "solve",
]

log = logging.getLogger(__name__)

_OMPL_LOCK = threading.Lock()  # OMPL's seed is global: one seeded run at a time


def _ompl():
    import ompl.base as ob
    import ompl.geometric as og
    import ompl.util as ou

    if not getattr(_ompl, "_configured", False):
        # Collect our OMPL objects (Python subclasses referenced from C++) before the bindings
        # are finalised; otherwise nanobind reports them as leaked at exit.
        atexit.register(gc.collect)
        if os.environ.get("TAMP_OMPL_LOG") != "1":
            ou.noOutputHandler()  # OMPL prints to stdout otherwise; set TAMP_OMPL_LOG=1 to see it
        ou.setLogLevel(ou.LOG_WARN)
        _ompl._configured = True  # type: ignore[attr-defined]
    return ob, og, ou


@dataclass(frozen=True)
class OmplPlanner:
    """One of OMPL's planners as this adapter offers it: its class in ``ompl.geometric``,
    whether it optimises path length (``mode`` and ``cost_threshold`` matter for it) and
    whether a seed fixes its path."""

    ompl_class: str
    optimizing: bool = False
    deterministic: bool = True


#: our name -> the OMPL planner, declared once (:mod:`tamp.motion.planning`'s registry reads
#: it). OMPL's PRM and PRM* grow the roadmap while a second thread looks for a solution, so
#: where they stop (and so the path) depends on thread timing: the same seed can give another
#: path.
OMPL_PLANNERS: Mapping[str, OmplPlanner] = MappingProxyType(
    {
        "ompl_rrt_connect": OmplPlanner("RRTConnect"),
        "rrt": OmplPlanner("RRT"),
        "prm": OmplPlanner("PRM", deterministic=False),
        "prm_star": OmplPlanner("PRMstar", optimizing=True, deterministic=False),
        "rrt_star": OmplPlanner("RRTstar", optimizing=True),
        "informed_rrt_star": OmplPlanner("InformedRRTstar", optimizing=True),
        "bit_star": OmplPlanner("BITstar", optimizing=True),
        "aorrtc": OmplPlanner("AORRTC", optimizing=True),
        "fmt": OmplPlanner("FMT"),
        "kpiece": OmplPlanner("KPIECE1"),
        "bkpiece": OmplPlanner("BKPIECE1"),
        "lbkpiece": OmplPlanner("LBKPIECE1"),
    }
)

#: our name -> OMPL class name
PLANNER_NAMES: Mapping[str, str] = MappingProxyType(
    {name: p.ompl_class for name, p in OMPL_PLANNERS.items()}
)

#: default range as a fraction of the space's extent, for the tree extenders
_SHORT_RANGE = {"ompl_rrt_connect": 0.05, "rrt": 0.05}

# option -> (OMPL setter, converter); the planners that have each setter are found by looking.
_SETTERS: dict[str, tuple[str, type]] = {
    "range": ("setRange", float),
    "goal_bias": ("setGoalBias", float),
    "intermediate_states": ("setIntermediateStates", bool),
    "rewire_factor": ("setRewireFactor", float),
    "samples_per_batch": ("setSamplesPerBatch", int),
    "num_samples": ("setNumSamples", int),
    "nearest_k": ("setNearestK", bool),
    "max_nearest_neighbors": ("setMaxNearestNeighbors", int),
    "border_fraction": ("setBorderFraction", float),
    "informed_sampling": ("setInformedSampling", bool),
    "tree_pruning": ("setTreePruning", bool),
    "use_k_nearest": ("setUseKNearest", bool),
}
_EXTRA_OPTIONS = frozenset({"cost_threshold"})
_POSITIVE = frozenset(
    {"range", "rewire_factor", "samples_per_batch", "num_samples", "border_fraction"}
)
_FRACTIONS = frozenset({"goal_bias", "border_fraction"})


def planner_options(name: str) -> frozenset[str]:
    """The options planner ``name`` accepts (typed setters it has, plus ``cost_threshold`` for
    the optimising ones)."""
    _, og, _ = _ompl()
    cls = getattr(og, PLANNER_NAMES[name])
    found = {opt for opt, (setter, _) in _SETTERS.items() if hasattr(cls, setter)}
    if OMPL_PLANNERS[name].optimizing:
        found |= _EXTRA_OPTIONS
    return frozenset(found)


class OmplSpace:
    """OMPL's space information for a :class:`GroupSpace`: bounds, validity, motions.

    With a weighted metric OMPL's coordinates are the group's scaled by the weights, so that
    OMPL's L2 distance is the weighted one.

    After ``deadline`` (a ``time.perf_counter()`` time; none by default) every state and motion
    is invalid: OMPL's planners check their termination condition once per iteration, and an
    iteration of PRM, KPIECE or AORRTC checks many long motions (measured: 10 ms budgets ended
    after 15-29 ms). Refusing the rest is conservative (nothing unchecked enters a path) and
    ends the iteration at once; before the deadline nothing changes.
    """

    def __init__(
        self, space: GroupSpace, *, deadline: float = math.inf, count_valid: bool = False
    ) -> None:
        ob, _, _ = _ompl()
        if space.metric.kind == "l1":
            raise InputError(
                "OMPL's planners measure L2 distances; use the weighted_l2 or l2 metric, or the "
                "est / biest planners for L1"
            )
        self.space = space
        self.dim = space.dim
        self.scale = np.asarray(space.metric.weights, dtype=float)
        self.state_space = ob.RealVectorStateSpace(self.dim)
        bounds = ob.RealVectorBounds(self.dim)
        for i in range(self.dim):
            bounds.setLow(i, float(space.lower[i] * self.scale[i]))
            bounds.setHigh(i, float(space.upper[i] * self.scale[i]))
        self.state_space.setBounds(bounds)
        self.si = ob.SpaceInformation(self.state_space)
        dim, scale = self.dim, self.scale

        unit = bool(np.all(scale == 1.0))

        def to_x(state) -> np.ndarray:
            x = np.array([state[i] for i in range(dim)])
            return x if unit else x / scale

        self.to_x = to_x

        # The callbacks run thousands of times per plan: they fill preallocated full joint
        # vectors and call the checker's unvalidated fast paths (OMPL keeps states in bounds).
        checker = space.checker
        indices = space.indices
        continuous, motion_free_full = space.continuous, space.motion_free_full
        q_a, q_b = space.base.copy(), space.base.copy()

        def fill(q: np.ndarray, state) -> np.ndarray:
            for i in range(dim):
                q[indices[i]] = state[i] if unit else state[i] / scale[i]
            return q

        clock = time.perf_counter
        # (a list, not an attribute of self: the callback must not keep self, which keeps the
        # space information that keeps the callback, alive through C++)
        counts = self._counts = [0]

        def is_valid(state) -> bool:
            if clock() > deadline:
                return False
            return checker.is_valid_unchecked(fill(q_a, state))

        def is_valid_counted(state) -> bool:
            if clock() > deadline:
                return False
            if checker.is_valid_unchecked(fill(q_a, state)):
                counts[0] += 1
                return True
            return False

        if count_valid:
            is_valid = is_valid_counted

        self.si.setStateValidityChecker(is_valid)

        class _Motion(ob.MotionValidator):
            """Checks a whole edge in one compiled call, at the problem's workspace resolution."""

            def checkMotion(self, s1, s2, *rest):
                if clock() > deadline:
                    return False
                # (an edge proven continuously is recorded: certification skips it)
                return motion_free_full(fill(q_a, s1), fill(q_b, s2), continuous)

        # The validator is built on a space information of its own, not on self.si: a Python
        # validator keeps the one it is built on alive, and self.si owns the validator, so
        # building it on self.si made a cycle through C++ that Python's collector cannot see
        # (every plan leaked both; nanobind listed them at exit). Our checkMotion never reads
        # the validator's space information.
        self._motion_validator = _Motion(ob.SpaceInformation(self.state_space))
        self.si.setMotionValidator(self._motion_validator)
        self.si.setup()

    @property
    def valid_states(self) -> int:
        """How many states were found valid (with ``count_valid``; else 0)."""
        return self._counts[0]

    def state(self, x: np.ndarray):
        """An OMPL state for group vector ``x`` (values set one by one: ``copyFromReals``
        segfaults in the 2.0.1 wheel)."""
        s = self.state_space.allocState()
        for i in range(self.dim):
            s[i] = float(x[i] * self.scale[i])
        return s

    def path_to_array(self, path) -> np.ndarray:
        return np.array([self.to_x(path.getState(i)) for i in range(path.getStateCount())])

    def array_to_path(self, xs: np.ndarray):
        _, og, _ = _ompl()
        path = og.PathGeometric(self.si)
        for x in xs:
            path.append(self.state(x))
        return path


def _configure(planner, name: str, options: dict[str, Any]) -> None:
    for key, value in options.items():
        if key in _EXTRA_OPTIONS:
            continue
        setter, kind = _SETTERS[key]
        if kind is bool:
            if not isinstance(value, bool | np.bool_):
                raise InputError(
                    f"planner {name!r} option {key} must be true or false, got {value!r}"
                )
        else:
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise InputError(f"planner {name!r} option {key} must be a number, got {value!r}")
            if not math.isfinite(value) or value < 0 or (key in _POSITIVE and value == 0):
                raise InputError(
                    f"planner {name!r} option {key} must be a finite number "
                    f"{'> 0' if key in _POSITIVE else '>= 0'}, got {value!r}"
                )
            if key in _FRACTIONS and value > 1:
                raise InputError(f"planner {name!r} option {key} must be in [0, 1], got {value!r}")
            if kind is int and value != int(value):
                raise InputError(f"planner {name!r} option {key} must be an integer, got {value!r}")
        try:
            getattr(planner, setter)(kind(value))
        except (TypeError, ValueError, RuntimeError) as error:  # OMPL checks ranges itself
            raise InputError(f"planner {name!r} option {key}={value!r}: {error}") from None


def _post_reserve(time_limit: float) -> float:
    """The part of a planning budget (s) that OMPL's planner leaves for what follows it in
    :func:`tamp.motion.planning.plan`: simplifying and certifying the path, which cannot be
    interrupted (a few milliseconds in clutter). A quarter of the budget, at most 5 ms."""
    return min(0.25 * time_limit, 0.005)


#: Samples FMT* is given per second of budget when the caller sets no ``num_samples`` (it drew
#: about 2700 per second on this project's 2-core machine, in a narrow passage; less when busy).
_FMT_SAMPLES_PER_S = 2000.0


def solve(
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
) -> BackendResult:
    """Run OMPL planner ``name`` from ``x_start`` to any of ``x_goals`` (group vectors), in
    ``time_limit`` seconds from the call (setup included), less :func:`_post_reserve`."""
    ob, og, ou = _ompl()
    with _OMPL_LOCK:
        entry = time.perf_counter()
        deadline = entry + float(time_limit) - _post_reserve(float(time_limit))
        ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)  # a new seed for the RNGs made below
        osp = OmplSpace(space, deadline=deadline, count_valid=name == "bit_star")
        pdef = ob.ProblemDefinition(osp.si)
        pdef.addStartState(osp.state(x_start))
        goal = ob.GoalStates(osp.si)
        for x in x_goals:
            goal.addState(osp.state(x))
        goal.setThreshold(1e-9)
        pdef.setGoal(goal)
        objective = ob.PathLengthOptimizationObjective(osp.si)
        threshold = options.get("cost_threshold")
        if threshold is not None and (
            isinstance(threshold, bool)
            or not isinstance(threshold, int | float | np.number)
            or not threshold > 0
        ):
            raise InputError(
                f"planner {name!r} option cost_threshold must be > 0, got {threshold!r}"
            )
        if threshold is not None:
            objective.setCostThreshold(ob.Cost(float(threshold)))
        elif mode == "first" or not OMPL_PLANNERS[name].optimizing:
            objective.setCostThreshold(ob.Cost(math.inf))
        pdef.setOptimizationObjective(objective)
        planner = getattr(og, PLANNER_NAMES[name])(osp.si)
        if name in _SHORT_RANGE and "range" not in options:
            # OMPL's default range is 20 % of the space's extent, which for an arm means edges
            # of several radians that mostly fail in clutter; 5 % of the extent (0.67 rad for
            # the Panda's arm) made RRT-Connect faster and far more reliable in cluttered
            # scenes (MotionBenchMaker: all 300 problems solved, mean time halved and more).
            planner.setRange(_SHORT_RANGE[name] * float(osp.state_space.getMaximumExtent()))
        if name == "fmt" and "num_samples" not in options:
            # FMT* draws all its samples and their neighbourhoods before it checks the time:
            # with OMPL's 1000 samples that took 150 ms, so a 50 ms budget ran 3x over. The
            # sample count follows the budget instead (_FMT_SAMPLES_PER_S), so a step that
            # cannot be interrupted stays within the time the caller gave.
            planner.setNumSamples(int(min(1000, max(30, _FMT_SAMPLES_PER_S * time_limit))))
        _configure(planner, name, options)
        planner.setProblemDefinition(pdef)
        planner.setup()
        left = max(deadline - time.perf_counter(), 1e-4)  # (the setup took some of the time)
        condition = ob.timedPlannerTerminationCondition(left)
        if mode == "first":
            condition = ob.plannerOrTerminationCondition(
                condition, ob.exactSolnPlannerTerminationCondition(pdef)
            )
        status = planner.solve(condition)
        if name == "bit_star":
            # BIT*'s getPlannerData leaves its graph keeping the space information alive in C++
            # until exit (nanobind then reports it and our validator as leaked, in a pure-OMPL
            # script too): count the states its graph was built from instead
            tree_size = osp.valid_states
        else:
            data = ob.PlannerData(osp.si)
            planner.getPlannerData(data)
            tree_size = int(data.numVertices())
        text = status.asString() if hasattr(status, "asString") else str(status)
        has_path = pdef.hasSolution()
        path = osp.path_to_array(pdef.getSolutionPath()) if has_path else None
        exact = pdef.hasExactSolution()
        # Free the planner's own data now: BIT*'s graph otherwise keeps the space information
        # alive through C++ reference cycles until exit (and nanobind reports it as leaked).
        pdef.clearSolutionPaths()
        planner.clear()
    if exact and path is not None:
        return BackendResult(MotionStatus.SUCCESS, list(path), tree_size)
    if has_path and path is not None:
        return BackendResult(
            MotionStatus.APPROXIMATE,
            list(path),
            tree_size,
            f"{name} reached only an approximate solution in {time_limit:g} s",
        )
    mapping = {
        "Invalid start": MotionStatus.INVALID_START,
        "Invalid goal": MotionStatus.INVALID_GOAL,
        "Infeasible": MotionStatus.INFEASIBLE,
    }
    return BackendResult(
        mapping.get(text, MotionStatus.TIMEOUT),
        None,
        tree_size,
        f"{name} found no path in {time_limit:g} s ({text}; {tree_size} states)",
    )


def _shorten(simplifier, omp_path, time_limit: float) -> None:
    """Vertex reduction and shortcuts until they stop paying or the time is spent: straight
    edges between path states, which stay clear of obstacles more than B-spline smoothing's
    curves do (those hug obstacles, where continuous checks are slow and often fail)."""
    deadline = time.perf_counter() + time_limit
    for _ in range(4):
        before = omp_path.length()
        simplifier.reduceVertices(omp_path)
        simplifier.ropeShortcutPath(omp_path)
        if omp_path.length() > before - 1e-6 * max(before, 1.0) or time.perf_counter() > deadline:
            break
    simplifier.collapseCloseVertices(omp_path)


def simplify_path(space: GroupSpace, path: np.ndarray, time_limit: float, seed: int) -> np.ndarray:
    """Shorten ``path`` (group vectors) with OMPL's PathSimplifier: vertex reduction and rope
    shortcuts while they pay, then collapsing close vertices. Every change is motion-checked
    continuously by our validator (no B-spline smoothing: its curves hug obstacles, where
    continuous checks are slow and often fail), and the edges kept from the input are checked
    continuously before the result is returned. Returns the new path, or the input when the
    result does not check; ``time_limit`` (s) bounds the shortening (a change tried after it
    is refused).
    """
    _ob, og, ou = _ompl()
    deadline = time.perf_counter() + float(time_limit)
    if space.metric.kind == "l1":  # OMPL shortens in L2; a shorter L2 path is fine under L1 too
        space = dataclasses.replace(space, metric=make_metric("l2", space.dim))
    with _OMPL_LOCK:
        ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
        # every change is checked continuously, so the result is certified as it is made
        osp = OmplSpace(dataclasses.replace(space, continuous=True), deadline=deadline)
        omp_path = osp.array_to_path(path)
        simplifier = og.PathSimplifier(osp.si)
        _shorten(simplifier, omp_path, float(time_limit))
        result = osp.path_to_array(omp_path)
    scale = max(1.0, float(np.abs(path).max()))
    if (
        len(result) < 2
        or np.abs(result[0] - path[0]).max() > 1e-12 * scale
        or np.abs(result[-1] - path[-1]).max() > 1e-12 * scale
    ):
        log.warning("path simplification changed the path's ends; keeping the input path")
        return path
    # exactly the input's ends (the weighted metric's scaling rounds them); the edges the
    # shortening made were checked continuously, and certify checks those it kept from the input
    result[0], result[-1] = path[0], path[-1]
    if not space.certify(result):
        log.debug("the simplified path does not check continuously; keeping the input path")
        return path
    return result
