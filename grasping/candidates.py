"""Grasp candidates for boxes, cylinders, spheres and meshes.

A candidate is a pose ``X_OG`` of the gripper's tool frame G in the object frame O, a pre-grasp
opening (the distance between the finger pads before closing, m), and the approach direction
(the way the tool moves towards the object, a unit vector in O).

Every generator proposes a grasp centre (the point between the intended contacts), an approach
direction and a closing axis, and hands them to one fit (:func:`_fit`) that measures the object
against the gripper model with points sampled on the object's surface:

- the depth: the contacts sit at the middle of the pads unless the palm would come within
  ``palm_margin`` of the object, in which case the hand backs off (and the candidate is dropped
  if the contacts would then miss the pads);
- the width: the object's extent along the closing axis between the fingers; the grasp is
  re-centred on it, dropped if it does not fit with ``min_clearance`` per side, and the
  pre-grasp opening leaves ``clearance`` per side where the gripper opens that far.

Per shape (frames: O as in :mod:`tamp.core.shapes`; gravity acts along -z of O in the trials):

- cylinders: side grasps around the axis (``side_yaws`` angles, ``side_heights`` heights,
  ``side_elevations`` approach angles tilted down from horizontal) and top grasps (approach
  along -z, ``top_yaws`` closing directions);
- boxes: every face pair that fits, approached from the four sides around its closing axis,
  with ``box_offsets`` offsets along the pads' lateral axis;
- spheres: ``sphere_directions`` approach directions (a Fibonacci set) times ``sphere_rolls``
  closing directions;
- meshes: antipodal point pairs on the surface of the convex hull (the trials simulate the hull),
  with the friction-cone test (half-angle ``atan(mu)``, mu = object x finger friction) and the
  width within the span, then ``mesh_approaches`` approach directions around each closing axis.

An object too wide for the gripper gives no candidates and a message that says so.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np

from grasping.gripper import GripperModel
from grasping.objects import GraspObject, describe_shape, hull_of
from tamp.core.shapes import Box, Cylinder, Mesh, Shape, Sphere
from tamp.core.transforms import make_pose, quat_wxyz_from_rotation

__all__ = ["CandidateSet", "CandidateSettings", "GraspCandidate", "generate_candidates"]

#: Contacts must lie at least this far (m) inside the pads' ends along the approach axis.
_PAD_TOLERANCE = 1e-3


@dataclass(frozen=True)
class CandidateSettings:
    """How candidates are proposed. Lengths in m, angles in rad.

    ``clearance``: gap per side between pad and object at the pre-grasp opening (when the
    gripper opens that far). ``min_clearance``: the smallest gap per side for the object to fit.
    ``palm_margin``: closest approach of the palm to the object. The counts are described in
    the module docstring. ``mesh_samples``: surface points for antipodal sampling;
    ``mesh_pairs``: antipodal pairs kept (the best by friction-cone margin, spread out);
    ``sample_seed``: seed of the surface sampling (candidates are deterministic).
    """

    clearance: float = 0.005
    min_clearance: float = 0.002
    palm_margin: float = 0.005
    side_yaws: int = 8
    side_heights: int = 3
    side_elevations: tuple[float, ...] = (0.0, math.radians(30.0))
    top_yaws: int = 4
    box_offsets: int = 3
    sphere_directions: int = 10
    sphere_rolls: int = 2
    mesh_samples: int = 400
    mesh_pairs: int = 12
    mesh_approaches: int = 4
    sample_seed: int = 0

    def key(self) -> dict:
        """JSON-ready form for the database key."""
        data = asdict(self)
        data["side_elevations"] = [round(v, 9) for v in self.side_elevations]
        return data


@dataclass(frozen=True)
class GraspCandidate:
    """One candidate grasp.

    ``index``: position in the object's candidate list (it seeds the candidate's trials).
    ``kind``: ``side``, ``top``, ``face``, ``sphere`` or ``antipodal``. ``p_OG`` (m) and
    ``quat_OG_wxyz``: the tool frame's pose in O. ``opening``: pre-grasp distance between the
    pads (m). ``object_width``: the object's extent between the pads (m). ``approach_O`` and
    ``closing_O``: unit vectors in O.
    """

    index: int
    kind: str
    p_OG: tuple[float, float, float]
    quat_OG_wxyz: tuple[float, float, float, float]
    opening: float
    object_width: float
    approach_O: tuple[float, float, float]
    closing_O: tuple[float, float, float]

    @property
    def X_OG(self) -> np.ndarray:
        """The tool frame's pose in O as a 4x4 matrix."""
        return make_pose(self.p_OG, self.quat_OG_wxyz)


