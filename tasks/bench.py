"""``tamp bench tasks [--tasks a,b] [--robots r,s] [--repeat N] [--workers 1,2] [--json]``:
the task specs planned end to end (with ``--robots``, each task's spec for each robot:
``TASK.yaml`` for the Panda, ``TASK_ROBOT.yaml`` for another, reported as ``TASK@ROBOT``).

For each task of ``tasks/specs/`` (by default ``pick_place``, ``pick_pour_place``,
``blocks_sussman``, ``cluttered_pick``, ``sort_bottles``, ``nonmonotonic``, ``hanoi3`` and
``wash_and_store``):

- ``first_solution_s``: the planning time to the first complete solution: every feedback
  round's ``Task.plan`` and symbolic search (the median of ``--repeat`` runs, each with its own
  seed 0, 1, ...);
- ``ten_solutions_s``: the time to ten solutions (one run, seed 0) and ``solutions`` found;
- ``symbolic_plan_s``: the symbolic search;
- ``stage_time_s``: compute time by action kind (transit and pick, pour, place ...), summed
  over the stages of each action container, in the ten-solution run;
- ``symbolic_plans_tried`` and ``feedback_facts``: the plans the feedback loop tried and the facts
  it learned from geometry;
- ``sim_success``, ``liquid_in_glass`` and ``sim_speed``: the best solution replayed in pybullet
  (``tamp simulate``): its verdict, the fraction of the liquid that ends in the pour's target, and
  simulated seconds per wall second (target >= 5, issue 18); ``sim_cpu_speed``: simulated seconds
  per CPU second of the replay's thread, the same figure less disturbed by other processes;
- ``dense_check_ok``: the ten-solution file passes ``tamp check`` (dense exact check,
  continuity, limits);
- with ``--workers 1,2``: ``ten_solutions_s_workers_N``, the ten-solution run planned with N
  stage workers (``Task.plan(workers=N)``; each preceded by an untimed run that starts the
  pool and warms its workers), the runs alternated ``--repeat`` times and the median kept;
  ``workers_same_solutions``: whether every N gave the costs of the first N;
  ``workers_jobs``: what the workers did in the last run of each N (stages.stage_jobs.JobStats);
  ``ten_solutions_cpu_s_workers_N``: the CPU seconds of the planning process over the whole
  pipeline call (median) and ``ten_solutions_worker_cpu_s_workers_N`` the workers' CPU seconds
  on the run's jobs: on a machine that others load, the wall-clock figures say little, these
  say where the work went (the planning process's share is the part that stays serial);
  ``ten_solutions_worker_process_cpu_s_workers_N`` (N > 1): the CPU seconds of the workers'
  processes per run (the mean over the runs; from ``/proc``, in 10 ms ticks, None elsewhere):
  the jobs and what a worker spends beside them. The planning process's CPU plus this, divided
  by the machine's cores, is the least wall time a run can take: measured on the 2-core
  machine it is within 5-10 % of the two-worker figure, so that run is bound by CPU time, and
  only less CPU time in all makes it faster;
  ``workers_priority``: the workers' scheduling priority for each N > 1
  (:data:`stages.worker_pool.PRIORITIES`; ``TAMP_WORKER_PRIORITY`` chooses).
  Issue 20's target: pick_pour_place ``ten_solutions_s_workers_2`` <= 0.6 x
  ``ten_solutions_s_workers_1`` on a 2-core machine.
- with ``--ceiling``: ``ten_solutions_s_alone``, ``ten_solutions_s_two_copies`` and
  ``two_copies_ceiling``, the machine's own limit for that ratio: the one-worker run alone and
  as two independent copies at once (:mod:`tasks.bench_ceiling`).

The kernels are compiled (:func:`tamp.warmup.warm_up`) and the grasp database is filled
before any clock starts; the output says how long that took. Targets (issue 14, warm, on a
2-core machine): pick_pour_place ``first_solution_s`` <= 2 and ``ten_solutions_s`` <= 10;
pick_place ``first_solution_s`` <= 0.5; issue 17: every task's ``first_solution_s`` <= 10.
"""

from __future__ import annotations

import argparse
import json
import logging
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["main", "measure_task", "planning_s"]

SPECS_DIR = Path(__file__).resolve().parent / "specs"
DEFAULT_TASKS = (
    "pick_place",
    "pick_pour_place",
    "blocks_sussman",
    "cluttered_pick",
    "sort_bottles",
    "nonmonotonic",
    "hanoi3",
    "wash_and_store",
)


def _stage_times(run: Any) -> dict[str, float]:
    out: dict[str, float] = {}
    for action in run.actions:
        total = sum(s.compute_time for s in action.stage.children)  # each counts its own
        out[action.kind] = out.get(action.kind, 0.0) + total
    return out


