"""What a physics replay found for one solution: :class:`PhysicsRecord` and
:class:`PhysicsTrack`, values of the solution file's format (:mod:`tamp.solution_file.physics`),
re-exported here for existing callers."""

from tamp.solution_file.physics import VERDICTS as VERDICTS
from tamp.solution_file.physics import PhysicsRecord as PhysicsRecord
from tamp.solution_file.physics import PhysicsTrack as PhysicsTrack

__all__ = ["VERDICTS", "PhysicsRecord", "PhysicsTrack"]
