"""The TAMP pipeline: from a task spec to solved stages.

1. **Facts** (:mod:`tasks.facts`): the symbolic state of the start scene.
2. **Symbolic plan**: the manipulation domain (``symbolic/domains/manipulation.pddl``) orders
   the actions that reach the spec's goal.
3. **Expansion**: each action becomes a stage template, all in one stage tree:

   ========== =============================================================================
   action     stages
   ========== =============================================================================
   pick       ``transit`` (Connect) then Pick: approach, grasp (ComputeIK over the grasps),
              close, attach, lift
   unstack    the same, off the object below
   place      ``transfer`` (Connect) then Place: lower, release, detach, retreat, with place
              poses drawn in the region (or on the support)
   stack      the same, over the centre of the object below, wherever it is then
   pour       ``transfer to pour`` (Connect) to a pour pose (the held container upright
              beside the target on the robot's side, ``clearance`` from it; ComputeIK), then
              Pour: tilt about a pivot chosen so the mouth ends just inside the target's near
              rim, hold, tilt back
   wash       ``wait clear of the washer`` (MoveTo a named pose) while the washer runs
   ========== =============================================================================

   Each action is a serial container named ``"<k> <action> <args>"``, so a failure's stage path
   names its action. The stage framework solves the tree with alternatives over grasps, IK
   solutions and placements, cheapest first.
4. **Setup before the clock**: the kernels are compiled (:func:`tamp.warmup.warm_up`), the
   sphere models of the movable objects are built or read, and the grasps of every movable
   object are read from the grasp database (simulated in pybullet only where it lacks them)
   before the planning budget starts; the times are recorded.

The result (:class:`PipelineResult`) holds the symbolic plan, the stage tree, the planning
result, and writes the solution file with the plan, the action of each stage and the spec.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from stages import MotionReuse, SerialContainer, Task
from stages.builtin import (
    CartesianPlanner,
    ComputeIK,
    Connect,
    CurrentState,
    GeneratePlacePose,
    JointInterpolationPlanner,
    Pick,
    Place,
    Pour,
    SamplingPlanner,
    set_robot,
)
from stages.builtin.generate_place_pose import lowest_offset
from symbolic import Planner, SearchLimits, parse_domain, parse_problem
from symbolic.domains import domain_file
from symbolic.plan import Plan, PlanStep
from tamp.core.shapes import Box, Cylinder
from tamp.errors import InfeasibleError, InputError
from tasks.facts import SymbolicState, scene_facts, symbolic_problem
from tasks.spec import ObjectSpec, TaskSpec

__all__ = [
    "ActionRecord",
    "PipelineResult",
    "SymbolicResult",
    "build_task",
    "plan_symbolic",
    "run_pipeline",
]

log = logging.getLogger(__name__)

#: Output sample spacing of the timed trajectories (s).
DT = 0.02
#: Margin (m) kept from a support's edges when places are drawn on it without a region.
EDGE_MARGIN = 0.05


@dataclass(frozen=True)
class SymbolicResult:
    """The symbolic side: the plan, the state it started from, the PDDL problem and the time
    the search took (s)."""

    plan: Plan
    state: SymbolicState
    problem_text: str
    seconds: float
    algorithm: str
    #: every plan expanded (``planning.symbolic.alternatives``), cheapest first; the first is
    #: ``plan``
    alternatives: tuple[Plan, ...] = ()

    @property
    def plans(self) -> tuple[Plan, ...]:
        return self.alternatives or (self.plan,)


@dataclass(frozen=True)
class ActionRecord:
    """One action of the symbolic plan and the stage container that carries it out."""

    index: int
    step: PlanStep
    stage: Any
    #: which of the symbolic plans expanded as alternatives (0: the first)
    branch: int = 0

    @property
    def kind(self) -> str:
        return self.step.name

    @property
    def label(self) -> str:
        return f"{self.step.name}({', '.join(self.step.args)})"


@dataclass
class PipelineResult:
    """Everything one pipeline run made: the spec, the symbolic plan, the stage tree and its
    planning result, the start state and the setup times (s)."""

    spec: TaskSpec
    symbolic: SymbolicResult | None
    task: Task
    actions: tuple[ActionRecord, ...]
    result: Any
    start: Any
    setup: Mapping[str, float] = field(default_factory=dict)
    seed: int = 0
    timeout: float | None = None
    max_solutions: int | None = None
    #: every symbolic plan tried: its actions, outcome, the facts it taught and why
    rounds: list[dict[str, Any]] = field(default_factory=list)
    #: facts learned from geometry in force for this plan
    learned: tuple[str, ...] = ()
    #: why the feedback loop ended without a solution (every round's lesson), if it did
    ending: str = ""
    #: the actions of every plan expanded as alternatives (``actions`` is the one that solved)
    all_actions: tuple[ActionRecord, ...] = ()

    def branches(self) -> list[tuple[ActionRecord, ...]]:
        """The actions of each symbolic plan in the stage tree, in order."""
        records = self.all_actions or self.actions
        count = 1 + max((a.branch for a in records), default=0)
        return [tuple(a for a in records if a.branch == b) for b in range(count)]

    def __bool__(self) -> bool:
        return bool(self.result)

    @property
    def solutions(self) -> tuple[Any, ...]:
        return tuple(self.result.solutions)

    @property
    def planning_s(self) -> float:
        """Seconds of planning: every feedback round's ``Task.plan`` and the symbolic searches
        (setup, outside every budget, not counted)."""
        stages_s = sum(float(r.get("planning_s", 0.0)) for r in self.rounds)
        return stages_s + float(self.setup.get("symbolic_s", 0.0))

    def action_of(self, stage: Any) -> ActionRecord | None:
        """The action whose container holds ``stage`` (None for the start)."""
        s = stage
        while s is not None:
            for a in self.all_actions or self.actions:
                if a.stage is s:
                    return a
            s = getattr(s, "parent", None)
        return None

    def goal_holds(self) -> list[bool]:
        """Per solution, whether the spec's goal literals hold in its final scene (facts
        derived from geometry, as at the start)."""
        out = []
        for solution in self.result.solutions:
            state = scene_facts(self.spec, solution.end.state.scene)
            # (poured and clean are events, not states the scene shows: only the stage tree
            # knows them)
            out.append(
                all(
                    state.holds(g.predicate, *g.args) == g.positive
                    for g in self.spec.goal
                    if g.predicate not in ("poured", "clean")
                )
            )
        return out

    def explanation(self) -> str:
        """Why planning found nothing, naming the action, the stage and the reason."""
        if self.result:
            return ""
        if self.ending:
            return self.ending
        text = str(self.result.explanation) if self.result.explanation is not None else ""
        text = text or f"no solution ({self.result.reason.value})"
        for a in self.all_actions or self.actions:  # name the action that failed first
            if f"'{a.stage.path}/" in text or f"'{a.stage.path}'" in text:
                plan = f"plan {a.branch + 1}, " if len(self.branches()) > 1 else ""
                return f"{plan}action {a.index} {a.label} failed: {text}"
        return text

    def pipeline_record(self) -> dict[str, Any]:
        """The ``pipeline`` section of the solution file: the spec, the symbolic plan with the
        stage of each action, the setup times."""
        stage_ids = {id(s): i for i, s in enumerate(self.task.walk())}
        return {
            "spec_file": str(self.spec.path),
            "spec": _plain(self.spec.data),
            "symbolic": None
            if self.symbolic is None
            else {
                "problem": self.symbolic.problem_text,
                "algorithm": self.symbolic.algorithm,
                "time_s": self.symbolic.seconds,
                "facts": self.symbolic.state.pddl_facts(),
                "plan": [
                    {
                        "index": a.index,
                        "action": a.step.name,
                        "args": list(a.step.args),
                        "stage": stage_ids.get(id(a.stage)),
                        "stage_path": a.stage.path,
                    }
                    for a in self.actions
                ],
                "alternatives": [
                    {
                        "plan": [a.label for a in branch],
                        "stages": [stage_ids.get(id(a.stage)) for a in branch],
                        "solved": bool(branch) and bool(branch[-1].stage.solutions),
                    }
                    for branch in self.branches()
                ]
                if len(self.branches()) > 1
                else [],
            },
            "goal_holds": self.goal_holds(),
            "rounds": self.rounds,
            "learned": list(self.learned),
            "setup": dict(self.setup),
        }

    def write(self, path: str | Path) -> Path:
        """Write the solution file (``tamp-solution/1`` with the ``pipeline`` section)."""
        from stages.record import write_solution_file

        return write_solution_file(
            path,
            self.task,
            self.result,
            self.spec.robot,
            self.start,
            description=self.spec.description,
            seed=self.seed,
            timeout=self.timeout,
            max_solutions=self.max_solutions,
            pipeline=self.pipeline_record(),
        )


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


# ================================================================================ symbolic


@dataclass(frozen=True)
class _HtnAnswer:
    """An HTN planner's answer in the shape of a search result."""

    status: Any
    plan: Plan | None
    algorithm: str

    def __bool__(self) -> bool:
        return bool(self.status)


