"""``tamp bench reliability [--skip-cold] [--fuzz N] [--json]``: does a budget mean planning
time, does a cold machine plan what a warm one plans, and is bad input refused clearly?

- ``cold_first_plan_same_as_warm``: ``pick_place`` planned in a fresh process with an empty
  numba cache (``NUMBA_CACHE_DIR`` in a temporary folder: every kernel compiles), then again
  in a second process with that cache; true when both find the same solutions (costs and
  first trajectory). ``cold_compile_s`` is the cold process's warm-up. ``--skip-cold`` leaves
  it out (it takes minutes).
- ``timeout_overshoot_ms_p95``: how far past its budget a call returns (ms, 95th percentile)
  over every planner of :data:`tamp.motion.planning.PLANNERS` (a narrow-passage problem:
  the hand into an open box, budgets 10, 50, 200 ms) and ``Task.plan`` of the
  pick-pour-place (budgets 10 ms to 1 s, 3 seeds); ``timeout_within_tolerance`` the fraction
  within the limit plus 10 % or plus 5 ms, whichever is larger; the worst calls are listed, and
  ``timeout_misses`` lists every call outside the tolerance. The load average when it ran is
  ``load_average`` (a busy machine stretches every call).
- ``fuzz_cases``, ``fuzz_tracebacks``, ``fuzz_hangs``: ``--fuzz N`` seeded random mutations
  (keys deleted, values of the wrong type, NaN, huge and negative numbers, unicode, text cut
  short) of the shipped task specs and of a solution file, each read by its loader; a
  traceback is any exception other than a located ``InputError``, a hang a read over 10 s.
"""

from __future__ import annotations

import argparse
import copy
import json
import logging
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["fuzz", "main", "overshoot"]

SPECS_DIR = Path(__file__).resolve().parent / "specs"


# ------------------------------------------------------------------------------ cold vs warm

_WORKER = """
import json, sys, time
t0 = time.perf_counter()
from tamp.warmup import warm_up
from tasks.pipeline import run_pipeline
from tasks.spec import load_task_spec
spec = load_task_spec(sys.argv[1])
w = warm_up(spec.robot)
run = run_pipeline(spec, solutions=2, timeout=600.0, seed=0)
subs = run.result.solutions[0].sub_trajectories() if run.result else []
first = [s.trajectory.positions.round(9).tolist() for s in subs if s.trajectory is not None]
print(json.dumps({"compile_s": w.seconds, "costs": [round(c, 9) for c in run.result.costs],
                  "first": first, "planning_s": run.result.elapsed}))
"""


