"""The solution file's format: one JSON document with everything a planning run produced.

``"format": "tamp-solution/1"``; the layout is documented in docs/solution_file.md. The viewer,
the physics replay and any outside checker read only this file, through this package, which
imports only the kernel (``tamp``): reading a file loads neither the stage framework nor a
planner. The writer of a planned task is :mod:`stages.record`, beside the framework.

- the typed values (:mod:`~tamp.solution_file.records`): :class:`SolutionFile` and its parts;
  the segment values :class:`SceneChange`, :class:`Marker`, :class:`Controller` and the physics
  replay's :class:`PhysicsRecord`;
- the validating reader (:mod:`~tamp.solution_file.reader`): :func:`read_solution_file`,
  :func:`parse_solution_document` (an error names the file, the JSON path and what was
  expected);
- storage (:mod:`~tamp.solution_file.storage`): :func:`add_physics` stores a physics replay's
  results in an existing file, atomically.
"""

from tamp.solution_file.controller import Controller as Controller
from tamp.solution_file.physics import PhysicsRecord as PhysicsRecord
from tamp.solution_file.physics import PhysicsTrack as PhysicsTrack
from tamp.solution_file.reader import parse_solution_document as parse_solution_document
from tamp.solution_file.reader import read_solution_file as read_solution_file
from tamp.solution_file.records import FORMAT as FORMAT
from tamp.solution_file.records import SEGMENT_KINDS as SEGMENT_KINDS
from tamp.solution_file.records import RobotInfo as RobotInfo
from tamp.solution_file.records import Segment as Segment
from tamp.solution_file.records import SolutionFile as SolutionFile
from tamp.solution_file.records import SolutionRecord as SolutionRecord
from tamp.solution_file.records import StageRecord as StageRecord
from tamp.solution_file.records import StateRecord as StateRecord
from tamp.solution_file.records import TaskInfo as TaskInfo
from tamp.solution_file.storage import add_physics as add_physics
from tamp.solution_file.values import Marker as Marker
from tamp.solution_file.values import SceneChange as SceneChange

__all__ = [
    "FORMAT",
    "SEGMENT_KINDS",
    "Controller",
    "Marker",
    "PhysicsRecord",
    "PhysicsTrack",
    "RobotInfo",
    "SceneChange",
    "Segment",
    "SolutionFile",
    "SolutionRecord",
    "StageRecord",
    "StateRecord",
    "TaskInfo",
    "add_physics",
    "parse_solution_document",
    "read_solution_file",
]