def _file_key(name: str) -> tuple[str, int]:
    path = domain_file(name)
    return str(path), path.stat().st_mtime_ns


@functools.lru_cache(maxsize=4)
def _parsed_domain(key: tuple[str, int]) -> Any:
    path = Path(key[0])
    return parse_domain(path.read_text(encoding="utf-8"), file=str(path))


def _manipulation_domain() -> Any:
    """The manipulation domain, parsed once per process (again if its file changes)."""
    return _parsed_domain(_file_key("manipulation.pddl"))


@functools.lru_cache(maxsize=4)
def _parsed_methods(key: tuple[str, int], domain_key: tuple[str, int]) -> Any:
    from symbolic import load_methods

    return load_methods(Path(key[0]), _parsed_domain(domain_key))


def _manipulation_methods() -> Any:
    """The manipulation domain's HTN methods, read once per process (loading them took
    13-16 ms, longer than the HTN planning itself)."""
    return _parsed_methods(_file_key("manipulation_methods.yaml"), _file_key("manipulation.pddl"))


def plan_symbolic(spec: TaskSpec, *, extra_facts: Sequence[str] = ()) -> SymbolicResult:
    """Plan the order of actions for ``spec``'s goal from its start scene. Raises
    InfeasibleError when the goal cannot be reached symbolically (or the search ran out)."""
    domain = _manipulation_domain()
    state = scene_facts(spec)
    text = symbolic_problem(spec, state, (*(f.pddl() for f in spec.facts), *tuple(extra_facts)))
    problem = parse_problem(text, domain, file=f"{spec.path.name} (derived problem)")
    options = spec.planning["symbolic"]
    limits = SearchLimits(time_s=options["time_limit"])
    t0 = time.perf_counter()
    result: Any = None
    if options["htn"]:
        from symbolic import HtnPlanner, validate_plan

        methods = _manipulation_methods()
        result = HtnPlanner(domain, problem, methods).plan(limits=limits)
        if result and not validate_plan(domain, problem, result.plan.steps):
            log.warning("%s: the HTN plan does not validate; searching instead", spec.name)
            result = None
        elif result:
            result = _HtnAnswer(result.status, result.plan, "htn")
        elif result is not None:
            log.info("%s: the HTN methods found no plan (%s); searching", spec.name, result.status)
    planner = None
    if not result:
        planner = Planner(domain, problem)
        result = planner.plan(search=options["search"], limits=limits)
    alternatives: tuple[Plan, ...] = ()
    if result and options["alternatives"] > 1:
        planner = planner or Planner(domain, problem)
        remaining = max(options["time_limit"] - (time.perf_counter() - t0), 1e-3)
        top = planner.top_k(options["alternatives"], limits=SearchLimits(time_s=remaining))
        first = result.plan
        others = [p for p in top.plans if p.steps != first.steps]
        alternatives = (first, *others[: options["alternatives"] - 1])
    seconds = time.perf_counter() - t0
    if not result:
        facts = " ".join(state.pddl_facts())
        raise InfeasibleError(
            f"{spec.path.name}: the goal {', '.join(map(str, spec.goal))} cannot be reached "
            f"symbolically ({result.status.value}); the start scene gives: {facts}"
        )
    assert result.plan is not None
    return SymbolicResult(result.plan, state, text, seconds, str(result.algorithm), alternatives)


