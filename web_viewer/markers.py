"""The markers of the record shown, drawn as few scene nodes: one mesh per toggle and colour.

A solution's markers (frames ``X_WF``, points ``xyz``, arrows ``start``/``end``, texts at
``xyz``) are grouped by their toggle (a category of
:data:`web_viewer.inspector.MARKER_CATEGORIES`). :func:`marker_meshes` builds, per category, one
triangle mesh per colour in the world frame: the red, green and blue axes of all its frames,
its orange arrows (shaft and head), its red points. :class:`MarkerLayer` sends them with
viser as plain meshes, so a solution's nine markers are four or five nodes, not nine to
eighteen, and they share the plain material's shader program with the scene's boxes and
cylinders (viser's own arrows and frame axes are instanced meshes with a shader program of
their own, one more to compile in a browser that renders in software). Texts stay labels.

Frames: every vertex is in the world frame W (metres); ``X_WF`` is frame F in W.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp.solution_file import Marker

__all__ = [
    "ARROW_COLOR",
    "AXIS_COLORS",
    "POINT_COLOR",
    "MarkerLayer",
    "MarkerMeshes",
    "marker_meshes",
]

log = logging.getLogger(__name__)

#: colours (RGB, 0-255) of a frame's x, y and z axes, of an arrow and of a point
AXIS_COLORS = ((230, 50, 50), (50, 190, 70), (50, 90, 235))
ARROW_COLOR = (240, 160, 20)
POINT_COLOR = (230, 60, 60)
#: sizes (m): a frame's axis length and radius; an arrow's shaft radius, head radius and
#: head length; a point's radius
AXIS_LENGTH = 0.06
AXIS_RADIUS = 0.003
SHAFT_RADIUS = 0.004
HEAD_RADIUS = 0.01
HEAD_LENGTH = 0.02
POINT_RADIUS = 0.01
#: facets around a cylinder or cone
SECTIONS = 12


@dataclass
class MarkerMeshes:
    """What one category's markers draw: ``meshes`` maps an RGB colour to a merged
    ``trimesh.Trimesh`` in W; ``labels`` are (text, xyz in W); ``count`` is the number of
    markers drawn."""

    meshes: dict[tuple[int, int, int], Any]
    labels: list[tuple[str, tuple[float, float, float]]]
    count: int


def _finite(values: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.shape != shape or not np.isfinite(array).all():
        raise ValueError(f"{what} needs {shape} finite numbers")
    return array


def _along(mesh: Any, p0: np.ndarray, p1: np.ndarray) -> Any:
    """``mesh`` (built along +z from z = 0 to its height) moved to run from ``p0`` to ``p1``."""
    import trimesh

    direction = p1 - p0
    T = trimesh.geometry.align_vectors([0.0, 0.0, 1.0], direction / np.linalg.norm(direction))
    T[:3, 3] = p0
    mesh.apply_transform(T)
    return mesh


def _cylinder(p0: np.ndarray, p1: np.ndarray, radius: float) -> Any:
    import trimesh

    return trimesh.creation.cylinder(radius=radius, segment=[p0, p1], sections=SECTIONS)


def _arrow(start: np.ndarray, end: np.ndarray) -> list[Any]:
    """An arrow from ``start`` to ``end``: a shaft and a head ending at ``end`` (an arrow
    shorter than its head is all head); nothing for a zero-length arrow."""
    import trimesh

    length = float(np.linalg.norm(end - start))
    if length < 1e-9:
        return []
    head = min(HEAD_LENGTH, length)
    neck = start + (end - start) * (1.0 - head / length)
    parts = []
    if length - head > 1e-9:
        parts.append(_cylinder(start, neck, SHAFT_RADIUS))
    cone = trimesh.creation.cone(radius=HEAD_RADIUS, height=head, sections=SECTIONS)
    parts.append(_along(cone, neck, end))
    return parts


def _frame(X_WF: np.ndarray) -> list[list[Any]]:
    """The x, y and z axes of frame ``X_WF`` (one list of meshes per axis)."""
    origin = X_WF[:3, 3]
    return [[_cylinder(origin, origin + AXIS_LENGTH * X_WF[:3, i], AXIS_RADIUS)] for i in range(3)]


def _point(xyz: np.ndarray) -> Any:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=2, radius=POINT_RADIUS)
    sphere.apply_translation(xyz)
    return sphere


def marker_meshes(markers: Iterable[tuple[str, Marker]]) -> dict[str, MarkerMeshes]:
    """Per category, what its markers draw (see :class:`MarkerMeshes`). ``markers`` are
    (category, marker) pairs. A marker whose data is missing or malformed is left out with
    a warning, as is a kind the viewer does not draw."""
    import trimesh

    parts: dict[str, dict[tuple[int, int, int], list[Any]]] = {}
    labels: dict[str, list[tuple[str, tuple[float, float, float]]]] = {}
    counts: dict[str, int] = {}
    for category, marker in markers:
        data = marker.data
        try:
            pieces: list[tuple[tuple[int, int, int], list[Any]]] = []
            if marker.kind == "frame" and "X_WF" in data:
                X_WF = _finite(data["X_WF"], (4, 4), "a frame's X_WF")
                pieces = list(zip(AXIS_COLORS, _frame(X_WF), strict=True))
            elif marker.kind == "point" and "xyz" in data:
                pieces = [(POINT_COLOR, [_point(_finite(data["xyz"], (3,), "a point's xyz"))])]
            elif marker.kind == "arrow" and "start" in data and "end" in data:
                start = _finite(data["start"], (3,), "an arrow's start")
                end = _finite(data["end"], (3,), "an arrow's end")
                pieces = [(ARROW_COLOR, _arrow(start, end))]
            elif marker.kind == "text" and "xyz" in data:
                xyz = _finite(data["xyz"], (3,), "a text's xyz")
                text = str(data.get("text", marker.name))
                labels.setdefault(category, []).append((text, tuple(float(v) for v in xyz)))
            else:
                continue
        except (TypeError, ValueError) as error:
            log.warning("marker %r (%s) not shown: %s", marker.name, marker.kind, error)
            continue
        for colour, meshes in pieces:
            parts.setdefault(category, {}).setdefault(colour, []).extend(meshes)
        counts[category] = counts.get(category, 0) + 1
    out = {}
    for category, count in counts.items():
        meshes = {
            colour: trimesh.util.concatenate(group)
            for colour, group in parts.get(category, {}).items()
            if group
        }
        out[category] = MarkerMeshes(meshes, labels.get(category, []), count)
    return out


class MarkerLayer:
    """The marker nodes under ``/markers`` of ``server``'s scene: :meth:`show` replaces
    them, :meth:`set_visible` shows or hides a category's."""

    def __init__(self, server: Any) -> None:
        self.server = server
        self._nodes: dict[str, list[Any]] = {}
        self._counts: dict[str, int] = {}
        self._shown = 0  # node names are never reused (a removed node's name may linger)

    @property
    def counts(self) -> dict[str, int]:
        """How many markers each category draws now."""
        return dict(self._counts)

    def visible(self, category: str) -> bool:
        """Whether ``category``'s markers are shown (False when it has none)."""
        nodes = self._nodes.get(category, [])
        return bool(nodes) and all(bool(node.visible) for node in nodes)

    def clear(self) -> None:
        for nodes in self._nodes.values():
            for node in nodes:
                node.remove()
        self._nodes = {}
        self._counts = {}

    def show(self, markers: Iterable[tuple[str, Marker]], visible: dict[str, bool]) -> None:
        """Draw ``markers`` ((category, marker) pairs) instead of what was drawn; a category
        is shown when ``visible`` says so (default: shown)."""
        self.clear()
        scene = self.server.scene
        for category, drawn in marker_meshes(markers).items():
            self._shown += 1
            root = f"/markers/m{self._shown}"
            shown = bool(visible.get(category, True))
            nodes = []
            for k, (colour, mesh) in enumerate(drawn.meshes.items()):
                nodes.append(
                    scene.add_mesh_simple(
                        f"{root}/mesh{k}",
                        np.asarray(mesh.vertices, dtype=np.float32),
                        np.asarray(mesh.faces, dtype=np.uint32),
                        color=colour,
                        visible=shown,
                    )
                )
            for k, (text, xyz) in enumerate(drawn.labels):
                nodes.append(scene.add_label(f"{root}/label{k}", text, position=xyz, visible=shown))
            self._nodes[category] = nodes
            self._counts[category] = drawn.count

    def set_visible(self, category: str, visible: bool) -> None:
        for node in self._nodes.get(category, []):
            node.visible = bool(visible)
