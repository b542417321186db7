"""Geometric feedback to the symbolic planner: why an action failed, as facts.

When the stage tree of a symbolic plan finds no solution, :func:`diagnose` reads the failures
of the first action that found nothing and turns them into facts of the manipulation domain
(``symbolic/domains/manipulation.pddl``), added to the start state of the next symbolic plan:

- a pick of ``A`` whose grasps collide with a movable object ``B`` (grasp IK, approach, the
  transit to the grasp), for the object named most often: ``(obstructs-from B R A)`` when ``B``
  stands in region ``R`` then (``B`` blocks ``A`` whenever it is in ``R``: a plan that moves
  ``B`` away and must put it back does so after ``A``), and ``(obstructs B A)`` when ``B``
  stands there at the start (or when it stands in no region: moving it anywhere clears it);
- a pick of ``A`` that fails for any other reason (out of reach, IK everywhere):
  ``(blocked A)``;
- a place or stack of ``A`` on ``S`` whose place poses collide with a movable ``B`` that stands
  on ``S`` then: ``(occupies B S)`` (``S`` has no room while ``B`` is on it), with ``(full S)``
  when ``B`` stands there at the start;
- any other place or stack of ``A`` on ``S`` whose place poses all fail (out of reach, in the
  way of something fixed, too large): ``(cannot-place A S)``.

Where an object stands when the action runs is read from the plan: its last place or stack
before the action, else the start state. Each finding carries its reason in words, for the
record and the explanation. Failure comments name colliding pairs as ``a - b`` (``all 2 IK
solution(s) in collision: panda_link5 - box``); that is what is read here.

A round need not explore its whole stage tree to learn this. :class:`RoundWatch`, called after
every planning step, ends a round early when its first unsolved action has failed
``threshold`` times after the action before it found ``inputs`` solutions, and those failures
already show a movable object in the way (a new ``obstructs``, ``obstructs-from`` or
``occupies`` fact): more of the round would try every remaining combination against the same
object (sort_bottles' first round ran into the blue bottle 288 times). Other reasons (out of
reach, no free place pose) can be bad luck of the first grasps, and a ``cannot-place`` or
``blocked`` fact can make the goal unreachable, so they wait for the round to end.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass
from typing import Any

__all__ = ["Finding", "RoundWatch", "diagnose", "where_stands"]

_PAIR = re.compile(r"([A-Za-z0-9_\-]+) - ([A-Za-z0-9_\-]+)")


@dataclass(frozen=True)
class Finding:
    """A fact learned from geometry (PDDL, ``(obstructs b a)``) and why (words). ``also``:
    facts that hold at the start because of it (``(full s)`` for an object that occupies
    ``s`` from the start), added with it."""

    fact: str
    reason: str
    also: tuple[str, ...] = ()


def _failures_under(stage: Any) -> list[str]:
    out = []
    for s in stage.walk():
        out.extend(f.comment for f in s.failures if f.comment)
    return out


def _named_objects(comments: list[str], movable: set[str], exclude: str) -> Counter[str]:
    counts: Counter[str] = Counter()
    for text in comments:
        for a, b in _PAIR.findall(text):
            for name in (a, b):
                if name in movable and name != exclude:
                    counts[name] += 1
    return counts


def _first_failed(run: Any) -> Any:
    """The first action whose container found no solution."""
    for action in run.actions:
        if not action.stage.solutions:
            return action
    return None


def where_stands(run: Any, obj: str, before: int) -> tuple[str | None, bool]:
    """Where ``obj`` stands when action ``before`` (1-based) of ``run``'s plan starts: the
    surface of its last place or stack before it (the most specific: a region rather than the
    table it is part of), else where it stands at the start; and whether that is its start
    place (it was not moved before)."""
    for action in reversed(run.actions[: before - 1]):
        if action.step.name in ("place", "stack") and action.step.args[0] == obj:
            return action.step.args[1], False
        if action.step.name in ("pick", "unstack") and action.step.args[0] == obj:
            return None, False  # picked and not put down: held
    state = run.symbolic.state if run.symbolic is not None else None
    if state is None:
        return None, True
    regions = {r.name for r in run.spec.regions}
    under = [a[1] for p, a in state.facts if p == "on" and a[0] == obj]
    in_region = [s for s in under if s in regions]
    if in_region:
        return in_region[0], True
    return (under[0] if under else None), True


def diagnose(run: Any) -> list[Finding]:
    """Facts that explain why ``run`` (a :class:`~tasks.pipeline.PipelineResult` without a
    solution) failed; empty when nothing can be said."""
    action = _first_failed(run)
    if action is None:
        return []
    spec = run.spec
    movable = {o.name for o in spec.objects if o.movable}
    kind, args = action.step.name, action.step.args
    comments = _failures_under(action.stage)
    regions = {r.name for r in spec.regions}
    if kind in ("pick", "unstack"):
        target = args[0]
        named = _named_objects(comments, movable, target)
        if named:
            blocker, count = named.most_common(1)[0]
            why = f"{count} failure(s) of {action.label} collide with {blocker}"
            place, at_start = where_stands(run, blocker, action.index)
            if place in regions:
                return [
                    Finding(
                        f"(obstructs-from {blocker} {place} {target})",
                        f"{why}, which stands in {place}",
                        (f"(obstructs {blocker} {target})",) if at_start else (),
                    )
                ]
            return [Finding(f"(obstructs {blocker} {target})", why)]
        why = comments[0] if comments else "no grasp could be reached"
        return [Finding(f"(blocked {target})", f"{action.label}: {why}")]
    if kind in ("place", "stack"):
        obj, where = args[0], args[1]
        named = _named_objects(comments, movable, obj)
        for blocker, _count in named.most_common():
            place, at_start = where_stands(run, blocker, action.index)
            if place == where:
                return [
                    Finding(
                        f"(occupies {blocker} {where})",
                        f"{action.label}: {sum(named.values())} place pose(s) collide with "
                        f"{blocker}, which stands on {where}",
                        (f"(full {where})",) if at_start else (),
                    )
                ]
        why = comments[0] if comments else "no place pose could be reached"
        if named:
            why = f"{sum(named.values())} place pose(s) collide with {', '.join(sorted(named))}"
        return [Finding(f"(cannot-place {obj} {where})", f"{action.label}: {why}")]
    return []


#: the facts a round may be ended early for (a movable object in the way: moving it is a plan)
_EARLY = ("(obstructs ", "(obstructs-from ", "(occupies ")


@dataclass
class _Partial:
    """What :func:`diagnose` reads of a run: the spec, the symbolic result, the actions."""

    spec: Any
    symbolic: Any
    actions: tuple[Any, ...]


class RoundWatch:
    """A step listener (:meth:`stages.Task.add_step_listener`) that ends a feedback round
    early (see the module docstring): when the first action without a solution has ``inputs``
    solutions of the action before it to start from and ``threshold`` failures in its stages,
    its failures are diagnosed, and if they show a movable object in the way that ``learned``
    does not hold yet, the task is preempted and :attr:`finding` says why. The failures are
    diagnosed again each time their count doubles. Counts of steps and failures only: the
    same seed ends the same round at the same step."""

    def __init__(
        self,
        spec: Any,
        symbolic: Any,
        actions: tuple[Any, ...],
        learned: tuple[str, ...] | list[str],
        *,
        threshold: int = 32,
        inputs: int = 2,
    ) -> None:
        self.run = _Partial(spec, symbolic, tuple(actions))
        self.learned = set(learned)
        self.threshold = threshold
        self.inputs = inputs
        self._next: dict[int, int] = {}
        #: the finding the round was ended for, and the action and its failure count then
        self.finding: Finding | None = None
        self.action: Any = None
        self.failures = 0

    def __call__(self, task: Any) -> None:
        if self.finding is not None:
            return
        before = None
        for action in self.run.actions:
            if not action.stage.solutions:
                break
            before = action
        else:
            return
        if before is not None and len(before.stage.solutions) < self.inputs:
            return
        count = sum(len(s.failures) for s in action.stage.walk())
        if count < self._next.get(action.index, self.threshold):
            return
        self._next[action.index] = 2 * count
        for finding in diagnose(self.run):
            if finding.fact not in self.learned and finding.fact.startswith(_EARLY):
                self.finding, self.action, self.failures = finding, action, count
                task.preempt()
                return

    @property
    def note(self) -> str:
        """Why the round was ended early, in words ("" when it was not)."""
        if self.finding is None:
            return ""
        return (
            f"ended early after {self.failures} failures of action {self.action.index} "
            f"{self.action.label}: {self.finding.reason}"
        )
