"""Collision checking of a robot in a scene: self, world and attached objects.

:class:`CollisionChecker` answers, for one (robot, scene) pair:

- :meth:`~CollisionChecker.is_valid` -- is this joint vector free of collisions?
- :meth:`~CollisionChecker.is_valid_batch` -- the same for many joint vectors at once;
- :meth:`~CollisionChecker.check_motion` -- is the straight joint-space motion between two
  vectors free, checked so densely that no point of the robot (or of what it carries) moves more
  than ``resolution`` metres (1 cm by default) between two checked states;
- :meth:`~CollisionChecker.colliding_pairs` -- which pairs collide, by name (links, objects);
- :meth:`~CollisionChecker.distance` -- the smallest distance and the closest pair.

How: the robot's collision geometry is its links' convex hulls (see
:mod:`tamp.core.robot_model`); obstacles are exact boxes, cylinders and spheres, and convex hulls
of meshes. Every answer is exact with respect to that geometry. A compiled sphere filter
(:mod:`tamp.core.collision.kernels`) settles most states with spheres that provably cover (outer)
or lie inside (inner) each body; the pairs it cannot settle go to coal's GJK through pinocchio,
with coal's cached GJK guess turned off and a tolerance of 1e-8 (with the defaults, coal missed
penetrations of 1 mm here). :meth:`~CollisionChecker.is_valid_exact` skips the filter entirely
and serves as the independent check of the filter.

Every validity check (:meth:`~CollisionChecker.is_valid`, :meth:`~CollisionChecker.is_valid_batch`,
:meth:`~CollisionChecker.is_valid_exact`, :meth:`~CollisionChecker.check_motion`, discrete and
continuous, and :meth:`~CollisionChecker.check_path`) also refuses a state outside the robot's
joint limits (by more than :data:`LIMIT_TOLERANCE`), and
:meth:`~CollisionChecker.limit_violation` says which joint, its value and its limits
(``"panda_finger_joint1 = 0.24 is outside [0, 0.04]"``). A caller that wants the geometry alone
asks for it by name: ``limits=False``. The planners' fast paths
(:meth:`~CollisionChecker.is_valid_unchecked`, :meth:`~CollisionChecker.motion_is_free` and the
compiled planners) test geometry only: they sample within the limits.

Checkers are cached per collision signature of the scene: use :func:`checker_for`.
"""

from __future__ import annotations

import logging
import math
import operator
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from tamp.core.collision import kernels
from tamp.core.collision.world import CollisionWorld, compile_world
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene
from tamp.errors import InputError

__all__ = [
    "DEFAULT_RESOLUTION",
    "LIMIT_TOLERANCE",
    "CollisionChecker",
    "CollisionStats",
    "DistanceReport",
    "MotionCheck",
    "checker_for",
    "clear_checker_cache",
]

log = logging.getLogger(__name__)

#: Default motion-check resolution: no robot point moves more than this between checks (m).
DEFAULT_RESOLUTION = 0.01
#: A joint this far (rad or m) beyond a position limit still counts as within it (rounding).
LIMIT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MotionCheck:
    """Outcome of a motion check; truthy when the motion is free.

    ``last_valid`` is the fraction of the motion, in [0, 1], up to the last state known free
    before the first collision (1.0 when free; only meaningful with ``ordered=True``).
    ``pair`` names the first colliding pair found, when asked for. ``reason`` says why the
    motion is not free: ``"motion end: panda_finger_joint1 = 0.24 is outside [0, 0.04]"`` (a
    state outside the joint limits; nothing was collision-checked then), ``"in collision:
    panda_hand - box"``, ``"in collision"`` when the pair was not asked for, or ``"not proven
    free: closest pair panda_hand - box at 0.0004 m"`` (within the margin of a continuous
    check); empty when free.
    """

    valid: bool
    last_valid: float
    states_checked: int
    pair: tuple[str, str] | None = None
    q_invalid: np.ndarray | None = None
    reason: str = ""

    def __bool__(self) -> bool:
        return self.valid


@dataclass(frozen=True)
class DistanceReport:
    """Smallest distance (m; negative when penetrating) between two checked bodies, their names
    and the nearest points in the world frame."""

    distance: float
    name_a: str
    name_b: str
    p_WA: np.ndarray
    p_WB: np.ndarray


@dataclass
class CollisionStats:
    """Counters since the checker was made (or :meth:`CollisionChecker.reset_stats`)."""

    state_checks: int = 0
    motion_checks: int = 0
    undecided_states: int = 0
    exact_pair_checks: int = 0
    #: States refused for a joint outside its limits, before any collision test.
    outside_limits: int = 0
    extra: dict[str, int] = field(default_factory=dict)


