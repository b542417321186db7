"""One MotionBenchMaker problem planned and checked: what ``tamp bench mbm`` runs in one process
(:mod:`tamp.bench.mbm`) and on Ray workers (:mod:`tamp.bench.mbm_ray`), so that neither imports
the other for it.

:func:`run_problem` builds the problem's checker, plans with :func:`tamp.motion.plan` and
checks the path with :func:`dense_exact_check`: coal alone (no sphere filter), at states so
close that no robot point moves more than :data:`CHECK_RESOLUTION` between neighbours.
"""

from __future__ import annotations

import itertools
import logging
import time

import numpy as np

from tamp.bench.mbm_data import MBMProblem, mbm_robot
from tamp.core.collision import CollisionChecker
from tamp.motion.planning import PlanningProblem, plan

__all__ = ["CHECK_RESOLUTION", "dense_exact_check", "run_problem", "warm_up"]

log = logging.getLogger(__name__)

#: the independent check's resolution: no robot point moves more than this between states (m)
CHECK_RESOLUTION = 0.005


def _body_points(checker: CollisionChecker) -> list[tuple[int, np.ndarray]]:
    """(geometry index, points in the geometry's frame) for every robot and attached body:
    mesh vertices, box corners, or the corners of a box around a cylinder or sphere. A rigid
    motion moves every point of a convex body by at most the most any of these moves."""
    import coal

    from tamp.core.shapes import load_mesh_vertices

    out = []
    model = checker.geometry_model
    for index, geometry in enumerate(model.geometryObjects):
        if geometry.parentJoint == 0:
            continue  # fixed in the world
        shape = geometry.geometry
        if geometry.meshPath:
            points = load_mesh_vertices(geometry.meshPath) * np.asarray(geometry.meshScale)
        else:
            if isinstance(shape, coal.Box):
                half = np.asarray(shape.halfSide)
            elif isinstance(shape, coal.Cylinder):
                half = np.array([shape.radius, shape.radius, shape.halfLength])
            elif isinstance(shape, coal.Sphere):
                half = np.full(3, shape.radius)
            else:
                aabb = shape.aabb_local
                half = np.maximum(np.abs(aabb.min_), np.abs(aabb.max_))
            points = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
        out.append((index, np.asarray(points, dtype=float)))
    return out


def dense_exact_check(checker: CollisionChecker, path: np.ndarray) -> bool:
    """The independent check of a returned path: coal alone (no sphere filter), at states so
    close that no point of the robot moves more than 5 mm between neighbours, measured with
    pinocchio's forward kinematics of every body's vertices (not with the checker's own bounds).
    """
    import pinocchio as pin

    model, geometry_model = checker.robot.model, checker.geometry_model
    data = model.createData()
    geometry_data = pin.GeometryData(geometry_model)
    bodies = _body_points(checker)

    def points_at(q: np.ndarray) -> np.ndarray:
        pin.updateGeometryPlacements(model, data, geometry_model, geometry_data, q)
        return np.concatenate(
            [
                p @ geometry_data.oMg[i].rotation.T + geometry_data.oMg[i].translation
                for i, p in bodies
            ]
        )

    for a, b in itertools.pairwise(path):
        if not checker.is_valid_exact(a):
            return False
        stack = [(0.0, 1.0, points_at(a), points_at(b))]
        while stack:
            t0, t1, p0, p1 = stack.pop()
            if np.linalg.norm(p1 - p0, axis=1).max() <= CHECK_RESOLUTION or t1 - t0 < 1e-7:
                if not checker.is_valid_exact(a + t1 * (b - a)):
                    return False
                continue
            tm = 0.5 * (t0 + t1)
            pm = points_at(a + tm * (b - a))
            stack.append((tm, t1, pm, p1))
            stack.append((t0, tm, p0, pm))
    return True


def warm_up(problem: MBMProblem, **options) -> None:
    """Compile (or load) every kernel planning can run before anything is timed: the project's
    warm-up (:func:`tamp.warmup.warm_up`, every specialisation the planners use, such as the
    continuous motion check that certifies a path the shortcutter left uncertified: loaded
    from numba's cache inside the first problem that needed it, it had cost that problem
    0.1-0.2 s), then ``problem`` planned once without its straight line (so the planner runs)
    with ``run_problem``'s ``options``."""
    from tamp.warmup import warm_up as warm_up_kernels

    warm_up_kernels(mbm_robot())
    run_problem(problem, validate=False, direct_connection=False, **options)


def run_problem(
    problem: MBMProblem,
    *,
    planner: str,
    time_limit: float,
    seed: int,
    validate: bool = True,
    direct_connection: bool = True,
    simplifier: str = "auto",
    planner_options: dict | None = None,
) -> dict:
    """Plan one problem and check its path; returns a row of figures. ``planner_options``:
    the planner's options (``PlanningProblem.options``), none by default."""
    robot = mbm_robot()
    checker = CollisionChecker(robot, problem.scene())
    start = problem.full_q(robot, problem.start)
    goals = [problem.full_q(robot, g) for g in problem.goals]
    valid = checker.is_valid_exact(start) and any(checker.is_valid_exact(g) for g in goals)
    request = PlanningProblem(
        checker,
        start,
        goals,
        planner=planner,
        time_limit=time_limit,
        seed=seed + problem.index,
        direct_connection=direct_connection,
        simplifier=simplifier,
        options=dict(planner_options or {}),
    )
    t0 = time.perf_counter()
    result = plan(request)
    wall = time.perf_counter() - t0
    row = {
        "problem": problem.name,
        "valid": bool(valid),
        "solved": bool(result),
        "ms": (wall - result.stats.simplify_time) * 1e3,
        "simplify_ms": result.stats.simplify_time * 1e3,
        "certify_ms": result.stats.certify_time * 1e3,
        "certified": result.stats.certified,
        "length_before": result.stats.length_before,
        "length_after": result.stats.length_after,
        "path_valid": False,
        "status": result.status.value,
    }
    if result and validate:
        row["path_valid"] = dense_exact_check(checker, result.path)
        if not row["path_valid"]:
            log.warning("%s: the returned path fails the dense exact check", problem.name)
    return row