@dataclass(frozen=True)
class CandidateSet:
    """The candidates of one object; ``message`` says why there are none (empty otherwise)."""

    candidates: tuple[GraspCandidate, ...]
    message: str = ""


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _perpendicular(v: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to ``v``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return _unit(np.cross(v, helper))


def _fibonacci_sphere(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = math.pi * (3.0 - math.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _grid(lo: float, hi: float, spacing: float) -> np.ndarray:
    count = max(2, min(60, math.ceil((hi - lo) / spacing) + 1))
    return np.linspace(lo, hi, count)


@functools.lru_cache(maxsize=64)
def surface_points(shape: Shape, spacing: float = 0.004) -> np.ndarray:
    """Points (N, 3) on the surface of ``shape`` in O, about ``spacing`` (m) apart; for a mesh,
    on its convex hull. Deterministic."""
    if isinstance(shape, Box):
        hx, hy, hz = (s / 2.0 for s in shape.size)
        half = (hx, hy, hz)
        faces = []
        for axis in range(3):
            u, v = [a for a in range(3) if a != axis]
            gu, gv = np.meshgrid(
                _grid(-half[u], half[u], spacing), _grid(-half[v], half[v], spacing)
            )
            for sign in (-1.0, 1.0):
                pts = np.zeros((gu.size, 3))
                pts[:, u] = gu.ravel()
                pts[:, v] = gv.ravel()
                pts[:, axis] = sign * half[axis]
                faces.append(pts)
        points = np.vstack(faces)
    elif isinstance(shape, Cylinder):
        r, h = shape.radius, shape.length / 2.0
        n_theta = max(24, min(180, math.ceil(2 * math.pi * r / spacing)))
        theta = np.linspace(0.0, 2 * math.pi, n_theta, endpoint=False)
        zs = _grid(-h, h, spacing)
        tt, zz = np.meshgrid(theta, zs)
        side = np.column_stack([r * np.cos(tt.ravel()), r * np.sin(tt.ravel()), zz.ravel()])
        caps = []
        for radius in _grid(0.0, r, spacing):
            k = max(1, math.ceil(2 * math.pi * radius / spacing))
            a = np.linspace(0.0, 2 * math.pi, k, endpoint=False)
            ring = np.column_stack([radius * np.cos(a), radius * np.sin(a)])
            for z in (-h, h):
                caps.append(np.column_stack([ring, np.full(len(ring), z)]))
        points = np.vstack([side, *caps])
    elif isinstance(shape, Sphere):
        n = max(200, min(6000, math.ceil(4 * math.pi * shape.radius**2 / spacing**2)))
        points = _fibonacci_sphere(n) * shape.radius
    else:
        vertices, faces = hull_of(shape)
        points, _ = _sample_hull(vertices, faces, 3000, np.random.default_rng(0))
        points = np.vstack([vertices, points])
    points.setflags(write=False)
    return points


def _sample_hull(
    vertices: np.ndarray, faces: np.ndarray, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted random points on a convex hull and their outward unit normals."""
    tri = vertices[faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = np.linalg.norm(cross, axis=1)
    keep = area > 1e-12
    tri, cross, area = tri[keep], cross[keep], area[keep]
    normals = cross / area[:, None]
    outward = np.einsum("ij,ij->i", normals, tri.mean(axis=1) - vertices.mean(axis=0)) >= 0.0
    normals[~outward] *= -1.0
    chosen = rng.choice(len(tri), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    t = tri[chosen]
    points = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    return points, normals[chosen]


@dataclass(frozen=True)
class _Proposal:
    kind: str
    centre: np.ndarray
    approach: np.ndarray
    closing: np.ndarray


def _fit(
    proposal: _Proposal,
    points: np.ndarray,
    gripper: GripperModel,
    settings: CandidateSettings,
) -> tuple[str, dict | None]:
    """Place the gripper for a proposal: returns ``("ok", fields)`` or ``(reason, None)``."""
    a = _unit(proposal.approach)
    c = _unit(proposal.closing - (proposal.closing @ a) * a)
    lat = np.cross(a, c)
    rel = points - proposal.centre
    A, C, L = rel @ a, rel @ c, rel @ lat
    margin = settings.palm_margin

    pad_lo, pad_hi = gripper.pad_approach
    finger_lo, finger_hi = gripper.finger_approach
    lateral_reach = gripper.finger_lateral + margin
    max_width = gripper.width_open - 2.0 * settings.min_clearance

    def between_fingers(d: float) -> np.ndarray:
        """Points the fingers would sweep with the tool at ``centre + d * approach``."""
        inside = (A - d >= finger_lo) & (A - d <= finger_hi)
        return inside & (np.abs(L) <= lateral_reach)

    d = -(pad_lo + pad_hi) / 2.0  # contacts on the middle of the pads
    # Too wide where the pads would touch it: that is the reason, whatever the palm says.
    preferred = between_fingers(d)
    if preferred.any() and float(np.ptp(C[preferred])) > max_width:
        return "wide", None
    if gripper.linkage:  # knuckles between the fingers: the palm's front line by line
        # only points that could pull d back: a front is at most the palm's reach, so a point
        # with A - reach >= d cannot (on the xArm's bottle, 4 of 5 surface points)
        near = np.flatnonzero(A < d + gripper.palm_reach(margin) + 1e-6)
        front = gripper.palm_front(C[near], L[near], margin)
        hit = np.isfinite(front)
        if hit.any():
            d = min(d, float((A[near][hit] - front[hit]).min()))
    else:
        box = gripper.palm_box  # triad coordinates: (approach, closing, lateral) min then max
        in_palm = (C >= box[1] - margin) & (C <= box[4] + margin)
        in_palm &= (L >= box[2] - margin) & (L <= box[5] + margin)
        if in_palm.any():
            d = min(d, float(A[in_palm].min()) - gripper.palm_approach - margin)
    if -d > pad_hi - _PAD_TOLERANCE:
        return "palm", None  # backing the palm off would leave the contacts beyond the pads

    between = between_fingers(d)
    if not between.any():
        return "empty", None
    c_lo, c_hi = float(C[between].min()), float(C[between].max())
    width = c_hi - c_lo
    if width > max_width:
        return "wide", None
    centre = proposal.centre + (c_lo + c_hi) / 2.0 * c
    opening = min(gripper.width_open, width + 2.0 * settings.clearance)

    R_O_triad = np.column_stack([a, c, lat])
    R_OG = R_O_triad @ gripper.R_G_triad.T
    p_OG = centre + d * a
    return "ok", {
        "kind": proposal.kind,
        "p_OG": tuple(float(v) for v in p_OG),
        "quat_OG_wxyz": tuple(float(v) for v in quat_wxyz_from_rotation(R_OG)),
        "opening": float(opening),
        "object_width": float(width),
        "approach_O": tuple(float(v) for v in a),
        "closing_O": tuple(float(v) for v in c),
    }


def _cylinder_proposals(
    shape: Cylinder, gripper: GripperModel, settings: CandidateSettings
) -> list[_Proposal]:
    proposals = []
    h = shape.length / 2.0
    reach = max(0.0, h - gripper.pad_lateral - settings.palm_margin)
    heights = (
        np.linspace(-reach, reach, settings.side_heights) if settings.side_heights > 1 else [0.0]
    )
    z = np.array([0.0, 0.0, 1.0])
    for elevation in settings.side_elevations:
        for height in heights:
            for k in range(settings.side_yaws):
                theta = 2.0 * math.pi * k / settings.side_yaws
                radial = np.array([math.cos(theta), math.sin(theta), 0.0])
                approach = -math.cos(elevation) * radial - math.sin(elevation) * z
                closing = np.array([-math.sin(theta), math.cos(theta), 0.0])
                proposals.append(
                    _Proposal("side", np.array([0.0, 0.0, float(height)]), approach, closing)
                )
    pad_length = gripper.pad_approach[1] - gripper.pad_approach[0]
    depth = min(h, pad_length / 2.0 + settings.palm_margin)
    for k in range(settings.top_yaws):
        phi = math.pi * k / settings.top_yaws
        proposals.append(
            _Proposal(
                "top",
                np.array([0.0, 0.0, h - depth]),
                -z,
                np.array([math.cos(phi), math.sin(phi), 0.0]),
            )
        )
    return proposals


def _box_proposals(
    shape: Box, gripper: GripperModel, settings: CandidateSettings
) -> list[_Proposal]:
    proposals = []
    half = np.asarray(shape.size) / 2.0
    pad_centre = sum(gripper.pad_approach) / 2.0
    reach = pad_centre - gripper.palm_approach - settings.palm_margin  # contact line to palm
    axes = np.eye(3)
    for closing_axis in range(3):
        for approach_axis in range(3):
            if approach_axis == closing_axis:
                continue
            lateral_axis = 3 - closing_axis - approach_axis
            spread = half[lateral_axis] - gripper.pad_lateral - settings.palm_margin
            offsets = (
                np.linspace(-spread, spread, settings.box_offsets)
                if spread > 0 and settings.box_offsets > 1
                else [0.0]
            )
            for sign in (1.0, -1.0):  # the hand comes from the +sign side, moving along -sign
                depth = min(half[approach_axis], reach)
                for offset in offsets:
                    centre = (sign * (half[approach_axis] - depth)) * axes[approach_axis]
                    centre = centre + offset * axes[lateral_axis]
                    proposals.append(
                        _Proposal("face", centre, -sign * axes[approach_axis], axes[closing_axis])
                    )
    return proposals


def _sphere_proposals(
    shape: Sphere, gripper: GripperModel, settings: CandidateSettings
) -> list[_Proposal]:
    proposals = []
    for direction in _fibonacci_sphere(settings.sphere_directions):
        approach = -direction
        u = _perpendicular(approach)
        v = np.cross(approach, u)
        for k in range(settings.sphere_rolls):
            angle = math.pi * k / settings.sphere_rolls
            closing = math.cos(angle) * u + math.sin(angle) * v
            proposals.append(_Proposal("sphere", np.zeros(3), approach, closing))
    return proposals


def _mesh_proposals(
    shape: Mesh, obj: GraspObject, gripper: GripperModel, settings: CandidateSettings
) -> tuple[list[_Proposal], str]:
    vertices, faces = hull_of(shape)
    rng = np.random.default_rng(settings.sample_seed)
    points, normals = _sample_hull(vertices, faces, settings.mesh_samples, rng)
    mu = obj.friction * gripper.finger_friction
    cos_cone = math.cos(min(math.atan(mu), math.radians(89.0))) - 1e-6
    max_width = gripper.width_open - 2.0 * settings.min_clearance

    delta = points[None, :, :] - points[:, None, :]  # from point i to point j
    dist = np.linalg.norm(delta, axis=2)
    np.fill_diagonal(dist, np.inf)
    line = delta / dist[:, :, None]
    cos_i = -np.einsum("ijk,ik->ij", line, normals)  # finger at i pushes along +line
    cos_j = np.einsum("ijk,jk->ij", line, normals)  # finger at j pushes along -line
    ok = (cos_i >= cos_cone) & (cos_j >= cos_cone) & (dist > 2e-3)
    ok &= np.triu(np.ones_like(ok, dtype=bool), k=1)
    antipodal = ok & (dist <= max_width)
    if not antipodal.any():
        if ok.any():
            narrowest = float(dist[ok].min())
            opens = gripper.width_open * 1000
            return [], (
                f"every antipodal pair is too wide for the gripper (narrowest "
                f"{narrowest * 1000:.1f} mm, the gripper opens to {opens:.1f} mm)"
            )
        return [], "no antipodal point pairs within the friction cone"
    i_idx, j_idx = np.nonzero(antipodal)
    quality = np.minimum(cos_i[i_idx, j_idx], cos_j[i_idx, j_idx])
    order = np.argsort(-quality, kind="stable")
    kept: list[tuple[np.ndarray, np.ndarray]] = []
    for n in order:
        centre = (points[i_idx[n]] + points[j_idx[n]]) / 2.0
        axis = line[i_idx[n], j_idx[n]]
        if any(
            np.linalg.norm(centre - c) < 0.01 and abs(float(axis @ x)) > math.cos(math.radians(20))
            for c, x in kept
        ):
            continue
        kept.append((centre, axis))
        if len(kept) >= settings.mesh_pairs:
            break
    proposals = []
    for centre, axis in kept:
        u = _perpendicular(axis)
        v = np.cross(axis, u)
        for k in range(settings.mesh_approaches):
            angle = 2.0 * math.pi * k / settings.mesh_approaches
            approach = math.cos(angle) * u + math.sin(angle) * v
            proposals.append(_Proposal("antipodal", centre, approach, axis))
    return proposals, ""


def generate_candidates(
    obj: GraspObject,
    gripper: GripperModel,
    settings: CandidateSettings | None = None,
) -> CandidateSet:
    """All candidates for ``obj`` with ``gripper``, in a deterministic order.

    Returns an empty set with a message when the object is too wide for the gripper (or every
    proposal is rejected for another reason, which the message names).
    """
    settings = settings or CandidateSettings()
    shape = obj.shape
    note = ""
    if isinstance(shape, Cylinder):
        proposals = _cylinder_proposals(shape, gripper, settings)
    elif isinstance(shape, Box):
        proposals = _box_proposals(shape, gripper, settings)
    elif isinstance(shape, Sphere):
        proposals = _sphere_proposals(shape, gripper, settings)
    else:
        proposals, note = _mesh_proposals(shape, obj, gripper, settings)
    points = surface_points(shape)
    candidates: list[GraspCandidate] = []
    rejected = {"wide": 0, "palm": 0, "empty": 0}
    for proposal in proposals:
        verdict, fields = _fit(proposal, points, gripper, settings)
        if fields is None:
            rejected[verdict] += 1
            continue
        candidates.append(GraspCandidate(index=len(candidates), **fields))
    if candidates:
        return CandidateSet(tuple(candidates))
    what = describe_shape(shape)
    if note:
        message = f"no grasp candidates for {what} with {gripper.name}: {note}"
    elif rejected["wide"] and rejected["wide"] >= rejected["palm"]:
        message = (
            f"no grasp candidates for {what}: the object is too wide for {gripper.name} in every "
            f"tried direction (the gripper opens to {gripper.width_open * 1000:.1f} mm and needs "
            f"{settings.min_clearance * 1000:.1f} mm clearance per side)"
        )
    else:
        message = (
            f"no grasp candidates for {what} with {gripper.name}: "
            f"{rejected['wide']} too wide, {rejected['palm']} with the palm in the way, "
            f"{rejected['empty']} with nothing between the fingers"
        )
    return CandidateSet((), message)