class _MotionScratch(NamedTuple):
    """What :func:`~tamp.core.collision.kernels.motion_begin` writes, kept across motions."""

    found: np.ndarray  # grid states proven
    queue: np.ndarray  # bisection queue
    ivals: np.ndarray  # proven stretches [t0, t1]
    ctrl: np.ndarray  # control (CTRL_SIZE)
    tcur: np.ndarray  # ordered walk: next state, last free state
    undecided: np.ndarray  # (P,) the pairs left to coal
    out: np.ndarray  # (1,) the fraction the other pairs allow
    rates: np.ndarray  # (P,) per-pair travel bounds (m)


def _coal_scratch(model: Any, geometry_model: Any, padding: float) -> tuple[Any, Any]:
    """Pinocchio's ``GeometryData`` of ``geometry_model`` with coal's requests set for exact
    answers (the cached GJK guess off, a tolerance of 1e-8, the security margin ``padding``
    (m)), and the broadphase manager (a dynamic AABB tree) of the reference check."""
    import coal
    import pinocchio as pin

    data = pin.GeometryData(geometry_model)
    for request in data.collisionRequests:
        request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        request.gjk_tolerance = 1e-8
        request.security_margin = padding
        request.enable_contact = False
    broadphase = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(model, geometry_model, data)
    for request in data.distanceRequests:
        request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        request.gjk_tolerance = 1e-8
        request.enable_signed_distance = True
    return data, broadphase


