"""The pieces every planner shares: the planning space of a problem and the backend's result
(its status is a :class:`~tamp.motion.status.MotionStatus`, re-exported here).

:class:`GroupSpace` is what a planner sees: the group's coordinates, their limits, the metric,
validity and motion checks, with every other joint held. Planners return a
:class:`BackendResult` to :func:`tamp.motion.planning.plan`, which builds the public result.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from tamp.core.collision import CollisionChecker, CollisionWorld
from tamp.motion.metrics import Metric
from tamp.motion.status import MotionStatus

__all__ = [
    "BackendResult",
    "GroupSpace",
    "MotionStatus",
    "nearest_first",
    "positive_number",
    "straight_line",
]


def positive_number(value: object) -> bool:
    """Whether ``value`` is a finite number > 0 (not a bool): the check of every time budget,
    resolution and range a planner takes."""
    return (
        not isinstance(value, bool)
        and isinstance(value, int | float | np.number)
        and math.isfinite(value)
        and value > 0
    )


def edge_key(qa: np.ndarray, qb: np.ndarray) -> bytes:
    """A key of the motion between full joint vectors ``qa`` and ``qb``, either way round."""
    return _bytes_key(qa.tobytes(), qb.tobytes())


def _bytes_key(a: bytes, b: bytes) -> bytes:
    """:func:`edge_key` of the vectors whose bytes are ``a`` and ``b``."""
    return a + b if a <= b else b + a


def _add_proven(
    proven: set[bytes], path: np.ndarray, flags: np.ndarray, base: np.ndarray, indices: np.ndarray
) -> None:
    """Add to ``proven`` the keys of the edges of ``path`` (group vectors at ``indices`` of
    full vectors that are ``base`` elsewhere) whose ``flags`` are set."""
    full = np.empty((len(path), len(base)))
    full[:] = base
    full[:, indices] = path
    rows = [row.tobytes() for row in full]  # (each row's bytes once)
    for k in np.flatnonzero(flags).tolist():
        proven.add(_bytes_key(rows[k], rows[k + 1]))


@dataclass
class GroupSpace:
    """The planning space of one problem: the group's coordinates with everything else held.

    Planners see group vectors ``x`` (dim = number of group joints); :meth:`full` turns one into
    the full joint vector, with the other joints from ``base``.

    :attr:`proven` keeps the edges (pairs of full joint vectors, as bytes) that a motion check
    has already proven free continuously, so that :meth:`certify` does not check them again;
    spaces made from this one by :func:`dataclasses.replace` share it.
    """

    checker: CollisionChecker
    indices: np.ndarray
    base: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    metric: Metric
    resolution: float
    continuous: bool = False
    # the edges proven so far (the keys of :attr:`proven`), and the paths whose proven edges
    # :meth:`record_proven` was given and no lookup has needed yet (shared by replace())
    _proven: set[bytes] = field(default_factory=set, repr=False, compare=False)
    _pending: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = field(
        default_factory=list, repr=False, compare=False
    )
    _levers: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)
    _extent: float | None = field(default=None, init=False, repr=False, compare=False)
    _full_bounds: tuple[np.ndarray, np.ndarray] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    @property
    def proven(self) -> set[bytes]:
        """The edges (:func:`edge_key` of pairs of full joint vectors) a motion check has
        proven free continuously."""
        pending = self._pending
        while pending:
            _add_proven(self._proven, *pending.pop())
        return self._proven

    @property
    def dim(self) -> int:
        return len(self.indices)

    @property
    def extent(self) -> float:
        """The largest distance in the space: from the lower to the upper limits, in the
        metric. Computed once."""
        if self._extent is None:
            self._extent = self.metric.distance(self.lower, self.upper)
        return self._extent

    @property
    def world(self) -> CollisionWorld:
        """The checker's compiled collision world (what the compiled planners take)."""
        return self.checker.world

    @property
    def levers(self) -> np.ndarray:
        """The world's lever arms (bodies x joints, m) for every state of this space: widened
        for a prismatic joint whose range here is beyond what they assume. Computed once; read
        only, as the compiled motion checks take them."""
        if self._levers is None:
            self._levers = self.world.levers_for(self.full(self.lower), self.full(self.upper))
        return self._levers

    def full(self, x: np.ndarray) -> np.ndarray:
        """Full joint vector of group vector ``x``."""
        q = self.base.copy()
        q[self.indices] = x
        return q

    def within_limits(self, x: np.ndarray) -> bool:
        """Whether group vector ``x`` is within the joint limits."""
        return not ((x < self.lower).any() or (x > self.upper).any())

    def is_valid(self, x: np.ndarray) -> bool:
        """Collision-free and within limits."""
        return self.within_limits(x) and self.checker.is_valid(self.full(x))

    def valid_full_rows(self, Q: np.ndarray) -> np.ndarray:
        """:meth:`is_valid` of every row of ``Q`` (M, nq), full joint vectors already validated
        (finite, the base's values outside the group; a contiguous float array), in one batched
        check (with the mimic joints set, as every validity check has them): (M,) bool."""
        checker = self.checker
        if self._full_bounds is None:
            # the group's limits at its joints, the checker's at the others (a group's limits
            # are within the robot's), so that one comparison tests both (two took 40 us)
            lower, upper = (bound.copy() for bound in checker.limit_bounds)
            lower[self.indices] = np.maximum(lower[self.indices], self.lower)
            upper[self.indices] = np.minimum(upper[self.indices], self.upper)
            self._full_bounds = (lower, upper)
        lower, upper = self._full_bounds
        return checker.is_valid_batch_within(checker.robot.apply_mimic(Q), lower, upper)

    def motion_free(self, xa: np.ndarray, xb: np.ndarray) -> bool:
        """Is the straight motion from ``xa`` (assumed free) to ``xb`` free?"""
        return self.motion_free_full(self.full(xa), self.full(xb), self.continuous)

    def motion_free_full(self, qa: np.ndarray, qb: np.ndarray, continuous: bool) -> bool:
        """:meth:`motion_free` for full joint vectors (contiguous floats), recording a motion
        proven free continuously in :attr:`proven`."""
        free = self.checker.motion_is_free(qa, qb, self.resolution, continuous)
        if free and self.checker.last_motion_proven:
            self._proven.add(edge_key(qa, qb))
        return free

    def record_proven(self, path: np.ndarray, flags: np.ndarray) -> None:
        """Record in :attr:`proven` the edges of ``path`` (group vectors) whose ``flags`` say a
        check proved them free continuously. (Their keys are made at the first lookup: most
        plans never look, and the keys took 60 us of a plan.)"""
        if flags.any():
            # (copies: a caller may set a path's ends in place afterwards)
            self._pending.append(
                (
                    np.array(path, dtype=float),
                    np.array(flags, dtype=np.bool_),
                    self.base,
                    self.indices,
                )
            )

    def certified_free(self, xa: np.ndarray, xb: np.ndarray) -> bool:
        """Whether the motion from ``xa`` to ``xb`` is free continuously: a lookup in
        :attr:`proven`, else a continuous check (recorded when it passes)."""
        qa, qb = self.full(xa), self.full(xb)
        return edge_key(qa, qb) in self.proven or self.motion_free_full(qa, qb, True)

    def certify(self, path: np.ndarray) -> bool:
        """Whether every edge of ``path`` (group vectors) is free continuously (edges proven
        so before are not checked again)."""
        return all(self.certified_free(a, b) for a, b in itertools.pairwise(path))

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """Uniform random group vector within the limits."""
        return rng.uniform(self.lower, self.upper)