def planning_s(run: Any) -> float:
    """Seconds of planning a pipeline run took (:attr:`PipelineResult.planning_s`)."""
    return float(run.planning_s)


def measure_workers(spec: Any, workers: list[int], *, repeat: int) -> dict[str, Any]:
    """The ten-solution run with each number of stage workers (see the module docstring)."""
    from stages.worker_pool import configured_priority, worker_pool
    from tasks.pipeline import run_pipeline

    times: dict[int, list[float]] = {n: [] for n in workers}
    cpu: dict[int, list[float]] = {n: [] for n in workers}
    worker_cpu: dict[int, list[float]] = {n: [] for n in workers}
    costs: dict[int, list[float]] = {}
    jobs: dict[str, Any] = {}
    # the workers' process CPU per run (None where /proc cannot be read)
    process_cpu: dict[int, list[float | None]] = {n: [] for n in workers if n > 1}
    for n in workers:  # setup: the pool of n started, its workers warm
        run_pipeline(spec, solutions=10, seed=0, plan_workers=n)
    for _ in range(repeat):
        for n in workers:  # alternated: a load that changes hits every N alike
            pool = worker_pool(n) if n > 1 else None
            p0 = None if pool is None else pool.process_cpu_s()
            c0 = time.process_time()
            run = run_pipeline(spec, solutions=10, seed=0, plan_workers=n)
            cpu[n].append(time.process_time() - c0)
            if pool is not None:
                p1 = pool.process_cpu_s()
                process_cpu[n].append(None if p0 is None or p1 is None else p1 - p0)
            times[n].append(planning_s(run))
            costs[n] = list(run.result.costs)
            stats = run.result.jobs
            jobs[str(n)] = None if stats is None else stats.to_dict()
            worker_cpu[n].append(0.0 if stats is None else stats.worker_cpu_s)
    out: dict[str, Any] = {
        f"ten_solutions_s_workers_{n}": statistics.median(times[n]) for n in workers
    }
    out.update({f"ten_solutions_runs_s_workers_{n}": times[n] for n in workers})
    for n in workers:
        out[f"ten_solutions_cpu_s_workers_{n}"] = statistics.median(cpu[n])
        out[f"ten_solutions_worker_cpu_s_workers_{n}"] = statistics.median(worker_cpu[n])
        if n > 1:  # (the mean: the figures come in 10 ms ticks)
            runs = process_cpu[n]
            out[f"ten_solutions_worker_process_cpu_s_workers_{n}"] = (
                None if None in runs else statistics.mean(runs)  # type: ignore[arg-type]
            )
    first = costs[workers[0]]
    out["workers_same_solutions"] = all(costs[n] == first for n in workers)
    out["workers_priority"] = {str(n): configured_priority(n) for n in workers if n > 1}
    out["workers_jobs"] = jobs
    return out


