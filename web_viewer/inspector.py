"""The stage inspector's model: a stage's own solutions and failures, why a failure failed,
and what kind each marker is. Pure functions over a :class:`~tamp.solution_file.SolutionFile`
(nothing here talks to viser).

- :func:`stage_entries` lists what a stage made that the file holds: for a leaf stage, each of
  its sub-solutions that is part of a recorded task solution (a segment names the stage and
  the framework's solution id) and each of its recorded failures; for a container, the parts
  of the task solutions that ran through it and the failures below it; for the task, its
  solutions and every failure. A stage's solutions that no task solution used are counted in
  the stage's statistics but not stored in the file, so they cannot be listed.
- :func:`sort_entries` orders them by cost, id, duration or comment.
- :func:`colliding_pairs` reads the colliding pairs out of a failure comment
  (``"... in collision: panda_hand - bottle, panda_link5 - table"``); the solution file has no
  structured field for them.
- :func:`failure_kind` says what a failure is about (``"ik"``, ``"cartesian"``,
  ``"collision"``, ``"other"``), and :func:`marker_category` sorts markers into the kinds the
  viewer toggles (:data:`MARKER_CATEGORIES`).
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from tamp.solution_file import Marker, Segment, SolutionFile, SolutionRecord, StageRecord

__all__ = [
    "MARKER_CATEGORIES",
    "SORT_KEYS",
    "StageEntry",
    "colliding_pairs",
    "compare_markdown",
    "entries_markdown",
    "failure_kind",
    "marker_category",
    "sort_entries",
    "stage_entries",
    "stage_label",
    "stage_tree_markdown",
    "subtree_ids",
]

#: the marker kinds the viewer can toggle, in the order of the toggles
MARKER_CATEGORIES = (
    "grasp frames",
    "IK targets",
    "place poses",
    "pour waypoints",
    "Cartesian arrows",
    "other markers",
)
#: how a stage's entries can be sorted
SORT_KEYS = ("cost", "id", "duration", "comment")

_PAIR_LIST = re.compile(r"in collision[^:]*:\s*([^()]+)")
_PAIR = re.compile(r"([^\s,]+) - ([^\s,]+)")


@dataclass(frozen=True, eq=False)
class StageEntry:
    """One row of the inspector: ``record`` is what plays when it is chosen (a failure's
    own record, or a record made of the segments of a sub-solution); ``source`` is the id of
    the task solution it was taken from (None for a failure); ``stage`` the stage that made
    it."""

    record: SolutionRecord
    stage: int
    source: int | None = None

    @property
    def failed(self) -> bool:
        return self.record.failed

    @property
    def cost(self) -> float:
        return self.record.cost

    @property
    def comment(self) -> str:
        return self.record.comment

    @property
    def id(self) -> int:
        return self.record.id

    def label(self, file: SolutionFile) -> str:
        """The text of the entry in the inspector's dropdown."""
        text = self.record.comment.splitlines()[0] if self.record.comment else ""
        if len(text) > 50:
            text = text[:47] + "..."
        if self.failed:
            return f"✗ [id {self.id}] {file.stages[self.stage].name}: {text or 'failed'}"
        return f"✓ [id {self.id}] cost {self.cost:.3g}: {text}".rstrip(": ")


def subtree_ids(file: SolutionFile, stage: int) -> set[int]:
    """``stage`` and the ids of every stage below it."""
    out = {stage}
    todo = [stage]
    while todo:
        for child in file.stages[todo.pop()].children:
            if child not in out:
                out.add(child)
                todo.append(child)
    return out


def _piece(
    record: SolutionRecord, segments: Sequence[Segment], stage: int, sid: int
) -> SolutionRecord:
    cost = float(sum(s.cost for s in segments))
    comment = "; ".join(s.comment for s in segments if s.comment)
    markers = tuple(m for s in segments for m in s.markers)
    return SolutionRecord(
        id=sid,
        stage=stage,
        failed=False,
        cost=cost,
        comment=comment,
        segments=tuple(segments),
        markers=markers,
    )