class CollisionChecker:
    """Exact collision checking of ``robot`` in ``scene``; see the module docstring.

    ``padding`` (m) inflates the robot and what it carries (0 by default).
    ``use_filter=False`` turns the sphere filter off (every check then goes to coal).
    ``use_gjk=False`` leaves the compiled GJK out (states the spheres cannot decide go to coal).
    The compiled geometry is :attr:`world` (:func:`~tamp.core.collision.compile_world`); a
    checker adds coal's scratch, its settings and its counters. A checker is not thread-safe;
    make one per thread with ``checker_for(..., private=True)``.
    """

    def __init__(
        self,
        robot: RobotModel,
        scene: Scene | None = None,
        *,
        padding: float = 0.0,
        use_filter: bool = True,
        continuous: bool = False,
        use_gjk: bool = True,
        world: CollisionWorld | None = None,
    ) -> None:
        import pinocchio as pin

        if isinstance(padding, bool) or not isinstance(padding, int | float | np.number):
            raise InputError(f"collision padding must be a number of metres, got {padding!r}")
        if not math.isfinite(padding) or padding < 0:
            raise InputError(f"collision padding must be >= 0 m, got {padding!r}")
        scene = scene if scene is not None else Scene()
        if world is None:
            world = compile_world(robot, scene, use_gjk=use_gjk)
        elif world.robot is not robot or world.scene.collision_signature() != (
            scene.collision_signature()
        ):
            raise InputError("collision checker: the world given was compiled for another scene")
        #: The robot and scene compiled for the kernels (shared, read-only).
        self.world = world
        #: Motion checks prove the whole motion free, continuously (True), or every state of a
        #: grid at most ``resolution`` of robot motion apart (False, the default: several times
        #: faster near obstacles; :func:`tamp.motion.planning.plan` certifies the paths it
        #: returns continuously). Each motion check can also choose.
        self.continuous = bool(continuous)
        #: In continuous motion checks, a state nearer than this (m) to collision counts as
        #: colliding: the margin that makes a continuous proof finite. Allow the pairs that must
        #: touch (held objects and fingers, an object on its support while placing).
        self.contact_tolerance = 1e-3
        self.robot = robot
        self.scene = scene
        self.padding = float(padding)
        self.use_filter = use_filter
        self.stats = CollisionStats()
        self._pin = pin
        self._model = robot.model
        self._data = robot.model.createData()
        self._pair_names = list(world.pair_names)
        self._coal: tuple[Any, Any] | None = None  # (made at the first exact check)
        # the kernels' arrays, by the short names the calls below use
        self._F, self._I = world.filter_floats, world.filter_ints
        self._GF, self._GI = world.exact_floats, world.exact_ints
        self._path_counts = np.zeros(2, dtype=np.int64)  # (motions, states) of check_path
        self._p_kind = world.pair_kind
        self._motion_scratch: _MotionScratch | None = None
        #: Whether the last motion the fast path called free was proven free continuously, at
        #: every point (always so for a continuous check; for a discrete one when the
        #: clearances of its checked states happen to cover the whole motion).
        self.last_motion_proven = False
        self._one_status = np.zeros(1, dtype=np.int64)
        self._one_undecided = np.zeros((1, world.n_pairs), dtype=np.bool_)
        # The joint limits with the tolerance, as arrays (batches) and lists: one state's test
        # over Python floats takes about 1 us, a third of the same test in numpy ufuncs, on an
        # is_valid of about 11 us.
        self._lower_ok = robot.lower - LIMIT_TOLERANCE
        self._upper_ok = robot.upper + LIMIT_TOLERANCE
        self._lower_list = self._lower_ok.tolist()
        self._upper_list = self._upper_ok.tolist()

    @property
    def limit_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The bounds (nq,) a valid joint vector keeps: the joint limits widened by
        :data:`LIMIT_TOLERANCE`. Read only."""
        return self._lower_ok, self._upper_ok

    @property
    def geometry_model(self) -> Any:
        """Pinocchio's ``GeometryModel`` of the world (:attr:`CollisionWorld.geometry_model`,
        made at its first use), for the exact (coal) checks. Not to be modified."""
        return self.world.geometry_model

    @property
    def geometry_data(self) -> Any:
        """Pinocchio's ``GeometryData`` for the exact (coal) checks, made at the first use: a
        checker whose states the spheres decide never needs it (a task that changes its scene
        at every step builds a checker per scene)."""
        return self._coal_made()[0]

    @property
    def _broadphase(self) -> Any:
        return self._coal_made()[1]

    def _coal_made(self) -> tuple[Any, Any]:
        if self._coal is None:
            self._coal = _coal_scratch(self._model, self.geometry_model, self.padding)
        return self._coal

    # ------------------------------------------------------------------ bookkeeping

    @property
    def pair_names(self) -> list[tuple[str, str]]:
        """Names of every checked pair (links, attached and world objects)."""
        return list(self._pair_names)

    def reset_stats(self) -> None:
        """Zero the counters in :attr:`stats`."""
        self.stats = CollisionStats()

    def body_travel(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """(B,) upper bounds (m) on how far any point of each body moves along the straight
        joint-space motion from ``q0`` to ``q1``."""
        q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        return self.world.levers_for(q0, q1) @ np.abs(q1 - q0)

    def max_displacement(self, q0: np.ndarray, q1: np.ndarray) -> float:
        """Upper bound (m) on how far any point of the robot or what it carries moves along the
        straight joint-space motion from ``q0`` to ``q1``."""
        travel = self.body_travel(q0, q1)
        return float(travel.max()) if len(travel) else 0.0

    # ------------------------------------------------------------------ states

    def _classify(
        self, Q: np.ndarray, stop_at_collision: bool
    ) -> tuple[np.ndarray, np.ndarray, int]:
        n = len(Q)
        status = np.zeros(n, dtype=np.int64)
        undecided = np.zeros((n, self.world.n_pairs), dtype=np.bool_)
        count = kernels.classify_batch(
            Q, self._F, self._I, self._GF, self._GI, self.padding, stop_at_collision, status,
            undecided,
        )  # fmt: skip
        return status, undecided, int(count)

    def _exact_pairs(self, q: np.ndarray, pairs: np.ndarray) -> int:
        """Index of the first of ``pairs`` that collides at ``q`` (exact), or -1."""
        pin = self._pin
        pin.updateGeometryPlacements(
            self._model, self._data, self.geometry_model, self.geometry_data, q
        )
        for p in pairs:
            self.stats.exact_pair_checks += 1
            if pin.computeCollision(self.geometry_model, self.geometry_data, int(p)):
                return int(p)
        return -1

    def _within_limits(self, q: np.ndarray) -> bool:
        """Whether the validated vector ``q`` is within the joint limits (with the tolerance)."""
        v = q.tolist()
        return all(map(operator.le, self._lower_list, v)) and all(
            map(operator.le, v, self._upper_list)
        )

    def _describe_limits(self, q: np.ndarray) -> str:
        """Every joint of ``q`` outside its limits, with its value and the limits (rad or m)."""
        robot = self.robot
        outside = np.flatnonzero((q < self._lower_ok) | (q > self._upper_ok))
        return "; ".join(
            f"{robot.joint_names[i]} = {q[i]:.4g} is outside "
            f"[{robot.lower[i]:.4g}, {robot.upper[i]:.4g}]"
            for i in outside
        )

    def limit_violation(self, q: np.ndarray) -> str | None:
        """Why ``q`` is outside the joint limits, joint by joint (``"panda_finger_joint1 = 0.24
        is outside [0, 0.04]"``, values in rad or m), or None when every joint is within its
        limits (up to :data:`LIMIT_TOLERANCE`). The reason the validity checks give for refusing
        a state that :meth:`colliding_pairs` finds free."""
        q = self.robot.check_q(q)
        return None if self._within_limits(q) else self._describe_limits(q)

    def is_valid(self, q: np.ndarray, *, limits: bool = True) -> bool:
        """True when ``q`` (full joint vector) is within the joint limits and has no collision.

        ``limits=False`` tests the geometry alone. Why ``q`` is invalid:
        :meth:`limit_violation`, else :meth:`first_colliding_pair`."""
        q = self.robot.check_q(q)
        if limits and not self._within_limits(q):
            self.stats.outside_limits += 1
            return False
        return self.is_valid_unchecked(q)

    def is_valid_unchecked(self, q: np.ndarray) -> bool:
        """:meth:`is_valid` of the geometry alone without input validation, for planners' inner
        loops (which sample within the joint limits): ``q`` must be a contiguous float array of
        length ``nq`` with finite values."""
        self.stats.state_checks += 1
        if not self.use_filter:
            return self._exact_geometry(q)
        status, undecided = self._one_status, self._one_undecided
        kernels.classify_batch(
            q[None, :], self._F, self._I, self._GF, self._GI, self.padding, True, status,
            undecided,
        )  # fmt: skip
        if status[0] == kernels.UNDECIDED:
            self.stats.undecided_states += 1
            return self._exact_pairs(q, np.flatnonzero(undecided[0])) < 0
        return bool(status[0] == kernels.FREE)

    def is_valid_batch(self, Q: np.ndarray, *, limits: bool = True) -> np.ndarray:
        """Validity (N,) bool of every row of ``Q`` (N, nq): within the joint limits and free
        of collision. Rows outside the limits are not collision-checked; ``limits=False`` tests
        the geometry alone. Why row i is invalid: :meth:`limit_violation` of ``Q[i]``, else
        :meth:`first_colliding_pair`."""
        return self.is_valid_batch_unchecked(self.robot.check_batch(Q), limits=limits)

    def is_valid_batch_unchecked(self, Q: np.ndarray, *, limits: bool = True) -> np.ndarray:
        """:meth:`is_valid_batch` without input validation, for rows already validated (each by
        ``robot.check_q`` or all by ``robot.check_batch``: a contiguous (N, nq) float array,
        finite, mimic joints set). Planning's check of its start and goals (the validation
        took a third of this call's 60 us)."""
        if not limits:
            return self._valid_rows(Q, stop_at_collision=False)
        return self.is_valid_batch_within(Q, self._lower_ok, self._upper_ok)

    def is_valid_batch_within(
        self, Q: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> np.ndarray:
        """:meth:`is_valid_batch_unchecked` with the bounds ``lower`` and ``upper`` (nq,) in
        place of the joint limits: bounds within them (a planning group's own, the limits'
        tolerance for the other joints; see :attr:`limit_bounds`). A row outside is invalid and
        not collision-checked."""
        inside = ((Q >= lower) & (Q <= upper)).all(axis=1)
        if inside.all():
            return self._valid_rows(Q, stop_at_collision=False)
        self.stats.outside_limits += int(len(Q) - inside.sum())
        valid = np.zeros(len(Q), dtype=bool)
        if inside.any():
            valid[inside] = self._valid_rows(
                np.ascontiguousarray(Q[inside]), stop_at_collision=False
            )
        return valid

    def _valid_rows(self, Q: np.ndarray, *, stop_at_collision: bool) -> np.ndarray:
        self.stats.state_checks += len(Q)
        if not self.use_filter:
            return np.array([self._exact_geometry(q) for q in Q], dtype=bool)
        status, undecided, count = self._classify(Q, stop_at_collision)
        valid = status == kernels.FREE
        if count < len(Q):
            valid[count:] = False
        left = status[:count] == kernels.UNDECIDED
        if not left.any():  # (the spheres decided every state: the common case)
            return valid
        for i in np.flatnonzero(left):
            self.stats.undecided_states += 1
            valid[i] = self._exact_pairs(Q[i], np.flatnonzero(undecided[i])) < 0
        return valid

    def is_valid_exact(self, q: np.ndarray, *, limits: bool = True) -> bool:
        """Validity of ``q`` by coal alone, through pinocchio's broadphase, without the sphere
        filter: the reference the filter is tested against. A state outside the joint limits
        is invalid, unless ``limits=False`` (the geometry alone)."""
        q = self.robot.check_q(q)
        if limits and not self._within_limits(q):
            self.stats.outside_limits += 1
            return False
        return self._exact_geometry(q)

    def _exact_geometry(self, q: np.ndarray) -> bool:
        """:meth:`is_valid_exact` of the geometry alone, for a validated ``q``."""
        if not self._pair_names:
            return True
        return not self._pin.computeCollisions(self._model, self._data, self._broadphase, q, True)

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Names of every colliding pair at ``q`` (exact, all pairs), e.g.
        ``[("panda_hand", "bottle")]``; empty when free. Geometry only: a joint outside its
        limits is no pair (see :meth:`limit_violation`)."""
        q = self.robot.check_q(q)
        self._pin.computeCollisions(
            self._model, self._data, self.geometry_model, self.geometry_data, q, False
        )
        return [
            self._pair_names[k]
            for k, result in enumerate(self.geometry_data.collisionResults)
            if result.isCollision()
        ]

    def first_colliding_pair(self, q: np.ndarray) -> tuple[str, str] | None:
        """One colliding pair at ``q`` by name, or None when free (geometry only, as
        :meth:`colliding_pairs`)."""
        pairs = self.colliding_pairs(q)
        return pairs[0] if pairs else None

    def distance(self, q: np.ndarray, *, include_self: bool = True) -> DistanceReport:
        """Smallest distance over the checked pairs at ``q`` (m; negative = penetration).

        ``include_self=False`` leaves out robot-robot pairs (clearance to the world only).
        """
        q = self.robot.check_q(q)
        candidates = [
            k for k in range(len(self._pair_names)) if include_self or self._p_kind[k] == 0
        ]
        if not candidates:
            return DistanceReport(math.inf, "", "", np.zeros(3), np.zeros(3))
        pin = self._pin
        pin.computeDistances(self._model, self._data, self.geometry_model, self.geometry_data, q)
        results = self.geometry_data.distanceResults
        best = min(candidates, key=lambda k: results[k].min_distance)
        r = results[best]
        a, b = self._pair_names[best]
        return DistanceReport(
            float(r.min_distance),
            a,
            b,
            np.array(r.getNearestPoint1()),
            np.array(r.getNearestPoint2()),
        )

    # ------------------------------------------------------------------ motions

    def motion_states(
        self, q0: np.ndarray, q1: np.ndarray, resolution: float = DEFAULT_RESOLUTION
    ) -> np.ndarray:
        """The states (n + 1, nq) from ``q0`` to ``q1`` spaced so that no robot point moves more
        than ``resolution`` metres between neighbours (both ends included)."""
        if not math.isfinite(resolution) or resolution <= 0:
            raise InputError(
                f"motion resolution must be a positive length in metres, got {resolution!r}"
            )
        q0 = self.robot.check_q(q0, "motion start")
        q1 = self.robot.check_q(q1, "motion end")
        steps = max(1, math.ceil(self.max_displacement(q0, q1) / resolution))
        t = np.linspace(0.0, 1.0, steps + 1)[:, None]
        return q0[None, :] + t * (q1 - q0)[None, :]

    def _motion(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        resolution: float,
        ordered: bool,
        continuous: bool | None = None,
    ) -> tuple[float, int, np.ndarray, float]:
        """Core of the motion checks: ``(fraction of the motion at the first collision found,
        or -1 when free; states checked; the state there; in ordered mode, the fraction of the
        last free state at most one resolution step before it)``.

        The compiled kernel proves stretches of the motion free with sphere clearances
        (conservative advancement); where spheres cannot decide a state, the undecided pairs'
        exact distances (coal) prove the stretch around it in the same way. The motion is free
        when proven stretches cover all of it, so a motion called free is free continuously,
        not only at the checked states. A state closer than :attr:`contact_tolerance` (m) to
        collision counts as colliding.
        """
        continuous = self.continuous if continuous is None else bool(continuous)
        world = self.world
        levers, extents = world.levers, world.extent_limits
        margin = self.motion_margin(continuous)
        scratch = self._motion_scratch
        if scratch is None:
            scratch = self._grow_motion_scratch(256)
        while True:
            found, queue, ivals, ctrl, tcur, undecided, out, rates = scratch
            code, t, steps = kernels.motion_begin(
                q0, q1, levers, resolution, ordered, self._F, self._I, self._GF, self._GI, margin,
                found, queue, ivals, ctrl, tcur, undecided, out, rates, continuous, extents,
            )  # fmt: skip
            if code == kernels.MOTION_BEYOND_LEVERS:  # a prismatic joint beyond them: widen them
                levers, extents = world.levers_for(q0, q1), np.full(len(q0), np.inf)
                continue
            if code != kernels.MOTION_SCRATCH_SHORT:
                break
            scratch = self._grow_motion_scratch(steps + 1)
        if code == kernels.MOTION_BAD_INPUT:
            raise InputError(
                f"motion check: resolution must be a positive length (m), got {resolution!r}, "
                "and joint values must be finite"
            )

        def before(t_bad: float) -> float:
            # the last state checked free, with the contact tolerance to spare
            return float(tcur[1]) if ordered else 0.0

        while code != kernels.MOTION_FREE:
            q = q0 + t * (q1 - q0)
            if code != kernels.MOTION_NEED_EXACT:  # colliding, or a proof too long to finish
                self.stats.state_checks += int(ctrl[kernels.CTRL_CHECKED])
                return t, int(ctrl[kernels.CTRL_CHECKED]), q, before(t)
            # exact distances of the pairs the spheres could not decide
            self.stats.undecided_states += 1
            reach = float(out[0])
            self._pin.updateGeometryPlacements(
                self._model, self._data, self.geometry_model, self.geometry_data, q
            )
            for p in np.flatnonzero(undecided):
                self.stats.exact_pair_checks += 1
                result = self._pin.computeDistance(self.geometry_model, self.geometry_data, int(p))
                d = float(result.min_distance) - margin
                if not d > 0.0:  # within the margin (or colliding)
                    self.stats.state_checks += int(ctrl[kernels.CTRL_CHECKED])
                    return t, int(ctrl[kernels.CTRL_CHECKED]), q, before(t)
                rate = rates[p]
                if rate > 0:
                    reach = min(reach, d / rate)
            if not kernels.motion_record(t, reach, steps, found, ivals, ctrl, tcur):
                self.stats.state_checks += int(ctrl[kernels.CTRL_CHECKED])
                return t, int(ctrl[kernels.CTRL_CHECKED]), q, before(t)
            code, t = kernels.check_motion_ca(
                q0, q1, rates, levers, steps, self._F, self._I, self._GF, self._GI, margin, found,
                queue, ivals, ctrl, tcur, undecided, out,
            )  # fmt: skip
        self.stats.state_checks += int(ctrl[kernels.CTRL_CHECKED])
        self.last_motion_proven = bool(ctrl[kernels.CTRL_PROVEN])
        return -1.0, int(ctrl[kernels.CTRL_CHECKED]), q1, 1.0

    def motion_margin(self, continuous: bool) -> float:
        """The distance (m) a motion check makes every pair keep: the padding, plus in a
        continuous check the contact tolerance (the spheres prove a state free only with it to
        spare)."""
        return self.padding + (self.contact_tolerance if continuous else 0.0)

    def levers_for(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """The lever arms (B, nq) for the motion ``q0 -> q1`` (see
        :meth:`CollisionWorld.levers_for`)."""
        return self.world.levers_for(q0, q1)

    def _grow_motion_scratch(self, states: int) -> _MotionScratch:
        size = max(states, 256)
        n_pairs = self.world.n_pairs
        self._motion_scratch = _MotionScratch(
            np.empty(size, dtype=np.bool_),  # grid states proven
            np.empty((2 * size + 2, 2), dtype=np.int64),  # bisection queue
            np.empty((4 * size + 4096, 2)),  # proven stretches [t0, t1]
            np.zeros(kernels.CTRL_SIZE, dtype=np.int64),  # control
            np.zeros(2),  # ordered walk: next state, last free state
            np.empty(n_pairs, dtype=np.bool_),  # the pairs left to coal
            np.zeros(1),  # the fraction the other pairs allow
            np.zeros(n_pairs),  # per-pair travel bounds (m)
        )
        return self._motion_scratch

    def check_motion(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        *,
        resolution: float = DEFAULT_RESOLUTION,
        check_start: bool = True,
        ordered: bool = False,
        name_pair: bool = False,
        continuous: bool | None = None,
        limits: bool = True,
    ) -> MotionCheck:
        """Check the straight joint-space motion from ``q0`` to ``q1``.

        ``resolution`` (m): no point of the robot or of what it carries moves more than this
        between two checked states. A checked state's clearance proves the stretch around it
        free (conservative advancement), and the states inside it are skipped.
        ``continuous=True`` (default: the checker's :attr:`continuous`) asks for more: proven
        stretches must cover the whole motion, so the motion is free at every point, not only
        at the resolution; a state within :attr:`contact_tolerance` of collision then counts
        as colliding. ``check_start=False`` skips ``q0`` (a planner that knows it is free).
        ``ordered=True`` walks from ``q0`` and reports in ``last_valid`` the fraction of the last
        state known free before the first collision; otherwise states are visited in bisection
        order, which finds collisions sooner. ``name_pair=True`` names the colliding pair (or,
        within the contact tolerance, the closest one).

        A motion with an end outside the joint limits is refused before any collision test
        (``reason`` names the joint; ``last_valid`` 0), even with ``check_start=False``;
        ``limits=False`` checks the geometry alone.
        """
        q0 = self.robot.check_q(q0, "motion start")
        q1 = self.robot.check_q(q1, "motion end")
        if not math.isfinite(resolution) or resolution <= 0:
            raise InputError(
                f"motion resolution must be a positive length in metres, got {resolution!r}"
            )
        self.stats.motion_checks += 1
        # The motion is a straight line in joint space: each joint moves monotonically from
        # its start value to its end value, so every state in between is within the limits if
        # and only if both ends are. Two tests stand for the whole motion.
        if limits and not (self._within_limits(q0) and self._within_limits(q1)):
            self.stats.outside_limits += 1
            what, q = ("motion end", q1) if self._within_limits(q0) else ("motion start", q0)
            reason = f"{what}: {self._describe_limits(q)}"
            return MotionCheck(False, 0.0, 0, None, q.copy(), reason)
        if check_start and not self.is_valid_unchecked(q0):
            pair = self.first_colliding_pair(q0) if name_pair else None
            return MotionCheck(False, 0.0, 1, pair, q0.copy(), _collision_reason(pair))
        if not self.use_filter:
            Q = self.motion_states(q0, q1, resolution)
            for k in range(1, len(Q)):
                if not self._exact_geometry(Q[k]):
                    pair = self.first_colliding_pair(Q[k]) if name_pair else None
                    return MotionCheck(
                        False, (k - 1) / (len(Q) - 1), k, pair, Q[k].copy(), _collision_reason(pair)
                    )
            return MotionCheck(True, 1.0, len(Q))
        bad, checked, q_bad, last_valid = self._motion(q0, q1, resolution, ordered, continuous)
        if bad < 0:
            return MotionCheck(True, 1.0, checked)
        pair = None
        reason = "in collision"
        if name_pair:  # a collision, or (within the contact tolerance) the closest pair
            pair = self.first_colliding_pair(q_bad)
            reason = _collision_reason(pair)
            if pair is None:
                closest = self.distance(q_bad)
                pair = (closest.name_a, closest.name_b)
                # (within the motion margin, or a proof too long to finish)
                reason = (
                    f"not proven free: closest pair {pair[0]} - {pair[1]} at "
                    f"{closest.distance:.3g} m"
                )
        return MotionCheck(False, last_valid, checked, pair, q_bad, reason)

    def motion_is_free(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        resolution: float = DEFAULT_RESOLUTION,
        continuous: bool | None = None,
    ) -> bool:
        """Fast path for planners: is the motion from ``q0`` to ``q1`` free, continuously?

        Light validation only (finite values, a positive resolution, checked in the kernel): the
        caller passes contiguous float arrays of length ``nq``. The geometry alone, with no
        joint-limit test: planners sample within the limits; :meth:`check_motion` tests them.
        """
        self.stats.motion_checks += 1
        return self._motion(q0, q1, resolution, False, continuous)[0] < 0

    def check_path(
        self, path: np.ndarray, *, resolution: float = DEFAULT_RESOLUTION, limits: bool = True
    ) -> MotionCheck:
        """Check a piecewise-linear path (M, nq): every waypoint and every segment.

        A path with a waypoint outside the joint limits is refused before any collision test
        (``reason`` names the waypoint and the joint; ``last_valid`` 0): the segments are
        straight in joint space, so the waypoints are the only states to test.
        ``limits=False`` checks the geometry alone.
        """
        path = self.robot.check_batch(path, "path")
        if len(path) == 0:
            raise InputError("path: empty")
        if limits:
            inside = ((path >= self._lower_ok) & (path <= self._upper_ok)).all(axis=1)
            if not inside.all():
                self.stats.outside_limits += 1
                k = int(np.argmin(inside))
                reason = f"waypoint {k}: {self._describe_limits(path[k])}"
                return MotionCheck(False, 0.0, 0, None, path[k].copy(), reason)
        if len(path) == 1:
            ok = self.is_valid(path[0], limits=False)
            return MotionCheck(ok, 1.0 if ok else 0.0, 1, reason="" if ok else "in collision")
        if not math.isfinite(resolution) or resolution <= 0:
            raise InputError(
                f"motion resolution must be a positive length in metres, got {resolution!r}"
            )
        checked = 0
        k = 0
        last = len(path) - 1
        while k < last:
            if k > 0 and self.use_filter:
                # the free segments in one compiled call; the first that is not (a collision,
                # or a state the spheres leave to coal) is checked below as before
                k, checked = self._free_segments(path, k, resolution, checked)
                if k >= last:
                    break
            result = self.check_motion(
                path[k], path[k + 1], resolution=resolution, check_start=k == 0, limits=False
            )
            checked += result.states_checked
            if not result:
                return MotionCheck(
                    False,
                    k / last,
                    checked,
                    result.pair,
                    result.q_invalid,
                    f"segment {k}: {result.reason}",
                )
            k += 1
        return MotionCheck(True, 1.0, checked)

    def _free_segments(
        self, path: np.ndarray, k0: int, resolution: float, checked: int
    ) -> tuple[int, int]:
        """Check segments ``k0, k0 + 1, ...`` of ``path`` (validated, within the limits) in
        the compiled kernel (:func:`~tamp.core.collision.kernels.path_segments`), with the
        checker's continuity: returns the first segment that is not proven free there (``M -
        1`` when all are) and ``checked`` plus the states the free ones took."""
        path = np.ascontiguousarray(path, dtype=float)
        if not path.flags.writeable:
            path = path.copy()  # (one compiled signature: read-only arrays get their own)
        counts = self._path_counts
        counts[:] = 0
        margin = self.motion_margin(self.continuous)
        world = self.world
        k, _code, _t = kernels.path_segments(
            path, k0, world.levers, world.extent_limits, float(resolution), self.continuous,
            self._F, self._I, self._GF, self._GI, margin, counts,
        )  # fmt: skip
        self.stats.motion_checks += int(counts[0])
        self.stats.state_checks += int(counts[1])
        return int(k), checked + int(counts[1])


def _collision_reason(pair: tuple[str, str] | None) -> str:
    """A motion check's ``reason`` for a collision, with the pair when it was named."""
    return f"in collision: {pair[0]} - {pair[1]}" if pair is not None else "in collision"


def _bisection_order(index: np.ndarray) -> np.ndarray:
    """Reorder ``index`` so that the ends come first, then midpoints of ever finer halves
    (the order OMPL's discrete motion validator uses): collisions are found sooner."""
    n = len(index)
    if n <= 2:
        return index
    order = [0, n - 1]
    seen = np.zeros(n, dtype=bool)
    seen[[0, n - 1]] = True
    queue = [(0, n - 1)]
    while queue:
        next_queue = []
        for lo, hi in queue:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if not seen[mid]:
                seen[mid] = True
                order.append(mid)
            next_queue.append((lo, mid))
            next_queue.append((mid, hi))
        queue = next_queue
    return index[np.array(order)]


_CACHE: OrderedDict[tuple, CollisionChecker] = OrderedDict()
#: the scenes whose checkers :func:`checker_for` keeps (the last used; about 0.3 MB each, 0.7
#: MB once an exact check has made coal's data: at most about 180 MB): a task that changes its
#: scene at every step meets many (hanoi3 planned 222 a run, and with 64 kept built 28 of them
#: twice)
_CACHE_SIZE = 256
_CACHE_LOCK = threading.Lock()


def checker_for(
    robot: RobotModel,
    scene: Scene | None = None,
    *,
    padding: float = 0.0,
    continuous: bool = False,
    private: bool = False,
) -> CollisionChecker:
    """The collision checker of (``robot``, ``scene``), cached per collision signature.

    ``private=True`` builds a new one that is not shared (one per thread).
    """
    scene = scene if scene is not None else Scene()
    if private:
        return CollisionChecker(robot, scene, padding=padding, continuous=continuous)
    key = (id(robot), scene.collision_signature(), float(padding), bool(continuous))
    with _CACHE_LOCK:
        checker = _CACHE.get(key)
        if checker is not None and checker.robot is robot:
            _CACHE.move_to_end(key)
            return checker
    checker = CollisionChecker(robot, scene, padding=padding, continuous=continuous)
    with _CACHE_LOCK:
        _CACHE[key] = checker
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return checker


def clear_checker_cache() -> None:
    """Forget every cached checker."""
    with _CACHE_LOCK:
        _CACHE.clear()
