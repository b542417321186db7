"""Grasp candidates for primitives and meshes, and what is refused; the candidates for every
built-in robot's hand (the Panda's parallel fingers, the xArm 6's linkage)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from grasping.candidates import CandidateSettings, generate_candidates
from grasping.gripper import GripperModel
from grasping.objects import GraspObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.errors import InputError


def test_tool_frame_axes_match_the_candidate(
    builtin_hand: GripperModel, bottle: GraspObject
) -> None:
    """X_OG maps the gripper's approach and closing axes onto the candidate's, in O."""
    for candidate in generate_candidates(bottle, builtin_hand).candidates:
        R_OG = candidate.X_OG[:3, :3]

        assert pytest.approx(candidate.approach_O, abs=1e-9) == R_OG @ builtin_hand.approach_G
        assert pytest.approx(candidate.closing_O, abs=1e-9) == R_OG @ builtin_hand.closing_G


def test_bottle_side_and_top_grasps(builtin_hand: GripperModel, bottle: GraspObject) -> None:
    """The bottle gets side grasps around its axis and top grasps, all squeezing its diameter."""
    candidates = generate_candidates(bottle, builtin_hand).candidates
    kinds = {c.kind for c in candidates}
    side = [c for c in candidates if c.kind == "side"]

    assert {"side", "top"} == kinds
    assert 8 * 3 <= len(side)
    for c in candidates:
        assert math.isclose(0.0, c.closing_O[2], abs_tol=1e-9)  # closing across the axis
        assert math.isclose(0.07, c.object_width, abs_tol=2e-4)
        assert 0.07 + 2 * 0.002 <= c.opening <= builtin_hand.width_open + 1e-12
    top = [c for c in candidates if c.kind == "top"]
    assert all(pytest.approx((0.0, 0.0, -1.0)) == c.approach_O for c in top)
    assert [c.index for c in candidates] == list(range(len(candidates)))


def test_palm_stays_clear_of_the_object(builtin_hand: GripperModel, bottle: GraspObject) -> None:
    """No side grasp brings the palm within its margin (5 mm) of the bottle, to within the
    resolution of the surface sampling (0.2 mm): a parallel hand's flat palm measured along
    the approach axis, a linkage's palm (its knuckles reach between the fingers) line by line
    at points all round the bottle's side."""
    hand, r = builtin_hand, bottle.shape.radius
    angle, height = np.meshgrid(np.linspace(0, 2 * np.pi, 180), np.linspace(-0.1, 0.1, 41))
    p_O = np.column_stack([r * np.cos(angle.ravel()), r * np.sin(angle.ravel()), height.ravel()])
    triad = np.array([hand.approach_G, hand.closing_G, hand.lateral_G])
    margin = 0.005 - 2e-4
    lines_on_the_palm = 0
    for c in generate_candidates(bottle, hand).candidates:
        if c.kind != "side" or c.approach_O[2] != 0.0:
            continue
        if hand.linkage:
            X_GO = np.linalg.inv(c.X_OG)
            A, C, L = triad @ (X_GO[:3, :3] @ p_O.T + X_GO[:3, 3:])
            near = A < hand.palm_reach(margin) + 1e-6  # the others are beyond the palm
            front = hand.palm_front(C[near], L[near], margin)
            lines_on_the_palm += int(np.isfinite(front).sum())

            assert (A[near] >= front).all(), c.index
            continue
        axis_in_G = np.linalg.inv(c.X_OG) @ np.array([0.0, 0.0, c.p_OG[2], 1.0])
        nearest = float(axis_in_G[:3] @ hand.approach_G) - r

        assert hand.palm_approach + 0.005 - 2e-4 <= nearest
    assert lines_on_the_palm > 0 or not hand.linkage  # the check saw the palm


def test_box_uses_only_face_pairs_that_fit(builtin_hand: GripperModel) -> None:
    """A 5 x 20 x 20 cm box is squeezed only across its 5 cm, from four sides."""
    box = GraspObject(Box((0.05, 0.20, 0.20)), mass=0.3)
    candidates = generate_candidates(box, builtin_hand).candidates

    assert candidates
    assert all(math.isclose(1.0, abs(c.closing_O[0]), abs_tol=1e-9) for c in candidates)
    approaches = {tuple(np.round(c.approach_O, 6)) for c in candidates}
    assert {(0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)} == approaches


def test_sphere_candidates_pass_through_the_centre(builtin_hand: GripperModel) -> None:
    """Sphere grasps close across a diameter from several directions."""
    ball = GraspObject(Sphere(0.03), mass=0.1)
    candidates = generate_candidates(
        ball, builtin_hand, CandidateSettings(sphere_directions=6)
    ).candidates

    assert 12 == len(candidates)
    for c in candidates:
        assert math.isclose(0.06, c.object_width, abs_tol=2e-4)


def test_too_wide_object_gets_no_candidates_and_a_message(builtin_hand: GripperModel) -> None:
    """A 10 cm cylinder gets no candidates, and the message says it is too wide."""
    wide = GraspObject(Cylinder(0.05, 0.1), mass=0.3)

    found = generate_candidates(wide, builtin_hand)

    assert () == found.candidates
    assert "too wide" in found.message
    assert f"{builtin_hand.width_open * 1000:.1f} mm" in found.message


def test_mesh_antipodal_candidates(builtin_hand: GripperModel, tmp_path: Path) -> None:
    """A capsule mesh gets antipodal candidates whose width fits the gripper."""
    path = tmp_path / "capsule.stl"
    trimesh.creation.capsule(height=0.06, radius=0.025).export(path)
    capsule = GraspObject(Mesh(str(path)), mass=0.2, friction=0.5)

    candidates = generate_candidates(capsule, builtin_hand).candidates

    assert candidates
    assert {"antipodal"} == {c.kind for c in candidates}
    assert all(c.object_width <= builtin_hand.width_open - 0.004 for c in candidates)
    assert generate_candidates(capsule, builtin_hand).candidates == candidates


def test_mesh_too_wide_everywhere(builtin_hand: GripperModel, tmp_path: Path) -> None:
    """A 12 cm icosphere has antipodal pairs, all too wide: no candidates, and why."""
    path = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=2, radius=0.06).export(path)

    found = generate_candidates(GraspObject(Mesh(str(path)), mass=0.2), builtin_hand)

    assert () == found.candidates
    assert "too wide" in found.message


def test_broken_mesh_names_the_file_and_the_reason(tmp_path: Path) -> None:
    """A mesh file that does not load is an InputError naming the file."""
    path = tmp_path / "broken.obj"
    path.write_text("this is not a mesh\n")

    with pytest.raises(InputError, match=r"broken\.obj"):
        GraspObject(Mesh(str(path)), mass=0.2)


@pytest.mark.parametrize("mass", [0.0, -0.5, float("nan")])
def test_mass_must_be_positive(mass: float) -> None:
    """Zero, negative or NaN mass is an InputError that names the mass."""
    with pytest.raises(InputError, match="mass"):
        GraspObject(Cylinder(0.035, 0.2), mass=mass)


def test_negative_friction_is_refused() -> None:
    """A negative friction coefficient is an InputError."""
    with pytest.raises(InputError, match="friction"):
        GraspObject(Cylinder(0.035, 0.2), mass=0.5, friction=-0.1)


def test_candidates_are_deterministic(builtin_hand: GripperModel, bottle: GraspObject) -> None:
    """Generating twice gives the same candidates."""
    assert generate_candidates(bottle, builtin_hand) == generate_candidates(bottle, builtin_hand)
