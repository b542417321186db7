"""Fallbacks: try the children in order, the next one only when the previous one is exhausted
without a solution.

What "exhausted" means depends on the interface the children share, so Fallbacks has three
variants, chosen when planning starts:

- **generator**: the first child that produces any solution is the only one used; later
  children run only if every earlier one finished without a solution.
- **propagator** (forward or backward): per incoming state (a *job*): the job goes to the first
  child; if that child finishes it without a solution, to the next; the job is done as soon as
  one child solved it (or all failed: then, with pruning on, the job's branch is pruned).
- **connector**: per state pair: the first child gets every pair; a pair the first child fails
  to connect goes to the second child, and so on; a pair the last child fails is a failure of
  the Fallbacks. Children must all be connectors.
"""

from __future__ import annotations

import logging
from bisect import insort_right
from typing import Any

from stages.connector import Connector, _pair_key
from stages.flags import CONNECT, GENERATE, PROPAGATE_BACKWARD, PROPAGATE_FORWARD
from stages.interface import ENABLED, Interface, InterfaceState, SortedInterface
from stages.parallel import ParallelContainer
from stages.solution import Solution
from stages.stage import InitProblem, Stage

__all__ = ["Fallbacks"]

logger = logging.getLogger(__name__)

_GEN, _PROP, _CONN = "generator", "propagator", "connector"


class Fallbacks(ParallelContainer):
    """Children tried in order; see the module docstring for the three variants."""

    kind = "fallbacks"

    def __init__(self, name: str, **options: Any) -> None:
        super().__init__(name, **options)
        self._clear_variant()

    def reset(self) -> None:
        super().reset()
        self._clear_variant()

    def _clear_variant(self) -> None:
        #: "generator", "propagator" or "connector" once planning started
        self.variant: str | None = None
        self._current = 0
        self._forward = True
        self._job: InterfaceState[Any] | None = None
        self._job_has_solutions = False
        self._job_reported = False
        self._active: int | None = None

    def _init_external_interfaces(self, problems: list[InitProblem]) -> None:
        req = self._required_resolved
        if req == GENERATE:
            self.variant = _GEN
        elif req in (PROPAGATE_FORWARD, PROPAGATE_BACKWARD):
            self.variant = _PROP
            self._forward = req == PROPAGATE_FORWARD
            # jobs wait here; they are handed to one child at a time
            if self._forward:
                self.starts = SortedInterface()
            else:
                self.ends = SortedInterface()
        elif req == CONNECT:
            bad = [c.name for c in self._children if not isinstance(c, Connector)]
            if bad:
                problems.append(
                    InitProblem(
                        self.path,
                        "fallbacks with a connector interface need connector children; "
                        f"not connectors: {', '.join(bad)}",
                    )
                )
                return
            self.variant = _CONN
            first = self._children[0]
            self.starts = Interface(
                lambda s, u: self._copy_state(True, s, first.starts, u)  # type: ignore[arg-type]
            )
            self.ends = Interface(
                lambda s, u: self._copy_state(False, s, first.ends, u)  # type: ignore[arg-type]
            )
        else:
            problems.append(InitProblem(self.path, "cannot resolve the children's interface"))

    # ------------------------------------------------------------------ computing
    def _can_compute(self) -> bool:
        if self._budget is not None and self.compute_time >= self._budget:
            return False
        if self.variant == _CONN:
            for i, child in enumerate(self._children):
                if child._can_compute():
                    self._active = i
                    return True
            self._active = None
            return False
        n = len(self._children)
        if self._current < n and not self._children[self._current]._can_compute():
            return self._next_job()
        return self._current < n

    def _compute(self) -> None:
        if self.variant == _CONN:
            if self._active is not None:
                self._children[self._active]._run_compute()
            return
        n = len(self._children)
        if self._current < n:
            child = self._children[self._current]
            child._run_compute()
            if (
                self.variant == _PROP
                and self._job is not None
                and self._current == n - 1
                and not self._job_has_solutions
                and not self._job_reported
                and not child._can_compute()
            ):
                # the last child is done with the job, without a solution: prune now, before
                # the stages around us spend time on the dead branch
                self._job_reported = True
                self._job_failed(self._job)

    def _next_job(self) -> bool:
        """Advance to the next child (and job); True when the current child can compute."""
        children = self._children
        n = len(children)
        if self.variant == _GEN:
            if self._solutions:
                self._current = n  # stay with the child that succeeded: done
                return False
            self._current += 1
            while self._current < n and not children[self._current]._can_compute():
                self._current += 1
            return self._current < n
        jobs = self.starts if self._forward else self.ends
        assert jobs is not None
        job = self._job
        if job is not None:
            if not self._job_has_solutions:
                self._current += 1  # this child could not solve the job: try the next one
                if self._current < n:
                    logger.debug("%s: trying %r", self.path, children[self._current].name)
            else:
                self._current = n  # solved: the job is done
        solved = self._job_has_solutions
        self._job_has_solutions = False
        if self._current >= n:
            if job is not None:
                if not solved and not self._job_reported:
                    self._job_failed(job)
                if job.owner is jobs:
                    jobs.remove(job)
                self._job = None
            self._current = 0
        if self._job is None:
            front = jobs.front()
            if front is None or not front.enabled:
                return False
            self._job = front
            self._job_reported = False
        job = self._job
        self._set_status(not self._forward, None, None, job, ENABLED)
        child = children[self._current]
        target = child.starts if self._forward else child.ends
        assert target is not None
        self._copy_state(self._forward, job, target, 0)
        return True

    def _job_failed(self, job: InterfaceState[Any]) -> None:
        # every child finished the job without a solution: it is a dead end
        if self._pruning and self.parent is not None:
            if self._forward:
                self.parent._on_child_failure(self, job, None)
            else:
                self.parent._on_child_failure(self, None, job)

    # ------------------------------------------------------------------ children's results
    def _on_child_solution(self, solution: Solution) -> None:
        if self.variant == _PROP:
            self._job_has_solutions = True
        self._lift_child(solution)

    def _on_child_failure(
        self, child: Stage, start: InterfaceState[Any] | None, end: InterfaceState[Any] | None
    ) -> None:
        # a child's failure prunes nothing here: the next child may still succeed
        if self.variant != _CONN or start is None or end is None:
            return
        i = self._children.index(child)
        if i + 1 < len(self._children):
            nxt = self._children[i + 1]
            assert isinstance(nxt, Connector)
            insort_right(nxt.pending, (start, end), key=_pair_key)
        elif self.parent is not None:
            self.parent._on_child_failure(
                self, self._int2ext.get(start, start), self._int2ext.get(end, end)
            )
