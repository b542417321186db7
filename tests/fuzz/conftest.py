"""Shared pieces of the fuzz tests: mutations of documents and texts, and a hang guard.

Each reader is fed mutations of a real input (a shipped task spec, a planned solution file, a
shipped PDDL file, the Panda's robot config): deleted keys, wrong types, NaN and infinities,
huge and negative numbers, unicode, duplicated items, truncated or spliced text. The law is the
same for all: the reader returns, or raises its project's input error naming the file (and the
place in it); never another exception, never a hang.

The mutators take hypothesis' ``data`` object (``st.data()``) so a test draws its mutation from
the document it was given; they come to the tests as fixtures because the test modules are
imported without a package (``--import-mode=importlib``). Every draw is labelled, so a failing
example prints as the path, the operation and the value that broke the reader.

Each test's number of examples is bounded (the folder runs in well under a minute) and
deterministic (``derandomize=True``); each module reads ``TAMP_FUZZ_SCALE`` (default 1) to
multiply them, for a longer hunt by hand: ``TAMP_FUZZ_SCALE=20 .venv/bin/python -m pytest
tests/fuzz``.
"""

from __future__ import annotations

import contextlib
import copy
import math
import re
import signal
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from hypothesis import reject
from hypothesis import strategies as st

#: What a value may be replaced by: every JSON/YAML kind, and the numbers that break code.
NASTY_NUMBERS = (
    0,
    -1,
    1,
    -0.0,
    0.5,
    -1e-300,
    1e-300,
    1e300,
    -1e300,
    10**30,
    -(10**30),
    2**63,
    2**1000,
    10**400,
    math.nan,
    math.inf,
    -math.inf,
)
NASTY_STRINGS = (
    "",
    " ",
    "é",
    "名前",
    "\u202e",
    "\x00",
    "\ufeff",
    "a" * 5000,
    "on(",
    "not on(bottle)",
    "pybullet_data:",
    "../../../../etc/passwd",
    "/",
    "~",
    "nan",
    ".inf",
    "\x00.yaml",
    "missing.yaml",
    "missing.stl",
    "pybullet_data:missing.urdf",
    "~nosuchuser/x.yaml",
    "a" * 300 + ".yaml",
    "9" * 5000,
)
NASTY_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from(NASTY_NUMBERS),
    st.integers(),
    st.floats(),
    st.sampled_from(NASTY_STRINGS),
    st.text(max_size=12),
    st.lists(st.one_of(st.floats(), st.integers(), st.text(max_size=4)), max_size=5),
    st.dictionaries(st.text(max_size=6), st.one_of(st.integers(), st.none()), max_size=3),
)

#: Pieces of text spliced into a file: syntax that opens and never closes, tags, anchors,
#: control characters, a byte-order mark, and deep nesting (a recursive reader's limit).
SPLICES = (
    "[",
    "{",
    "(",
    ")",
    ":",
    "- ",
    "\t",
    "\n",
    '"',
    "'",
    "#",
    "&a ",
    "*a ",
    "!!python/object/apply:os.system ['true'] ",
    "!!binary ",
    "\x00",
    "\x07",
    "\ufeff",
    "\ud7ff",
    "é",
    "€",
    "1e999",
    "-1e999",
    "nan",
    "NaN",
    "Infinity",
    "[a]: ",
    "? [a]\n: ",
    "{a: 1}: ",
    "&x [*x] ",
    "9" * 5000,
    "-" + "9" * 5000,
    "[" * 3000,
    "{" * 3000,
    "(" * 3000,
    "[" * 3000 + "]" * 3000,
    "(" * 3000 + ")" * 3000,
)

_OPERATIONS = ("delete", "replace", "rename", "duplicate", "empty", "wrap", "nest")

#: How deep the ``nest`` operation buries a value in lists: deeper than any file of ours, and
#: than the readers' nesting limits (tamp.core.yaml_io.MAX_DEPTH), but still writable.
NEST_DEPTH = 150


def _children(node: Any) -> list[Any]:
    if isinstance(node, dict):
        return list(node)
    if isinstance(node, list):
        return list(range(len(node)))
    return []


def _pick_path(data: Any, tree: Any) -> list[Any]:
    """A path from the root: a depth is drawn, then a child at each level (so shallow keys are
    hit as often as the numbers deep in a trajectory)."""
    path: list[Any] = []
    node = tree
    depth = data.draw(st.integers(0, 15), label="depth")
    while _children(node) and len(path) < depth:
        keys = _children(node)
        key = keys[data.draw(st.integers(0, len(keys) - 1), label="child")]
        path.append(key)
        node = node[key]
    return path


