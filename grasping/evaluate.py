"""Evaluate grasp candidates: several noisy trials each, in parallel across processes.

The trials of candidate ``i`` draw their pose noise from a generator seeded with
``(seed, i)``, so the results are the same whatever the number of workers and whatever order the
candidates finish in. Each worker process runs whole candidates; every trial opens its own
pybullet client.

A candidate's score is the mean of its trial scores; it holds when every trial held.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from grasping.candidates import GraspCandidate
from grasping.gripper import GripperModel
from grasping.objects import GraspObject
from grasping.progress import ProgressBar
from grasping.trial import TrialResult, TrialSettings, run_trial
from tamp.errors import InputError

__all__ = [
    "CandidateResult",
    "TrialPool",
    "available_cores",
    "candidate_rng",
    "evaluate_candidate",
    "evaluate_candidates",
]

logger = logging.getLogger(__name__)

# glibc's mallopt parameters (malloc.h).
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3


@dataclass(frozen=True)
class CandidateResult:
    """The trials of one candidate (``index`` as in its candidate set), their mean ``score``
    in [0, 1], and whether every trial held."""

    index: int
    score: float
    holds: bool
    trials: tuple[TrialResult, ...]


def available_cores() -> int:
    """Cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def candidate_rng(seed: int, index: int) -> np.random.Generator:
    """The noise generator of candidate ``index`` for base ``seed``."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(index)]))


def evaluate_candidate(
    gripper: GripperModel,
    obj: GraspObject,
    candidate: GraspCandidate,
    settings: TrialSettings,
    seed: int,
) -> CandidateResult:
    """Run ``settings.trials`` trials of one candidate, in this process."""
    rng = candidate_rng(seed, candidate.index)
    trials = tuple(
        run_trial(gripper, obj, candidate, settings, rng) for _ in range(settings.trials)
    )
    score = float(np.mean([t.score for t in trials]))
    return CandidateResult(candidate.index, score, all(t.held for t in trials), trials)


def _worker_init() -> None:
    """Set up a worker process (ours alone, so process-wide settings are fine here).

    Every pybullet client allocates about 30 MB that glibc would map fresh, and fault in page by
    page, for each trial; keeping such blocks on the heap makes a trial's set-up 4x cheaper.
    """
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None)
            libc.mallopt(_M_MMAP_THRESHOLD, 64 * 1024 * 1024)
            libc.mallopt(_M_TRIM_THRESHOLD, 256 * 1024 * 1024)


class _RayExecutor(Executor):
    """Candidates as Ray tasks (one CPU each): a local Ray of ``workers`` CPUs, or the cluster
    at ``address``. Results are the same as in processes: each candidate's noise comes from its
    own seed, whichever worker runs it."""

    def __init__(self, address: str | None, workers: int) -> None:
        try:
            import ray
        except ImportError:
            raise InputError("--ray needs Ray: pip install 'tamp[ray]'") from None
        self._ray = ray
        self._started = not ray.is_initialized()
        if self._started:
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        self._remote = ray.remote(num_cpus=1, max_retries=2)(_ray_evaluate)

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        if fn is not evaluate_candidate:
            raise InputError("the Ray trial pool runs grasp candidates only")
        return self._remote.remote(*args, **kwargs).future()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if self._started:
            self._ray.shutdown()
            self._started = False


def _ray_evaluate(*args: object, **kwargs: object) -> CandidateResult:
    """:func:`evaluate_candidate` in a Ray worker, set up like a pool worker first."""
    _worker_init()
    return evaluate_candidate(*args, **kwargs)  # type: ignore[arg-type]


class TrialPool:
    """A pool of worker processes for trials, reusable across objects; a context manager.

    ``workers=None`` uses every available core; ``1`` runs in this process. On Linux workers are
    forked (quick to start, and a caller's script needs no ``if __name__ == "__main__"`` guard);
    they use only pybullet clients they open themselves, never one the caller has open.
    Elsewhere they are spawned. ``ray`` (an address, or ``""`` for a local Ray of ``workers``
    CPUs) runs the candidates as Ray tasks instead, across the machines of a cluster.
    """

    def __init__(self, workers: int | None = None, *, ray: str | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or workers < 1):
            raise InputError(f"workers must be a positive integer, got {workers!r}")
        self.workers = workers or available_cores()
        self.ray = ray
        self._executor: Executor | None = None

    def _pool(self) -> Executor:
        if self._executor is None and self.ray is not None:
            self._executor = _RayExecutor(self.ray or None, self.workers)
        if self._executor is None:
            method = "fork" if sys.platform.startswith("linux") else "spawn"
            context = multiprocessing.get_context(method)
            self._executor = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=context, initializer=_worker_init
            )
        return self._executor

    def evaluate(
        self,
        gripper: GripperModel,
        obj: GraspObject,
        candidates: Sequence[GraspCandidate],
        settings: TrialSettings,
        seed: int = 0,
        *,
        progress: bool | None = None,
        label: str = "grasp trials",
        on_result: Callable[[CandidateResult], None] | None = None,
    ) -> tuple[CandidateResult, ...]:
        """Evaluate ``candidates`` and return their results in the same order.

        ``progress`` draws a bar on stderr (``None``: when stderr is a terminal); ``on_result`` is
        called with each result as it arrives (in completion order), so that a caller can keep
        what finished when the rest is interrupted.
        """
        candidate_rng(seed, 0)  # check the seed here rather than in a worker
        total = len(candidates) * settings.trials
        results: dict[int, CandidateResult] = {}
        with ProgressBar(total, label, unit="trials", enabled=progress) as bar:
            if self.ray is None and (self.workers == 1 or len(candidates) <= 1):
                for candidate in candidates:
                    result = evaluate_candidate(gripper, obj, candidate, settings, seed)
                    results[candidate.index] = result
                    if on_result is not None:
                        on_result(result)
                    bar.update(settings.trials)
            else:
                pool = self._pool()
                futures = [
                    pool.submit(evaluate_candidate, gripper, obj, candidate, settings, seed)
                    for candidate in candidates
                ]
                for future in as_completed(futures):
                    result = future.result()
                    results[result.index] = result
                    if on_result is not None:
                        on_result(result)
                    bar.update(settings.trials)
        return tuple(results[c.index] for c in candidates)

    def close(self) -> None:
        """Stop the worker processes."""
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def __enter__(self) -> TrialPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def evaluate_candidates(
    gripper: GripperModel,
    obj: GraspObject,
    candidates: Sequence[GraspCandidate],
    settings: TrialSettings,
    seed: int = 0,
    *,
    workers: int | None = None,
    progress: bool | None = None,
) -> tuple[CandidateResult, ...]:
    """Evaluate ``candidates`` with a pool of ``workers`` processes that lives for this call."""
    with TrialPool(workers) as pool:
        return pool.evaluate(gripper, obj, candidates, settings, seed, progress=progress)
