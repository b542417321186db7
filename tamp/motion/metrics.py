"""Distance metrics in a joint group's space: L2 (the default), weighted L2 and L1.

A metric measures the distance between group joint vectors (radians, or metres for prismatic
joints); weights are per joint and unitless. OMPL's real-vector space measures L2, so the OMPL
adapter realises weighted L2 by planning in coordinates scaled by the weights; L1 is available
to the planners written here (EST, BiEST, the roadmap) and refused, with a clear message, by the
OMPL planners.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from tamp.errors import InputError

__all__ = ["METRICS", "Metric", "make_metric"]

METRICS = ("l2", "weighted_l2", "l1")


@dataclass(frozen=True)
class Metric:
    """A distance between joint vectors of one group; ``weights`` has one entry per joint."""

    kind: str
    weights: np.ndarray
    #: all weights 1 (set by :func:`make_metric`; the L2 path length then takes a faster path)
    unit: bool = field(default=False, compare=False)

    def distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """Distance between two group vectors."""
        d = (np.asarray(a) - np.asarray(b)) * self.weights
        return float(np.abs(d).sum() if self.kind == "l1" else np.sqrt(d @ d))

    def distances(self, a: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Distances (N,) from ``a`` to each row of ``B`` (N, dim)."""
        d = (np.asarray(B) - np.asarray(a)[None, :]) * self.weights[None, :]
        return np.abs(d).sum(axis=1) if self.kind == "l1" else np.sqrt((d * d).sum(axis=1))

    def path_length(self, path: np.ndarray) -> float:
        """Sum of the distances between consecutive rows of ``path``."""
        if len(path) < 2:
            return 0.0
        if self.unit and self.kind == "l2":
            # (Python floats: half the time of the numpy expression on a planner's short path)
            rows = np.asarray(path, dtype=float).tolist()
            return float(sum(map(math.dist, rows[:-1], rows[1:])))
        d = np.diff(np.asarray(path), axis=0) * self.weights[None, :]
        per = np.abs(d).sum(axis=1) if self.kind == "l1" else np.sqrt((d * d).sum(axis=1))
        return float(per.sum())


def make_metric(kind: str, dim: int, weights: Sequence[float] | None = None) -> Metric:
    """Build a metric: ``"l2"``, ``"weighted_l2"`` (needs ``weights``) or ``"l1"`` (optional
    ``weights``). Raises InputError for an unknown kind or bad weights."""
    if weights is None and kind in ("l2", "l1") and type(dim) is int and dim > 0:
        return _unit_metric(kind, dim)
    if kind not in METRICS:
        raise InputError(f"unknown distance metric {kind!r}; expected one of {', '.join(METRICS)}")
    if weights is None:
        if kind == "weighted_l2":
            raise InputError("the weighted_l2 metric needs weights, one per joint of the group")
        w = np.ones(dim)
    else:
        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != (dim,):
            raise InputError(
                f"metric weights: expected {dim} values (one per joint), got {w.shape}"
            )
        if not np.isfinite(w).all() or (w <= 0).any():
            raise InputError(f"metric weights must be positive and finite, got {w.tolist()}")
    w.setflags(write=False)
    return Metric(kind, w, unit=weights is None)


@functools.lru_cache(maxsize=64)
def _unit_metric(kind: str, dim: int) -> Metric:
    """The metric of ``kind`` with unit weights (a value: shared, its weights read-only)."""
    w = np.ones(dim)
    w.setflags(write=False)
    return Metric(kind, w, unit=True)