# ================================================================================ expansion


def _sampling(options: Mapping[str, Any]) -> SamplingPlanner:
    return SamplingPlanner(
        planner=options["planner"],
        time_limit=options["time_limit"],
        simplify_time=options["simplify_time"],
        velocity_scale=options["velocity_scale"],
        acceleration_scale=options["acceleration_scale"],
        dt=DT,
    )


def _footprint(obj: ObjectSpec, margin: float) -> tuple[float, float, float, float]:
    """``(x_min, x_max, y_min, y_max)`` of a support's top, ``margin`` m in from its edges
    (an axis-aligned box or a cylinder; its bounding square otherwise)."""
    p = obj.X_WO[:3, 3]
    shape = obj.shape
    if isinstance(shape, Box):
        R = obj.X_WO[:3, :3]
        half = np.abs(R[:2, :]) @ (np.asarray(shape.size) / 2.0)
    elif isinstance(shape, Cylinder):
        half = np.full(2, shape.radius / math.sqrt(2.0))
    else:
        half = np.full(2, shape.bounding_radius() / 2.0)
    hx, hy = (max(0.0, float(h) - margin) for h in half)
    return (p[0] - hx, p[0] + hx, p[1] - hy, p[1] + hy)


def _serial(name: str, *children: Any) -> SerialContainer:
    container = SerialContainer(name)
    container.add(*children)
    return container


