"""The pieces every planner shares: the planning space of a problem and the outcome statuses.

:class:`GroupSpace` is what a planner sees: the group's coordinates, their limits, the metric,
validity and motion checks, with every other joint held. Planners return a
:class:`BackendResult` to :func:`tamp.motion.planning.plan`, which builds the public result.
"""

from __future__ import annotations

import enum
import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from tamp.core.collision import CollisionChecker
from tamp.motion.metrics import Metric

__all__ = [
    "BackendResult",
    "GroupSpace",
    "PlanStatus",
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
    a, b = qa.tobytes(), qb.tobytes()
    return a + b if a <= b else b + a


class PlanStatus(enum.Enum):
    """How a planning request ended; truthy only for :attr:`EXACT`."""

    EXACT = "exact"
    APPROXIMATE = "approximate"
    TIMEOUT = "timeout"
    INVALID_START = "invalid start"
    INVALID_GOAL = "invalid goal"
    INFEASIBLE = "infeasible"

    def __bool__(self) -> bool:
        return self is PlanStatus.EXACT


@dataclass
class GroupSpace:
    """The planning space of one problem: the group's coordinates with everything else held.

    Planners see group vectors ``x`` (dim = number of group joints); :meth:`full` turns one into
    the full joint vector, with the other joints from ``base``.

    ``proven`` keeps the edges (pairs of full joint vectors, as bytes) that a motion check has
    already proven free continuously, so that :meth:`certify` does not check them again; spaces
    made from this one by :func:`dataclasses.replace` share it.
    """

    checker: CollisionChecker
    indices: np.ndarray
    base: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    metric: Metric
    resolution: float
    continuous: bool = False
    proven: set[bytes] = field(default_factory=set, repr=False, compare=False)

    @property
    def dim(self) -> int:
        return len(self.indices)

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
        (finite, the base's values outside the group), in one batched check: (M,) bool."""
        X = Q[:, self.indices]
        inside = ~((X < self.lower).any(axis=1) | (X > self.upper).any(axis=1))
        return inside & self.checker.is_valid_batch(Q)

    def motion_free(self, xa: np.ndarray, xb: np.ndarray) -> bool:
        """Is the straight motion from ``xa`` (assumed free) to ``xb`` free?"""
        return self.motion_free_full(self.full(xa), self.full(xb), self.continuous)

    def motion_free_full(self, qa: np.ndarray, qb: np.ndarray, continuous: bool) -> bool:
        """:meth:`motion_free` for full joint vectors (contiguous floats), recording a motion
        proven free continuously in :attr:`proven`."""
        free = self.checker.motion_is_free(qa, qb, self.resolution, continuous)
        if free and self.checker.last_motion_proven:
            self.proven.add(edge_key(qa, qb))
        return free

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
    """What a planner backend returns to :func:`plan`."""

    status: PlanStatus
    path: list[np.ndarray] | None
    tree_size: int = 0
    message: str = ""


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
            return BackendResult(PlanStatus.EXACT, [x_start, x_goals[k]], 2)
    return None
