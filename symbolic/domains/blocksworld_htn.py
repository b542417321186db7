"""HTN methods for 4-operator blocksworld: the near-optimal algorithm of Gupta & Nau (1992).

Repeatedly move a block that can go straight to its final place (on the table, or onto a block
that is already final and clear); when none can, put a misplaced block that is in the way on
the table. Every block is moved at most twice, so a plan has at most 4 steps per block (the
optimum is NP-hard to find; this is within a factor of two of it). The goal is read from the
problem: its ``(on x y)``, ``(ontable x)`` and ``(clear x)`` atoms; blocks it does not mention
may end anywhere, except on a block that the goal wants clear or wants another block on.

The root task is ``(achieve-goals)``. Works with the IPC domain and with
``symbolic/domains/blocksworld.pddl`` (same predicate and action names).
"""

from __future__ import annotations

from symbolic.htn import HtnState, MethodLibrary

__all__ = ["METHODS"]

_TABLE = "table"
_HAND = "hand"


def _positions(state: HtnState) -> tuple[dict[str, str], set[str]]:
    """Where each block is (another block, ``table`` or ``hand``) and which blocks are clear."""
    where: dict[str, str] = {}
    for x, y in state.facts("on"):
        where[x] = y
    for (x,) in state.facts("ontable"):
        where[x] = _TABLE
    for (x,) in state.facts("holding"):
        where[x] = _HAND
    clear = {x for (x,) in state.facts("clear")}
    return where, clear


def _goal_positions(state: HtnState) -> tuple[dict[str, str], dict[str, str | None]]:
    """Where the goal wants each block, and for each block that must end with a given block on
    it (or, ``None``, with nothing on it) that block."""
    goal = {x: y for x, y in state.goal_facts("on")}
    for (x,) in state.goal_facts("ontable"):
        goal[x] = _TABLE
    above: dict[str, str | None] = {y: x for x, y in state.goal_facts("on")}
    for (x,) in state.goal_facts("clear"):
        above.setdefault(x, None)
    return goal, above


def _is_done(
    block: str,
    where: dict[str, str],
    goal: tuple[dict[str, str], dict[str, str | None]],
    memo: dict[str, bool],
) -> bool:
    """True when ``block`` and everything below it are where the goal wants them.

    A block the goal says nothing about is not done when it sits on a block that the goal
    wants some other block on (or wants clear): it is in the way and has to move. Without
    this, with the goal ``(on a x)`` and ``y`` on ``x``, ``y`` counted as done, ``x`` never
    became clear and the methods found nothing to do.
    """
    if block == _TABLE:
        return True
    known = memo.get(block)
    if known is not None:
        return known
    target, above = goal
    below = where.get(block, _TABLE)
    if block in target and target[block] != below:
        done = False
    elif below == _TABLE:
        done = True
    elif below == _HAND or (below in above and above[below] != block):
        done = False  # in the hand, or in the way of the block that must go on ``below``
    else:
        done = _is_done(below, where, goal, memo)
    memo[block] = done
    return done


def achieve_goals(state: HtnState) -> list[tuple[str, ...]] | None:
    """Move one block towards its final place and recurse; nothing left to do ends it."""
    where, clear = _positions(state)
    for block, place in where.items():
        if place == _HAND:
            return [("put-down", block), ("achieve-goals",)]
    goal = _goal_positions(state)
    memo: dict[str, bool] = {}
    waiting = None
    for block in where:
        if _is_done(block, where, goal, memo) or block not in clear:
            continue
        target = goal[0].get(block, _TABLE)
        if target == _TABLE:
            return [("move-one", block, _TABLE), ("achieve-goals",)]
        if _is_done(target, where, goal, memo) and target in clear:
            return [("move-one", block, target), ("achieve-goals",)]
        if waiting is None and where[block] != _TABLE:
            waiting = block
    if waiting is not None:
        return [("move-one", waiting, _TABLE), ("achieve-goals",)]
    return []


def move_one(state: HtnState, block: str, target: str) -> list[tuple[str, ...]]:
    """Pick ``block`` up and put it on ``target`` (a block or ``table``)."""
    return [("get", block), ("put", block, target)]


def get(state: HtnState, block: str) -> list[tuple[str, ...]] | None:
    """Take ``block`` in the hand, from the table or from the block below it."""
    if not state.holds("clear", block) or not state.holds("handempty"):
        return None
    if state.holds("ontable", block):
        return [("pick-up", block)]
    for x, y in state.facts("on"):
        if x == block:
            return [("unstack", block, y)]
    return None


def put(state: HtnState, block: str, target: str) -> list[tuple[str, ...]] | None:
    """Put the held ``block`` on ``target``."""
    if not state.holds("holding", block):
        return None
    if target == _TABLE:
        return [("put-down", block)]
    return [("stack", block, target)]


METHODS = MethodLibrary(root=(("achieve-goals",),), domain="blocksworld")
METHODS.declare("achieve-goals", achieve_goals)
METHODS.declare("move-one", move_one)
METHODS.declare("get", get)
METHODS.declare("put", put)
