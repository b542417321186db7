"""The physics replay of a solution, as the viewer reads it: a small validating reader.

A solution of a solution file may carry a ``physics`` block (written by ``tamp plan
--simulate`` or ``tamp simulate --write``; issue 18)::

    {"verdict": "success" | "failure", "reasons": [str, ...],
     "first_drift_segment": int | null, "sim_speed": float,
     "track": {"t": [s, ...],
               "objects": {name: [[x, y, z, qw, qx, qy, qz], ...]},
               "liquid": {container: [[[x, y, z], ...], ...]}}}

``t`` are sample times (s) from the solution's start, increasing; each object has one pose per
``t`` (world frame, metres, quaternion ``wxyz``); each container's liquid has, per ``t``, the
centres of its spheres (world frame, m). :func:`parse_physics` validates one block (an error
names the JSON path and what was expected, as :mod:`tamp.solution_file` does);
:func:`read_physics` reads every solution's block from a file, by solution id.

Until ``tamp.solution_file`` reads the block itself, this module reads it from the raw JSON; a
:class:`~tamp.solution_file.SolutionRecord` that has a ``physics`` attribute is preferred
(:func:`physics_of`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tamp.core.transforms import rotation_from_quat_wxyz
from tamp.errors import InputError

__all__ = ["PhysicsRecord", "PhysicsTrack", "parse_physics", "physics_of", "read_physics"]

VERDICTS = ("success", "failure")


@dataclass(frozen=True, eq=False)
class PhysicsTrack:
    """Simulated motion over time: sample times ``t`` (s, shape (N,)), object poses
    ``objects[name]`` (N, 7) as ``xyz`` + ``wxyz`` in the world frame, and liquid sphere
    centres ``liquid[container]`` (N, S, 3) in the world frame (m)."""

    t: np.ndarray
    objects: Mapping[str, np.ndarray]
    liquid: Mapping[str, np.ndarray]

    @property
    def duration(self) -> float:
        """The last sample time (s); 0 for an empty track."""
        return float(self.t[-1]) if len(self.t) else 0.0

    def _where(self, t: float) -> tuple[int, int, float]:
        """The samples around ``t`` and the weight of the second (times clamped to the track)."""
        n = len(self.t)
        if n == 1 or t <= self.t[0]:
            return 0, 0, 0.0
        if t >= self.t[-1]:
            return n - 1, n - 1, 0.0
        k = int(np.searchsorted(self.t, t, side="right"))
        t0, t1 = float(self.t[k - 1]), float(self.t[k])
        return k - 1, k, (t - t0) / (t1 - t0) if t1 > t0 else 0.0

    def object_poses(self, t: float) -> dict[str, np.ndarray]:
        """``X_WO`` (4x4) of every tracked object at time ``t`` (s): positions interpolated
        linearly between samples, orientations by normalised linear interpolation of the
        quaternions (the samples are close together); clamped to the track's ends."""
        if not len(self.t):
            return {}
        i, j, w = self._where(float(t))
        out = {}
        for name, rows in self.objects.items():
            a, b = rows[i], rows[j]
            p = (1.0 - w) * a[:3] + w * b[:3]
            qb = b[3:] if float(np.dot(a[3:], b[3:])) >= 0.0 else -b[3:]
            q = (1.0 - w) * a[3:] + w * qb
            X = np.eye(4)
            X[:3, :3] = rotation_from_quat_wxyz(q / np.linalg.norm(q))
            X[:3, 3] = p
            out[name] = X
        return out

    def liquid_at(self, t: float) -> dict[str, np.ndarray]:
        """The sphere centres (S, 3) of every container's liquid at time ``t`` (s)."""
        if not len(self.t):
            return {}
        i, j, w = self._where(float(t))
        return {name: (1.0 - w) * rows[i] + w * rows[j] for name, rows in self.liquid.items()}


@dataclass(frozen=True, eq=False)
class PhysicsRecord:
    """The physics verdict of one solution: ``verdict`` (``"success"`` or ``"failure"``),
    the ``reasons``, the index of the segment in which an object first drifted more than
    1 cm from the plan (None: none did), ``sim_speed`` (simulated seconds per wall second)
    and the :class:`PhysicsTrack` (None when the file carries no track)."""

    verdict: str
    reasons: tuple[str, ...]
    first_drift_segment: int | None
    sim_speed: float | None
    track: PhysicsTrack | None

    @property
    def ok(self) -> bool:
        """Whether the replay succeeded."""
        return self.verdict == "success"

    def summary(self) -> str:
        """One line: the verdict, where it first drifted and the first reason."""
        text = "physics ✓" if self.ok else "physics ✗"
        if self.first_drift_segment is not None:
            text += f" (drift in segment {self.first_drift_segment + 1})"
        if not self.ok and self.reasons:
            text += f": {self.reasons[0]}"
        return text


def _fail(where: str, path: str, message: str) -> InputError:
    return InputError(f"{path}: {message}", where=where)