def stage_entries(file: SolutionFile, stage: int) -> list[StageEntry]:
    """What the file holds of ``stage``'s own solutions and failures (see the module
    docstring), solutions first in the order met, then failures in order of creation."""
    if stage == 0:
        return [
            StageEntry(s, s.stage if s.failed else 0, None if s.failed else s.id)
            for s in file.solutions
        ]
    st = file.stages[stage]
    below = subtree_ids(file, stage)
    out: list[StageEntry] = []
    seen: set[tuple[int, ...]] = set()
    for sol in file.successes:
        if not st.children:  # a leaf: each of its sub-solutions once
            for seg in sol.segments:
                if seg.stage == stage and (seg.solution,) not in seen:
                    seen.add((seg.solution,))
                    out.append(StageEntry(_piece(sol, [seg], stage, seg.solution), stage, sol.id))
            continue
        run = [seg for seg in sol.segments if seg.stage in below]  # a container's part
        key = tuple(seg.solution for seg in run)
        if run and key not in seen:
            seen.add(key)
            sid = next((i for i in st.solution_ids if i in key), sol.id)
            out.append(StageEntry(_piece(sol, run, stage, sid), stage, sol.id))
    for sol in file.failures:
        if sol.stage in below:
            out.append(StageEntry(sol, sol.stage))
    return out


def sort_entries(entries: Sequence[StageEntry], key: str = "cost") -> list[StageEntry]:
    """``entries`` sorted by ``key`` (one of :data:`SORT_KEYS`): cost (cheapest first,
    failures last), id, duration (longest first) or comment (alphabetical)."""
    if key == "cost":
        return sorted(entries, key=lambda e: (math.inf if e.failed else e.cost, e.id))
    if key == "id":
        return sorted(entries, key=lambda e: e.id)
    if key == "duration":
        return sorted(entries, key=lambda e: (-e.record.duration, e.id))
    if key == "comment":
        return sorted(entries, key=lambda e: (e.comment.lower(), e.id))
    raise ValueError(f"unknown sort key {key!r}; use one of {', '.join(SORT_KEYS)}")


def _cell(text: str) -> str:
    return html.escape(text).replace("|", "\\|").replace("\n", " ")


def entries_markdown(file: SolutionFile, stage: int, entries: Sequence[StageEntry]) -> str:
    """The inspector's table of ``stage``'s entries: id, ✓/✗, cost, duration, comment; and
    how many of the stage's solutions the file holds."""
    st = file.stages[stage]
    solved = sum(1 for e in entries if not e.failed)
    failed = len(entries) - solved
    head = f"**{_cell(st.name)}** ({_cell(st.class_name or st.kind)}): ✓ {st.solved} ✗ {st.failed}"
    lines = [head]
    if stage != 0 and solved < st.solved:
        lines.append(
            f"*{solved} of its {st.solved} solutions are part of a recorded task solution*"
        )
    if failed < st.failed and not st.children:
        lines.append(f"*{failed} of its {st.failed} failures are recorded*")
    if not entries:
        lines.append("*nothing recorded for this stage*")
        return "\n\n".join(lines)
    rows = ["| id | | cost | s | comment |", "|--:|:-:|--:|--:|:--|"]
    for e in entries:
        cost = "∞" if e.failed else f"{e.cost:.3g}"
        mark = "<span style='color:#c0392b'>✗</span>" if e.failed else "✓"
        comment = e.comment.splitlines()[0] if e.comment else ""
        if len(comment) > 160:
            comment = comment[:157] + "..."
        if e.failed and e.stage != stage:
            comment = f"{file.stages[e.stage].name}: {comment}"
        rows.append(f"| {e.id} | {mark} | {cost} | {e.record.duration:.2f} | {_cell(comment)} |")
    lines.append("\n".join(rows))
    return "\n\n".join(lines)


def stage_label(file: SolutionFile, st: StageRecord) -> str:
    """A stage in the inspector's dropdown: its name indented by depth (stable while the
    counts change, so a live view keeps the selection)."""
    depth = st.path.count("/")
    return f"{'· ' * depth}{st.name} [{st.id}]"


