"""The compiled GJK against coal: its lower bounds are never above the true distance, tight for
separated shapes, and zero (or below) for intersecting ones."""

from __future__ import annotations

import zlib

import coal
import numpy as np
import pytest

from tamp.core.collision.geometry import mesh_hull
from tamp.core.collision.gjk_kernels import BOX, CYLINDER, POLYTOPE, TOLERANCE, gjk_lower_bound
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.transforms import rotation_from_quat_wxyz


def _csr(vertices: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    neighbours: list[list[int]] = [[] for _ in range(len(vertices))]
    for i, j in edges:
        neighbours[i].append(int(j))
        neighbours[j].append(int(i))
    start = np.cumsum([0] + [len(n) for n in neighbours]).astype(np.int64)
    return start, np.array([k for n in neighbours for k in n], dtype=np.int64)


@pytest.fixture(scope="module")
def hulls() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    robot: RobotModel = load_robot("panda")
    out = []
    for g in robot.collision_model.geometryObjects:
        vertices, edges = mesh_hull(g.meshPath, tuple(np.asarray(g.meshScale)))
        out.append((vertices, *_csr(vertices, edges)))
    return out


def _coal_polytope(vertices: np.ndarray):
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(0, len(vertices))
    bvh.addVertices(vertices)
    bvh.endModel()
    bvh.buildConvexHull(True, "Qt")
    return bvh.convex, bvh


@pytest.mark.parametrize("start", ["point", "direction"])
@pytest.mark.parametrize("other", ["polytope", "box", "cylinder", "sphere", "capsule"])
def test_lower_bound_matches_coal(hulls, other: str, start: str) -> None:
    """Over 600 random placements of a Panda link hull against another shape, the bound is
    never above coal's distance, within the search's TOLERANCE (1 um) of it when apart and at
    most 0 when they intersect: started from a point of A - B (the centres' difference) or
    from any direction (``cab_is_direction``, a random one here)."""
    # a stable seed (str hashes change from one process to the next)
    rng = np.random.default_rng(zlib.crc32(other.encode()))
    directions = np.random.default_rng(7)
    empty = np.zeros(0, dtype=np.int64)
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-10
    worst, apart, touching = 0.0, 0, 0
    for _ in range(600):
        va, sa, ea = hulls[rng.integers(len(hulls))]
        Ra, Rb = (rotation_from_quat_wxyz(rng.normal(size=4)) for _ in range(2))
        ta, tb = rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.2, 0.2, 3)
        radius, half = rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.2)
        half3 = rng.uniform(0.01, 0.2, 3)
        vb, sb, eb, kb, rb = np.zeros((1, 3)), empty, empty, POLYTOPE, 0.0
        if other == "polytope":
            vb, sb, eb = hulls[rng.integers(len(hulls))]
            geometry, _keep = _coal_polytope(vb)  # the BVH must outlive its hull
        elif other == "box":
            kb, geometry = BOX, coal.Box(*(2 * half3))
        elif other == "cylinder":
            kb, rb, geometry = CYLINDER, radius, coal.Cylinder(radius, 2 * half)
        elif other == "sphere":
            rb, geometry = radius, coal.Sphere(radius)
        else:
            vb, rb = np.array([[0.0, 0.0, -half], [0.0, 0.0, half]]), radius
            geometry = coal.Capsule(radius, 2 * half)
        shape_a, _keep_a = _coal_polytope(va)
        result = coal.DistanceResult()
        d = coal.distance(
            shape_a, coal.Transform3s(Ra, ta), geometry, coal.Transform3s(Rb, tb), request, result
        )
        cab = (Ra @ va.mean(axis=0) + ta) - (Rb @ vb.mean(axis=0) + tb)
        if start == "direction":
            cab = directions.normal(size=3)
        lower = gjk_lower_bound(
            POLYTOPE, Ra, ta, va, 0, len(va), sa, ea, 0.0, 0.0, np.zeros(3),
            kb, Rb, tb, vb, 0, len(vb), sb, eb, rb, half, half3, cab, np.empty(27),
            np.zeros(7, dtype=np.bool_), 1e300, start == "direction",
        )  # fmt: skip
        assert lower <= max(d, 0.0) + 1e-9
        if d > 1e-6:
            apart += 1
            worst = max(worst, d - lower)
        elif d < -1e-6:
            touching += 1
            assert lower <= 1e-12
    assert apart > 100 and touching > 50
    assert worst < TOLERANCE + 1e-9
