"""The markers' merged meshes: one per category and colour, in the world frame."""

from __future__ import annotations

import numpy as np

from tamp.solution_file import Marker
from web_viewer.markers import (
    ARROW_COLOR,
    AXIS_COLORS,
    AXIS_LENGTH,
    HEAD_RADIUS,
    POINT_COLOR,
    marker_meshes,
)


def _frame(x: float) -> Marker:
    X = np.eye(4)
    X[:3, 3] = (x, 0.0, 0.5)
    return Marker(name="target", kind="frame", data={"X_WF": X.tolist()})


def test_markers_of_a_category_are_merged_per_colour():
    """Two frames and an arrow of one toggle are four meshes (x, y, z axes, the arrow); a
    point of another toggle is its own; a text is a label."""
    arrow = Marker(name="lift", kind="arrow", data={"start": [0, 0, 0], "end": [0, 0, 0.1]})
    point = Marker(name="pivot", kind="point", data={"xyz": [1.0, 2.0, 3.0]})
    text = Marker(name="note", kind="text", data={"xyz": [0, 0, 1], "text": "here"})

    drawn = marker_meshes(
        [("a", _frame(0.0)), ("a", _frame(1.0)), ("a", arrow), ("b", point), ("b", text)]
    )

    assert {"a", "b"} == set(drawn)
    assert 3 == drawn["a"].count and 2 == drawn["b"].count
    assert {*AXIS_COLORS, ARROW_COLOR} == set(drawn["a"].meshes)
    assert {POINT_COLOR} == set(drawn["b"].meshes)
    assert [("here", (0.0, 0.0, 1.0))] == drawn["b"].labels
    x_axes = drawn["a"].meshes[AXIS_COLORS[0]]
    lo, hi = x_axes.bounds  # both frames' x axes: from x = 0 to 1 + the axis length
    np.testing.assert_allclose([lo[0], hi[0]], [0.0, 1.0 + AXIS_LENGTH], atol=1e-9)
    tip = drawn["a"].meshes[ARROW_COLOR].bounds
    np.testing.assert_allclose(tip[1], [HEAD_RADIUS, HEAD_RADIUS, 0.1], atol=1e-3)
    np.testing.assert_allclose(drawn["b"].meshes[POINT_COLOR].centroid, [1, 2, 3], atol=1e-6)


def test_a_malformed_marker_is_left_out(caplog):
    """A frame without a 4x4 pose, a non-finite arrow and an unknown kind draw nothing; the
    first two say why."""
    bad_frame = Marker(name="f", kind="frame", data={"X_WF": [[1, 0], [0, 1]]})
    bad_arrow = Marker(
        name="a", kind="arrow", data={"start": [0, 0, 0], "end": [0, float("nan"), 0]}
    )
    unknown = Marker(name="u", kind="cloud", data={})

    drawn = marker_meshes([("a", bad_frame), ("a", bad_arrow), ("a", unknown)])

    assert {} == drawn
    assert "marker 'f' (frame) not shown" in caplog.text
    assert "marker 'a' (arrow) not shown" in caplog.text