def stage_tree_markdown(file: SolutionFile, playing: int | None = None) -> str:
    """The stage tree table (solved, failed, compute time); the stage ``playing`` and the
    containers above it are marked ▶ and bold."""
    active: set[int] = set()
    s = playing
    while s is not None:
        active.add(s)
        s = file.stages[s].parent
    depth = {0: 0}
    rows = ["| stage | ✓ | ✗ | time (s) |", "|:--|--:|--:|--:|"]
    for st in file.stages:
        if st.parent is not None:
            depth[st.id] = depth[st.parent] + 1
        indent = "&nbsp;&nbsp;&nbsp;" * depth[st.id]
        name = _cell(st.name)
        if st.id == playing:
            name = f"<span style='color:#1c7ed6'>▶ **{name}**</span>"
        elif st.id in active:
            name = f"**{name}**"
        rows.append(f"| {indent}{name} | {st.solved} | {st.failed} | {st.compute_time:.2f} |")
    return "\n".join(rows)


def colliding_pairs(comment: str) -> list[tuple[str, str]]:
    """The colliding pairs a failure comment names, in order, each once: ``"all 2 IK
    solution(s) in collision: panda_hand - box, panda_link5 - table"`` gives
    ``[("panda_hand", "box"), ("panda_link5", "table")]``; none gives ``[]``."""
    out: list[tuple[str, str]] = []
    for listed in _PAIR_LIST.findall(comment or ""):
        for a, b in _PAIR.findall(listed):
            if (a, b) not in out:
                out.append((a, b))
    return out


def failure_kind(file: SolutionFile, record: SolutionRecord) -> str:
    """What a failure is about: ``"ik"`` (an IK stage, or a comment about IK: the target
    frame is what matters), ``"cartesian"`` (a straight-line stage that did not reach its
    distance: achieved and missing part), ``"collision"`` (a state in collision: the
    colliding pair) or ``"other"``."""
    st = file.stages[record.stage]
    comment = record.comment or ""
    if (
        st.class_name == "ComputeIK"
        or comment.startswith(("IK", "no IK"))
        or "IK solution" in comment
    ):
        return "ik"
    if st.class_name == "MoveRelative" or "min_distance not reached" in comment:
        return "cartesian"
    if colliding_pairs(comment):
        return "collision"
    return "other"


def _generator_class(file: SolutionFile, st: StageRecord) -> str:
    for child in st.children:
        return file.stages[child].class_name
    return ""


def marker_category(file: SolutionFile, stage: int | None, marker: Marker) -> str:
    """The toggle a marker of stage ``stage`` belongs to (one of :data:`MARKER_CATEGORIES`):
    a grasp generator's frames (and the IK target of the IK stage over it) are grasp frames,
    a place generator's (and its IK stage's) place poses, other IK and MoveTo targets IK
    targets, a pour stage's points and arrows pour waypoints, a Cartesian (MoveRelative)
    stage's arrows Cartesian arrows."""
    cls = (
        file.stages[stage].class_name if stage is not None and 0 <= stage < len(file.stages) else ""
    )
    if cls == "ComputeIK":
        cls = _generator_class(file, file.stages[stage]) or cls  # type: ignore[index]
        if cls not in ("GenerateGraspPose", "GeneratePlacePose"):
            return "IK targets"
    if cls == "GenerateGraspPose":
        return "grasp frames"
    if cls == "GeneratePlacePose":
        return "place poses"
    if cls in ("MoveTo", "GeneratePose"):
        return "IK targets"
    if cls == "Pour":
        return "pour waypoints"
    if cls == "MoveRelative" or marker.kind == "arrow":
        return "Cartesian arrows"
    return "other markers"


def compare_markdown(file: SolutionFile, a: SolutionRecord, b: SolutionRecord) -> str:
    """Two solutions side by side: cost and duration of each, and the difference."""

    def cost(s: SolutionRecord) -> str:
        return "∞ (failed)" if s.failed else f"{s.cost:.4g}"

    rows = [
        "| | shown | ghost |",
        "|:--|--:|--:|",
        f"| id | {a.id} | {b.id} |",
        f"| cost | {cost(a)} | {cost(b)} |",
        f"| duration (s) | {a.duration:.2f} | {b.duration:.2f} |",
        f"| segments | {len(a.segments)} | {len(b.segments)} |",
    ]
    lines = ["\n".join(rows)]
    if not a.failed and not b.failed:
        lines.append(
            f"ghost − shown: cost {b.cost - a.cost:+.3g}, duration {b.duration - a.duration:+.2f} s"
        )
    return "\n\n".join(lines)
