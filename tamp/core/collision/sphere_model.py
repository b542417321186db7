"""Sphere models of convex bodies: outer spheres that cover a body, inner spheres inside it.

The fast collision filter (:mod:`tamp.core.collision.kernels`) answers most state checks with
sphere tests alone, and hands only the undecided pairs to coal. That is exact because:

- the **outer** spheres of a body cover it completely, so if no outer sphere touches an
  obstacle, the body does not either (a "free" answer is never wrong);
- the **inner** spheres lie inside the body, so if an inner sphere touches an obstacle, the body
  does too (a "colliding" answer is never wrong).

Covering a convex polytope by spheres rigorously: the polytope is cut into convex pieces by
planes (recursively along each piece's longest axis), and every piece is bounded by a sphere
around its vertices. A piece of a convex polytope P cut by a plane is the convex hull of P's
vertices on that side and of the points where P's edges cross the plane, so its vertices are
known exactly and a sphere that contains them contains the piece. Inner spheres are centred at
interior points with the radius of the distance to the nearest facet plane.

No library does this for coal hulls, so it is written here (VAMP and cuRobo use hand-made or
optimised sphere sets; we derive ours from the meshes with a guarantee instead).

Building a robot's models takes seconds (the Panda's: about 3 s), so
:mod:`tamp.core.collision` keeps them on disk, in :func:`sphere_cache_path`, written with
:func:`save_sphere_models` and read with :func:`load_sphere_models` as plain arrays.
"""

from __future__ import annotations

import contextlib
import functools
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "SphereSet",
    "SphereTree",
    "inner_spheres",
    "load_sphere_models",
    "outer_sphere_tree",
    "outer_spheres",
    "save_sphere_models",
    "sphere_cache_path",
    "sphere_model_of_points",
]


@dataclass(frozen=True)
class SphereSet:
    """Spheres in the body's own frame: ``centres`` (N, 3) in metres and ``radii`` (N,)."""

    centres: np.ndarray
    radii: np.ndarray

    def __len__(self) -> int:
        return len(self.radii)


def _hull(points: np.ndarray):
    from scipy.spatial import ConvexHull

    return ConvexHull(points, qhull_options="Qt")


def _bounding_sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    """A small sphere containing ``points``: Ritter's start refined by Badoiu-Clarkson steps."""
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    for i in range(1, 60):
        far = points[np.argmax(np.linalg.norm(points - centre, axis=1))]
        centre = centre + (far - centre) / (i + 1)
    radius = float(np.linalg.norm(points - centre, axis=1).max())
    # Compare with the box centre and keep the better one.
    box_centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    box_radius = float(np.linalg.norm(points - box_centre, axis=1).max())
    if box_radius < radius:
        centre, radius = box_centre, box_radius
    return centre, radius


def _edges_of(points: np.ndarray) -> np.ndarray:
    """Unique edges (E, 2) of the triangulated hull of ``points`` (a superset of true edges)."""
    hull = _hull(points)
    simplices = hull.simplices
    edges = np.concatenate([simplices[:, [0, 1]], simplices[:, [1, 2]], simplices[:, [2, 0]]])
    edges.sort(axis=1)
    return np.unique(edges, axis=0)


