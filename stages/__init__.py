"""The stage framework: MoveIt Task Constructor's semantics in Python.

Build a :class:`Task` from stages (generators, propagators, connectors) inside containers
(serial chains, alternatives, fallbacks, mergers, wrappers), then call :meth:`Task.plan`.
See docs/stages.md for the concepts, and :mod:`stages.testing` for scripted mock stages.
"""

from stages.compute import Generator as Generator
from stages.compute import MonitoringGenerator as MonitoringGenerator
from stages.compute import Propagator as Propagator
from stages.connector import Connector as Connector
from stages.connector import default_compatibility as default_compatibility
from stages.container import ContainerBase as ContainerBase
from stages.container import SerialContainer as SerialContainer
from stages.controller import Controller as Controller
from stages.cost_terms import Constant as Constant
from stages.cost_terms import CostTerm as CostTerm
from stages.cost_terms import LambdaCost as LambdaCost
from stages.cost_terms import PathLength as PathLength
from stages.cost_terms import TrajectoryCostTerm as TrajectoryCostTerm
from stages.cost_terms import TrajectoryDuration as TrajectoryDuration
from stages.explain import FailureExplanation as FailureExplanation
from stages.fallbacks import Fallbacks as Fallbacks
from stages.flags import Direction as Direction
from stages.interface import Interface as Interface
from stages.interface import InterfaceState as InterfaceState
from stages.interface import Priority as Priority
from stages.interface import Status as Status
from stages.merger import Merger as Merger
from stages.parallel import Alternatives as Alternatives
from stages.parallel import ParallelContainer as ParallelContainer
from stages.properties import Source as Source
from stages.run_context import RunContext as RunContext
from stages.solution import Solution as Solution
from stages.solution import SolutionSequence as SolutionSequence
from stages.solution import SubTrajectory as SubTrajectory
from stages.solution import WrappedSolution as WrappedSolution
from stages.stage import InitProblem as InitProblem
from stages.stage import Stage as Stage
from stages.stage import StageTreeError as StageTreeError
from stages.stage import TaskStatus as TaskStatus
from stages.stage_jobs import JobStats as JobStats
from stages.stage_jobs import MotionReuse as MotionReuse
from stages.task import Task as Task
from stages.task import TaskResult as TaskResult
from stages.trajectory import JointTrajectory as JointTrajectory
from stages.trajectory import Marker as Marker
from stages.trajectory import SceneChange as SceneChange
from stages.trajectory import merge_trajectories as merge_trajectories
from stages.wrappers import LimitSolutions as LimitSolutions
from stages.wrappers import PassThrough as PassThrough
from stages.wrappers import PredicateFilter as PredicateFilter
from stages.wrappers import Wrapper as Wrapper

__all__ = [
    "Alternatives",
    "Connector",
    "Constant",
    "ContainerBase",
    "Controller",
    "CostTerm",
    "Direction",
    "FailureExplanation",
    "Fallbacks",
    "Generator",
    "InitProblem",
    "Interface",
    "InterfaceState",
    "JobStats",
    "JointTrajectory",
    "LambdaCost",
    "LimitSolutions",
    "Marker",
    "Merger",
    "MonitoringGenerator",
    "MotionReuse",
    "ParallelContainer",
    "PassThrough",
    "PathLength",
    "PredicateFilter",
    "Priority",
    "Propagator",
    "RunContext",
    "SceneChange",
    "SerialContainer",
    "Solution",
    "SolutionSequence",
    "Source",
    "Stage",
    "StageTreeError",
    "Status",
    "SubTrajectory",
    "Task",
    "TaskResult",
    "TaskStatus",
    "TrajectoryCostTerm",
    "TrajectoryDuration",
    "WrappedSolution",
    "Wrapper",
    "default_compatibility",
    "merge_trajectories",
]
