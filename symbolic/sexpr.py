"""S-expression reader for PDDL text, keeping the position of every item for error messages.

PDDL is case-insensitive: symbols are lower-cased as they are read. Comments run from ``;`` to
the end of the line; a line ends at LF, CR LF or a lone CR (as in old Mac files). A list is an
:class:`SList` (a ``list`` of symbols and lists) that remembers the offset of itself and of each
child in the :class:`Source` text; :meth:`Source.location` turns an offset into a file, line and
column.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field

from symbolic.errors import ParseError, SourceLocation

__all__ = ["SList", "SNode", "Source", "read_sexprs"]

# A '?' always starts a new token, so "(aircraft?a)" reads as (aircraft ?a), as in Fast Downward.
_TOKEN = re.compile(r"[()]|\?[^\s();?]*|[^\s();?]+")
_COMMENT = re.compile(r";[^\r\n]*")
#: A line end: LF, CR LF, or a lone CR.
_LINE_END = re.compile(r"\r\n?|\n")


@dataclass
class Source:
    """A text and the file it came from (``None`` for a string).

    Positions in the lists read from it are character offsets, except after
    :func:`read_sexprs` read the whole text: then they are token numbers (cheaper to record),
    which :meth:`location` turns into offsets when an error needs them.
    """

    text: str
    file: str | None = None
    _line_starts: list[int] | None = field(default=None, repr=False)
    token_positions: bool = field(default=False, repr=False)
    _token_starts: list[int] | None = field(default=None, repr=False)

    def location(self, position: int) -> SourceLocation:
        """The 1-based line and column of a position (see the class docstring)."""
        offset = position
        if self.token_positions:
            if self._token_starts is None:
                text = _COMMENT.sub(_blank, self.text) if ";" in self.text else self.text
                self._token_starts = [m.start() for m in _TOKEN.finditer(text)]
            starts = self._token_starts
            offset = starts[position] if position < len(starts) else len(self.text)
        if self._line_starts is None:
            starts = [0]
            starts.extend(m.end() for m in _LINE_END.finditer(self.text))
            self._line_starts = starts
        line = bisect.bisect_right(self._line_starts, offset) - 1
        return SourceLocation(self.file, line + 1, offset - self._line_starts[line] + 1)


class SList(list):
    """A parenthesised list: its items, its own start offset and the start offset of each item.

    ``end`` is the offset just after its closing parenthesis.
    """

    __slots__ = ("end", "offsets", "start")

    def __init__(self, start: int) -> None:
        super().__init__()
        self.start = start
        self.end = start
        self.offsets: list[int] = []


def _blank(match: re.Match[str]) -> str:
    return " " * len(match.group())


SNode = str | SList


def read_sexprs(source: Source, text: str | None = None, base: int = 0) -> SList:
    """Read every top-level expression into one list.

    By default the whole of ``source.text`` is read, and positions are token numbers (see
    :class:`Source`); a reader of another format passes the ``text`` of one of its fields and
    the offset ``base`` where that text starts in the source, and positions are character
    offsets into the source. Raises :class:`ParseError` on a stray or a missing parenthesis.
    """
    if text is None:
        source.token_positions = True
        return _read_tokens(source, source.text)
    if ";" in text:
        # Blank comments out (same length, so offsets stay right).
        text = _COMMENT.sub(_blank, text)
    lowered = text.lower()
    if len(lowered) != len(text):  # a rare character whose lower case is longer
        lowered = text
    top = SList(base)
    stack: list[SList] = []
    current = top
    offsets = top.offsets
    for match in _TOKEN.finditer(lowered):
        token = match.group()
        if token == "(":
            start = base + match.start()
            new = SList(start)
            current.append(new)
            offsets.append(start)
            stack.append(current)
            current = new
            offsets = new.offsets
        elif token == ")":
            if not stack:
                raise ParseError(
                    "no ')' here (it closes nothing)",
                    found="')'",
                    where=source.location(base + match.start()),
                )
            current.end = base + match.end()
            current = stack.pop()
            offsets = current.offsets
        else:
            current.append(token if len(lowered) == len(text) else token.lower())
            offsets.append(base + match.start())
    if stack:
        raise ParseError(
            f"')' to close the list opened at {source.location(current.start)}",
            found="the end of the text",
            where=source.location(base + len(text)),
        )
    top.end = base + len(text)
    return top


def _read_tokens(source: Source, text: str) -> SList:
    """:func:`read_sexprs` of a whole text, with token numbers as positions."""
    if ";" in text:
        text = _COMMENT.sub(_blank, text)
    # Lower case does not move token boundaries, so token numbers match the original text.
    tokens = _TOKEN.findall(text.lower())
    top = SList(0)
    stack: list[SList] = []
    current = top
    offsets = top.offsets
    for index, token in enumerate(tokens):
        if token == "(":
            new = SList(index)
            current.append(new)
            offsets.append(index)
            stack.append(current)
            current = new
            offsets = new.offsets
        elif token == ")":
            if not stack:
                raise ParseError(
                    "no ')' here (it closes nothing)", found="')'", where=source.location(index)
                )
            current.end = index + 1
            current = stack.pop()
            offsets = current.offsets
        else:
            current.append(token)
            offsets.append(index)
    if stack:
        raise ParseError(
            f"')' to close the list opened at {source.location(current.start)}",
            found="the end of the text",
            where=source.location(len(tokens)),
        )
    top.end = len(tokens)
    return top
