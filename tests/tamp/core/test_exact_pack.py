"""The packed edge graphs of the compiled GJK's polytopes (collision.geometry.pack_exact_shapes)."""

from __future__ import annotations

import numpy as np

from tamp.core.collision import geometry
from tamp.core.robot_model import load_robot


def _reference_csr(shapes) -> tuple[np.ndarray, np.ndarray]:
    """The edge graphs as CSR, the plain way: each vertex's neighbours in edge order."""
    offsets = [0]
    for shape in shapes:
        offsets.append(offsets[-1] + len(shape.vertices))
    neighbours: list[list[int]] = [[] for _ in range(offsets[-1])]
    for shape, first in zip(shapes, offsets, strict=False):
        for i, j in shape.edges:
            neighbours[first + int(i)].append(first + int(j))
            neighbours[first + int(j)].append(first + int(i))
    start = np.cumsum([0] + [len(n) for n in neighbours]).astype(np.int64)
    return start, np.array([k for n in neighbours for k in n], dtype=np.int64)


def test_the_packed_edge_graphs_are_those_of_the_hulls_in_edge_order():
    """For the Panda's hulls the vectorised packing gives exactly the reference CSR arrays, so
    the compiled GJK walks the same neighbours in the same order."""
    robot = load_robot("panda")
    shapes = [
        geometry.exact_of_geometry(g, g.placement.homogeneous)
        for g in robot.collision_model.geometryObjects
    ]
    captured = {}

    def capture(arrays):
        captured.update(arrays)
        return real(arrays)

    real = geometry.kernels.pack_exact
    geometry.kernels.pack_exact = capture
    try:
        geometry.pack_exact_shapes(shapes, [], True)
    finally:
        geometry.kernels.pack_exact = real
    start, adj = _reference_csr(shapes)

    assert len(adj) > 1000  # the hulls have edges to walk
    np.testing.assert_array_equal(start, captured["gadj_start"])
    np.testing.assert_array_equal(adj, captured["gadj"])
