"""``tamp batch SPECS... --out DIR [--ray ADDRESS] [--workers N]``: plan many task specs.

Each task spec is planned end to end (:func:`tasks.pipeline.run_pipeline`) in a Ray worker; the
results stream into ``DIR`` as they come:

- ``<name>.json``: the solution file of each spec (``name``: the spec's file stem, made unique
  with ``-2``, ``-3`` ... when two specs share one), written whole or not at all (to a
  temporary file beside it, then renamed);
- ``summary.json`` (every job: spec, status ``solved`` / ``failed`` / ``error``, solutions, best
  cost, planning and setup seconds, the explanation of a failure) and ``summary.md`` (the same as
  a table), rewritten the same way after each result.

Without ``--ray`` a local Ray is started with ``--workers`` CPUs (default: every core), which
needs nothing set up; ``--ray ADDRESS`` joins an existing cluster (``ray start --head`` on one
machine, ``ray start --address ...`` on the others; the project must be installed on each).
``--local`` plans in this process, one spec after the other, without Ray.

A worker process that dies (killed, out of memory) is retried by Ray (``--retries``, default 2);
a spec that cannot be read or planned is a result (``error`` / ``failed``), not retried. A batch
stopped halfway and started again plans only what is missing: a job whose entry in
``summary.json`` has the same key (the spec file's content, seed, solutions, timeout) and whose
solution file (for ``solved`` and ``failed``) is present is skipped. The same spec and seed give
the same solutions in any worker.

Ray is an optional dependency (``pip install 'tamp[ray]'``; ``make`` installs it).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import os
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tamp.errors import InputError

__all__ = ["Job", "JobResult", "main", "plan_job", "run_batch"]

log = logging.getLogger(__name__)

SUMMARY = "summary.json"
#: Fault injection for tests: a file path; the first job that finds it absent creates it and
#: kills its own worker process, so that Ray's retry is exercised.
CRASH_ONCE_ENV = "TAMP_BATCH_CRASH_ONCE"


@dataclass(frozen=True)
class Job:
    """One spec to plan: its file, the name of its results, the options and a key that changes
    when any of them (or the file's content) does."""

    spec: str
    name: str
    key: str
    seed: int | None = None
    solutions: int | None = None
    timeout: float | None = None


@dataclass
class JobResult:
    """What one job gave: the summary entry and the solution file's text (None without one)."""

    name: str
    spec: str
    key: str
    status: str  # solved | failed | error
    solutions: int = 0
    best_cost_s: float | None = None
    planning_s: float = 0.0
    setup_s: float = 0.0
    message: str = ""
    worker: str = ""
    document: str | None = field(default=None, repr=False)

    def entry(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("document")
        d["file"] = f"{self.name}.json" if self.document is not None else None
        return d


def _key(path: Path, seed: int | None, solutions: int | None, timeout: float | None) -> str:
    digest = hashlib.sha256(path.read_bytes())
    digest.update(json.dumps([seed, solutions, timeout]).encode())
    return digest.hexdigest()[:16]


def make_jobs(
    specs: Sequence[str | Path],
    *,
    seed: int | None = None,
    solutions: int | None = None,
    timeout: float | None = None,
) -> list[Job]:
    """One job per spec file, with unique result names; InputError for a missing file."""
    jobs, names = [], set()
    for s in specs:
        path = Path(s)
        if not path.is_file():
            raise InputError(f"{s}: no such task spec file")
        name, n = path.stem, 1
        while name in names:
            n += 1
            name = f"{path.stem}-{n}"
        names.add(name)
        key = _key(path, seed, solutions, timeout)
        jobs.append(Job(str(path.resolve()), name, key, seed, solutions, timeout))
    return jobs


def plan_job(job: Job) -> JobResult:
    """Plan one job in this process (what a worker runs): the pipeline, the solution file's
    text; a spec that cannot be read or planned is an ``error`` result that says why."""
    crash = os.environ.get(CRASH_ONCE_ENV)
    if crash and not Path(crash).exists():
        Path(crash).write_text(job.name)
        os._exit(17)  # a worker that dies: Ray retries the job in a new one
    from symbolic.errors import SymbolicError
    from tamp.errors import TampError
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    worker = f"{os.uname().nodename}:{os.getpid()}"
    base = {"name": job.name, "spec": job.spec, "key": job.key, "worker": worker}
    try:
        spec = load_task_spec(job.spec)
        run = run_pipeline(spec, solutions=job.solutions, timeout=job.timeout, seed=job.seed)
        with tempfile.TemporaryDirectory() as folder:
            document = run.write(Path(folder) / "solution.json").read_text(encoding="utf-8")
    except (TampError, SymbolicError) as error:
        return JobResult(status="error", message=str(error), **base)
    planning = run.planning_s
    setup = sum(float(v) for v in run.setup.values())
    costs = run.result.costs
    return JobResult(
        status="solved" if run.result else "failed",
        solutions=len(run.result.solutions),
        best_cost_s=float(costs[0]) if costs else None,
        planning_s=planning,
        setup_s=setup,
        message=run.explanation(),
        document=document,
        **base,
    )


def _write_whole(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file, then a rename)."""
    fd, partial = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.chmod(partial, 0o644)
        os.replace(partial, path)
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise


def _read_summary(out: Path) -> dict[str, dict[str, Any]]:
    path = out / SUMMARY
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return {e["name"]: e for e in data["jobs"]}
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise InputError(
            f"{path}: not a batch summary ({error}); remove it to start over"
        ) from None


def _done(out: Path, job: Job, entry: dict[str, Any] | None) -> bool:
    if entry is None or entry.get("key") != job.key:
        return False
    if entry.get("status") == "error":
        return True
    return bool(entry.get("file")) and (out / str(entry["file"])).is_file()


def _markdown(entries: list[dict[str, Any]]) -> str:
    lines = [
        "| task | status | solutions | best cost (s) | planning (s) | setup (s) | note |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in entries:
        cost = "" if e.get("best_cost_s") is None else f"{e['best_cost_s']:.2f}"
        note = (e.get("message") or "").replace("|", "/").replace("\n", " ")[:120]
        lines.append(
            f"| {e['name']} | {e['status']} | {e.get('solutions', 0)} | {cost} | "
            f"{e.get('planning_s', 0.0):.2f} | {e.get('setup_s', 0.0):.2f} | {note} |"
        )
    return "\n".join(lines) + "\n"


def _write_summary(out: Path, jobs: list[Job], entries: dict[str, dict[str, Any]]) -> None:
    ordered = [entries[j.name] for j in jobs if j.name in entries]
    _write_whole(out / SUMMARY, json.dumps({"jobs": ordered}, indent=1) + "\n")
    _write_whole(out / "summary.md", _markdown(ordered))


def _ray_runner(address: str | None, workers: int | None, retries: int) -> Callable[..., Any]:
    """A function that runs jobs on Ray and yields their results as they finish."""
    try:
        import ray
    except ImportError:
        raise InputError(
            "tamp batch needs Ray: pip install 'tamp[ray]' (or run with --local)"
        ) from None
    if not ray.is_initialized():
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(max_retries=retries, num_cpus=1)(plan_job)

    def run(jobs: list[Job]):
        pending = {remote.remote(job): job for job in jobs}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                job = pending.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as error:  # the worker died more often than retried
                    yield JobResult(
                        job.name, job.spec, job.key, "error", message=f"worker lost: {error}"
                    )

    return run


def run_batch(
    jobs: list[Job],
    out: str | Path,
    *,
    local: bool = False,
    address: str | None = None,
    workers: int | None = None,
    retries: int = 2,
) -> list[dict[str, Any]]:
    """Plan every job not yet done in ``out``; the summary entries of all jobs, in order."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    entries = _read_summary(out)
    todo = [j for j in jobs if not _done(out, j, entries.get(j.name))]
    log.info("%d job(s), %d already done, %d to plan", len(jobs), len(jobs) - len(todo), len(todo))
    if todo:
        if local:

            def runner(batch: list[Job]):
                return map(plan_job, batch)
        else:
            runner = _ray_runner(address, workers, retries)
        for result in runner(todo):
            if result.document is not None:
                _write_whole(out / f"{result.name}.json", result.document)
            entries[result.name] = result.entry()
            _write_summary(out, jobs, entries)
            log.info("%s: %s (%s)", result.name, result.status, result.worker)
    _write_summary(out, jobs, entries)
    return [entries[j.name] for j in jobs if j.name in entries]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tamp batch", description=__doc__.split("\n\n")[0])
    parser.add_argument("specs", nargs="+", help="task spec files (YAML)")
    parser.add_argument("--out", required=True, help="folder for the results")
    parser.add_argument("--ray", metavar="ADDRESS", help="join this Ray cluster")
    parser.add_argument("--workers", type=int, help="CPUs of a local Ray (default: all)")
    parser.add_argument("--local", action="store_true", help="plan in this process, no Ray")
    parser.add_argument("--retries", type=int, default=2, help="retries of a dead worker")
    parser.add_argument("--seed", type=int, help="override each spec's planning.seed")
    parser.add_argument("--solutions", type=int, help="override planning.solutions")
    parser.add_argument("--timeout", type=float, help="override planning.timeout (s)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    args = parser.parse_args(argv)
    for name in ("workers", "solutions"):
        value = getattr(args, name)
        if value is not None and value < 1:
            parser.error(f"--{name} must be at least 1, got {value}")
    if args.retries < 0:
        parser.error(f"--retries must be >= 0, got {args.retries}")
    if args.timeout is not None and not args.timeout > 0:
        parser.error(f"--timeout must be > 0 s, got {args.timeout}")
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    jobs = make_jobs(args.specs, seed=args.seed, solutions=args.solutions, timeout=args.timeout)
    t0 = time.perf_counter()
    entries = run_batch(
        jobs,
        args.out,
        local=args.local,
        address=args.ray,
        workers=args.workers,
        retries=args.retries,
    )
    wall = time.perf_counter() - t0
    print(_markdown(entries), end="")
    solved = sum(e["status"] == "solved" for e in entries)
    print(f"{solved} of {len(entries)} solved; {wall:.1f} s; results in {args.out}")
    if args.json:
        print(json.dumps({"jobs": entries, "wall_s": wall}))
    return 0 if solved == len(entries) else 1


if __name__ == "__main__":
    sys.exit(main())
