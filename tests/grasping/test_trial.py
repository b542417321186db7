"""Stability trials in pybullet: what holds, what fails, and that results are reproducible."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import trimesh

from grasping._bullet import connect_direct, pybullet
from grasping.candidates import GraspCandidate, generate_candidates
from grasping.evaluate import evaluate_candidate, evaluate_candidates
from grasping.gripper import GripperModel
from grasping.objects import GraspObject
from grasping.trial import TrialSettings, run_trial
from tamp.core.shapes import Box, Mesh

QUICK = TrialSettings(trials=2)


def _moved(candidate: GraspCandidate, shift_O: np.ndarray) -> GraspCandidate:
    return dataclasses.replace(
        candidate, p_OG=tuple(float(v) for v in np.add(candidate.p_OG, shift_O))
    )


def test_centred_side_grasp_on_the_bottle_holds(
    panda_hand: GripperModel, bottle: GraspObject, centred_side_grasp: GraspCandidate
) -> None:
    """A centred side grasp on the 0.5 kg bottle holds through lift and shake, with noise."""
    result = evaluate_candidate(panda_hand, bottle, centred_side_grasp, QUICK, seed=0)

    assert result.holds
    assert [True, True] == [t.held for t in result.trials]
    assert all(t.slip_translation < 0.005 for t in result.trials)
    assert 0.5 < result.score <= 1.0


@pytest.mark.parametrize(
    ("label", "shift"),
    [("hand backed off 6 cm", None), ("fingers above the top", np.array([0.0, 0.0, 0.13]))],
)
def test_fingers_beside_the_object_fail(
    panda_hand: GripperModel,
    bottle: GraspObject,
    centred_side_grasp: GraspCandidate,
    label: str,
    shift: np.ndarray | None,
) -> None:
    """Fingers that close beside the bottle, not around it, grasp nothing."""
    if shift is None:
        shift = -0.06 * np.asarray(centred_side_grasp.approach_O)
    beside = _moved(centred_side_grasp, shift)

    result = run_trial(panda_hand, bottle, beside, QUICK, 0, noise=False)

    assert (False, 0.0) == (result.held, result.score), label
    assert "closed on nothing" == result.reason


@pytest.mark.parametrize(("offset", "holds"), [(0.01, True), (0.03, False)])
def test_finger_inside_the_object_approaches_and_pushes(
    panda_hand: GripperModel,
    bottle: GraspObject,
    centred_side_grasp: GraspCandidate,
    offset: float,
    holds: bool,
) -> None:
    """With a finger inside the bottle the hand approaches from clear of it: a finger 1 cm in
    nudges the standing bottle and still grasps it, one 3 cm in pushes it out of reach."""
    inside = _moved(centred_side_grasp, offset * np.asarray(centred_side_grasp.closing_O))
    in_place = run_trial(panda_hand, bottle, centred_side_grasp, QUICK, 0, noise=False)

    result = run_trial(panda_hand, bottle, inside, QUICK, 0, noise=False)

    assert holds == result.held
    assert "intersects" not in result.reason
    assert result.sim_time > (in_place.sim_time if holds else 0.6)


@pytest.mark.parametrize(("force", "holds"), [(3.0, False), (10.0, True)])
def test_grasp_force_against_the_weight(
    panda_hand: GripperModel,
    bottle: GraspObject,
    centred_side_grasp: GraspCandidate,
    force: float,
    holds: bool,
) -> None:
    """Two pads with friction 0.5 hold 4.9 N of bottle with 10 N each, not with 3 N each."""
    settings = TrialSettings(trials=1, grasp_force=force)

    result = run_trial(panda_hand, bottle, centred_side_grasp, settings, 0, noise=False)

    assert holds == result.held
    if not holds:
        assert result.reason.startswith("slipped")


def test_same_seed_gives_the_same_scores(
    panda_hand: GripperModel, bottle: GraspObject, centred_side_grasp: GraspCandidate
) -> None:
    """The same seed reproduces every trial exactly; another seed draws other noise."""
    first = evaluate_candidate(panda_hand, bottle, centred_side_grasp, QUICK, seed=5)
    again = evaluate_candidate(panda_hand, bottle, centred_side_grasp, QUICK, seed=5)
    other = evaluate_candidate(panda_hand, bottle, centred_side_grasp, QUICK, seed=6)

    assert first == again
    assert first.trials != other.trials


def test_results_do_not_depend_on_the_number_of_workers(
    panda_hand: GripperModel, bottle: GraspObject
) -> None:
    """One process or two, the candidates' results are identical and in candidate order."""
    candidates = generate_candidates(bottle, panda_hand).candidates[::12]
    settings = TrialSettings(trials=1)

    alone = evaluate_candidates(panda_hand, bottle, candidates, settings, 3, workers=1)
    pooled = evaluate_candidates(panda_hand, bottle, candidates, settings, 3, workers=2)

    assert alone == pooled
    assert [c.index for c in candidates] == [r.index for r in pooled]


def test_results_on_a_local_ray_are_those_of_one_process(
    panda_hand: GripperModel, bottle: GraspObject
) -> None:
    """The trials as Ray tasks on a local Ray of 2 CPUs (tamp grasps build --ray): the same
    results, in candidate order."""
    pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'tamp[ray]'")
    from grasping.evaluate import TrialPool

    candidates = generate_candidates(bottle, panda_hand).candidates[::12]
    settings = TrialSettings(trials=1)

    alone = evaluate_candidates(panda_hand, bottle, candidates, settings, 3, workers=1)
    with TrialPool(2, ray="") as pool:
        on_ray = pool.evaluate(panda_hand, bottle, candidates, settings, 3, progress=False)

    assert alone == on_ray


