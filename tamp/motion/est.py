"""EST and BiEST: expansive-space trees, written here because the OMPL wheel does not expose them.

Hsu, Latombe and Motwani, "Path planning in expansive configuration spaces", ICRA 1997 (and
IJCGA 1999). A tree grows by choosing where it is sparse:

1. pick a tree node x with probability proportional to 1 / w(x), where w(x) is the number of
   tree nodes within distance d of x (x included);
2. sample K points uniformly in the d-neighbourhood of x (clipped to the joint limits);
3. keep a sample y with probability 1 / w(y) -- a rejected sample is never collision-checked;
4. link x to y if the state y and the motion x -> y are free.

EST grows one tree from the start and tries to link each new node to the nearest goal (with
probability ``goal_bias``, or always when the goal is within d). BiEST grows a tree from the
start and one rooted at every goal, alternately, and after each new node tries to link it to the
nearest node of the other tree. Both use the problem's metric (L2, weighted L2 or L1).

Neighbour counts are kept exactly and incrementally: adding y adds 1 to w of every node within d
of y. Queries are brute force over the tree, vectorised; trees here stay in the thousands.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tamp.errors import InputError
from tamp.motion.group_space import BackendResult, GroupSpace, MotionStatus

__all__ = ["EST_OPTIONS", "solve_biest", "solve_est"]

EST_OPTIONS = frozenset({"range", "neighbourhood", "samples_per_expansion", "goal_bias"})


@dataclass
class _Tree:
    """Nodes (capacity-doubling array), parents, neighbour counts w within radius d."""

    dim: int
    d: float
    metric: Any
    nodes: np.ndarray = field(init=False)
    parent: np.ndarray = field(init=False)
    w: np.ndarray = field(init=False)
    root_id: np.ndarray = field(init=False)
    n: int = 0

    def __post_init__(self) -> None:
        self.nodes = np.empty((256, self.dim))
        self.parent = np.empty(256, dtype=np.int64)
        self.w = np.empty(256)
        self.root_id = np.empty(256, dtype=np.int64)

    def neighbours(self, x: np.ndarray) -> np.ndarray:
        """Boolean mask over the nodes within d of ``x``."""
        return self.metric.distances(x, self.nodes[: self.n]) <= self.d

    def add(self, x: np.ndarray, parent: int, root: int) -> int:
        if self.n == len(self.nodes):
            grow = len(self.nodes)
            self.nodes = np.vstack([self.nodes, np.empty((grow, self.dim))])
            self.parent = np.concatenate([self.parent, np.empty(grow, dtype=np.int64)])
            self.w = np.concatenate([self.w, np.empty(grow)])
            self.root_id = np.concatenate([self.root_id, np.empty(grow, dtype=np.int64)])
        near = self.neighbours(x) if self.n else np.zeros(0, dtype=bool)
        self.w[: self.n][near] += 1.0
        k = self.n
        self.nodes[k] = x
        self.parent[k] = parent
        self.w[k] = 1.0 + float(near.sum())
        self.root_id[k] = root if parent < 0 else self.root_id[parent]
        self.n += 1
        return k

    def pick(self, rng: np.random.Generator) -> int:
        """A node drawn with probability proportional to 1 / w."""
        inv = 1.0 / self.w[: self.n]
        c = np.cumsum(inv)
        return int(min(np.searchsorted(c, rng.uniform(0.0, c[-1])), self.n - 1))

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        d = self.metric.distances(x, self.nodes[: self.n])
        k = int(np.argmin(d))
        return k, float(d[k])

    def branch(self, k: int) -> list[np.ndarray]:
        """Nodes from the root to node k."""
        out = []
        while k >= 0:
            out.append(self.nodes[k].copy())
            k = int(self.parent[k])
        return out[::-1]


def _settings(space: GroupSpace, options: dict[str, Any]) -> tuple[float, float, int, float]:
    extent = float(space.metric.distance(space.lower, space.upper))
    for key, value in options.items():
        if isinstance(value, bool) or not isinstance(value, int | float | np.number):
            raise InputError(f"EST option {key} must be a number, got {value!r}")
    step = float(options.get("range", 0.1 * extent))
    d = float(options.get("neighbourhood", step))
    k_value = options.get("samples_per_expansion", 5)
    if k_value != int(k_value):
        raise InputError(f"EST option samples_per_expansion must be an integer, got {k_value!r}")
    k = int(k_value)
    bias = float(options.get("goal_bias", 0.05))
    if not (
        math.isfinite(step)
        and step > 0
        and math.isfinite(d)
        and d > 0
        and k >= 1
        and 0.0 <= bias <= 1.0
    ):
        raise InputError(
            "EST options: range and neighbourhood must be positive, samples_per_expansion >= 1, "
            f"goal_bias in [0, 1]; got range={step}, neighbourhood={d}, "
            f"samples_per_expansion={k}, goal_bias={bias}"
        )
    return step, d, k, bias


def _sample_near(
    space: GroupSpace, x: np.ndarray, radius: float, count: int, rng: np.random.Generator
) -> np.ndarray:
    """Up to ``count`` points uniform in the metric ball of ``radius`` about ``x`` and within
    the joint limits (rejection sampling, so points are not piled on the limits)."""
    w = space.metric.weights
    dim = space.dim
    out = []
    for _ in range(8):  # a few rounds of rejection; near a corner of the limits fewer survive
        n = 2 * count
        if space.metric.kind == "l1":
            # uniform in the cross-polytope: exponential spacings give a uniform simplex point
            e = rng.exponential(size=(n, dim + 1))
            r = (e[:, :dim] / e.sum(axis=1, keepdims=True)) * radius
            offsets = r * rng.choice((-1.0, 1.0), size=(n, dim))
        else:
            g = rng.normal(size=(n, dim))
            g /= np.linalg.norm(g, axis=1, keepdims=True)
            offsets = g * radius * rng.uniform(size=(n, 1)) ** (1.0 / dim)
        y = x[None, :] + offsets / w[None, :]
        inside = ((y >= space.lower) & (y <= space.upper)).all(axis=1)
        out.extend(y[inside])
        if len(out) >= count:
            break
    return np.array(out[:count]).reshape(-1, dim)


def _expand(
    tree: _Tree,
    space: GroupSpace,
    rng: np.random.Generator,
    step: float,
    k: int,
) -> list[int]:
    """One EST expansion: the indices of the new nodes (every kept sample whose state and
    motion from the picked node are free)."""
    x_id = tree.pick(rng)
    x = tree.nodes[x_id].copy()
    new = []
    for y in _sample_near(space, x, step, k, rng):
        w_y = max(1.0, float(tree.neighbours(y).sum()))
        if rng.uniform() >= 1.0 / w_y:
            continue  # rejected: never collision-checked
        if space.is_valid(y) and space.motion_free(x, y):
            new.append(tree.add(y, x_id, tree.root_id[x_id]))
    return new


def solve_est(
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
    """EST from ``x_start`` to any of ``x_goals``; see the module docstring."""
    step, d, k, bias = _settings(space, options)
    tree = _Tree(space.dim, d, space.metric)
    tree.add(x_start, -1, 0)
    goals = np.asarray(x_goals)
    deadline = time.perf_counter() + time_limit
    best = math.inf
    while time.perf_counter() < deadline:
        for new in _expand(tree, space, rng, step, k):
            y = tree.nodes[new]
            dist = space.metric.distances(y, goals)
            g = int(np.argmin(dist))
            best = min(best, float(dist[g]))
            if (dist[g] <= d or rng.uniform() < bias) and space.motion_free(y, goals[g]):
                path = [*tree.branch(new), goals[g].copy()]
                return BackendResult(MotionStatus.SUCCESS, path, tree.n)
    return BackendResult(
        MotionStatus.TIMEOUT,
        None,
        tree.n,
        f"est found no path in {time_limit:g} s ({tree.n} nodes; closest to a goal {best:.3g})",
    )


def solve_biest(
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
    """Bidirectional EST: a start tree and a goal tree rooted at every goal, grown in turn."""
    step, d, k, _ = _settings(space, options)
    trees = (_Tree(space.dim, d, space.metric), _Tree(space.dim, d, space.metric))
    trees[0].add(x_start, -1, 0)
    for g, x in enumerate(x_goals):
        trees[1].add(np.asarray(x, dtype=float), -1, g)
    deadline = time.perf_counter() + time_limit
    turn = 0
    while time.perf_counter() < deadline:
        grow, other = trees[turn], trees[1 - turn]
        turn = 1 - turn
        for new in _expand(grow, space, rng, step, k):
            y = grow.nodes[new]
            near, dist = other.nearest(y)
            if dist > step:
                continue
            z = other.nodes[near]
            if not space.motion_free(y, z):
                continue
            a, b = (grow.branch(new), other.branch(near))
            path = a + b[::-1] if grow is trees[0] else b + a[::-1]
            return BackendResult(MotionStatus.SUCCESS, path, trees[0].n + trees[1].n)
    return BackendResult(
        MotionStatus.TIMEOUT,
        None,
        trees[0].n + trees[1].n,
        f"biest found no path in {time_limit:g} s ({trees[0].n} + {trees[1].n} nodes)",
    )
