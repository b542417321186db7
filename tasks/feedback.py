"""Geometric feedback to the symbolic planner: why an action failed, as facts.

When the stage tree of a symbolic plan finds no solution, :func:`diagnose` reads the failures
of the first action that found nothing and turns them into facts of the manipulation domain:

- a pick of ``A`` whose grasps collide with a movable object ``B`` (grasp IK, approach, the
  transit to the grasp): ``(obstructs B A)`` for the object named most often, so the next plan
  moves ``B`` first;
- a pick of ``A`` that fails for any other reason (out of reach, IK everywhere):
  ``(blocked A)``;
- a place or stack of ``A`` on ``S`` whose place poses all fail (``S`` is full, out of reach,
  in the way): ``(cannot-place A S)``.

Each finding carries its reason in words, for the record and the explanation. Failure comments
name colliding pairs as ``a - b`` (``all 2 IK solution(s) in collision: panda_link5 - box``);
that is what is read here.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass
from typing import Any

__all__ = ["Finding", "diagnose"]

_PAIR = re.compile(r"([A-Za-z0-9_\-]+) - ([A-Za-z0-9_\-]+)")


@dataclass(frozen=True)
class Finding:
    """A fact learned from geometry (PDDL, ``(obstructs b a)``) and why (words)."""

    fact: str
    reason: str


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
    if kind in ("pick", "unstack"):
        target = args[0]
        named = _named_objects(comments, movable, target)
        if named:
            blocker, count = named.most_common(1)[0]
            return [
                Finding(
                    f"(obstructs {blocker} {target})",
                    f"{count} failure(s) of {action.label} collide with {blocker}",
                )
            ]
        why = comments[0] if comments else "no grasp could be reached"
        return [Finding(f"(blocked {target})", f"{action.label}: {why}")]
    if kind in ("place", "stack"):
        why = comments[0] if comments else "no place pose could be reached"
        named = _named_objects(comments, movable, args[0])
        if named:
            why = f"{sum(named.values())} place pose(s) collide with {', '.join(sorted(named))}"
        return [Finding(f"(cannot-place {args[0]} {args[1]})", f"{action.label}: {why}")]
    return []