def test_another_simulation_in_the_process_does_not_interfere(
    panda_hand: GripperModel, bottle: GraspObject, centred_side_grasp: GraspCandidate
) -> None:
    """A trial gives the same result while another pybullet client is open and stepping."""
    alone = run_trial(panda_hand, bottle, centred_side_grasp, QUICK, 11)
    other = connect_direct()
    try:
        pybullet.setGravity(0, 0, -3.0, physicsClientId=other)
        sphere = pybullet.createCollisionShape(
            pybullet.GEOM_SPHERE, radius=0.1, physicsClientId=other
        )
        pybullet.createMultiBody(1.0, sphere, physicsClientId=other)
        for _ in range(50):
            pybullet.stepSimulation(physicsClientId=other)
        beside = run_trial(panda_hand, bottle, centred_side_grasp, QUICK, 11)
        pybullet.stepSimulation(physicsClientId=other)
    finally:
        pybullet.disconnect(physicsClientId=other)

    assert alone == beside


def test_other_gripper_holds_a_box(jaws: GripperModel) -> None:
    """The two-jaw box gripper from its own config holds a 4 cm box across a face pair."""
    box = GraspObject(Box((0.04, 0.04, 0.06)), mass=0.2, friction=0.6)
    candidates = generate_candidates(box, jaws).candidates
    side = next(c for c in candidates if c.approach_O[2] == 0.0 and abs(c.p_OG[2]) < 1e-9)

    result = run_trial(jaws, box, side, TrialSettings(trials=1), 0, noise=False)

    assert result.held, result.reason


def test_mesh_grasp_holds(panda_hand: GripperModel, tmp_path: Path) -> None:
    """The best antipodal candidate of a capsule mesh holds it."""
    path = tmp_path / "capsule.obj"
    trimesh.creation.capsule(height=0.06, radius=0.025).export(path)
    capsule = GraspObject(Mesh(str(path)), mass=0.2, friction=0.5)
    candidate = generate_candidates(capsule, panda_hand).candidates[0]

    result = run_trial(panda_hand, capsule, candidate, TrialSettings(trials=1), 0, noise=False)

    assert result.held, result.reason


def test_hand_is_held_at_the_grasp_pose(
    panda_hand: GripperModel, bottle: GraspObject, centred_side_grasp: GraspCandidate
) -> None:
    """The constraint, anchored at the tool frame through the hand's centre of mass, holds the
    hand where the grasp says: the fingers' joint frames (URDF link frames, read from pybullet)
    sit 58.4 mm along the hand's z axis, 45 mm behind the tool frame."""
    from grasping.trial import _World

    world = _World(panda_hand, bottle, centred_side_grasp.X_OG, 0.079, QUICK)
    try:
        for _ in range(120):
            world.step()
        origins = [
            pybullet.getLinkState(world.hand, joint, physicsClientId=world.client)[4]
            for joint in world.fingers
        ]
    finally:
        world.close()
    X_WG = world.X_WO0 @ centred_side_grasp.X_OG
    X_WH = X_WG @ np.linalg.inv(panda_hand.pose_HG)
    p_W_expected = X_WH[:3, :3] @ np.array([0.0, 0.0, 0.0584]) + X_WH[:3, 3]

    np.testing.assert_allclose(p_W_expected, np.mean(origins, axis=0), atol=1e-3)


def _centred(gripper: GripperModel, bottle: GraspObject, kind: str) -> GraspCandidate:
    """The bottle's centred side grasp (mid-height, approaching along -x) or a top grasp."""
    for candidate in generate_candidates(bottle, gripper).candidates:
        if kind == "top" and candidate.kind == "top":
            return candidate
        if (
            kind == "side"
            and candidate.kind == "side"
            and abs(candidate.p_OG[2]) < 1e-9
            and abs(candidate.approach_O[0] + 1.0) < 1e-9
        ):
            return candidate
    raise AssertionError(f"no {kind} grasp among the bottle's candidates for {gripper.name}")


@pytest.mark.parametrize("robot", ["panda", "xarm6"])
@pytest.mark.parametrize("kind", ["side", "top"])
def test_every_builtin_gripper_holds_the_bottle(robot: str, kind: str, bottle: GraspObject) -> None:
    """The bottle held from the side and from the top by every built-in gripper (the xArm's
    linkage too: its knuckles coupled and sub-stepped, its pads compliant) through the whole
    protocol, without noise."""
    from grasping.gripper import load_gripper

    gripper = load_gripper(robot, "hand")

    result = run_trial(gripper, bottle, _centred(gripper, bottle, kind), QUICK, 0, noise=False)

    assert (True, "held") == (result.held, result.reason)
    assert result.slip_translation < 0.005


def test_a_linkage_without_sub_steps_is_keyed_apart(bottle: GraspObject) -> None:
    """The sub-steps are part of a linkage gripper's database key, and not of a parallel
    gripper's (whose keys stay as they were)."""
    from grasping.gripper import load_gripper

    xarm, panda = load_gripper("xarm6", "hand"), load_gripper("panda", "hand")
    one = dataclasses.replace(QUICK, linkage_sub_steps=1)

    assert QUICK.key(xarm) != one.key(xarm)
    assert QUICK.key(panda) == one.key(panda)
    assert "linkage_sub_steps" not in QUICK.key(panda)
