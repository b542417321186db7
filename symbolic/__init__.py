"""The symbolic planner: PDDL and YAML domains, grounding, search, HTN, plan validation.

Pure Python (PyYAML for the YAML forms), independent of the geometric parts. The common case::

    from symbolic import Planner

    planner = Planner.from_files("domain.pddl", "problem.pddl")
    result = planner.plan()                     # fast: lazy greedy best-first with h_FF
    result = planner.plan(search="optimal")     # optimal: A* LM-cut | bidirectional BFS
    if result:
        print(result.plan, result.statistics)
    planner.add_facts(["(obstructs cup bottle)"])   # feedback from geometry, then replan
    planner.top_k(3)                                 # the three cheapest plans

See ``docs/symbolic.md`` for the supported PDDL subset, the YAML formats, the searches and the
heuristics.
"""

from symbolic.errors import ModelError as ModelError
from symbolic.errors import ParseError as ParseError
from symbolic.errors import SourceLocation as SourceLocation
from symbolic.errors import SymbolicError as SymbolicError
from symbolic.errors import SymbolicInputError as SymbolicInputError
from symbolic.errors import SymbolicInternalError as SymbolicInternalError
from symbolic.errors import UnsupportedFeatureError as UnsupportedFeatureError
from symbolic.grounding import GroundAction as GroundAction
from symbolic.grounding import Grounder as Grounder
from symbolic.grounding import GroundTask as GroundTask
from symbolic.heuristics import HEURISTICS as HEURISTICS
from symbolic.htn import HtnPlanner as HtnPlanner
from symbolic.htn import HtnResult as HtnResult
from symbolic.htn import HtnState as HtnState
from symbolic.htn import MethodLibrary as MethodLibrary
from symbolic.htn_methods import load_methods as load_methods
from symbolic.model import Atom as Atom
from symbolic.model import Domain as Domain
from symbolic.model import Problem as Problem
from symbolic.pddl import domain_to_pddl as domain_to_pddl
from symbolic.pddl import parse_domain as parse_domain
from symbolic.pddl import parse_problem as parse_problem
from symbolic.pddl import problem_to_pddl as problem_to_pddl
from symbolic.plan import Plan as Plan
from symbolic.plan import PlanStep as PlanStep
from symbolic.plan import parse_plan as parse_plan
from symbolic.plan import read_plan_file as read_plan_file
from symbolic.planner import SEARCHES as SEARCHES
from symbolic.planner import Planner as Planner
from symbolic.planner import load_domain as load_domain
from symbolic.planner import load_problem as load_problem
from symbolic.planner import search_task as search_task
from symbolic.search import SearchLimits as SearchLimits
from symbolic.search import SearchResult as SearchResult
from symbolic.search import SearchStatistics as SearchStatistics
from symbolic.search import SearchStatus as SearchStatus
from symbolic.topk import TopKResult as TopKResult
from symbolic.validate import ValidationResult as ValidationResult
from symbolic.validate import validate_plan as validate_plan
from symbolic.yaml_io import domain_to_yaml as domain_to_yaml
from symbolic.yaml_io import parse_domain_yaml as parse_domain_yaml
from symbolic.yaml_io import parse_problem_yaml as parse_problem_yaml
from symbolic.yaml_io import problem_to_yaml as problem_to_yaml

__all__ = [
    "HEURISTICS",
    "SEARCHES",
    "Atom",
    "Domain",
    "GroundAction",
    "GroundTask",
    "Grounder",
    "HtnPlanner",
    "HtnResult",
    "HtnState",
    "MethodLibrary",
    "ModelError",
    "ParseError",
    "Plan",
    "PlanStep",
    "Planner",
    "Problem",
    "SearchLimits",
    "SearchResult",
    "SearchStatistics",
    "SearchStatus",
    "SourceLocation",
    "SymbolicError",
    "SymbolicInputError",
    "SymbolicInternalError",
    "TopKResult",
    "UnsupportedFeatureError",
    "ValidationResult",
    "domain_to_pddl",
    "domain_to_yaml",
    "load_domain",
    "load_methods",
    "parse_domain",
    "parse_domain_yaml",
    "parse_plan",
    "parse_problem",
    "parse_problem_yaml",
    "problem_to_pddl",
    "problem_to_yaml",
    "read_plan_file",
    "search_task",
    "validate_plan",
]