def _array(value: Any, where: str, path: str, shape_tail: tuple[int, ...], what: str) -> np.ndarray:
    """``value`` as a finite float array of shape (N, *shape_tail)."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise _fail(where, path, f"expected {what}") from None
    if a.ndim != 1 + len(shape_tail) or a.shape[1:] != shape_tail:
        if not (a.size == 0 and a.ndim == 1):
            raise _fail(where, path, f"expected {what}, got an array of shape {a.shape}")
        a = a.reshape((0, *shape_tail))
    if not np.isfinite(a).all():
        raise _fail(where, path, "expected finite numbers")
    return a


def parse_physics(data: Any, *, where: str = "<memory>", path: str = "physics") -> PhysicsRecord:
    """Validate one ``physics`` block (see the module docstring); raises InputError naming
    ``where`` (the file), the JSON ``path`` of the bad key and what was expected."""
    if not isinstance(data, Mapping):
        raise _fail(where, path, "expected an object")
    verdict = data.get("verdict")
    if verdict not in VERDICTS:
        raise _fail(
            where, f"{path}.verdict", f"expected one of {', '.join(VERDICTS)}, got {verdict!r}"
        )
    reasons = data.get("reasons", [])
    if not isinstance(reasons, list) or not all(isinstance(r, str) for r in reasons):
        raise _fail(where, f"{path}.reasons", "expected an array of strings")
    drift = data.get("first_drift_segment")
    if drift is not None and (isinstance(drift, bool) or not isinstance(drift, int) or drift < 0):
        raise _fail(
            where, f"{path}.first_drift_segment", f"expected an index >= 0 or null, got {drift!r}"
        )
    speed = data.get("sim_speed")
    if speed is not None:
        if (
            isinstance(speed, bool)
            or not isinstance(speed, int | float)
            or not math.isfinite(speed)
        ):
            raise _fail(where, f"{path}.sim_speed", f"expected a finite number, got {speed!r}")
        speed = float(speed)
    track = None
    if data.get("track") is not None:
        track = _parse_track(data["track"], where, f"{path}.track")
    return PhysicsRecord(verdict, tuple(reasons), drift, speed, track)


def _parse_track(data: Any, where: str, path: str) -> PhysicsTrack:
    if not isinstance(data, Mapping):
        raise _fail(where, path, "expected an object")
    t = _array(data.get("t", []), where, f"{path}.t", (), "an array of sample times (s)")
    if len(t) and (np.diff(t) < 0).any():
        raise _fail(where, f"{path}.t", "sample times must not decrease")
    n = len(t)
    objects: dict[str, np.ndarray] = {}
    raw = data.get("objects") or {}
    if not isinstance(raw, Mapping):
        raise _fail(where, f"{path}.objects", "expected an object of name: poses")
    for name, rows in raw.items():
        p = f"{path}.objects.{name}"
        a = _array(rows, where, p, (7,), "one [x, y, z, qw, qx, qy, qz] per sample time")
        if len(a) != n:
            raise _fail(where, p, f"expected {n} poses (one per sample time), got {len(a)}")
        norms = np.linalg.norm(a[:, 3:], axis=1)
        if (norms < 1e-9).any():
            raise _fail(where, p, "a quaternion is zero")
        a[:, 3:] /= norms[:, None]
        a.setflags(write=False)
        objects[str(name)] = a
    liquid: dict[str, np.ndarray] = {}
    raw = data.get("liquid") or {}
    if not isinstance(raw, Mapping):
        raise _fail(where, f"{path}.liquid", "expected an object of container: spheres")
    for name, frames in raw.items():
        p = f"{path}.liquid.{name}"
        if not isinstance(frames, list) or len(frames) != n:
            raise _fail(where, p, f"expected {n} lists of sphere centres (one per sample time)")
        try:
            a = np.array(frames, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise _fail(
                where, p, "expected the same number of [x, y, z] centres per sample time"
            ) from None
        if n and (a.ndim != 3 or a.shape[2] != 3):
            raise _fail(
                where, p, f"expected [[[x, y, z], ...], ...], got an array of shape {a.shape}"
            )
        if not np.isfinite(a).all():
            raise _fail(where, p, "expected finite numbers")
        a = a.reshape((n, -1, 3)) if n else a.reshape((0, 0, 3))
        a.setflags(write=False)
        liquid[str(name)] = a
    t.setflags(write=False)
    return PhysicsTrack(t, objects, liquid)


def physics_of_document(data: Any, where: str = "<memory>") -> dict[int, PhysicsRecord]:
    """The physics block of every solution of a parsed solution-file document, by solution
    id (solutions without one are left out)."""
    out: dict[int, PhysicsRecord] = {}
    solutions = data.get("solutions") if isinstance(data, Mapping) else None
    if not isinstance(solutions, list):
        return out
    for i, sol in enumerate(solutions):
        if isinstance(sol, Mapping) and sol.get("physics") is not None:
            sid = sol.get("id")
            if isinstance(sid, int) and not isinstance(sid, bool):
                out[sid] = parse_physics(
                    sol["physics"], where=where, path=f"$.solutions[{i}].physics"
                )
    return out


def read_physics(path: str | Path) -> dict[int, PhysicsRecord]:
    """The physics blocks of the solution file at ``path``, by solution id; InputError for
    a file that cannot be read or a block that is not valid."""
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise InputError(f"cannot read solution file {p}: {error}") from None
    return physics_of_document(data, str(p))


def physics_of(solution: Any, table: Mapping[int, PhysicsRecord]) -> PhysicsRecord | None:
    """The physics of ``solution``: ``table[solution.id]`` (what :func:`read_physics` read
    from the file), else the record's own ``physics`` attribute when it carries one
    (:mod:`tamp.solution_file` reads the block too: its value is converted once and kept), else
    None."""
    found = table.get(getattr(solution, "id", -1))
    if found is not None:
        return found
    own = getattr(solution, "physics", None)
    if own is None or isinstance(own, PhysicsRecord):
        return own
    key = id(own)
    if key not in _CONVERTED:
        if len(_CONVERTED) >= 256:  # bounded: a long-running server loads many files
            _CONVERTED.clear()
        data = own.to_dict() if hasattr(own, "to_dict") else own
        _CONVERTED[key] = (own, parse_physics(data))
    return _CONVERTED[key][1]


#: records of stages.record converted to this module's type, by id (the record kept alive
#: beside it, so the id is not reused)
_CONVERTED: dict[int, tuple[Any, PhysicsRecord]] = {}
