"""Path shortcutting compiled together with the collision kernels: the fast planner's
simplifier.

What it does to a path (group vectors; every check a continuous motion check, so every edge it
makes is proven free at every point, with the checker's contact tolerance to spare):

1. **Vertex reduction** (greedy): from the start, jump to the farthest later vertex that a free
   straight motion reaches; repeat from there.
2. **Shortcuts between points of the path, largest gain first** (after Geraerts and Overmars,
   "Creating high-quality paths for motion planning", IJRR 2007, and Hauser and Ng-Thow-Hing,
   ICRA 2010, who connect random points rather than vertices): each of ``rounds`` rounds draws
   ``candidates`` pairs of points, the first uniformly by arc length and the second within the
   round's span of it, ranks them by what the straight motion between them would save, and
   checks at most ``tries`` of them in that order; the first that is free replaces the stretch
   between its points. The span is the whole path in the first round and shrinks geometrically
   to ``span`` of it in the last: long shortcuts first, then the corners that are left.
3. A continuous check of the edges kept from the input that no check had proven so (the
   planner's edges are checked at the grid's resolution).

Every change replaces a stretch of the path by a straight motion between two of its points, so
by the triangle inequality the path never gets longer, in the problem's metric. The random
points come from the problem's seeded generator, drawn before the compiled call, so a seed gives
the same path.

Why this shape. The time goes to the states the continuous checks evaluate, so the designs were
compared by counting them, on the compiled RRT-Connect's paths of the three MotionBenchMaker
sets with three seeds per problem (900 paths). With uniformly random pairs, a shortcut proven
free took 53 states and one that collides 4, and most proofs were of shortcuts a later one
replaced; ranking the candidates by gain makes each proof count, but over the whole path the
top-ranked candidates mostly collide (20 rounds: 3 accepted, 100 rejected); the shrinking span
keeps the later rounds to corners, where shortcuts mostly pass. A colliding shortcut usually
collides in its middle, so the midpoint is classified first, alone (9 to 27 % fewer states in
rejected shortcuts). A last vertex reduction took a fifth of the states for 0.3 % of the length
and was dropped. Smoothing does not pay here: one pass of Chaikin's corner cuts (the B-spline
smoothing of :func:`tamp.motion.smoothing.smooth_bspline` and OMPL's ``smoothBSpline``), checked
continuously after the shortcuts, saved 0.7 % of the median length on box for 15 % more states,
where three more rounds of shortcuts (15 against 12) saved 2 % for 13 %; corner cutting by
bisection did no better than the shortcuts either (the cuts multiply the vertices, and each is
a proof). The defaults came from the same counts: 12 rounds of 32 candidates checked 15 % fewer
states than 15 of 24 on box for 0.4 % more length.

Why compiled: through Python, OMPL's simplifier pays a callback per motion into the kernel, and
here the whole simplification is one call on the same compiled motion checks as
:mod:`tamp.motion.rrt_connect`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from tamp.core import jit_cache
from tamp.core.collision import kernels
from tamp.errors import InputError
from tamp.motion import metric_kernels
from tamp.motion.group_space import GroupSpace, edge_key

__all__ = ["SHORTCUT_DEFAULTS", "ShortcutResult", "available", "shortcut_path"]

log = logging.getLogger(__name__)

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}

#: The defaults of :func:`shortcut_path`: ``rounds`` of shortcuts, ``candidates`` pairs drawn
#: per round, at most ``tries`` of them checked per round, ``min_gain``, the least a shortcut
#: must save (in the problem's metric, rad for a revolute arm), and ``span``, the longest
#: stretch a candidate of the last round spans, as a fraction of the path's length (the first
#: round's span the whole path, and the span shrinks geometrically between them).
SHORTCUT_DEFAULTS = {"rounds": 12, "candidates": 32, "tries": 4, "min_gain": 0.01, "span": 0.2}

# counters: motion checks, states checked, shortcuts accepted, edges left unproven
_N_COUNTERS = 4


@nb.njit(**_JIT)
def _free(
    xa, xb, qa, qb, indices, levers, resolution, model, exact, margin, found, queue, ivals,
    ctrl, tcur, undecided, out, rates, work, clock, counters,
):  # fmt: skip
    """Whether the motion from group vector ``xa`` to ``xb`` is free continuously (the other
    joints at their values in ``qa`` and ``qb``). A proof that needs more grid states than the
    scratch holds counts as a collision (the caller sizes it for the path's extent).

    The midpoint is classified first, alone: a colliding one (or one within the margin) ends
    the check at one state, where the motion check would first spend one on the end, a point of
    the path that is free anyway."""
    for i in range(xa.shape[0]):
        qa[indices[i]] = 0.5 * (xa[i] + xb[i])
    clock[0] += 1  # (stamps the fine-sphere centres this state computes in ``work``)
    status, _ = kernels.evaluate_state(
        qa, model, exact, True, margin, rates, False, undecided, work, clock[0],
        0.0, qa, qa,
    )  # fmt: skip
    counters[1] += 1
    if status != kernels.FREE:
        counters[0] += 1
        return False
    for i in range(xa.shape[0]):
        qa[indices[i]] = xa[i]
        qb[indices[i]] = xb[i]
    code, _, _ = kernels.motion_compiled(
        qa, qb, levers, resolution, True, model, exact, margin, found, queue, ivals, ctrl, tcur,
        undecided, out, rates, work, clock, False, 0.5,
    )  # fmt: skip
    counters[0] += 1
    counters[1] += ctrl[kernels.CTRL_CHECKED]
    return code == kernels.MOTION_FREE


@nb.njit(**_JIT)
def _segment_at(cum, n, s):
    """Index k of the segment ``[cum[k], cum[k + 1]]`` that arc length ``s`` falls in."""
    lo, hi = 0, n - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if cum[mid] <= s:
            lo = mid
        else:
            hi = mid - 1
    return lo


@nb.njit(**_JIT)
def _point(P, cum, k, s, x):
    """The point at arc length ``s`` on segment ``k`` of ``P`` into ``x``."""
    seg = cum[k + 1] - cum[k]
    f = (s - cum[k]) / seg if seg > 0.0 else 0.0
    f = min(max(f, 0.0), 1.0)
    for i in range(x.shape[0]):
        x[i] = P[k, i] + f * (P[k + 1, i] - P[k, i])


@nb.njit(**_JIT)
def _shorten(
    X, proven_in, U, base, indices, levers, resolution, weights, l1, F, I, GF, GI, margin,
    tries, min_gain, span, steps_max, P, flags, counters,
):  # fmt: skip
    """Shorten path ``X`` (n, dim) into ``P`` (its rows ``[:m]``; returns m and the result's
    length in the metric) with ``flags[k]`` saying edge k of the result is proven free
    continuously. ``proven_in`` (n - 1,) says which
    input edges are proven already; ``U`` (rounds, candidates, 2) holds the uniform draws in
    [0, 1) of the shortcut candidates: the first point at ``U[r, c, 0]`` of the path's length,
    the second ``2 U[r, c, 1] - 1`` times the round's span from it. See the module
    docstring."""
    model = kernels.unpack_model(F, I)
    exact = kernels.unpack_exact(GF, GI)
    work = kernels.make_scratch(model)
    clock = np.zeros(1, dtype=np.int64)
    found, queue, ivals, ctrl, tcur, undecided, out, rates = kernels.motion_work(
        model, steps_max + 2, 4 * steps_max + 4096
    )
    qa = base.copy()
    qb = base.copy()
    n, dim = X.shape
    cap = P.shape[0]
    for k in range(n):
        for i in range(dim):
            P[k, i] = X[k, i]
        if k < n - 1:
            flags[k] = proven_in[k]
    tmp = np.empty((cap, dim))
    tmp_flags = np.zeros(cap, dtype=np.bool_)
    cum = np.empty(cap)
    a = np.empty(dim)
    b = np.empty(dim)
    n_cand = U.shape[1]
    gains = np.empty(n_cand)
    s_lo = np.empty(n_cand)
    s_hi = np.empty(n_cand)
    # 1. vertex reduction: from each kept vertex, the farthest later vertex a free motion
    # reaches (an edge kept from the input keeps its flag)
    m2 = 1
    for i in range(dim):
        tmp[0, i] = P[0, i]
    i0 = 0
    while i0 < n - 1:
        j = n - 1
        ok = False
        while j > i0 + 1:
            if _free(
                P[i0], P[j], qa, qb, indices, levers, resolution, model, exact, margin, found,
                queue, ivals, ctrl, tcur, undecided, out, rates, work, clock, counters,
            ):  # fmt: skip
                ok = True
                break
            j -= 1
        for i in range(dim):
            tmp[m2, i] = P[j, i]
        tmp_flags[m2 - 1] = True if ok else flags[i0]
        m2 += 1
        i0 = j
    n = m2
    for k in range(n):
        for i in range(dim):
            P[k, i] = tmp[k, i]
        flags[k] = tmp_flags[k]
    # 2. shortcuts between points of the path, largest gain first
    for r in range(U.shape[0]):
        if n < 3:
            break
        # the candidates of this round and what each would save
        cum[0] = 0.0
        for k in range(n - 1):
            cum[k + 1] = cum[k] + metric_kernels.distance(P[k], P[k + 1], weights, l1)
        total = cum[n - 1]
        # the round's span: the whole path first, ``span`` of it in the last round
        width = total * span ** (r / max(U.shape[0] - 1, 1))
        m = 0
        for c in range(n_cand):
            s1 = U[r, c, 0] * total
            s2 = s1 + (2.0 * U[r, c, 1] - 1.0) * width
            if s1 > s2:
                s1, s2 = s2, s1
            s1 = max(s1, 0.0)
            s2 = min(s2, total)
            k1 = _segment_at(cum, n, s1)
            k2 = _segment_at(cum, n, s2)
            if k1 == k2:
                continue  # on one segment: nothing to save
            _point(P, cum, k1, s1, a)
            _point(P, cum, k2, s2, b)
            gain = (s2 - s1) - metric_kernels.distance(a, b, weights, l1)
            if gain <= min_gain:
                continue
            # insertion into the ranking, largest gain first
            j = m
            while j > 0 and gains[j - 1] < gain:
                gains[j] = gains[j - 1]
                s_lo[j] = s_lo[j - 1]
                s_hi[j] = s_hi[j - 1]
                j -= 1
            gains[j] = gain
            s_lo[j] = s1
            s_hi[j] = s2
            m += 1
        if n + 2 > cap:
            break
        for j in range(min(m, tries)):
            k1 = _segment_at(cum, n, s_lo[j])
            k2 = _segment_at(cum, n, s_hi[j])
            _point(P, cum, k1, s_lo[j], a)
            _point(P, cum, k2, s_hi[j], b)
            if not _free(
                a, b, qa, qb, indices, levers, resolution, model, exact, margin, found, queue,
                ivals, ctrl, tcur, undecided, out, rates, work, clock, counters,
            ):  # fmt: skip
                continue
            # P[:k1 + 1], a, b, P[k2 + 1:]; the pieces of cut edges keep their flags (a
            # stretch of a motion proven free is free)
            m2 = k1 + 1
            for k in range(m2):
                for i in range(dim):
                    tmp[k, i] = P[k, i]
                tmp_flags[k] = flags[k]
            if metric_kernels.distance(a, P[k1], weights, l1) > 1e-12:
                for i in range(dim):
                    tmp[m2, i] = a[i]
                m2 += 1
            tmp_flags[m2 - 1] = True  # the shortcut
            if metric_kernels.distance(b, P[k2 + 1], weights, l1) > 1e-12:
                for i in range(dim):
                    tmp[m2, i] = b[i]
                tmp_flags[m2] = flags[k2]
                m2 += 1
            for k in range(k2 + 1, n):
                for i in range(dim):
                    tmp[m2, i] = P[k, i]
                if k < n - 1:
                    tmp_flags[m2] = flags[k]
                m2 += 1
            n = m2
            for k in range(n):
                for i in range(dim):
                    P[k, i] = tmp[k, i]
                flags[k] = tmp_flags[k]
            counters[2] += 1
            break
    # 3. certification: the edges kept from the input that no check proved continuously
    for k in range(n - 1):
        if not flags[k]:
            flags[k] = _free(
                P[k], P[k + 1], qa, qb, indices, levers, resolution, model, exact, margin,
                found, queue, ivals, ctrl, tcur, undecided, out, rates, work, clock, counters,
            )  # fmt: skip
            if not flags[k]:
                counters[3] += 1
    length = 0.0
    for k in range(n - 1):
        length += metric_kernels.distance(P[k], P[k + 1], weights, l1)
    return n, length


@dataclass(frozen=True)
class ShortcutResult:
    """What :func:`shortcut_path` did: the ``path`` (group vectors, the input's ends exactly),
    ``proven`` (one flag per edge: free continuously), ``certified`` (every edge proven),
    ``motion_checks`` and ``state_checks`` made, shortcuts ``accepted``, and the path's
    ``length`` in the space's metric."""

    path: np.ndarray
    proven: np.ndarray
    certified: bool
    motion_checks: int
    state_checks: int
    accepted: int
    length: float


def available(space: GroupSpace) -> bool:
    """Whether the compiled shortcutter can check ``space``'s motions: the checker's sphere
    filter is on and its compiled exact geometry covers every pair (as for the compiled
    RRT-Connect)."""
    return bool(space.checker.use_filter and space.world.exact_everywhere)


def _edge_flags(space: GroupSpace, path: np.ndarray) -> np.ndarray:
    """Which edges of ``path`` (group vectors) a check has proven free continuously."""
    if not space.proven:
        return np.zeros(max(len(path) - 1, 0), dtype=np.bool_)
    full = np.empty((len(path), len(space.base)))
    full[:] = space.base
    full[:, space.indices] = path
    return np.array(
        [edge_key(full[k], full[k + 1]) in space.proven for k in range(len(path) - 1)],
        dtype=np.bool_,
    )


def shortcut_path(
    space: GroupSpace,
    path: np.ndarray,
    rng: np.random.Generator,
    *,
    rounds: int = SHORTCUT_DEFAULTS["rounds"],
    candidates: int = SHORTCUT_DEFAULTS["candidates"],
    tries: int = SHORTCUT_DEFAULTS["tries"],
    min_gain: float = SHORTCUT_DEFAULTS["min_gain"],
    span: float = SHORTCUT_DEFAULTS["span"],
    proven: np.ndarray | None = None,
) -> ShortcutResult:
    """Shorten ``path`` (M, dim) of group vectors in ``space`` (see the module docstring);
    ``rng`` draws the candidates; ``proven`` (M - 1,) says which input edges a check proved
    free continuously (default: those recorded in ``space.proven``). The result keeps the
    input's ends exactly and is never longer in the space's metric; every edge it proves free
    continuously is recorded in ``space.proven``, and the checker's counters are updated.
    Needs :func:`available`."""
    if not available(space):
        raise InputError(
            "the compiled shortcutter needs the checker's sphere filter and compiled exact "
            "geometry (use_filter=True, use_gjk=True)"
        )
    X = np.ascontiguousarray(path, dtype=float)
    if X.ndim != 2 or X.shape[1] != space.dim or len(X) < 1 or not np.isfinite(X).all():
        raise InputError(f"path: expected finite (M, {space.dim}) group vectors, got {X.shape}")
    for name, value in (("rounds", rounds), ("candidates", candidates), ("tries", tries)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
            raise InputError(f"{name} must be an integer >= 0, got {value!r}")
    if not (isinstance(min_gain, int | float) and math.isfinite(min_gain) and min_gain >= 0):
        raise InputError(f"min_gain must be a length >= 0, got {min_gain!r}")
    if not (isinstance(span, int | float) and 0.0 < span <= 1.0):
        raise InputError(f"span must be a fraction in (0, 1], got {span!r}")
    checker = space.checker
    world = space.world
    if len(X) < 2:
        return ShortcutResult(X.copy(), np.zeros(0, dtype=np.bool_), True, 0, 0, 0, 0.0)
    if proven is None:
        proven_in = _edge_flags(space, X)
    else:
        proven_in = np.ascontiguousarray(proven, dtype=np.bool_)
        if proven_in.shape != (len(X) - 1,):
            raise InputError(
                f"proven: expected one flag per edge ({len(X) - 1}), got shape {proven_in.shape}"
            )
    U = rng.random((rounds, candidates, 2))
    base = np.ascontiguousarray(space.base, dtype=float)
    indices = np.ascontiguousarray(space.indices, dtype=np.int64)
    levers = space.levers
    # the most grid states a motion between points of the path can need: every joint sweeping
    # the path's range with its largest lever arm (the kernel's travel bound is below this)
    sweep = X.max(axis=0) - X.min(axis=0)
    reach = float(sweep @ levers[:, indices].max(axis=0)) if len(levers) else 0.0
    steps_max = math.ceil(reach / space.resolution) + 2
    cap = len(X) + rounds + 2
    P = np.empty((cap, space.dim))
    flags = np.zeros(cap, dtype=np.bool_)
    counters = np.zeros(_N_COUNTERS, dtype=np.int64)
    weights = np.ascontiguousarray(space.metric.weights, dtype=float)
    m, length = _shorten(
        X, proven_in, U, base, indices, levers, float(space.resolution), weights,
        space.metric.kind == "l1", world.filter_floats, world.filter_ints, world.exact_floats,
        world.exact_ints, checker.motion_margin(True), int(tries), float(min_gain), float(span),
        steps_max, P, flags, counters,
    )  # fmt: skip
    out = P[:m].copy()
    out[0], out[-1] = X[0], X[-1]  # (they are; bit for bit)
    proven_out = flags[: m - 1].copy()
    checker.stats.motion_checks += int(counters[0])
    checker.stats.state_checks += int(counters[1])
    space.record_proven(out, proven_out)
    return ShortcutResult(
        out,
        proven_out,
        bool(proven_out.all()),
        int(counters[0]),
        int(counters[1]),
        int(counters[2]),
        float(length),
    )


# compiled code above calls other modules' (numba's cache would keep an old copy of it)
jit_cache.refresh(__name__, (kernels, kernels.fk, kernels.gk, metric_kernels))