def cold_versus_warm() -> dict[str, Any]:
    """Plan pick_place cold (empty numba cache) and warm, in fresh processes."""
    with tempfile.TemporaryDirectory(prefix="tamp-numba-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = []
        for _ in range(2):
            done = subprocess.run(
                [sys.executable, "-c", _WORKER, str(SPECS_DIR / "pick_place.yaml")],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            out.append(json.loads(done.stdout.strip().splitlines()[-1]))
    cold, warm = out
    return {
        "cold_first_plan_same_as_warm": bool(
            cold["costs"] and cold["costs"] == warm["costs"] and cold["first"] == warm["first"]
        ),
        "cold_compile_s": cold["compile_s"],
        "warm_compile_s": warm["compile_s"],
        "cold_costs": cold["costs"],
        "warm_costs": warm["costs"],
    }


# ------------------------------------------------------------------------------ overshoot


def _cage_problem():
    """The Panda's hand, lowered into an open box: a narrow passage every planner finds hard."""
    from tamp.core.collision import checker_for
    from tamp.core.kinematics import frame_pose
    from tamp.core.robot_model import load_robot
    from tamp.core.scene import Scene, WorldObject
    from tamp.core.shapes import Box
    from tamp.core.transforms import translation

    robot = load_robot("panda")
    q0 = robot.named_pose("ready").copy()
    q1 = q0.copy()
    q1[0] = 2.0
    centre = frame_pose(robot, q1, "panda_hand")[:3, 3] + np.array([0.0, 0.0, -0.06])
    half, thick = 0.13, 0.01
    plates = []
    for axis in range(3):
        for sign in (-1, 1):
            if axis == 2 and sign == 1:
                continue  # open at the top: the arm comes in from above
            size = [2 * half + 2 * thick] * 3
            size[axis] = thick
            if axis < 2:
                size[2] = 0.14
            offset = np.zeros(3)
            offset[axis] = sign * (half + thick / 2)
            plates.append(
                WorldObject(f"plate{axis}{sign:+d}", Box(tuple(size)), translation(centre + offset))
            )
    return robot, checker_for(robot, Scene.from_objects(*plates)), q0, q1


def _tolerance(budget: float) -> float:
    return max(0.1 * budget, 0.005)


def overshoot() -> dict[str, Any]:
    """Budgets against the time calls took (see the module docstring)."""
    from tamp.motion import PlanningProblem, plan
    from tamp.motion.planning import PLANNERS
    from tamp.warmup import warm_up
    from tasks.pipeline import build_task, object_grasps, plan_symbolic, run_pipeline
    from tasks.spec import load_task_spec

    robot, checker, q0, q1 = _cage_problem()
    warm_up(robot)
    calls: list[tuple[str, float, float]] = []  # (what, budget s, took s)
    for name in PLANNERS:
        for budget in (0.01, 0.05, 0.2):
            t0 = time.perf_counter()
            plan(PlanningProblem(checker, q0, [q1], planner=name, time_limit=budget, seed=0))
            calls.append((f"plan {name}", budget, time.perf_counter() - t0))
    spec = load_task_spec(SPECS_DIR / "pick_pour_place.yaml")
    run_pipeline(spec)  # setup: grasps, first-call imports
    symbolic, grasps = plan_symbolic(spec), object_grasps(spec)
    for budget in (0.01, 0.05, 0.2, 0.5, 1.0):
        for seed in range(3):
            task, _, _ = build_task(spec, symbolic.plan, grasps)
            t0 = time.perf_counter()
            task.plan(100, timeout=budget, seed=seed)
            calls.append(
                (f"Task.plan pick_pour_place seed {seed}", budget, time.perf_counter() - t0)
            )
    over_ms = np.array([(took - budget) * 1000.0 for _, budget, took in calls])
    within = [took - budget <= _tolerance(budget) for _, budget, took in calls]
    worst = sorted(calls, key=lambda c: (c[2] - c[1]) - _tolerance(c[1]), reverse=True)[:5]
    misses = [c for c in calls if c[2] - c[1] > _tolerance(c[1])]
    return {
        "timeout_overshoot_ms_p95": float(np.percentile(over_ms, 95)),
        "timeout_overshoot_ms_max": float(over_ms.max()),
        "timeout_within_tolerance": float(np.mean(within)),
        "timeout_calls": len(calls),
        "timeout_worst": [
            {"call": what, "budget_ms": b * 1000.0, "took_ms": t * 1000.0} for what, b, t in worst
        ],
        "timeout_misses": [
            {"call": what, "budget_ms": b * 1000.0, "took_ms": t * 1000.0} for what, b, t in misses
        ],
        "load_average": os.getloadavg()[0],
    }


# ------------------------------------------------------------------------------ fuzzing


def _mutate(value: Any, rng: np.random.Generator) -> Any:
    """One random mutation somewhere inside ``value`` (plain YAML/JSON data)."""
    if isinstance(value, dict) and value:
        key = list(value)[int(rng.integers(len(value)))]
        out = dict(value)
        if rng.random() < 0.2:
            del out[key]
        else:
            out[key] = _mutate(value[key], rng)
        return out
    if isinstance(value, list) and value:
        i = int(rng.integers(len(value)))
        out = list(value)
        if rng.random() < 0.15:
            del out[i]
        else:
            out[i] = _mutate(value[i], rng)
        return out
    choices: list[Any] = [
        None, True, -1, 0, -1e300, 1e300, math.nan, math.inf, "ünïcødé ✓", "", [], {},
        [1, 2], {"x": 1}, "1.0", 3, -0.5,
    ]  # fmt: skip
    return choices[int(rng.integers(len(choices)))]


def _one(read, text: str, suffix: str, folder: Path, i: int) -> str:
    """``"ok"``, ``"clear"`` (a located InputError), ``"traceback"`` or ``"hang"``."""
    from tamp.errors import InputError

    path = folder / f"case{i}{suffix}"
    path.write_text(text, encoding="utf-8")
    t0 = time.perf_counter()
    try:
        read(path)
        outcome = "ok"
    except InputError as error:
        outcome = "clear" if path.name in str(error) else "traceback"
    except Exception:  # anything else escaped the readers' checks
        outcome = "traceback"
    if time.perf_counter() - t0 > 10.0:
        outcome = "hang"
    return outcome


def fuzz(cases: int, *, seed: int = 0) -> dict[str, Any]:
    """``cases`` mutations of the task specs and of a solution file, each read back."""
    import yaml

    from stages.record import read_solution_file
    from tamp.core.yaml_io import load_yaml
    from tasks.spec import load_task_spec

    rng = np.random.default_rng(seed)
    specs = [
        json.loads(json.dumps(load_yaml(p, yaml12_booleans=True)))
        for p in sorted(SPECS_DIR.glob("*.yaml"))
    ]
    counts = {"ok": 0, "clear": 0, "traceback": 0, "hang": 0}
    failures: list[str] = []
    with tempfile.TemporaryDirectory(prefix="tamp-fuzz-") as tmp:
        folder = Path(tmp)
        from tasks.pipeline import run_pipeline

        run = run_pipeline(load_task_spec(SPECS_DIR / "pick_place.yaml"), solutions=1)
        solution = json.loads(run.write(folder / "base.json").read_text())

        def read_spec(path: Path) -> None:
            load_task_spec(path).start_q()

        for i in range(cases):
            if i % 2 == 0:
                data = _mutate(copy.deepcopy(specs[int(rng.integers(len(specs)))]), rng)
                text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
                read, suffix = read_spec, ".yaml"
            else:
                data = _mutate(copy.deepcopy(solution), rng)
                text = json.dumps(data)
                read, suffix = read_solution_file, ".json"
            if rng.random() < 0.15:
                text = text[: int(rng.integers(len(text)))]  # cut short
            outcome = _one(read, text, suffix, folder, i)
            counts[outcome] += 1
            if outcome in ("traceback", "hang") and len(failures) < 5:
                failures.append(f"case {i} ({suffix}): {outcome}")
    return {
        "fuzz_cases": cases,
        "fuzz_clear_errors": counts["clear"],
        "fuzz_accepted": counts["ok"],
        "fuzz_tracebacks": counts["traceback"],
        "fuzz_hangs": counts["hang"],
        "fuzz_failures": failures,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="tamp bench reliability", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--skip-cold", action="store_true", help="leave out the cold-cache run")
    parser.add_argument("--fuzz", type=int, default=300, help="fuzz cases (default 300)")
    parser.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = parser.parse_args(argv)
    logging.getLogger().setLevel(logging.WARNING)
    figures: dict[str, Any] = {}
    if not args.skip_cold:
        print("cold versus warm: planning pick_place with an empty numba cache (minutes) ...")
        figures.update(cold_versus_warm())
        print(
            f"  same solutions cold and warm: {figures['cold_first_plan_same_as_warm']} "
            f"(cold compile {figures['cold_compile_s']:.0f} s, outside the budget)"
        )
    figures.update(overshoot())
    print(
        f"timeouts: p95 overshoot {figures['timeout_overshoot_ms_p95']:.1f} ms, max "
        f"{figures['timeout_overshoot_ms_max']:.1f} ms, {figures['timeout_within_tolerance']:.0%} "
        f"of {figures['timeout_calls']} calls within the limit + max(10 %, 5 ms)"
    )
    for w in figures["timeout_worst"]:
        print(f"  {w['call']}: budget {w['budget_ms']:.0f} ms, took {w['took_ms']:.1f} ms")
    figures.update(fuzz(args.fuzz))
    print(
        f"fuzz: {figures['fuzz_cases']} cases, {figures['fuzz_clear_errors']} clear errors, "
        f"{figures['fuzz_accepted']} accepted, {figures['fuzz_tracebacks']} tracebacks, "
        f"{figures['fuzz_hangs']} hangs"
    )
    if args.json:
        print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
