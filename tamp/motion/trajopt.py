"""Trajectory optimisation of a joint path: TrajOpt-style sequential convex programming.

:func:`optimize_path` shortens and smooths a collision-free path (M, nq) while keeping its ends
fixed, its joints within limits and every robot body at least ``margin`` metres from every
obstacle (and from the robot's other bodies), after Schulman et al., "Finding Locally Optimal,
Collision-Free Trajectories with Sequential Convex Optimization", RSS 2013 (and the IJRR 2014
paper "Motion planning with sequential convex optimization and convex collision checking"):

- the variables are the interior waypoints' joints of ``group`` (the other joints keep their
  values from the input path); the objective is the sum of squared joint steps (plus,
  optionally, squared second differences: a discrete acceleration);
- collision avoidance is the l1 penalty ``μ Σ max(0, r − d)`` over the signed distances ``d`` (coal,
  :mod:`tamp.core.collision.signed_distance`) of the pairs closer than ``r + check_distance`` at
  every free waypoint and at points inside every segment, each linearised with the pinocchio
  Jacobian of the robot's nearest point (``d ≈ d₀ + ∇d·Δq``); ``r`` is ``margin`` plus a small
  buffer, and never more than the start's and goal's own clearance (fixed ends that are closer than
  the margin cannot be moved away);
- each convex subproblem is a QP inside a box trust region, solved by casadi's ``conic``
  interface (DAQP, a dense dual active-set solver, by default, the fastest on these QPs; OSQP
  when DAQP gives up; HiGHS, qpOASES or IPOPT on request; pinocchio cannot be differentiated
  by casadi here, so the distances are linearised outside it, as TrajOpt does). Only the
  contacts that already violate the target get a slack variable; the others are hard
  constraints that the zero step satisfies, which keeps the QP feasible and well conditioned;
- a step is taken when the true merit improves by at least a quarter of what the model
  predicted; the trust region grows by 1.5 after a good step and shrinks by 10 after a bad one;
  when the trust region collapses or the model predicts no more improvement, the penalty ``μ``
  grows tenfold while the constraints are still violated.

Every result is checked: the optimised path must be collision-free (exact check, no robot point
moving more than ``resolution`` metres between checked states) and keep a clearance of at least
``min(margin, clearance of the input path)`` along every segment. Where a segment dips below it,
its worst point becomes a new constraint sample and the optimisation continues; if the checks
still fail, or the result is not better, the input path is returned with the reason.

Units: radians (and metres for prismatic joints) for joints, metres for distances, seconds.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, fields, replace

import numpy as np
import scipy.sparse as sp

from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.core.collision.signed_distance import Contacts, SignedDistanceModel, distance_model_for
from tamp.errors import InputError
from tamp.motion.costs import clearance, joint_path_length

__all__ = ["QP_SOLVERS", "TrajOptOptions", "TrajOptResult", "optimize_path"]

log = logging.getLogger(__name__)

#: How far beyond ``margin + margin_buffer`` clearances are measured and reported (m).
REPORT_DISTANCE = 0.01

#: casadi ``conic`` plugins that :func:`optimize_path` can use, fastest first on our QPs.
QP_SOLVERS = ("daqp", "osqp", "highs", "qpoases", "ipopt")


@dataclass(frozen=True)
class TrajOptOptions:
    """Options of :func:`optimize_path`.

    Distances in metres, joint quantities in radians.

    - ``margin``: the clearance to keep (d >= margin); ``margin_buffer``: the optimiser aims
      for ``margin + margin_buffer`` so that the points between constraint samples keep
      ``margin``; ``check_distance``: pairs closer than the target plus this are linearised.
    - ``length_weight``, ``acceleration_weight``: weights of the sum of squared joint steps and
      of squared second differences.
    - ``samples_per_segment``: constraint points inside each segment (besides the waypoints);
      ``contacts_per_sample``: how many of the nearest pairs count at each point;
      ``include_self``: whether robot-robot pairs count.
    - trust region (box, rad): ``trust_region`` initial, ``min_trust_region``,
      ``max_trust_region``, ``trust_shrink``, ``trust_expand``, ``improve_ratio``.
    - penalty (per metre of violation): ``penalty`` initial, ``penalty_increase``,
      ``max_penalty_increases``; ``constraint_tolerance`` (m) of violation that counts as met.
    - ``max_iterations``: QP solves in all; ``min_improvement``: the model improvement of the
      merit below which a penalty round ends (absolute) and ``min_improvement_ratio``
      (relative to the merit); ``time_limit`` (s) or None: no new QP starts after it (the
      final checks of the result come on top).
    - ``resolution`` (m): resolution of the final collision and clearance checks;
      ``max_refinements``: how often to add constraint samples where the check fails.
    - ``solver``: the casadi conic plugin (:data:`QP_SOLVERS`).
    """

    margin: float = 0.02
    margin_buffer: float = 0.004
    check_distance: float = 0.05
    length_weight: float = 1.0
    acceleration_weight: float = 0.0
    samples_per_segment: int = 1
    contacts_per_sample: int = 6
    include_self: bool = True
    trust_region: float = 0.2
    min_trust_region: float = 1e-4
    max_trust_region: float = 0.5
    trust_shrink: float = 0.1
    trust_expand: float = 1.5
    improve_ratio: float = 0.25
    penalty: float = 20.0
    penalty_increase: float = 10.0
    max_penalty_increases: int = 3
    constraint_tolerance: float = 1e-4
    max_iterations: int = 40
    min_improvement: float = 1e-5
    min_improvement_ratio: float = 1e-3
    time_limit: float | None = None
    resolution: float = DEFAULT_RESOLUTION
    max_refinements: int = 3
    solver: str = "daqp"

    def validated(self) -> TrajOptOptions:
        """These options, or InputError naming the first bad one."""
        positive = (
            "check_distance", "trust_region", "min_trust_region", "max_trust_region",
            "penalty", "resolution", "constraint_tolerance",
        )  # fmt: skip
        for name in positive:
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise InputError(f"trajopt option {name} must be positive, got {value!r}")
        non_negative = (
            "margin", "margin_buffer", "length_weight", "acceleration_weight",
            "min_improvement", "min_improvement_ratio",
        )  # fmt: skip
        for name in non_negative:
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
                raise InputError(f"trajopt option {name} must be >= 0, got {value!r}")
        if self.length_weight == 0 and self.acceleration_weight == 0:
            raise InputError("trajopt: length_weight and acceleration_weight are both zero")
        if not 0 < self.trust_shrink < 1:
            raise InputError(
                f"trajopt option trust_shrink must be in (0, 1), got {self.trust_shrink}"
            )
        if self.trust_expand < 1:
            raise InputError(f"trajopt option trust_expand must be >= 1, got {self.trust_expand}")
        if not 0 < self.improve_ratio < 1:
            raise InputError(
                f"trajopt option improve_ratio must be in (0, 1), got {self.improve_ratio}"
            )
        if self.penalty_increase <= 1:
            raise InputError(
                f"trajopt option penalty_increase must be > 1, got {self.penalty_increase}"
            )
        for name in ("samples_per_segment", "max_penalty_increases", "max_refinements"):
            if int(getattr(self, name)) < 0:
                raise InputError(f"trajopt option {name} must be >= 0")
        for name in ("contacts_per_sample", "max_iterations"):
            if int(getattr(self, name)) < 1:
                raise InputError(f"trajopt option {name} must be >= 1")
        if self.time_limit is not None and not self.time_limit > 0:
            raise InputError(f"trajopt option time_limit must be positive, got {self.time_limit}")
        if self.solver not in QP_SOLVERS:
            raise InputError(f"unknown QP solver {self.solver!r}; expected one of {QP_SOLVERS}")
        return self


@dataclass(frozen=True)
class TrajOptResult:
    """Outcome of :func:`optimize_path`; truthy when ``path`` is the optimised one.

    ``path`` (M, nq): the optimised path, or the input path when ``improved`` is False, with
    ``reason`` saying why. Lengths in rad (joint space, all joints); ``cost_*`` the objective
    (sum of weighted squared steps); ``clearance_*`` the smallest signed distance along the
    path (m) with its pair, ``inf`` when it is beyond ``margin + margin_buffer + 1 cm``;
    ``required_clearance`` the clearance the result had to keep (m). Counters: ``iterations``
    (QP solves), ``accepted`` steps, ``penalty`` reached, ``refinements`` (constraint samples
    added after a failed check); ``time_s`` in all, of which ``qp_time_s`` in the QP solver and
    ``distance_time_s`` in distances and gradients.
    """

    path: np.ndarray
    improved: bool
    reason: str
    length_before: float
    length_after: float
    cost_before: float
    cost_after: float
    clearance_before: float
    clearance_after: float
    clearance_pair: tuple[str, str] | None
    required_clearance: float
    max_violation: float
    iterations: int
    accepted: int
    penalty: float
    refinements: int
    time_s: float
    qp_time_s: float
    distance_time_s: float

    def __bool__(self) -> bool:
        return self.improved

    @property
    def length_ratio(self) -> float:
        """``length_after / length_before``."""
        return self.length_after / self.length_before if self.length_before > 0 else 1.0


# ---------------------------------------------------------------------- the problem


class _Problem:
    """The path optimisation problem: variables, objective, constraint samples, merit."""

    def __init__(
        self,
        path: np.ndarray,
        active: np.ndarray,
        model: SignedDistanceModel,
        options: TrajOptOptions,
        target: float,
        lower: np.ndarray,
        upper: np.ndarray,
    ) -> None:
        self.base = path.copy()
        self.active = active
        self.model = model
        self.options = options
        self.target = target
        self.M = len(path)
        self.na = len(active)
        self.nx = (self.M - 2) * self.na
        self.lower = np.tile(lower[active], self.M - 2)
        self.upper = np.tile(upper[active], self.M - 2)
        self._build_objective()
        S = int(options.samples_per_segment)
        segs, fracs = [], []
        for k in range(1, self.M - 1):  # free waypoints
            segs.append(k)
            fracs.append(0.0)
        for k in range(self.M - 1):
            for j in range(1, S + 1):
                segs.append(k)
                fracs.append(j / (S + 1))
        self.sample_seg = np.array(segs, dtype=np.intp)
        self.sample_frac = np.array(fracs)
        self.distance_time = 0.0

    # ------------------------------------------------------------------ objective

    def _build_objective(self) -> None:
        """F(x) = ‖D x + e‖² = ½ xᵀHx + fᵀx + c from the weighted squared first and second
        differences of the waypoints (free waypoints are variables, the ends constants)."""
        M, na = self.M, self.na
        o = self.options
        # W (R, M): each residual row as a weighted sum of the waypoints
        W = []
        if o.length_weight > 0:
            step = np.zeros((M - 1, M))
            step[np.arange(M - 1), np.arange(1, M)] = 1.0
            step[np.arange(M - 1), np.arange(M - 1)] = -1.0
            W.append(math.sqrt(o.length_weight) * step)
        if o.acceleration_weight > 0:
            second = np.zeros((M - 2, M))
            k = np.arange(M - 2)
            second[k, k] = 1.0
            second[k, k + 1] = -2.0
            second[k, k + 2] = 1.0
            W.append(math.sqrt(o.acceleration_weight) * second)
        Wm = np.vstack(W)
        fixed = self.base[:, self.active]
        # residual (R, na) = W_free X + W_ends X_ends, X the free waypoints (M - 2, na)
        self.W_free = Wm[:, 1:-1]
        self.E = Wm[:, [0, -1]] @ fixed[[0, -1]]
        eye = np.eye(na)
        self.H = 2.0 * np.kron(self.W_free.T @ self.W_free, eye)
        self.f = 2.0 * (self.W_free.T @ self.E).reshape(-1)
        self.H_csc = sp.csc_matrix(self.H)
        self.H_csc.sort_indices()

    def cost(self, x: np.ndarray) -> float:
        """The objective at ``x`` (rad²)."""
        r = self.W_free @ x.reshape(self.M - 2, self.na) + self.E
        return float(np.sum(r * r))

    # ------------------------------------------------------------------ path and samples

    def path(self, x: np.ndarray) -> np.ndarray:
        """The full path (M, nq) of the variables ``x``."""
        P = self.base.copy()
        P[1:-1, self.active] = x.reshape(self.M - 2, self.na)
        return P

    def add_sample(self, segment: int, fraction: float) -> None:
        """One more constraint point on ``segment`` at ``fraction``."""
        self.sample_seg = np.append(self.sample_seg, segment)
        self.sample_frac = np.append(self.sample_frac, fraction)

    def samples(self, x: np.ndarray) -> np.ndarray:
        """Joint vectors (S, nq) of the constraint points."""
        P = self.path(x)
        f = self.sample_frac[:, None]
        k = self.sample_seg
        return (1.0 - f) * P[k] + f * P[np.minimum(k + 1, self.M - 1)]

    def contacts(self, x: np.ndarray) -> tuple[Contacts, np.ndarray]:
        """The nearest contacts (at most ``contacts_per_sample`` per point) within the check
        distance at ``x``, and the sample states."""
        start = time.perf_counter()
        Q = self.samples(x)
        o = self.options
        found = self.model.contacts(
            Q, cutoff=self.target + o.check_distance, include_self=o.include_self
        )
        if len(found):
            order = np.lexsort((found.distance, found.state))
            found = found.subset(order)
            first = np.searchsorted(found.state, found.state, side="left")
            rank = np.arange(len(found)) - first
            found = found.subset(rank < o.contacts_per_sample)
        self.distance_time += time.perf_counter() - start
        return found, Q

    def violation(self, found: Contacts) -> np.ndarray:
        """``max(0, r − d)`` of every contact (m)."""
        return np.maximum(0.0, self.target - found.distance)

    def merit(self, x: np.ndarray, found: Contacts, mu: float) -> float:
        """True merit: objective plus ``mu`` times the summed violation."""
        return self.cost(x) + mu * float(self.violation(found).sum())

    # ------------------------------------------------------------------ linearisation

    def linearise(self, found: Contacts, Q: np.ndarray) -> np.ndarray:
        """(C, nx) Jacobian of the contacts' distances with respect to the variables."""
        start = time.perf_counter()
        G = self.model.gradients(Q, found)[:, self.active]
        C, na = len(found), self.na
        A = np.zeros((C, self.M - 2, na))
        seg = self.sample_seg[found.state]
        frac = self.sample_frac[found.state]
        rows = np.arange(C)
        for weight, k in ((1.0 - frac, seg), (frac, seg + 1)):
            free = (k >= 1) & (k <= self.M - 2) & (weight > 0)
            A[rows[free], k[free] - 1] += weight[free, None] * G[free]
        self.distance_time += time.perf_counter() - start
        return A.reshape(C, self.nx)


