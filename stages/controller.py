"""How a segment of a solution is to be driven: :class:`Controller`, a value of the solution
file's format (:mod:`tamp.solution_file.controller`), re-exported here for the stages that set
one."""

from tamp.solution_file.controller import CONTROLLER_TYPES as CONTROLLER_TYPES
from tamp.solution_file.controller import Controller as Controller

__all__ = ["CONTROLLER_TYPES", "Controller"]