def measure_task(
    name: str, *, repeat: int = 3, workers: list[int] | None = None, ceiling: bool = False
) -> dict[str, Any]:
    """The figures of task spec ``name`` (see the module docstring)."""
    from tasks.check import check_solution_file
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    spec = load_task_spec(SPECS_DIR / f"{name}.yaml")
    t0 = time.perf_counter()
    run_pipeline(spec, solutions=1, seed=0)  # setup: kernels, grasps, first-call imports
    setup_s = time.perf_counter() - t0
    firsts = []
    for seed in range(repeat):
        run = run_pipeline(spec, solutions=1, seed=seed)
        firsts.append(planning_s(run) if run.result else float("inf"))
    ten = run_pipeline(spec, solutions=10, seed=0)
    from tasks.replay import replay_solution

    with tempfile.TemporaryDirectory() as folder:
        path = ten.write(Path(folder) / f"{name}.json")
        report = check_solution_file(path)
        sim = replay_solution(path, solution=0, seed=0)  # the best solution, in physics
    in_target = [q.in_target for q in sim.liquid if q.in_target is not None]
    parallel = {} if not workers else measure_workers(spec, workers, repeat=repeat)
    if ceiling:
        from tasks.bench_ceiling import measure_two_copies

        parallel.update(measure_two_copies(SPECS_DIR / f"{name}.yaml", repeat=repeat))
    return {
        "first_solution_s": statistics.median(firsts),
        "first_solution_runs_s": firsts,
        "ten_solutions_s": planning_s(ten),
        "solutions": len(ten.result.solutions),
        "best_cost_s": ten.result.costs[0] if ten.result.costs else None,
        "symbolic_plan_s": ten.symbolic.seconds,
        "plan": [a.label for a in ten.actions],
        "stage_time_s": _stage_times(ten),
        "dense_check_ok": bool(report),
        "sim_success": bool(sim),
        "liquid_in_glass": in_target[0] if in_target else None,
        "sim_speed": sim.sim_speed,
        "sim_cpu_speed": sim.sim_seconds / sim.cpu_seconds if sim.cpu_seconds > 0 else None,
        "symbolic_plans_tried": len(ten.rounds),
        "feedback_facts": list(ten.learned),
        "dense_check_states": report.states,
        "setup_s": setup_s,
        **parallel,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tamp bench tasks", description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(DEFAULT_TASKS), help="comma-separated names")
    parser.add_argument("--repeat", type=int, default=3, help="runs for first_solution_s")
    parser.add_argument(
        "--robots",
        default=None,
        help="comma-separated robots (panda,xarm6): TASK for the Panda, TASK_ROBOT for another; "
        "reported as TASK@ROBOT",
    )
    parser.add_argument(
        "--workers",
        default=None,
        help="comma-separated stage worker counts (1,2): ten_solutions_s_workers_N for each",
    )
    parser.add_argument(
        "--ceiling",
        action="store_true",
        help="also the one-worker run alone and as two copies at once: two_copies_ceiling",
    )
    parser.add_argument("--json", action="store_true", help="end with one JSON line of figures")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")
    workers = None
    if args.workers is not None:
        try:
            workers = [int(w) for w in args.workers.split(",") if w.strip()]
        except ValueError:
            parser.error(f"--workers must be comma-separated integers, got {args.workers!r}")
        if not workers or any(w < 1 for w in workers):
            parser.error(f"--workers must be integers >= 1, got {args.workers!r}")
    logging.getLogger().setLevel(logging.WARNING)
    names = [n.strip() for n in args.tasks.split(",") if n.strip()]
    runs = [(n, n) for n in names]  # (reported as, spec)
    if args.robots is not None:
        robots = [r.strip() for r in args.robots.split(",") if r.strip()]
        runs = [(f"{n}@{r}", n if r == "panda" else f"{n}_{r}") for n in names for r in robots]
    known = sorted(p.stem for p in SPECS_DIR.glob("*.yaml"))
    unknown = [spec for _, spec in runs if spec not in known]
    if unknown:
        print(f"tamp bench tasks: unknown task(s) {', '.join(unknown)}; known: {', '.join(known)}")
        return 2
    from tamp.warmup import warm_up

    warm = warm_up()
    print(
        f"setup before the clock: kernels compiled or loaded in {warm.seconds:.1f} s; the grasp "
        "database is filled by each task's first (untimed) run"
    )
    figures: dict[str, Any] = {}
    for name, spec in runs:
        f = measure_task(spec, repeat=args.repeat, workers=workers, ceiling=args.ceiling)
        figures[name] = f
        stage = ", ".join(f"{k} {v:.2f}" for k, v in f["stage_time_s"].items())
        print(
            f"{name}: first solution {f['first_solution_s']:.2f} s (median of {args.repeat}), "
            f"10 solutions {f['ten_solutions_s']:.2f} s ({f['solutions']} found), symbolic "
            f"{f['symbolic_plan_s'] * 1000:.1f} ms; stage time by action: {stage}; dense check "
            f"{'ok' if f['dense_check_ok'] else 'FAILED'}; physics replay "
            f"{'ok' if f['sim_success'] else 'FAILED'} ({f['sim_speed']:.1f}x real time, "
            f"{f['sim_cpu_speed'] or 0:.1f}x per CPU s"
            + (
                f", liquid in glass {f['liquid_in_glass']:.0%}"
                if f["liquid_in_glass"] is not None
                else ""
            )
            + f"); setup {f['setup_s']:.1f} s"
        )
        if workers:
            per = ", ".join(
                f"{n} worker(s) {f[f'ten_solutions_s_workers_{n}']:.2f} s" for n in workers
            )
            same = "same" if f["workers_same_solutions"] else "DIFFERENT"
            cpus = ", ".join(
                f"{n}: {f[f'ten_solutions_cpu_s_workers_{n}']:.2f} + "
                f"{f[f'ten_solutions_worker_cpu_s_workers_{n}']:.2f}"
                for n in workers
            )
            print(
                f"{name}: 10 solutions with {per} (median of {args.repeat}); {same} solutions; "
                f"CPU s, planning process + workers: {cpus}"
            )
        if args.ceiling:
            print(
                f"{name}: one worker alone {f['ten_solutions_s_alone']:.3f} s, as one of two "
                f"copies at once {f['ten_solutions_s_two_copies']:.3f} s: the machine's "
                f"ceiling for the two-worker ratio {f['two_copies_ceiling']:.3f}"
            )
    if args.json:
        print(json.dumps({"warm_up_s": warm.seconds, "tasks": figures}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