@dataclass(frozen=True)
class BackendResult:
    """What a planner backend returns to :func:`plan`: a status, the path (group vectors), the
    tree or roadmap size, a message, and, when the backend knows it, ``proven``: one flag per
    edge of the path, True where a check proved the edge free continuously (the backend does not
    record those edges in :attr:`GroupSpace.proven`; :func:`plan` does, where it needs them)."""

    status: MotionStatus
    path: Sequence[np.ndarray] | np.ndarray | None
    tree_size: int = 0
    message: str = ""
    proven: np.ndarray | None = None


def nearest_first(metric: Metric, x: np.ndarray, goals: list[np.ndarray]) -> np.ndarray:
    """Indices of ``goals`` (group vectors) in increasing distance from ``x`` (int64)."""
    if len(goals) == 1:
        return np.zeros(1, dtype=np.int64)
    return np.argsort([metric.distance(x, g) for g in goals]).astype(np.int64)


def straight_line(
    space: GroupSpace, x_start: np.ndarray, x_goals: list[np.ndarray]
) -> BackendResult | None:
    """The straight line from ``x_start`` to the nearest goal it reaches free, checked
    continuously (so the path is certified at once: a discrete check and then a continuous one
    took twice the states), or None when every line collides."""
    for k in nearest_first(space.metric, x_start, x_goals).tolist():
        if space.certified_free(x_start, x_goals[k]):
            return BackendResult(MotionStatus.SUCCESS, [x_start, x_goals[k]], 2)
    return None