def _split(points: np.ndarray, axis: np.ndarray, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of the two pieces of conv(points) cut by the plane ``axis . x = offset``."""
    side = points @ axis - offset
    try:
        edges = _edges_of(points)
    except Exception:  # degenerate (flat) piece: its points and their pairwise crossings suffice
        n = len(points)
        edges = np.array([(i, j) for i in range(n) for j in range(i + 1, n)], dtype=int)
    a, b = points[edges[:, 0]], points[edges[:, 1]]
    sa, sb = side[edges[:, 0]], side[edges[:, 1]]
    crossing = (sa * sb) < 0
    t = sa[crossing] / (sa[crossing] - sb[crossing])
    cuts = a[crossing] + t[:, None] * (b[crossing] - a[crossing])
    on_plane = points[np.abs(side) <= 1e-12]
    lower = np.concatenate([points[side < 0], cuts, on_plane])
    upper = np.concatenate([points[side > 0], cuts, on_plane])
    return lower, upper


def _cover(
    points: np.ndarray, max_radius: float, max_depth: int
) -> list[tuple[np.ndarray, float, np.ndarray]]:
    """Cut conv(points) into convex pieces until each piece's bounding sphere has a radius of at
    most ``max_radius`` (or ``max_depth`` cuts); returns (centre, radius, piece vertices)."""
    points = np.unique(np.asarray(points, dtype=float), axis=0)
    with contextlib.suppress(Exception):  # a flat or degenerate body keeps every point
        points = points[_hull(points).vertices]
    pieces = [points]
    out: list[tuple[np.ndarray, float, np.ndarray]] = []
    depth = 0
    while pieces:
        next_pieces = []
        for piece in pieces:
            centre, radius = _bounding_sphere(piece)
            if radius <= max_radius or depth >= max_depth or len(piece) < 4:
                out.append((centre, radius, piece))
                continue
            centred = piece - piece.mean(axis=0)
            _, _, vt = np.linalg.svd(centred, full_matrices=False)
            axis = vt[0]
            proj = piece @ axis
            offset = 0.5 * (proj.min() + proj.max())
            lower, upper = _split(piece, axis, offset)
            next_pieces.extend(p for p in (lower, upper) if len(p))
        pieces = next_pieces
        depth += 1
    return out


def outer_spheres(
    vertices: np.ndarray, *, max_radius: float = 0.05, max_depth: int = 5, padding: float = 1e-6
) -> SphereSet:
    """Spheres whose union contains the convex hull of ``vertices`` (metres, body frame).

    Pieces are split along their longest principal axis until their bounding sphere's radius is
    at most ``max_radius`` or ``max_depth`` splits deep. ``padding`` (m) is added to every
    radius to absorb rounding.
    """
    pieces = _cover(vertices, max_radius, max_depth)
    return SphereSet(
        np.array([c for c, _, _ in pieces]), np.array([r + padding for _, r, _ in pieces])
    )


@dataclass(frozen=True)
class SphereTree:
    """Two levels of covering spheres: ``coarse`` spheres, and for coarse sphere k the fine
    spheres ``fine[k]`` that cover the same piece more tightly."""

    coarse: SphereSet
    fine: tuple[SphereSet, ...]


def outer_sphere_tree(
    vertices: np.ndarray,
    *,
    coarse_radius: float = 0.08,
    fine_radius: float = 0.04,
    fine_depth: int = 3,
    padding: float = 1e-6,
) -> SphereTree:
    """A :class:`SphereTree` of the convex hull of ``vertices`` (metres, body frame): coarse
    pieces of radius up to ``coarse_radius``, each cut at most ``fine_depth`` more times (so at
    most 2**fine_depth fine spheres per coarse one) towards ``fine_radius``."""
    pieces = _cover(vertices, coarse_radius, 5)
    fine = []
    for _, _, piece in pieces:
        sub = _cover(piece, fine_radius, fine_depth)
        fine.append(
            SphereSet(np.array([c for c, _, _ in sub]), np.array([r + padding for _, r, _ in sub]))
        )
    coarse = SphereSet(
        np.array([c for c, _, _ in pieces]), np.array([r + padding for _, r, _ in pieces])
    )
    return SphereTree(coarse, tuple(fine))


def inner_spheres(
    vertices: np.ndarray, *, count: int = 6, min_radius: float = 0.01, seed: int = 0
) -> SphereSet:
    """Up to ``count`` spheres inside the convex hull of ``vertices`` (body frame, metres).

    Candidates are interior sample points; each radius is the distance to the nearest facet
    plane, minus a hair. Spheres are chosen greedily by how much new volume they cover.
    """
    points = np.asarray(vertices, dtype=float)
    try:
        hull = _hull(points)
    except Exception:  # a flat body has no interior
        return SphereSet(np.zeros((0, 3)), np.zeros(0))
    normals, offsets = hull.equations[:, :3], hull.equations[:, 3]
    rng = np.random.default_rng(seed)
    lo, hi = points.min(axis=0), points.max(axis=0)
    candidates = rng.uniform(lo, hi, size=(4000, 3))
    depth = -(candidates @ normals.T + offsets).max(axis=1)  # distance to the nearest facet
    inside = depth > min_radius
    candidates, depth = candidates[inside], depth[inside] - 1e-6
    probe = rng.uniform(lo, hi, size=(4000, 3))
    probe = probe[(probe @ normals.T + offsets).max(axis=1) < 0]
    order = np.argsort(-depth)[:300]  # the deepest candidates
    candidates, depth = candidates[order], depth[order]
    # covers[i, k]: candidate sphere i contains probe point k.
    covers = np.linalg.norm(candidates[:, None, :] - probe[None, :, :], axis=2) <= depth[:, None]
    chosen: list[int] = []
    covered = np.zeros(len(probe), dtype=bool)
    for _ in range(count):
        if len(candidates) == 0 or len(probe) == 0:
            break
        gains = (covers & ~covered).sum(axis=1)
        best = int(np.argmax(gains))
        if gains[best] == 0:
            break
        chosen.append(best)
        covered |= covers[best]
    chosen_c = [candidates[i] for i in chosen]
    chosen_r = [float(depth[i]) for i in chosen]
    if not chosen_c:
        return SphereSet(np.zeros((0, 3)), np.zeros(0))
    return SphereSet(np.array(chosen_c), np.array(chosen_r))


@functools.lru_cache(maxsize=256)
def _cached_model(
    key: bytes, shape: tuple[int, int], coarse: float, fine: float
) -> tuple[SphereTree, SphereSet]:
    vertices = np.frombuffer(key, dtype=float).reshape(shape)
    tree = outer_sphere_tree(vertices, coarse_radius=coarse, fine_radius=fine)
    return tree, inner_spheres(vertices)


def sphere_model_of_points(
    vertices: np.ndarray, *, coarse_radius: float = 0.08, fine_radius: float = 0.03
) -> tuple[SphereTree, SphereSet]:
    """Outer sphere tree and inner spheres of the convex hull of ``vertices``; cached by the
    vertices and radii."""
    vertices = np.ascontiguousarray(vertices, dtype=float)
    return _cached_model(
        vertices.tobytes(), vertices.shape, float(coarse_radius), float(fine_radius)
    )


# ---------------------------------------------------------------------------- on disk

#: The ``format`` entry of a file written by :func:`save_sphere_models`.
FORMAT = "tamp-spheres/1"


def sphere_cache_path() -> Path:
    """``$TAMP_CACHE_DIR/spheres`` if that variable is set, else ``~/.cache/tamp/spheres``."""
    root = os.environ.get("TAMP_CACHE_DIR")
    base = Path(root).expanduser() if root else Path.home() / ".cache" / "tamp"
    return base / "spheres"


def _rows(spheres: SphereSet) -> np.ndarray:
    return np.column_stack([spheres.centres.reshape(-1, 3), spheres.radii.reshape(-1)])


def _set(rows: np.ndarray) -> SphereSet:
    return SphereSet(np.ascontiguousarray(rows[:, :3]), np.ascontiguousarray(rows[:, 3]))


def save_sphere_models(
    file: Path, models: Sequence[tuple[SphereTree, SphereSet]], *, key: str
) -> None:
    """Write ``models`` (each an outer tree and inner spheres) to ``file`` (.npz) as plain
    arrays, with ``key`` (what they were built from) to be checked on reading.

    Atomic: written to a temporary file in the same folder and renamed into place, so a reader
    never sees half a file. Raises OSError when the folder cannot be written.
    """
    coarse = [_rows(tree.coarse) for tree, _ in models]
    fine = [_rows(f) for tree, _ in models for f in tree.fine]
    inner = [_rows(spheres) for _, spheres in models]

    def starts(blocks: list[np.ndarray]) -> np.ndarray:
        return np.cumsum([0] + [len(b) for b in blocks], dtype=np.int64)

    def rows(blocks: list[np.ndarray]) -> np.ndarray:
        return np.concatenate(blocks) if blocks else np.zeros((0, 4))

    arrays = {
        "format": np.array(FORMAT),
        "key": np.array(key),
        "coarse": rows(coarse),
        "coarse_start": starts(coarse),  # model m's coarse spheres: rows [start[m], start[m+1])
        "fine": rows(fine),
        "fine_start": starts(fine),  # coarse sphere k's fine spheres, k counted over all models
        "inner": rows(inner),
        "inner_start": starts(inner),
    }
    file.parent.mkdir(parents=True, exist_ok=True)
    fd, partial = tempfile.mkstemp(dir=file.parent, prefix=f".{file.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as out:
            np.savez(out, allow_pickle=False, **arrays)
        os.chmod(partial, 0o644)  # mkstemp makes it private; the cache is for every user
        os.replace(partial, file)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(partial)
        raise


def load_sphere_models(file: Path, *, key: str) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """The models :func:`save_sphere_models` wrote to ``file`` under ``key``.

    Raises OSError when the file cannot be read and ValueError when it is not such a file
    (damaged, another format, another key, arrays that do not fit together)."""
    try:
        with np.load(file, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except OSError:
        raise
    except Exception as error:  # zipfile and numpy raise many kinds for a damaged file
        raise ValueError(f"{file}: not a sphere model file ({error})") from None
    try:
        if str(arrays["format"]) != FORMAT or str(arrays["key"]) != key:
            raise ValueError(f"{file}: another format or key")
        coarse, fine, inner = arrays["coarse"], arrays["fine"], arrays["inner"]
        c_start, f_start, i_start = (
            arrays["coarse_start"],
            arrays["fine_start"],
            arrays["inner_start"],
        )
    except KeyError as error:
        raise ValueError(f"{file}: no array {error.args[0]!r}") from None
    for name, rows in (("coarse", coarse), ("fine", fine), ("inner", inner)):
        if rows.dtype != np.float64 or rows.ndim != 2 or rows.shape[1] != 4:
            raise ValueError(f"{file}: {name} is not an (N, 4) float array")
        if not np.isfinite(rows).all() or (rows[:, 3] < 0).any():
            raise ValueError(f"{file}: {name} has non-finite values or negative radii")
    for start, rows, count in (
        (c_start, coarse, len(i_start) - 1),
        (f_start, fine, len(coarse)),
        (i_start, inner, len(c_start) - 1),
    ):
        ok = start.dtype == np.int64 and start.ndim == 1 and len(start) == count + 1
        if not ok or start[0] != 0 or start[-1] != len(rows) or (np.diff(start) < 0).any():
            raise ValueError(f"{file}: the sphere offsets do not fit the spheres")
    models = []
    for m in range(len(c_start) - 1):
        first, last = int(c_start[m]), int(c_start[m + 1])
        tree = SphereTree(
            _set(coarse[first:last]),
            tuple(_set(fine[f_start[k] : f_start[k + 1]]) for k in range(first, last)),
        )
        models.append((tree, _set(inner[i_start[m] : i_start[m + 1]])))
    return tuple(models)
