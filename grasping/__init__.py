"""Grasp synthesis with simulated stability checks, and the grasp database.

The grasp-generating stage calls :func:`best_grasps`::

    from grasping import GraspObject, best_grasps
    from tamp.core.shapes import Cylinder

    bottle = GraspObject(Cylinder(0.035, 0.20), mass=0.5, friction=0.5)
    found = best_grasps(bottle, 5, approach_O=(0, 0, -1))  # from above, within 30 deg
    for grasp in found.grasps:
        grasp.X_OG, grasp.finger_positions, grasp.score

Candidates (:func:`generate_candidates`) are tried in pybullet (:func:`run_trial`), in parallel
(:class:`TrialPool`), and kept in a :class:`GraspDatabase` on disk. See ``docs/grasping.md``.
"""

from grasping.api import GraspSet as GraspSet
from grasping.api import best_grasps as best_grasps
from grasping.api import build_grasps as build_grasps
from grasping.candidates import CandidateSet as CandidateSet
from grasping.candidates import CandidateSettings as CandidateSettings
from grasping.candidates import GraspCandidate as GraspCandidate
from grasping.candidates import generate_candidates as generate_candidates
from grasping.database import Grasp as Grasp
from grasping.database import GraspDatabase as GraspDatabase
from grasping.database import default_database_path as default_database_path
from grasping.evaluate import CandidateResult as CandidateResult
from grasping.evaluate import TrialPool as TrialPool
from grasping.evaluate import evaluate_candidates as evaluate_candidates
from grasping.gripper import GripperGeometry as GripperGeometry
from grasping.gripper import GripperModel as GripperModel
from grasping.gripper import load_gripper as load_gripper
from grasping.objects import GraspObject as GraspObject
from grasping.trial import TrialResult as TrialResult
from grasping.trial import TrialSettings as TrialSettings
from grasping.trial import run_trial as run_trial

__all__ = [
    "CandidateResult",
    "CandidateSet",
    "CandidateSettings",
    "Grasp",
    "GraspCandidate",
    "GraspDatabase",
    "GraspObject",
    "GraspSet",
    "GripperGeometry",
    "GripperModel",
    "TrialPool",
    "TrialResult",
    "TrialSettings",
    "best_grasps",
    "build_grasps",
    "default_database_path",
    "evaluate_candidates",
    "generate_candidates",
    "load_gripper",
    "run_trial",
]