@dataclass
class _Builder:
    """Builds stages of the pick, place and pour kinds, tracking which stage last changed the
    scene, which pick holds each object, and what each object stands on."""

    spec: TaskSpec
    grasps: Mapping[str, Sequence[Any]]
    last_scene_stage: Any = None
    holding_stage: dict[str, Any] = field(default_factory=dict)
    stands_on: dict[str, str] = field(default_factory=dict)
    by_name: dict[str, Any] = field(default_factory=dict)

    def options(self, kind: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """``planning.actions.<kind>`` with a stage's own values (not None) on top."""
        out = dict(self.spec.planning["actions"][kind])
        for key, value in (overrides or {}).items():
            if key in out and value is not None:
                out[key] = value
        return out

    def support_of(self, surface: str) -> str:
        region = self.spec.region(surface)
        return region.support if region is not None else surface

    def monitored(self, name: str | None, default: Any, what: str) -> Any:
        if name is None:
            if default is None:
                raise InputError(f"{what}: no earlier stage gives the scene to work in")
            return default
        return self.by_name[name]

    def connect(self, name: str, kind: str, overrides: Mapping[str, Any] | None = None) -> Connect:
        return Connect(name, _sampling(self.options(kind, overrides)))

    def pick_stage(
        self,
        name: str,
        obj: str,
        below: str | None = None,
        *,
        monitored: str | None = None,
        overrides: Mapping[str, Any] | None = None,
    ) -> Pick:
        o = self.options("pick", overrides)
        if below is None:
            below = self.stands_on.get(obj)
        pick = Pick(
            name,
            object=obj,
            monitored=self.monitored(monitored, self.last_scene_stage, f"pick {obj!r}"),
            support=None if below is None else self.support_of(below),
            grasp_options={"grasps": tuple(self.grasps[obj]), "k": o["grasps"]},
            approach_min_distance=o["approach"][0],
            approach_max_distance=o["approach"][1],
            lift_min_distance=o["lift"][0],
            lift_max_distance=o["lift"][1],
            max_ik_solutions=o["ik_solutions"],
            cartesian=CartesianPlanner(dt=DT),
            gripper_solver=JointInterpolationPlanner(dt=DT),
        )
        self.last_scene_stage = pick
        self.holding_stage[obj] = pick
        return pick

    def place_stage(
        self,
        name: str,
        obj: str,
        where: str,
        *,
        monitored: str | None = None,
        overrides: Mapping[str, Any] | None = None,
    ) -> Place:
        o = self.options("place", overrides)
        held_by = self.monitored(monitored, self.holding_stage.get(obj), f"place {obj!r}")
        region = self.spec.region(where)
        stack = region is None and self.spec.object(where).role != "support"
        support = self.support_of(where)
        options: dict[str, Any] = {
            "object": obj,
            "support": support,
            "clearance": o["clearance"],
            "forwarded_properties": ("grasp",),
        }
        if o["yaws"] is not None:
            options["z_rotations"] = o["yaws"]
        if region is not None:
            options["region"] = region.bounds
            options["samples"] = region.samples
            if region.yaw is not None:
                options["yaw_range"] = region.yaw
        elif not stack:
            x0, x1, y0, y1 = _footprint(self.spec.object(support), EDGE_MARGIN)
            if o["area"] is not None:  # the user's reachable part of the support
                a = o["area"]
                x0, x1, y0, y1 = max(x0, a[0]), min(x1, a[1]), max(y0, a[2]), min(y1, a[3])
                if x0 > x1 or y0 > y1:
                    raise InputError(
                        f"planning.actions.place.area {list(a)} does not meet the top of "
                        f"{support!r}"
                    )
            options["region"] = (x0, x1, y0, y1)
            options["samples"] = o["samples"]
        # (stacking: no region, the place goes over the centre of the object below as it is)
        generator = GeneratePlacePose("generate place pose", held_by, **options)
        place = Place(
            name,
            object=obj,
            monitored=held_by,
            support=support,
            place_generator=generator,
            lower_min_distance=o["lower"][0],
            lower_max_distance=o["lower"][1],
            retreat_min_distance=o["retreat"][0],
            retreat_max_distance=o["retreat"][1],
            max_ik_solutions=o["ik_solutions"],
            cartesian=CartesianPlanner(dt=DT),
            gripper_solver=JointInterpolationPlanner(dt=DT),
        )
        self.last_scene_stage = place
        self.holding_stage.pop(obj, None)
        self.stands_on[obj] = support
        return place

    def pour_stages(
        self,
        held: str,
        target: str,
        *,
        monitored: str | None = None,
        overrides: Mapping[str, Any] | None = None,
    ) -> tuple[ComputeIK, Pour]:
        """The pour pose and the Pour.

        The pour pose: the held container upright *beside* the target, on the side of the
        robot's base, ``clearance`` from the target's side and its bottom ``clearance`` above the
        target's bottom. The Pour tilts it by ``tilt`` about a pivot chosen so that at the full
        tilt its mouth is over the target's opening, 40% of the target's radius short of its
        axis, and low: the container's lower side ``clearance / 3`` above the target's near rim.
        A mouth that pivots in place over the target would pour from the container's height
        above it, and the liquid (tasks.replay) would fly over. Pose and pivot come from the
        target's pose in the spec.
        """
        o = self.options("pour", overrides)
        held_by = self.monitored(monitored, self.holding_stage.get(held), f"pour {held!r}")

        def reach(shape: Any) -> float:  # horizontal radius (m) of an upright shape
            if isinstance(shape, Cylinder):
                return float(shape.radius)
            if isinstance(shape, Box):
                return float(math.hypot(shape.size[0], shape.size[1]) / 2.0)
            return float(shape.bounding_radius())

        shape = self.spec.object(held).shape
        half = lowest_offset(shape, np.eye(3))  # the upright container's half height
        r_held = reach(shape)
        into = self.spec.object(target)
        p_T = into.X_WO[:3, 3]
        t_half = lowest_offset(into.shape, into.X_WO[:3, :3])
        bottom, rim = p_T[2] - t_half, p_T[2] + t_half
        r_t = reach(into.shape)
        u = np.array([p_T[0], p_T[1], 0.0])  # horizontal, from the robot's base to the target
        n_u = float(np.linalg.norm(u))
        u = u / n_u if n_u > 1e-6 else np.array([1.0, 0.0, 0.0])
        gap = float(o["clearance"])
        theta = float(o["tilt"])
        # In the vertical plane through the target's axis along u: coordinates (s, z), s along
        # u from the target's axis. Pour's rotation tips the container's top towards +s.
        c, s = math.cos(theta), math.sin(theta)
        R = np.array([[c, s], [-s, c]])
        s_start = -(r_held + r_t + gap)
        z_bottom = bottom + gap
        mouth_start = np.array([s_start, z_bottom + 2.0 * half])
        # At the full tilt: the mouth's centre at s_m; its lowest lip r_held from it along
        # (cos, -sin); the container's lower side rises from the lip (slope cot) for a tilt
        # past 90 deg, and crosses the near rim (s = -r_t) clearance / 3 above it.
        s_m = -0.4 * r_t
        lip = np.array([s_m + r_held * c, -r_held * s])  # (s, z below the mouth's centre)
        rise = (-r_t - lip[0]) * c / s if lip[0] > -r_t and abs(s) > 1e-6 else 0.0
        z_m = rim + gap / 3.0 - lip[1] - max(rise, 0.0)
        # The pivot P: mouth = P + R (mouth_start - P).
        pivot = np.linalg.solve(np.eye(2) - R, np.array([s_m, z_m]) - R @ mouth_start)
        X_pose = np.eye(4)
        X_pose[:3, 3] = p_T + s_start * u
        X_pose[2, 3] = z_bottom + half
        point = p_T + pivot[0] * u
        point[2] = pivot[1]
        pose_generator = GeneratePlacePose(
            "pour pose",
            held_by,
            object=held,
            pose=X_pose,
            z_rotations=o["yaws"],
            forwarded_properties=("grasp",),
        )
        pour_ik = ComputeIK(
            "pour pose IK",
            pose_generator,
            max_ik_solutions=o["ik_solutions"],
            forwarded_properties=("grasp", "object"),
        )
        pour = Pour(
            "pour",
            object=held,
            target=target,
            tilt=theta,
            hold=o["hold"],
            point=point,
            solver=CartesianPlanner(dt=DT),
        )
        return pour_ik, pour

    # -- the actions of a symbolic plan
    def pick(self, k: int, obj: str, below: str) -> SerialContainer:
        transit = self.connect("transit", "transit")
        return _serial(f"{k} pick {obj}", transit, self.pick_stage("pick", obj, below))

    def place(self, k: int, obj: str, where: str, *, stack: bool) -> SerialContainer:
        if obj not in self.holding_stage:
            raise InputError(f"action {k}: {obj!r} is placed but no earlier pick holds it")
        transfer = self.connect("transfer", "transfer")
        verb = "stack" if stack else "place"
        place = self.place_stage("place", obj, where)
        return _serial(f"{k} {verb} {obj} on {where}", transfer, place)

    def wash(self, k: int, obj: str, washer: str) -> SerialContainer:
        """The robot's part of a wash: the arm moves clear of the washer (to the named pose
        ``planning.actions.wash.wait``) while it runs; the symbolic state records the object
        clean."""
        from stages.builtin import MoveTo

        o = self.options("wash")
        wait = MoveTo("wait clear of the washer", o["wait"], _sampling(self.options("transit")))
        return _serial(f"{k} wash {obj} in {washer}", wait)

    def pour(self, k: int, held: str, target: str) -> SerialContainer:
        if held not in self.holding_stage:
            raise InputError(f"action {k}: {held!r} is poured but no earlier pick holds it")
        transfer = self.connect("transfer to pour", "transfer")
        return _serial(f"{k} pour {held} into {target}", transfer, *self.pour_stages(held, target))

    # -- an explicit stage tree
    def tree(self, node: Mapping[str, Any], start: Any) -> Any:
        """The stage of one node of the spec's ``stages`` (depth first, in time order)."""
        from stages import Alternatives, Fallbacks

        kind, name = node["type"], node["name"]
        if kind in ("serial", "alternatives", "fallbacks"):
            cls = {"serial": SerialContainer, "alternatives": Alternatives, "fallbacks": Fallbacks}
            container = cls[kind](name)
            for child in node["children"]:
                container.add(self.tree(child, start))
            stage = container
        elif kind == "current_state":
            stage = CurrentState(name, start)
            self.last_scene_stage = stage
        elif kind == "connect":
            stage = self.connect(name, "transit", node)
        elif kind == "move_to":
            from stages.builtin import MoveTo

            stage = MoveTo(name, node["goal"], _sampling(self.options("transit", node)))
        elif kind == "pick":
            stage = self.pick_stage(
                name, node["object"], node["support"], monitored=node["monitored"], overrides=node
            )
        elif kind == "place":
            stage = self.place_stage(
                name, node["object"], node["on"], monitored=node["monitored"], overrides=node
            )
        else:  # pour
            stage = _serial(
                name,
                *self.pour_stages(
                    node["object"], node["into"], monitored=node["monitored"], overrides=node
                ),
            )
        self.by_name[name] = stage
        return stage


def _picked_in_tree(node: Mapping[str, Any] | None) -> list[str]:
    if node is None:
        return []
    out = [node["object"]] if node["type"] == "pick" else []
    for child in node.get("children") or ():
        out.extend(_picked_in_tree(child))
    return out


def _stands_on(spec: TaskSpec, state: SymbolicState) -> dict[str, str]:
    """What each object stands on at the start (a support or an object, not a region)."""
    regions = {r.name for r in spec.regions}
    return {a[0]: a[1] for p, a in state.facts if p == "on" and a[1] not in regions}


def build_task(
    spec: TaskSpec, plan: Plan | Sequence[Plan] | None, grasps: Mapping[str, Sequence[Any]]
) -> tuple[Task, tuple[ActionRecord, ...], Any]:
    """The stage tree for ``spec``: of ``plan`` (see the module docstring), or the spec's own
    explicit ``stages`` when ``plan`` is None; the action record of each step and the start
    state. ``grasps`` maps each movable object to its grasps.

    Several plans become a tree of alternatives: the first steps they share once, then an
    Alternatives container (``alternatives after <k>``) with one serial container per next step
    (``plan <i>`` / ``plans <i>, <j>``), and so on. Every solution comes from one of the plans,
    cheapest first; the records say which (``branch``; a shared action has a record per plan)."""
    robot = spec.robot
    start = spec.start_state()
    task = Task(spec.name)
    set_robot(task, robot)
    stands_on = _stands_on(spec, scene_facts(spec))
    builder = _Builder(spec, grasps)
    builder.stands_on = dict(stands_on)
    if plan is None:
        if spec.stages is None:
            raise InputError(f"{spec.path.name}: no symbolic plan and no stage tree to build")
        root = spec.stages
        children = root["children"] if root["type"] == "serial" else [root]
        for child in children:
            task.add(builder.tree(child, start))
        return task, (), start
    current = CurrentState("start", start)
    task.add(current)
    plans = [plan] if isinstance(plan, Plan) else list(plan)
    if len(plans) == 1:
        builder.last_scene_stage = current
        return task, _add_actions(task, builder, plans[0], start), start
    builder.last_scene_stage = current
    records: list[ActionRecord] = []
    _add_plan_tree(task, builder, list(enumerate(plans)), 0, start, records)
    return task, tuple(records), start


def _copy_builder(builder: _Builder) -> _Builder:
    """A builder that goes on from where ``builder`` is, on its own (for one alternative)."""
    return dataclasses.replace(
        builder,
        holding_stage=dict(builder.holding_stage),
        stands_on=dict(builder.stands_on),
        by_name=dict(builder.by_name),
    )


def _add_plan_tree(
    parent: Any,
    builder: _Builder,
    plans: list[tuple[int, Plan]],
    depth: int,
    start: Any,
    records: list[ActionRecord],
) -> None:
    """Add several plans (``(branch, plan)``, sharing their first ``depth`` steps) to
    ``parent`` as a tree: the steps they still share once, then an Alternatives container with
    one serial container per next step, each going on with the plans that take it. A prefix
    that several plans share is solved once."""
    while True:
        nexts = {p.steps[depth] for _, p in plans if len(p.steps) > depth}
        if len(nexts) != 1 or any(len(p.steps) <= depth for _, p in plans):
            break
        step = plans[0][1].steps[depth]
        stage = _action_stage(builder, depth + 1, step, start)
        parent.add(stage)
        records.extend(ActionRecord(depth + 1, step, stage, b) for b, _ in plans)
        depth += 1
    if all(len(p.steps) <= depth for _, p in plans):
        return
    from stages import Alternatives

    groups: dict[PlanStep, list[tuple[int, Plan]]] = {}
    for b, p in plans:
        if len(p.steps) > depth:  # (a plan never ends where another goes on: it would stop)
            groups.setdefault(p.steps[depth], []).append((b, p))
    alternatives = Alternatives(f"alternatives after {depth}" if depth else "symbolic plans")
    for group in groups.values():
        names = ", ".join(str(b + 1) for b, _ in group)
        branch = SerialContainer(f"plan {names}" if len(group) == 1 else f"plans {names}")
        _add_plan_tree(branch, _copy_builder(builder), group, depth, start, records)
        alternatives.add(branch)
    parent.add(alternatives)


def _action_stage(builder: _Builder, k: int, step: PlanStep, start: Any) -> Any:
    """The stage container of action number ``k`` of a plan."""
    args = step.args
    template = builder.spec.template(step.name, args, k)
    if template is not None:  # the user's own stages for this kind of action
        return _serial(f"{k} {step.name} {' '.join(args)}", builder.tree(template, start))
    if step.name in ("pick", "unstack"):
        return builder.pick(k, args[0], args[1])
    if step.name in ("place", "stack"):
        return builder.place(k, args[0], args[1], stack=step.name == "stack")
    if step.name == "pour":
        return builder.pour(k, args[0], args[1])
    if step.name == "wash":
        return builder.wash(k, args[0], args[1])
    raise InputError(f"the symbolic plan has an action {step.name!r} that has no stages")


def _add_actions(
    parent: Any, builder: _Builder, plan: Plan, start: Any, *, branch: int = 0
) -> tuple[ActionRecord, ...]:
    """Add the stages of ``plan``'s actions to ``parent``, in order; their records."""
    records = []
    for k, step in enumerate(plan.steps, start=1):
        stage = _action_stage(builder, k, step, start)
        parent.add(stage)
        records.append(ActionRecord(k, step, stage, branch))
    return tuple(records)


# ================================================================================ setup


def _held_object_spheres(spec: TaskSpec) -> None:
    """The sphere models of the movable objects, which the collision checker needs once the
    robot holds one (:func:`tamp.core.collision.geometry.object_spheres`, kept on disk): built
    or read here, before the clock, not at the first scene with the object held (the demo
    bottle's took 0.19 s, in the planning process and again in every stage worker; the workers
    then read what this wrote)."""
    from tamp.core.collision.geometry import object_spheres

    for obj in spec.scene().objects.values():
        if obj.movable:
            object_spheres(obj.shape)


def annotated_grasps(spec: TaskSpec, name: str, robot: Any) -> list[Any]:
    """The spec's annotated grasps of object ``name`` as :class:`grasping.Grasp` values."""
    from grasping import load_gripper
    from grasping.database import Grasp
    from tamp.core.transforms import quat_wxyz_from_rotation

    g = spec.grasps.get(name)
    if g is None:
        return []
    ee_name = next(iter(robot.end_effectors))
    ee = robot.end_effectors[ee_name]
    gripper = load_gripper(str(robot.config.source), ee_name)
    shape = spec.object(name).shape
    out = []
    for i, (X_OG, width) in enumerate(zip(g.X_OG, g.widths, strict=True)):
        closing = X_OG[:3, 1]
        if width is None:
            width = _extent(shape, closing)
        opening = min(gripper.width_open, width + 0.02)
        out.append(
            Grasp(
                index=10_000 + i,
                kind="annotated",
                tool_frame=ee.tool_frame.name,
                p_OG=tuple(float(v) for v in X_OG[:3, 3]),
                quat_OG_wxyz=tuple(float(v) for v in quat_wxyz_from_rotation(X_OG[:3, :3])),
                opening=float(opening),
                finger_positions=tuple(float(v) for v in gripper.joint_values(opening)),
                approach_O=tuple(float(v) for v in X_OG[:3, 2]),
                closing_O=tuple(float(v) for v in closing),
                object_width=float(width),
                score=1.0,
                holds=True,
                trials=(),
            )
        )
    return out


def _extent(shape: Any, d_O: np.ndarray) -> float:
    """The shape's width (m) along the unit direction ``d_O`` through its centre."""
    d = np.abs(np.asarray(d_O, dtype=float))
    if isinstance(shape, Box):
        return float(
            2.0
            * np.min(np.where(d > 1e-9, np.asarray(shape.size) / 2.0 / np.maximum(d, 1e-9), np.inf))
        )
    if isinstance(shape, Cylinder):
        radial = math.hypot(d[0], d[1])
        limits = [
            shape.radius / radial if radial > 1e-9 else math.inf,
            shape.length / 2 / d[2] if d[2] > 1e-9 else math.inf,
        ]
        return float(2.0 * min(limits))
    return float(2.0 * shape.bounding_radius())


def object_grasps(
    spec: TaskSpec, *, seed: int = 0, workers: int | None = None, only: set[str] | None = None
) -> dict[str, list[Any]]:
    """The grasps of every movable object that the plan may pick: the annotated ones and the
    database's (simulated only where the database lacks them), as the spec's ``grasps.use``
    says. Raises InfeasibleError for an object no grasp holds."""
    from grasping import GraspObject, TrialSettings, best_grasps

    robot = spec.robot
    pick = spec.planning["actions"]["pick"]
    database = spec.planning["grasp_database"]
    if database is not None:
        database = str((spec.path.parent / database).resolve())
    out: dict[str, list[Any]] = {}
    for obj in spec.objects:
        if not obj.movable or (only is not None and obj.name not in only):
            continue
        annotated = annotated_grasps(spec, obj.name, robot)
        g = spec.grasps.get(obj.name)
        found: list[Any] = list(annotated)
        if g is None or g.use == "before":
            approach = None
            if pick["from_above"]:  # straight down in the world, in the object's frame
                approach = tuple(obj.X_WO[:3, :3].T @ np.array([0.0, 0.0, -1.0]))
            result = best_grasps(
                GraspObject(obj.shape, mass=obj.mass, friction=obj.friction),
                pick["grasps"],
                approach_O=approach,
                name=obj.name,
                database=database,
                trial_settings=TrialSettings(trials=pick["trials"]),
                seed=seed,
                workers=workers,
                progress=False,
            )
            found.extend(result.grasps)
            if not found:
                raise InfeasibleError(
                    f"{spec.path.name}: no grasp of {obj.name!r} holds: {result.message}"
                )
        out[obj.name] = found
    return out


# ================================================================================ run


def _solved_branch(records: tuple[ActionRecord, ...], result: Any) -> tuple[ActionRecord, ...]:
    """The actions of the plan whose stages made the best solution (the first plan's when
    there is no solution or a single plan)."""
    count = 1 + max((a.branch for a in records), default=0)
    branches = [tuple(a for a in records if a.branch == b) for b in range(count)]
    if count > 1 and result.solutions:
        best = result.solutions[0]
        paths = [st.creator.path for st in best.sub_trajectories() if st.creator is not None]
        for branch in branches:  # the plan whose last action made part of it
            prefix = branch[-1].stage.path + "/"
            if any(p.startswith(prefix) for p in paths):
                return branch
    return branches[0]


def _ending(
    spec: TaskSpec, rounds: Sequence[Mapping[str, Any]], last: str, *, repeated: bool = False
) -> str:
    """Why the feedback loop gave up: what each round learned, and the end."""
    lessons = [
        f"{fact} because {reason}"
        for entry in rounds
        for fact, reason in zip(
            entry.get("facts_added", ()), entry.get("reasons", ()), strict=False
        )
    ]
    goal = ", ".join(map(str, spec.goal))
    if repeated:
        return (
            f"{last}. This is the failure of an earlier plan again, after {len(rounds)} "
            f"symbolic plan(s); learned before: {'; '.join(lessons)}"
        )
    return (
        f"{last}. Geometry showed {'; '.join(lessons)}; with that, no symbolic plan reaches "
        f"the goal {goal} (after {len(rounds)} symbolic plan(s))"
    )


def run_pipeline(
    spec: TaskSpec,
    *,
    solutions: int | None = None,
    timeout: float | None = None,
    seed: int | None = None,
    workers: int | None = None,
    on_task: Callable[[Task, Any], None] | None = None,
    plan_workers: int = 1,
) -> PipelineResult:
    """Plan ``spec``: symbolic plan, stage tree, solve. ``solutions``, ``timeout`` (s, of
    planning only) and ``seed`` override the spec's ``planning`` values; ``on_task(task,
    start)`` is called with each stage tree and its start state before it is planned (the
    live viewer watches it there); ``plan_workers``: processes for the stages' motion planning
    (``Task.plan(workers=...)``; ``workers`` is the grasp simulation's). The kernels are
    compiled and the grasps read before the clock starts (``setup`` records how long).
    Raises InputError for a spec the stages cannot be built from and InfeasibleError when the
    goal cannot be reached symbolically; a geometric failure is a result whose
    :meth:`~PipelineResult.explanation` names the action, the stage and the reason."""
    from tamp.warmup import warm_up

    planning = spec.planning
    solutions = planning["solutions"] if solutions is None else solutions
    timeout = planning["timeout"] if timeout is None else timeout
    seed = planning["seed"] if seed is None else seed
    setup: dict[str, float] = {}

    t0 = time.perf_counter()
    symbolic = plan_symbolic(spec) if spec.stages is None else None
    setup["symbolic_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    warm = warm_up(spec.robot)
    setup["compile_s"] = warm.seconds if warm.fresh else 0.0
    _held_object_spheres(spec)
    setup["warm_up_s"] = time.perf_counter() - t0

    grasps: dict[str, list[Any]] = {}

    def grasps_for(plans: Sequence[Plan] | None) -> dict[str, list[Any]]:
        t = time.perf_counter()
        if plans is not None:
            picked = {s.args[0] for p in plans for s in p.steps if s.name in ("pick", "unstack")}
        else:
            picked = set(_picked_in_tree(spec.stages))
        new = picked - set(grasps)
        if new:
            grasps.update(object_grasps(spec, seed=seed, workers=workers, only=new))
        setup["grasps_s"] = setup.get("grasps_s", 0.0) + time.perf_counter() - t
        return {k: grasps[k] for k in picked}

    from tasks.feedback import RoundWatch, diagnose

    rounds: list[dict[str, Any]] = []
    learned: list[str] = []
    reuse = MotionReuse()  # a plan sharing its first actions with a failed one reuses them
    spent = 0.0
    max_rounds = planning["feedback_rounds"] if symbolic is not None else 1
    while True:
        plans = None if symbolic is None else symbolic.plans
        task, all_actions, start = build_task(spec, plans, grasps_for(plans))
        if on_task is not None:
            on_task(task, start)
        watch = None
        one_plan = len({a.branch for a in all_actions}) <= 1
        early = planning["feedback_early"]
        if early and symbolic is not None and one_plan and len(rounds) + 1 < max_rounds:
            watch = RoundWatch(spec, symbolic, all_actions, learned, threshold=early)
            task.add_step_listener(watch)
        reused_before = reuse.hits
        result = task.plan(
            solutions,
            timeout=max(timeout - spent, 0.0),
            seed=seed,
            workers=plan_workers,
            reuse=reuse if symbolic is not None else None,
        )
        actions = _solved_branch(all_actions, result)
        spent += result.elapsed
        log.info(
            "%s: %d solution(s) in %.2f s (%s)",
            spec.name,
            len(result.solutions),
            result.elapsed,
            result.reason.value,
        )
        run = PipelineResult(
            spec=spec,
            symbolic=symbolic,
            task=task,
            actions=actions,
            result=result,
            start=start,
            setup=setup,
            seed=seed,
            timeout=timeout,
            max_solutions=solutions,
            rounds=rounds,
            learned=tuple(learned),
            all_actions=all_actions,
        )
        entry: dict[str, Any] = {
            "plan": [a.label for a in actions],
            "solutions": len(result.solutions),
            "planning_s": result.elapsed,
            "failures": sum(len(s.failures) for s in task.walk()),
            "motions_reused": reuse.hits - reused_before,
        }
        if len(run.branches()) > 1:
            entry["alternatives"] = [[a.label for a in b] for b in run.branches()]
        if watch is not None and watch.finding is not None and not result:
            entry["ended_early"] = watch.note
        rounds.append(entry)
        if result or symbolic is None or len(rounds) >= max_rounds or spent >= timeout:
            entry["outcome"] = "solved" if result else run.explanation()
            return run
        findings = []
        for branch in run.branches():  # what each plan's failure teaches, once
            for f in diagnose(dataclasses.replace(run, actions=branch)):
                if f.fact not in learned and all(f.fact != g.fact for g in findings):
                    findings.append(f)
        entry["outcome"] = run.explanation()
        entry["facts_added"] = [f.fact for f in findings]
        entry["reasons"] = [f.reason for f in findings]
        if not findings:  # nothing new was learned: the same failure again ends the task
            if len(rounds) > 1:
                run.ending = _ending(spec, rounds, run.explanation(), repeated=True)
            return run
        for f in findings:
            learned.append(f.fact)
            learned.extend(x for x in f.also if x not in learned)
        log.info("%s: replanning with %s", spec.name, " ".join(f.fact for f in findings))
        t = time.perf_counter()
        try:
            symbolic = plan_symbolic(spec, extra_facts=learned)
        except InfeasibleError as error:
            entry["replan"] = str(error)
            run.ending = _ending(spec, rounds, run.explanation())
            return run
        finally:
            setup["symbolic_s"] += time.perf_counter() - t
