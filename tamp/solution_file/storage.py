"""Writing solution files safely: :func:`write_text_beside` (atomic, with the permissions of
any new file) and :func:`add_physics` (physics replay results stored in an existing file).
Imports only the kernel; the writer of a planned task is :mod:`stages.record`.
"""

from __future__ import annotations

import json
import logging
import os
import secrets
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tamp.errors import InputError
from tamp.solution_file.physics import PhysicsRecord
from tamp.solution_file.reader import parse_solution_document, read_solution_file

__all__ = ["add_physics", "write_text_beside"]

log = logging.getLogger(__name__)


def write_text_beside(out: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``out`` atomically: a reader never sees half a file; if
    anything fails, ``out`` is left as it was and no temporary file is left beside it. The
    file gets the permissions of any new file (see :func:`_create_beside`)."""
    fd, tmp = _create_beside(out)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _create_beside(out: Path) -> tuple[int, str]:
    """A new, empty, uniquely named file in ``out``'s folder, opened for writing: ``(fd,
    path)``. Unlike ``tempfile.mkstemp`` (always ``0o600``, private) it is created with
    ``0o666`` and the kernel applies the umask, as for any new file; setting the mode
    afterwards from ``os.umask`` would need to change the process-wide umask to read it."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = out.parent / f".{out.name}.{secrets.token_hex(4)}"  # as long as mkstemp's
        try:
            return os.open(tmp, flags, 0o666), str(tmp)
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {out}")


def add_physics(
    path: str | os.PathLike[str], physics: Mapping[int, PhysicsRecord | Mapping[str, Any]]
) -> Path:
    """Store physics replay results in the solution file at ``path``: ``physics`` maps a
    solution's ``id`` to its :class:`~stages.physics_record.PhysicsRecord` (or the same as
    plain data), kept under that solution record's ``physics`` key (replacing an earlier one).
    The file is validated before and after and rewritten atomically; raises InputError for an
    unreadable file, an unknown solution id or a malformed record."""
    out = Path(path)
    read_solution_file(out)  # a valid file to begin with, with clear errors otherwise
    data = json.loads(out.read_text(encoding="utf-8"))
    by_id = {s["id"]: s for s in data["solutions"]}
    for solution_id, record in physics.items():
        if solution_id not in by_id:
            raise InputError(f"no solution with id {solution_id}", where=str(out))
        if not isinstance(record, PhysicsRecord):
            record = PhysicsRecord.from_dict(record, f"solution {solution_id}: physics")
        by_id[solution_id]["physics"] = record.to_dict()
    parse_solution_document(data, str(out))  # what is written reads back
    write_text_beside(out, json.dumps(data, allow_nan=False))
    log.info("stored the physics replay of %d solution(s) in %s", len(physics), out)
    return out