def _mutate_once(data: Any, tree: Any) -> Any:
    path = _pick_path(data, tree)
    op = data.draw(st.sampled_from(_OPERATIONS), label="operation")
    if not path:  # the root itself
        return [tree] if op in ("wrap", "nest") else data.draw(NASTY_VALUES, label="root")
    parent = tree
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    value = parent[key]
    data.draw(st.just(".".join(map(str, path))), label="path")
    if op == "delete":
        del parent[key]
    elif op == "replace":
        parent[key] = data.draw(NASTY_VALUES, label="value")
    elif op == "rename" and isinstance(parent, dict):
        new = data.draw(st.one_of(st.sampled_from(NASTY_STRINGS), st.text(max_size=8)))
        parent[new] = parent.pop(key)
    elif op == "duplicate" and isinstance(parent, list):
        parent.insert(key, copy.deepcopy(value))
    elif op == "empty":
        parent[key] = type(value)() if isinstance(value, list | dict | str) else None
    elif op == "nest":
        for _ in range(NEST_DEPTH):
            value = [value]
        parent[key] = value
    else:  # wrap (or a rename/duplicate that does not apply to this parent)
        parent[key] = [value]
    return tree


def mutate_tree(data: Any, tree: Any, *, max_mutations: int = 3) -> Any:
    """A deep copy of the JSON-like ``tree`` with 1 to ``max_mutations`` mutations."""
    tree = copy.deepcopy(tree)
    for _ in range(data.draw(st.integers(1, max_mutations), label="mutations")):
        tree = _mutate_once(data, tree)
    return tree


def mutate_text(data: Any, text: str) -> str:
    """``text`` truncated, with a span deleted, or with a nasty piece spliced in."""
    op = data.draw(st.sampled_from(("truncate", "delete", "splice", "unicode")), label="text op")
    at = data.draw(st.integers(0, len(text)), label="at")
    if op == "truncate":
        return text[:at]
    if op == "delete":
        return text[:at] + text[at + data.draw(st.integers(1, 40), label="length") :]
    piece = (
        data.draw(st.sampled_from(SPLICES), label="piece")
        if op == "splice"
        else data.draw(st.text(min_size=1, max_size=4), label="piece")
    )
    return text[:at] + piece + text[at:]


ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class KnownBug:
    """A crash found by fuzzing in a file these tests may not change: reported to its owner,
    and pinned by a strict xfail test with the minimal reproducer (fixing it turns that test
    into an XPASS failure: then delete the xfail and this entry). The property tests skip
    inputs that hit it, so they keep checking everything else.

    It matches an exception of type ``exception`` raised (innermost project frame) in ``file``
    (relative to the repository) whose message matches the regex ``message``.
    """

    exception: type[BaseException]
    file: str
    message: str = ""

    def matches(self, error: BaseException) -> bool:
        if not isinstance(error, self.exception) or not re.search(self.message, str(error)):
            return False
        return _raised_in(error) == self.file


def _raised_in(error: BaseException) -> str | None:
    """The repository file of the innermost traceback frame outside the venv and the tests."""
    found = None
    tb = error.__traceback__
    while tb is not None:
        file = Path(tb.tb_frame.f_code.co_filename)
        if file.is_relative_to(ROOT) and not file.is_relative_to(ROOT / ".venv"):
            relative = file.relative_to(ROOT).as_posix()
            if not relative.startswith("tests/"):
                found = relative
        tb = tb.tb_next
    return found


#: The crashes found by fuzzing in files these tests may not change (see KnownBug); each has a
#: strict xfail reproducer in the test module of its reader. None open now: the ones found so
#: far are fixed, and their reproducers are plain tests.
KNOWN_BUGS: tuple[KnownBug, ...] = ()


def skip_known(error: BaseException) -> None:
    """Discard this example (hypothesis ``reject``) when ``error`` is one of the
    :data:`KNOWN_BUGS`; return otherwise, so the caller re-raises it."""
    if any(bug.matches(error) for bug in KNOWN_BUGS):
        reject()


class HangError(AssertionError):
    """A reader did not return in time."""


@contextlib.contextmanager
def _within(seconds: float) -> Iterator[None]:
    """Fail with :class:`HangError` when the block runs longer than ``seconds`` (wall clock): an
    alarm interrupts a reader stuck in Python code, and the elapsed time is checked too (for
    one stuck in C code, which the alarm only reaches on its return)."""
    use_alarm = hasattr(signal, "setitimer") and sys.platform != "win32"
    if use_alarm:

        def on_alarm(_signum: int, _frame: Any) -> None:
            raise HangError(f"the reader did not return within {seconds} s")

        previous = signal.signal(signal.SIGALRM, on_alarm)
        signal.setitimer(signal.ITIMER_REAL, seconds)
    start = time.monotonic()
    try:
        yield
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, previous)
        elapsed = time.monotonic() - start
        # also when the block raised: a reader that turns the alarm into an InputError hung
        if elapsed > seconds:
            raise HangError(f"the reader took {elapsed:.1f} s (limit {seconds} s)")


#: The wall-clock limit of one reader call, in seconds (a correct call takes milliseconds).
HANG_LIMIT = 10.0


class Fuzz:
    """What the fuzz tests share (a fixture, see the module docstring)."""

    mutate_tree = staticmethod(mutate_tree)
    mutate_text = staticmethod(mutate_text)
    skip_known = staticmethod(skip_known)
    KnownBug = KnownBug
    ROOT = ROOT
    HANG_LIMIT = HANG_LIMIT

    @staticmethod
    def within(seconds: float = HANG_LIMIT) -> contextlib.AbstractContextManager[None]:
        return _within(seconds)


@pytest.fixture(scope="session")
def fuzz() -> type[Fuzz]:
    return Fuzz
