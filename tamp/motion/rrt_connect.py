"""RRT-Connect compiled together with the collision kernels: the default planner.

Kuffner and LaValle, "RRT-Connect: an efficient approach to single-query path planning", ICRA
2000, with OMPL's ``RRTConnect`` conventions: a tree grows from the start and one from all the
goals at once; each iteration samples a state uniformly, extends one tree towards it by at most
``range``, and then grows the other tree towards the new node until it reaches it or is
trapped. A motion is added when the motion check proves it free; the first check of a new edge
is its new end. Two changes from OMPL's, both as VAMP's RRT-Connect has them (Thomason, Kingston
and Kavraki, "Motions in microseconds via vectorized sampling-based planning", ICRA 2024):

- the smaller tree extends (OMPL swaps the trees every iteration), so neither tree outgrows the
  other where it is boxed in;
- dynamic domains (Yershova, Jaillet, Simeon and LaValle, "Dynamic-domain RRTs: efficient
  exploration by controlling the sampling domain", ICRA 2005): once an extension from a node
  fails, the node takes only samples within ``dynamic_domain`` of it, a radius that grows a
  little after each extension from it that passes and shrinks a little after each that fails;
  a sample outside its nearest node's domain is passed over with no check. Nodes at the wall
  of an obstacle stop drawing the extensions into it that fail.

Measured on the three MotionBenchMaker sets with three seeds per problem (900 plans), counting
motion checks and the states they checked: the median plan checked 136 states (bookshelf), 254
(box) and 86 (table_pick) with both, 174, 300 and 98 with the smaller tree alone, against 286,
386 and 108 with OMPL's order; the bookshelf mean fell from 2358 states to 305, the 95th
percentile of its time model (5 us a motion, 2.5 us a state) from 42 ms to 6 ms.

The option ``line_share`` draws a share of the samples around the straight lines from the start
to the goals, once ``line_after`` samples were drawn uniformly (by default 40 % from the first
sample: :data:`LINE_SHARE`, :data:`LINE_AFTER`). On MotionBenchMaker's cage (the goal reaches
through a window between two bars into a walled box) uniform samples left the goal tree
trapped: in CPU time (100 problems, medians) cage planned in 6.3-6.8 ms and 9.1-9.8 ms with its
shortening, the other six sets in 1.1-1.8 and 2.3-4.1, and it was the number of checks, not
their cost (108 pairs on cage, 97 on box, 152 on table_pick): a median cage plan drew 3306
samples (2643 outside the domains, passed over), checked 487 motions and 1421 states, box 238,
56 and 262, and the goal tree made 603 of the 642 extensions (means: 370 failed at the new end,
211 in the motion, 22 passed), 1513 of the 1940 states. With 40 % of the samples on the line
cage plans in 3.4-4.4 ms (6.6-8.4 with its shortening; 1310 states with the shortening against
2081). Measured on cage and rejected before them (states per plan with its shortening, median,
2081 uniformly): a faster domain rate (0.05: 2526 states but 140 ms, spent on samples passed
over as the domains shrink), the goal tree's extensions at half or 1.5 times the range (2738,
2126), samples around the goal tree's nodes (normal, 0.3 or 0.6 rad) for half or 80 % of its
extensions (4186, 3280, 4946), the smaller tree by nodes plus a weight on its failed extensions
(2193-2392), VAMP's range and radius (2 and 4 rad: 2971), a range of 0.8 rad (2160 states, 5.8
against 6.6 ms, but longer shortened paths on bookshelf_thin and table_pick), and a state check
that tries the pair that proved the last colliding state first (the same states, no CPU time
gained in three alternations).

Why it is written here and not taken from OMPL (whose ``RRTConnect`` stays available as
``ompl_rrt_connect``): through the Python bindings every edge OMPL checks is a callback from
C++ into Python and back into the compiled kernel. On the MotionBenchMaker problems that glue
(about 10 us per edge and 4 us per state check) cost as much as a third of the planning time.
Here the loop, the nearest-neighbour search (brute force over the trees, which stay in the
hundreds to thousands of nodes) and the motion checks run in one compiled call per batch of
samples; Python only draws the random numbers (from the problem's ``numpy.random.Generator``,
so a seed gives the same path; one more compiled call makes them samples), watches the time
budget between batches and grows the trees.

It needs the checker's compiled exact geometry for every pair (the default); a checker without
it (``use_filter=False``, ``use_gjk=False``) is planned by OMPL's RRT-Connect instead.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any

import numba as nb
import numpy as np

from tamp.core import jit_cache
from tamp.core.collision import kernels
from tamp.errors import InputError
from tamp.motion import metric_kernels
from tamp.motion.group_space import (
    BackendResult,
    GroupSpace,
    MotionStatus,
    nearest_first,
    positive_number,
    straight_line,
)

__all__ = ["OPTIONS", "solve"]

log = logging.getLogger(__name__)

#: the options the planner takes
OPTIONS = frozenset({"range", "dynamic_domain", "line_share", "line_after"})

#: default range as a fraction of the space's extent (the largest distance in it). Measured on
#: the three MotionBenchMaker sets (100 problems each, planning time without simplification),
#: 8 % beat 5 % on every set in both median and mean (box 3.98 against 4.24 ms median, 5.4
#: against 8.2 mean; bookshelf 3.27 against 3.88, 18.8 against 25.7; table 1.59 against 1.80,
#: 2.6 against 3.5); 10 % and 13 % doubled the bookshelf mean. (OMPL's RRT-Connect, whose
#: edges each cost a callback, stays at 5 %.)
RANGE_FRACTION = 0.08

#: default dynamic-domain radius as a fraction of the space's extent (2.95 rad for the Panda):
#: a node whose extension failed takes samples only within this of it (see the module
#: docstring). Measured with the smaller tree extending, on the three MotionBenchMaker sets
#: with three seeds per problem, counting motion checks and states: 4, 3 and 2 rad (0.30, 0.22,
#: 0.15) against no domain gave bookshelf means of 350, 305 and 311 states against 669, box
#: 288, 269 and 307 against 370; 3 rad was the best on box and close to it on bookshelf.
DOMAIN_FRACTION = 0.22
#: how much a node's domain shrinks after a failed extension from it (and grows after one that
#: passes), and the least it shrinks to, as a fraction of the initial radius (Yershova et al.)
_DOMAIN_RATE = 1e-4
_DOMAIN_MIN = 1.0 / 3.0

#: default share of the samples drawn around the straight line from the start to a goal (the
#: rest uniformly in the bounds): a point of the segment, uniform along it, plus normal noise of
#: :data:`LINE_SIGMA_FRACTION` of the space's extent per coordinate (divided by the metric's
#: weight), clipped to the bounds. It draws the trees towards each other where the line is
#: blocked only in part: on MotionBenchMaker's cage (the goal through a window between two
#: bars, where the goal tree is trapped) most of the checks were the goal tree's failed
#: extensions towards uniform samples. Measured on the seven sets (100 problems each, states
#: checked per plan with its shortening, median; base: uniform samples), shares of 0.2, 0.3 and
#: 0.4: cage 1412, 1362 and 1310 states against 2081 (mean 1840, 1650, 1768 against 2583; CPU
#: planning time median 6.6 to 3.4-4.2 ms), box 666, 668, 632 against 720, the bookshelves
#: 460-564 against 508-565, table_pick 412, 412, 418 against 400, table_under_pick 594, 648,
#: 642 against 552; at 0.4 every set's median shortened path is shorter (cage 6.908 to 5.160
#: rad, box 4.426 to 3.995, bookshelf_thin 4.471 to 4.420), at 0.3 bookshelf_thin's was
#: longer (4.480). table_under_pick's line runs through the table: it checks more states with
#: the share from the first sample (see :data:`LINE_AFTER` for what that costs it now).
LINE_SHARE = 0.4
#: default number of samples drawn uniformly before the line's share starts (from the first batch
#: drawn after them: batches of 128, 256, 512, 512, ... samples, so 896 is the fourth batch on;
#: 0: from the first sample). Median samples per plan on the seven MotionBenchMaker sets: cage
#: 3128, the others 86-468. Measured (100 problems each, states checked per plan with its
#: shortening, median and mean; the median shortened path, rad), uniform against a share of 0.4
#: after 896 samples: cage 2081 and 2583 against 1546 and 1979 (6.908 against 5.382 rad; its
#: median planning time in the plan's statistics 6.4-6.8 against 4.0-4.2 ms), the others the
#: same within 1-4 % (box 720 against 726, table_under_pick 552 against 556, table_pick 400
#: against 401, bookshelf_small 565 against 542, bookshelf_tall 508 against 503,
#: bookshelf_thin 531 against 534), every median path as short or shorter. After 384 samples
#: table_under_pick checked 634 (15 % more), after 1408 cage 1685; from the first sample cage
#: 1310 but table_under_pick 642; a share of 0.6 after 896, cage 1444.
#:
#: It was 896 while the sets that plan in under 2 ms were slower: from the first sample
#: table_under_pick's median planning time had gone from 1.41-1.55 to 1.86-2.09 ms and the
#: bookshelves' from 1.3 to 1.7-1.8. Measured again after the kernels' speed-ups (issue 20;
#: ``tamp bench mbm --data`` on VAMP's seven sets, 100 problems each, planning median / total
#: median ms and the median shortened path in rad, after 896 against from the first sample,
#: one after the other at seed 0): cage 3.32 / 5.84 / 5.382 against 2.67 / 4.81 / 5.160, box
#: 1.40 / 2.87 / 4.426 against 1.31 / 2.66 / 3.995, bookshelf_small 1.19 / 2.37 / 4.605 against
#: 1.12 / 2.31 / 4.555, bookshelf_tall 1.19 / 2.55 / 4.648 against 1.11 / 2.36 / 4.564,
#: bookshelf_thin 1.42 / 3.04 / 4.454 against 1.31 / 2.88 / 4.420, table_pick 0.98 / 2.01 /
#: 4.487 against 0.99 / 2.04 / 4.395, table_under_pick 1.27 / 2.46 / 6.385 against 1.52 / 2.82
#: / 5.621; with the planner's seeds offset by 1000 (``--seed 1000``, four sets, the two runs
#: side by side): cage 3.60 / 6.04 against 2.94 / 5.09, box 1.45 / 2.83 against 1.32 / 2.60,
#: table_pick 0.99 / 2.02 against 1.03 / 2.05, table_under_pick 1.28 / 2.56 against 1.58 / 2.74.
#: Cage alone, alternated: 2.72 / 4.92 and 2.84 / 5.09 against 3.35 / 5.96 and 3.51 / 6.36.
#: So from the first sample: every median path shorter, cage's total at the edge of 5 ms
#: (4.8-5.3 ms at this host's normal speed, against 5.8-6.4), and
#: table_under_pick's planning 0.25-0.3 ms slower but well under 2 (shares of 0.25 and 0.55
#: from the first sample did no better there: 1.48 and 1.61 ms, and cage 3.10 and 3.19).
LINE_AFTER = 0
#: the noise around the line, as a fraction of the space's extent (0.5 rad for the Panda);
#: at a share of 0.3 (measured with the line's samples drawn through a wrapped generator), 0.3
#: and 1.0 rad checked 1348 and 1494 states on cage against 1378 at 0.5 rad
LINE_SIGMA_FRACTION = 0.0373

_TRAPPED, _ADVANCED, _REACHED = 0, 1, 2
_NEED_SAMPLES, _SOLVED, _FULL, _DIRECT = 0, 1, 2, 3
_METRIC_KIND = {"l2": 0, "weighted_l2": 0, "l1": 1}

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}

#: set once the planner is compiled in this process (see :func:`solve`)
_COMPILED: list[bool] = []


@nb.njit(**_JIT)
def _nearest(X, n, x, weights, l1):
    """Index of the node of ``X[:n]`` nearest to ``x`` (brute force; the first of equals). A
    node's sum stops once it reaches the best so far: its terms are never negative, so it
    could not win (the same node as the whole sums, with half the work on large trees)."""
    best = math.inf
    k_best = 0
    dim = x.shape[0]
    for k in range(n):
        s = 0.0
        if l1:
            for i in range(dim):
                s += abs(X[k, i] - x[i]) * weights[i]
                if s >= best:
                    break
        else:
            for i in range(dim):
                d = (X[k, i] - x[i]) * weights[i]
                s += d * d
                if s >= best:
                    break
        if s < best:
            best = s
            k_best = k
    return k_best


@nb.njit(**_JIT)
def _run(
    samples, k0, X, parent, proven, radius, n, step, domain, weights, l1, base, indices, levers,
    resolution, continuous, F, I, GF, GI, margin, counters, meet, goal_order, line_margin,
):  # fmt: skip
    """Run iterations on ``samples[k0:]`` (group vectors); returns ``(code, k)``: _SOLVED with
    the meeting nodes in ``meet`` (a start-tree node and a goal-tree node at the same state),
    _DIRECT when the straight line from the start to goal ``meet[1]`` is free, _FULL when a
    tree may not have room for one more iteration (grow it and call again from sample ``k``),
    _NEED_SAMPLES when every sample is used.

    Trees: ``X[t, :n[t]]`` nodes, ``parent[t]`` (-1 for a root), ``proven[t]`` whether the edge
    to the parent was proven free continuously, ``radius[t]`` the node's dynamic domain (a
    sample farther than that from its nearest node is passed over; inf until an extension from
    the node fails, then ``domain``, and a factor ``1 +- _DOMAIN_RATE`` after each extension that
    passes or fails, not below ``_DOMAIN_MIN`` of it; ``domain`` 0 turns this off); tree 0
    grows from the start, tree 1 from the goals. The smaller tree extends (the start's on a
    tie). ``counters``: unused, motion checks and states checked so far,
    the slack (the most nodes one iteration can add to a tree), and 1 to try the straight
    lines first (then reset): to the goals (tree 1's roots) in ``goal_order``, checked
    continuously with the distance ``line_margin`` (m) to spare, so that a line that passes is
    certified. (Here rather than in Python: the line and the trees share one compiled call.)"""
    model = kernels.unpack_model(F, I)
    exact = kernels.unpack_exact(GF, GI)
    work = kernels.make_scratch(model)
    clock = np.zeros(1, dtype=np.int64)
    found, queue, ivals, ctrl, tcur, undecided, out, rates = kernels.motion_work(model, 256, 4096)
    qa = base.copy()
    qb = base.copy()
    dim = X.shape[2]
    cap = X.shape[1]
    slack = counters[3]
    x_new = np.empty(dim)
    target = np.empty(dim)
    # The two motion checks below (the straight lines, the trees' edges) each grow the grid
    # scratch in place: written twice on purpose, since a shared helper (returning the scratch,
    # inlined or not) made planning 5-8 % slower in a same-time comparison.
    if counters[4] == 1:
        counters[4] = 0
        for r in range(goal_order.shape[0]):
            g = goal_order[r]
            for i in range(dim):
                qa[indices[i]] = X[0, 0, i]
                qb[indices[i]] = X[1, g, i]
            while True:
                code, _, steps = kernels.motion_compiled(
                    qa, qb, levers, resolution, True, model, exact, line_margin, found, queue,
                    ivals, ctrl, tcur, undecided, out, rates, work, clock, False, -1.0,
                )  # fmt: skip
                if code != kernels.MOTION_SCRATCH_SHORT:
                    break
                found = np.empty(2 * (steps + 1), dtype=np.bool_)
                queue = np.empty((4 * steps + 4, 2), dtype=np.int64)
            counters[1] += 1
            counters[2] += ctrl[kernels.CTRL_CHECKED]
            if code == kernels.MOTION_FREE:
                meet[0] = 0
                meet[1] = g
                return _DIRECT, k0
    for k in range(k0, samples.shape[0]):
        if n[0] + slack > cap or n[1] + slack > cap:
            return _FULL, k
        cur = 0 if n[0] <= n[1] else 1
        for i in range(dim):
            target[i] = samples[k, i]
        g = _TRAPPED
        added = -1
        # extend tree `cur` towards the sample, then connect the other tree to the new node
        for phase in range(2):
            t = cur if phase == 0 else 1 - cur
            while True:
                near = _nearest(X[t], n[t], target, weights, l1)
                d = metric_kernels.distance(X[t, near], target, weights, l1)
                if phase == 0 and d > radius[t, near]:
                    g = _TRAPPED  # outside the nearest node's domain: the next sample
                    break
                reach = d <= step
                # (reaching, exactly the target: the trees then meet at one state, bit for bit)
                for i in range(dim):
                    x_new[i] = target[i]
                    if not reach:
                        x_new[i] = X[t, near, i] + step / d * (target[i] - X[t, near, i])
                for i in range(dim):
                    qa[indices[i]] = X[t, near, i]
                    qb[indices[i]] = x_new[i]
                # The new end alone first: a colliding end is the motion's verdict, without the
                # motion's set-up (its travel bounds); most motions that fail, fail there (on
                # the seven MotionBenchMaker sets: the same paths, 5-10 % less planning time,
                # most on cage). A free end is not evaluated again by the (discrete) motion
                # check (``end_free``: 8 % fewer states on cage, the same paths)
                clock[0] += 1
                status, _ = kernels.evaluate_state(
                    qb, model, exact, True, margin, rates, False, undecided, work, clock[0], 0.0,
                    qb, qb,
                )  # fmt: skip
                counters[2] += 1
                if status != kernels.FREE:
                    code = kernels.MOTION_COLLIDING
                    counters[1] += 1
                else:
                    while True:
                        code, _, steps = kernels.motion_compiled(
                            qa, qb, levers, resolution, continuous, model, exact, margin, found,
                            queue, ivals, ctrl, tcur, undecided, out, rates, work, clock, True,
                            1.0,
                        )  # fmt: skip
                        if code != kernels.MOTION_SCRATCH_SHORT:
                            break
                        found = np.empty(2 * (steps + 1), dtype=np.bool_)
                        queue = np.empty((4 * steps + 4, 2), dtype=np.int64)
                    counters[1] += 1
                    counters[2] += ctrl[kernels.CTRL_CHECKED]
                if phase == 0 and domain > 0.0:
                    r = radius[t, near]
                    if code != kernels.MOTION_FREE:
                        radius[t, near] = (
                            domain
                            if r == math.inf
                            else max(r * (1.0 - _DOMAIN_RATE), domain * _DOMAIN_MIN)
                        )
                    elif r < math.inf:
                        radius[t, near] = r * (1.0 + _DOMAIN_RATE)
                if code != kernels.MOTION_FREE:
                    g = _TRAPPED
                    break
                m = n[t]
                if m >= cap:  # (only with goals outside the bounds: the slack covers the rest)
                    return _FULL, k + 1  # this iteration ends here; the trees stay sound
                for i in range(dim):
                    X[t, m, i] = x_new[i]
                parent[t, m] = near
                proven[t, m] = ctrl[kernels.CTRL_PROVEN] == 1
                radius[t, m] = math.inf
                n[t] = m + 1
                added = m
                g = _REACHED if reach else _ADVANCED
                if phase == 0 or g != _ADVANCED:
                    break  # the extension takes one step; the connection goes on while it can
            if phase == 0:
                if g == _TRAPPED:
                    break
                for i in range(dim):
                    target[i] = X[t, added, i]
                first = added
            elif g == _REACHED:
                meet[cur] = first
                meet[1 - cur] = added
                return _SOLVED, k + 1
    return _NEED_SAMPLES, samples.shape[0]


@nb.njit(**_JIT)
def _place_samples(U, lower, span, upper, near, goal, along, noise, x_start, ends, sigma):
    """The batch of samples (group vectors) from the generator's draws: row k is
    ``lower + span * U[k]`` (uniform in the bounds), or, for the r-th row with ``near[k]``, a
    point of the line from ``x_start`` to ``ends[goal[r]]`` at fraction ``along[r]`` plus
    ``sigma * noise[r]``, clipped to the bounds. The same operations in the same order as
    NumPy's vectorised expressions, so the same values bit for bit, in one call: the NumPy
    version took 90-150 us a batch of 512 with the line's share, 24 us without."""
    n, dim = U.shape
    out = np.empty((n, dim))
    r = 0
    for k in range(n):
        if near.shape[0] > 0 and near[k]:
            g = goal[r]  # (a row near a line has its goal, fraction and noise: r < len(goal))
            for i in range(dim):
                p = x_start[i] + along[r] * (ends[g, i] - x_start[i]) + sigma[i] * noise[r, i]
                # (np.clip: the lower bound, then the upper)
                p = lower[i] if p < lower[i] else p
                out[k, i] = upper[i] if p > upper[i] else p
            r += 1
        else:
            for i in range(dim):
                out[k, i] = lower[i] + span[i] * U[k, i]
    return out


def available(space: GroupSpace) -> bool:
    """Whether the compiled planner can check ``space``'s motions: the checker's sphere filter
    is on and its collision world's compiled exact geometry covers every pair (else OMPL's
    RRT-Connect runs)."""
    return bool(space.checker.use_filter and space.world.exact_everywhere)


@nb.njit(**_JIT)
def _path_between(X, parent, proven, meet):
    """The path (rows of ``X``) from the start tree's root to node ``meet[0]``, then from the
    goal tree's node ``meet[1]`` to its root, and its edges' ``proven`` flags. The meeting
    nodes are the same state: the path keeps one, and the goal tree's edge from it (plan()
    tells which goal the path ends at); edge k of the path is a head node's edge to its parent
    (``proven[0]`` of the node after it) or a tail node's (``proven[1]`` of the node itself).
    (Compiled: the lists, fancy indexing and concatenations took 36 us of a plan.)"""
    n_head = 0
    node = meet[0]
    while node >= 0:
        n_head += 1
        node = parent[0, node]
    n_tail = 0
    node = meet[1]
    while node >= 0:
        n_tail += 1
        node = parent[1, node]
    m = n_head + n_tail - 1
    dim = X.shape[2]
    path = np.empty((m, dim))
    flags = np.empty(m - 1, dtype=np.bool_)
    node = meet[0]
    k = n_head - 1
    while node >= 0:  # the head, from the meeting node back to the start
        for i in range(dim):
            path[k, i] = X[0, node, i]
        if k > 0:
            flags[k - 1] = proven[0, node]
        node = parent[0, node]
        k -= 1
    node = meet[1]
    k = n_head - 1
    while node >= 0:  # the tail, from the meeting node (again: the same state) to a goal
        if k > n_head - 1:
            for i in range(dim):
                path[k, i] = X[1, node, i]
        if parent[1, node] >= 0:
            flags[k] = proven[1, node]
        node = parent[1, node]
        k += 1
    return path, flags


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
    direct: bool = False,
) -> BackendResult:
    """Plan from ``x_start`` to any of ``x_goals`` (group vectors, all valid) within
    ``time_limit`` seconds, with samples from ``rng``. ``options``: ``range`` (the longest
    extension, in the space's metric; default 8 % of the space's extent) and
    ``dynamic_domain`` (the radius, in the space's metric, of the domain a node gets when an
    extension from it fails; default 22 % of the space's extent; 0 turns the domains off, so
    every sample is taken) and ``line_share`` (the share of the samples drawn around the
    straight lines from the start to the goals, default :data:`LINE_SHARE`; 0 draws them all
    uniformly) and ``line_after`` (how many samples are drawn uniformly before that share
    starts, default :data:`LINE_AFTER`; 0 from the first). ``mode`` does not matter
    (RRT-Connect stops at its first path).
    ``direct=True`` first tries the straight lines to the goals, nearest first, checked
    continuously (a line that passes is the path, certified). The result's ``proven`` flags
    say which edges a check proved free continuously."""
    if not available(space):
        from tamp.motion import ompl_adapter

        if direct:
            line = straight_line(space, x_start, x_goals)
            if line is not None:
                return line
        log.debug("no compiled exact geometry for every pair: OMPL's RRT-Connect plans instead")
        # (the domains and the line's samples are this planner's own: OMPL's has neither)
        ours = ("dynamic_domain", "line_share", "line_after")
        theirs = {k: v for k, v in options.items() if k not in ours}
        return ompl_adapter.solve(
            space, x_start, x_goals, name="ompl_rrt_connect", time_limit=time_limit, seed=seed,
            rng=rng, options=theirs, mode=mode,
        )  # fmt: skip
    metric = space.metric
    extent = space.extent
    step = options.get("range", RANGE_FRACTION * extent)
    if not positive_number(step):
        raise InputError(f"planner {name!r} option range must be a finite number > 0, got {step!r}")
    share = options.get("line_share", LINE_SHARE)
    if not (isinstance(share, int | float) and not isinstance(share, bool) and 0 <= share <= 1):
        raise InputError(
            f"planner {name!r} option line_share must be a number in [0, 1], got {share!r}"
        )
    share = float(share)
    line_after = options.get("line_after", LINE_AFTER)
    if line_after != 0 and not positive_number(line_after):
        raise InputError(
            f"planner {name!r} option line_after must be a number of samples >= 0, "
            f"got {line_after!r}"
        )
    step = float(step)
    domain = options.get("dynamic_domain", DOMAIN_FRACTION * extent)
    if domain != 0 and not positive_number(domain):
        raise InputError(
            f"planner {name!r} option dynamic_domain must be a finite number >= 0, got {domain!r}"
        )
    domain = float(domain)
    checker = space.checker
    world = space.world
    dim = space.dim
    base = np.ascontiguousarray(space.base, dtype=float)
    indices = np.ascontiguousarray(space.indices, dtype=np.int64)
    # the lever arms for every joint value the planner can reach (prismatic joints widened)
    levers = space.levers
    margin = checker.motion_margin(space.continuous)
    # the most nodes one iteration adds to a tree: the extension, then a connection of at most
    # the space's extent in range-long steps
    slack = math.ceil(extent / step) + 4
    cap = max(256, len(x_goals) + 4 * slack)
    X = np.empty((2, cap, dim))
    parent = np.full((2, cap), -1, dtype=np.int64)
    proven = np.zeros((2, cap), dtype=np.bool_)
    radius = np.full((2, cap), math.inf)
    X[0, 0] = x_start
    for k, g in enumerate(x_goals):
        X[1, k] = g
    n = np.array([1, len(x_goals)], dtype=np.int64)
    counters = np.array([0, 0, 0, slack, 0], dtype=np.int64)
    meet = np.full(2, -1, dtype=np.int64)
    weights = np.ascontiguousarray(metric.weights, dtype=float)
    l1 = _METRIC_KIND[metric.kind] == 1
    lower = np.asarray(space.lower, dtype=float)
    upper = np.asarray(space.upper, dtype=float)
    span = upper - lower
    line_ends = np.empty((0, dim))
    sigma = np.zeros(dim)
    if share > 0.0:
        line_ends = np.array(x_goals)  # (np.stack: 5 us more)
        # (a coordinate the metric does not weigh takes noise across its whole span)
        sigma = np.where(
            weights > 0, LINE_SIGMA_FRACTION * extent / np.maximum(weights, 1e-12), span
        )

    goal_order = nearest_first(metric, x_start, x_goals)
    line_margin = checker.motion_margin(True)

    def run(samples: np.ndarray, k: int) -> tuple[int, int]:
        return _run(
            samples, k, X, parent, proven, radius, n, step, domain, weights, l1, base, indices,
            levers, float(space.resolution), bool(space.continuous), world.filter_floats,
            world.filter_ints, world.exact_floats, world.exact_ints, margin, counters, meet,
            goal_order, line_margin,
        )  # fmt: skip

    no_rows = np.empty(0)
    no_flags = np.empty(0, dtype=np.bool_)
    no_goals = np.empty(0, dtype=np.int64)
    no_noise = np.empty((0, dim))
    if not _COMPILED:
        # the first call compiles the planner (tens of seconds on a fresh machine): not out of
        # the time budget (with no samples and no line to try it returns at once)
        run(np.empty((0, dim)), 0)
        _place_samples(
            no_noise, lower, span, upper, no_flags, no_goals, no_rows, no_noise, x_start,
            line_ends, sigma,
        )  # fmt: skip
        _path_between(X, parent, proven, np.zeros(2, dtype=np.int64))  # (the roots: one state)
        _COMPILED.append(True)
    counters[4] = int(direct)
    deadline = time.perf_counter() + time_limit
    # (a sample outside the domains costs no check, so a plan draws more of them than it
    # checks: batches start at 128, where 32 took three or four calls for a median plan; the
    # generator's stream is the same whatever the batches, so is the path)
    batch = 128
    drawn = 0  # samples drawn so far
    solved = False
    while not solved:
        # the generator's draws in a fixed order (the stream, so the path, depends on the seed
        # alone), placed by one compiled call (rng.uniform was 8x slower than rng.random)
        uniform = rng.random((batch, dim))
        near_line, goal, along, noise = no_flags, no_goals, no_rows, no_noise
        if share > 0.0 and drawn >= line_after:
            near_line = rng.random(batch) < share
            m = int(np.count_nonzero(near_line))
            if m:
                # (with one goal every row's is 0: Generator.integers draws nothing for a
                # range of one, so the stream is the same, and it cost 16 us a batch)
                goal = (
                    rng.integers(len(line_ends), size=m)
                    if len(line_ends) > 1
                    else np.zeros(m, dtype=np.int64)
                )
                along = rng.random(m)
                noise = rng.standard_normal((m, dim))
        samples = _place_samples(
            uniform, lower, span, upper, near_line, goal, along, noise, x_start, line_ends, sigma
        )
        drawn += batch
        k = 0
        while k < batch:
            code, k = run(samples, k)
            if code in (_SOLVED, _DIRECT):
                solved = True
                break
            if code == _FULL:
                X, parent, proven, radius = _grown(X, parent, proven, radius)
        if solved or time.perf_counter() > deadline:
            break
        batch = min(2 * batch, 512)
    checker.stats.motion_checks += int(counters[1])
    checker.stats.state_checks += int(counters[2])
    tree_size = int(n[0]) + int(n[1])
    if not solved:
        return BackendResult(
            MotionStatus.TIMEOUT,
            None,
            tree_size,
            f"{name} found no path in {time_limit:g} s ({tree_size} states)",
        )
    if code == _DIRECT:  # the straight line, checked continuously
        goal = x_goals[int(meet[1])]
        return BackendResult(
            MotionStatus.SUCCESS, np.stack([x_start, goal]), 2, proven=np.ones(1, dtype=np.bool_)
        )
    path, flags = _path_between(X, parent, proven, meet)
    return BackendResult(MotionStatus.SUCCESS, path, tree_size, proven=flags)


def _grown(X: np.ndarray, parent: np.ndarray, proven: np.ndarray, radius: np.ndarray):
    """The trees' arrays with twice the capacity."""
    cap = X.shape[1]
    X2 = np.empty((2, 2 * cap, X.shape[2]))
    X2[:, :cap] = X
    parent2 = np.full((2, 2 * cap), -1, dtype=np.int64)
    parent2[:, :cap] = parent
    proven2 = np.zeros((2, 2 * cap), dtype=np.bool_)
    proven2[:, :cap] = proven
    radius2 = np.full((2, 2 * cap), math.inf)
    radius2[:, :cap] = radius
    return X2, parent2, proven2, radius2


# compiled code above calls other modules' (numba's cache would keep an old copy of it)
jit_cache.refresh(__name__, (kernels, kernels.fk, kernels.gk, metric_kernels))