# ---------------------------------------------------------------------- the QP


def _dm_csc(rows: int, cols: int, indptr, indices, data):
    """A casadi DM from compressed-column arrays."""
    import casadi as ca

    sparsity = ca.Sparsity(rows, cols, np.asarray(indptr).tolist(), np.asarray(indices).tolist())
    return ca.DM(sparsity, np.asarray(data, dtype=float).tolist())


_SOLVER_OPTIONS = {
    "osqp": {
        "osqp": {
            "verbose": False, "eps_abs": 1e-6, "eps_rel": 1e-6, "polish": True,
            "max_iter": 20000,
        },
    },
    "daqp": {},
    "highs": {"highs": {"output_flag": False}},
    "qpoases": {"printLevel": "none"},
    "ipopt": {
        "nlpsol": "ipopt",
        "nlpsol_options": {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes"},
    },
}  # fmt: skip


def _solve_qp(
    problem: _Problem,
    x: np.ndarray,
    A: np.ndarray,
    found: Contacts,
    mu: float,
    trust: float,
) -> np.ndarray | None:
    """The trust-region step δ (nx,) of the convex subproblem, or None if the solver failed.

    min ½ δᵀHδ + (Hx + f)ᵀδ + μ Σ t  s.t.  d₀ + Aδ + t ≥ r,  t ≥ 0,
    max(−Δ, lower − x) ≤ δ ≤ min(Δ, upper − x).

    Elastic form: only contacts that violate the target at ``x`` get a slack ``t``; the others
    are hard constraints (``δ = 0`` satisfies them, so the QP is always feasible). Its step is
    the exact-penalty model's step among those that violate no new contact, and the QP is far
    better conditioned than with one slack per contact.
    """
    import casadi as ca

    nx = problem.nx
    lo = np.maximum(-trust, problem.lower - x)
    hi = np.minimum(trust, problem.upper - x)
    distance = found.distance
    if len(found):
        # A contact that cannot reach the target anywhere in the box needs no row: its
        # linearisation d₀ + gᵀδ stays above r for every δ in the box.
        reach = np.abs(A) @ np.maximum(-lo, hi)
        rows = np.flatnonzero(distance - reach < problem.target)
        A = A[rows]
        distance = distance[rows]
    C = len(distance)
    violated = np.flatnonzero(distance < problem.target)
    nt = len(violated)
    n = nx + nt
    # H = blockdiag(H_x, εI): a tiny curvature on the slacks keeps the QP strictly convex
    # (it changes nothing measurable). casadi matrices are built from compressed columns:
    # converting dense arrays element by element costs more than the solve.
    Hx = problem.H_csc
    H = _dm_csc(
        n,
        n,
        np.concatenate([Hx.indptr, Hx.nnz + np.arange(1, nt + 1)]),
        np.concatenate([Hx.indices, nx + np.arange(nt)]),
        np.concatenate([Hx.data, np.full(nt, 1e-6)]),
    )
    Aqp = np.zeros((C, n))
    Aqp[:, :nx] = A
    Aqp[violated, nx + np.arange(nt)] = 1.0
    Acsc = sp.csc_matrix(Aqp)
    Ad = _dm_csc(C, n, Acsc.indptr, Acsc.indices, Acsc.data)
    g = np.concatenate([problem.H @ x + problem.f, np.full(nt, mu)])
    lbx = np.concatenate([lo, np.zeros(nt)])
    ubx = np.concatenate([hi, np.full(nt, np.inf)])
    lba = problem.target - distance
    names = [problem.options.solver]
    if names[0] == "daqp":  # DAQP's dense active set is the fastest; OSQP if it gives up
        names.append("osqp")
    for name in names:
        options = dict(_SOLVER_OPTIONS[name])
        options["error_on_fail"] = False
        plugin = "nlpsol" if name == "ipopt" else name
        solver = ca.conic("trajopt_qp", plugin, {"h": H.sparsity(), "a": Ad.sparsity()}, options)
        result = solver(h=H, g=g, a=Ad, lba=lba, uba=np.full(C, np.inf), lbx=lbx, ubx=ubx)
        if not solver.stats().get("success", False):
            log.debug("QP solver %s failed: %s", name, solver.stats().get("return_status"))
            continue
        z = np.asarray(result["x"]).reshape(-1)
        if np.isfinite(z).all():
            # The solver's own tolerance may overstep the box slightly: clip into it.
            return np.clip(z[:nx], lo, hi)
    return None


def _model_merit(
    problem: _Problem, x: np.ndarray, delta: np.ndarray, A, found: Contacts, mu: float
) -> float:
    linear = found.distance + A @ delta
    return problem.cost(x + delta) + mu * float(np.maximum(0.0, problem.target - linear).sum())


# ---------------------------------------------------------------------- the algorithm


def _scp(
    problem: _Problem, x: np.ndarray, mu: float, deadline: float | None, budget: list
) -> tuple[np.ndarray, float, dict[str, int]]:
    """Sequential convex programming from ``x`` (TrajOpt, Algorithm 1): penalty rounds around
    trust-region rounds. ``budget`` is ``[QP solves, QP seconds]``, updated in place.
    Returns the final variables, the penalty reached and counters."""
    o = problem.options
    counts = {"accepted": 0, "qp_failures": 0}
    trust = o.trust_region
    found, Q = problem.contacts(x)
    for _round in range(int(o.max_penalty_increases) + 1):
        A = None
        while budget[0] < o.max_iterations:
            if deadline is not None and time.perf_counter() > deadline:
                break
            merit = problem.merit(x, found, mu)
            if A is None:
                A = problem.linearise(found, Q)
            budget[0] += 1
            start = time.perf_counter()
            delta = _solve_qp(problem, x, A, found, mu, trust)
            budget[1] += time.perf_counter() - start
            if delta is None:
                counts["qp_failures"] += 1
                trust *= o.trust_shrink
                if trust < o.min_trust_region:
                    break
                continue
            predicted = merit - _model_merit(problem, x, delta, A, found, mu)
            if predicted < o.min_improvement or predicted < o.min_improvement_ratio * merit:
                break  # converged for this penalty
            x_new = x + delta
            found_new, Q_new = problem.contacts(x_new)
            actual = merit - problem.merit(x_new, found_new, mu)
            if actual / predicted > o.improve_ratio:
                x, found, Q = x_new, found_new, Q_new
                A = None
                counts["accepted"] += 1
                trust = min(trust * o.trust_expand, o.max_trust_region)
            else:
                trust *= o.trust_shrink
                if trust < o.min_trust_region:
                    break
        violation = float(problem.violation(found).max()) if len(found) else 0.0
        if violation <= o.constraint_tolerance or budget[0] >= o.max_iterations:
            break
        if deadline is not None and time.perf_counter() > deadline:
            break
        mu *= o.penalty_increase
        trust = max(trust, o.trust_region)
    return x, mu, counts


def optimize_path(
    path: np.ndarray,
    checker: CollisionChecker,
    *,
    group: str | None = None,
    options: TrajOptOptions | None = None,
    **overrides,
) -> TrajOptResult:
    """Optimise ``path`` (M, nq) in ``checker``'s scene; see the module docstring.

    ``group`` names the joints that move (others keep their values along the path; default
    the robot config's ``default_group``);
    ``options`` (:class:`TrajOptOptions`) and keyword ``overrides`` of its fields (``margin=``,
    ``time_limit=``, ...) set how. Never raises for an outcome: a path that cannot be improved
    comes back unchanged with the reason. Raises InputError for bad input.
    """
    start = time.perf_counter()
    options = options or TrajOptOptions()
    known = {f.name for f in fields(TrajOptOptions)}
    unknown = set(overrides) - known
    if unknown:
        raise InputError(f"unknown trajopt option(s): {', '.join(sorted(unknown))}")
    options = replace(options, **overrides).validated()
    robot = checker.robot
    P = robot.check_batch(np.asarray(path, dtype=float), "trajopt path")
    if len(P) < 2:
        raise InputError(f"trajopt path: needs at least 2 waypoints, got {len(P)}")
    group = robot.default_group if group is None else group
    active = robot.group_indices(group)
    active = np.array([j for j in active if robot.joint_names[j] not in robot.fixed_joints])
    if len(active) == 0:
        raise InputError(f"trajopt: group {group!r} has no movable joint")
    deadline = None if options.time_limit is None else start + options.time_limit
    model = distance_model_for(checker)
    # Clearances are measured up to this distance (beyond it they are reported as inf).
    cutoff = options.margin + options.margin_buffer + REPORT_DISTANCE
    length_before = joint_path_length(P)

    def result(path_out, improved, reason, problem=None, x=None, mu=0.0, counts=None, cl=None):
        counts = counts or {}
        cl_in = clearance_in
        cl_out = cl if cl is not None else cl_in
        return TrajOptResult(
            path=path_out,
            improved=improved,
            reason=reason,
            length_before=length_before,
            length_after=joint_path_length(path_out),
            cost_before=cost_before,
            cost_after=problem.cost(x) if (problem is not None and improved) else cost_before,
            clearance_before=cl_in.distance,
            clearance_after=cl_out.distance,
            clearance_pair=cl_out.pair if math.isfinite(cl_out.distance) else None,
            required_clearance=required,
            max_violation=counts.get("violation", 0.0),
            iterations=budget[0],
            accepted=counts.get("accepted", 0),
            penalty=mu,
            refinements=counts.get("refinements", 0),
            time_s=time.perf_counter() - start,
            qp_time_s=budget[1],
            distance_time_s=problem.distance_time if problem is not None else 0.0,
        )

    budget: list = [0, 0.0]
    if not robot.within_limits(P[0], 1e-9) or not robot.within_limits(P[-1], 1e-9):
        raise InputError("trajopt path: the start or the goal is outside the joint limits")
    input_check = checker.check_path(P, resolution=options.resolution)
    clearance_in = clearance(
        P, checker, resolution=options.resolution, include_self=options.include_self,
        cutoff=cutoff,
    )  # fmt: skip
    d_ends = [
        model.min_distance(q, cutoff=cutoff, include_self=options.include_self) for q in P[[0, -1]]
    ]
    end_clearance = min(d.distance if d is not None else math.inf for d in d_ends)
    target = min(options.margin + options.margin_buffer, end_clearance)
    # The result must keep the margin, or the input's clearance where that is smaller.
    required = min(options.margin, clearance_in.distance) if input_check else 0.0
    required = max(required, 0.0)
    cost_before = math.nan
    if len(P) == 2:
        cost_before = options.length_weight * float(np.sum((P[1] - P[0])[active] ** 2))
        return result(P.copy(), False, "no interior waypoints to optimise")
    if end_clearance <= 0:
        problem = None
        cost_before = math.nan
        return result(P.copy(), False, "the start or the goal is in collision")

    lower, upper = robot.lower, robot.upper
    problem = _Problem(P, active, model, options, target, lower, upper)
    x0 = P[1:-1, active].reshape(-1)
    x0 = np.clip(x0, problem.lower, problem.upper)
    cost_before = problem.cost(x0)
    x = x0.copy()
    mu = options.penalty
    counts: dict = {"accepted": 0, "refinements": 0}
    reason = ""
    for refinement in range(int(options.max_refinements) + 1):
        x, mu, c = _scp(problem, x, mu, deadline, budget)
        counts["accepted"] += c["accepted"]
        found, _ = problem.contacts(x)
        counts["violation"] = float(problem.violation(found).max()) if len(found) else 0.0
        candidate = problem.path(x)
        check = checker.check_path(candidate, resolution=options.resolution)
        cl = clearance(
            candidate, checker, resolution=options.resolution,
            include_self=options.include_self, cutoff=cutoff,
        )  # fmt: skip
        if check and cl.distance >= required:
            cost_after = problem.cost(x)
            repaired = not input_check or cl.distance > clearance_in.distance
            if cost_after < cost_before - 1e-12 or (repaired and counts["accepted"]):
                return result(candidate, True, "optimised", problem, x, mu, counts, cl)
            why = "no step improved it" if not counts["accepted"] else "the cost did not go down"
            if deadline is not None and time.perf_counter() > deadline:
                why += " (time limit reached)"
            return result(
                P.copy(), False,
                f"not improved: {why} (cost {cost_after:.4g}, input {cost_before:.4g})",
                problem, x, mu, counts,
            )  # fmt: skip
        if not check:
            pair = check.pair
            if pair is None and check.q_invalid is not None:
                pair = checker.first_colliding_pair(check.q_invalid)
            reason = (
                f"optimised path collides ({pair[0]} - {pair[1]})"
                if pair
                else "optimised path collides"
            )
        else:
            reason = (
                f"optimised path's clearance {cl.distance:.4f} m < {required:.4f} m "
                f"({cl.name_a} - {cl.name_b})"
            )
        if refinement == int(options.max_refinements):
            break
        if deadline is not None and time.perf_counter() > deadline:
            reason += "; time limit reached"
            break
        if budget[0] >= options.max_iterations:
            reason += "; iteration limit reached"
            break
        # Add constraint samples where the check failed and continue.
        if cl.q is not None and math.isfinite(cl.distance) and cl.distance < required:
            problem.add_sample(cl.segment, cl.fraction)
        elif check.q_invalid is not None:
            seg, frac = _locate_on_path(candidate, check.q_invalid)
            problem.add_sample(seg, frac)
        else:
            break
        counts["refinements"] += 1
        mu = max(mu, options.penalty * options.penalty_increase)
    log.debug("trajopt returns the input path: %s", reason)
    return result(P.copy(), False, reason, problem, x, mu, counts)


def _locate_on_path(path: np.ndarray, q: np.ndarray) -> tuple[int, float]:
    """(segment, fraction) of the point of ``path`` nearest to ``q``."""
    best = (0, 0.0, math.inf)
    for k in range(len(path) - 1):
        a, b = path[k], path[k + 1]
        ab = b - a
        denom = float(ab @ ab)
        f = 0.0 if denom <= 0 else float(np.clip((q - a) @ ab / denom, 0.0, 1.0))
        d = float(np.linalg.norm(a + f * ab - q))
        if d < best[2]:
            best = (k, f, d)
    return best[0], best[1]
