"""What a physics replay found for one solution: the ``physics`` entry of a solution record.

Written by ``tamp plan --simulate`` and ``tamp simulate FILE --write`` (``tasks/replay.py``,
docs/replay.md) into the solution file, read back (optional) by
:func:`tamp.solution_file.read_solution_file`, shown by the viewer. The layout::

    {"verdict": "success" | "failure",
     "reasons": [str, ...],                 # why not, naming the object, segment and stage
     "first_drift_segment": int | null,     # first segment where an object drifted > 1 cm
     "sim_speed": float,                    # simulated s per wall s (the only wall-clock figure)
     "track": {"t": [s, ...],               # sample times from the solution's start, s
               "objects": {name: [[x, y, z, qw, qx, qy, qz], ...]},   # world frame, one per t
               "liquid": {container: [[[x, y, z], ...], ...]}}}       # per t, per sphere

Positions in metres in the world frame (objects to 0.1 mm, spheres to 1 mm), quaternions
``wxyz``. :meth:`PhysicsRecord.from_dict`
validates plain data and raises :class:`~tamp.errors.InputError` naming the key path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from tamp.errors import InputError

__all__ = ["VERDICTS", "PhysicsRecord", "PhysicsTrack"]

#: The verdicts of a replay.
VERDICTS = ("success", "failure")


@dataclass(frozen=True, eq=False)
class PhysicsTrack:
    """Simulated poses over time: ``t`` (T,) s from the solution's start; ``objects`` name ->
    (T, 7) ``[x, y, z, qw, qx, qy, qz]`` in the world frame; ``liquid`` container -> (T, N, 3)
    sphere centres in the world frame (m)."""

    t: np.ndarray
    objects: Mapping[str, np.ndarray] = field(default_factory=dict)
    liquid: Mapping[str, np.ndarray] = field(default_factory=dict)

    def to_dict(self, decimals: int = 4, liquid_decimals: int = 3) -> dict[str, Any]:
        """Plain data: times, object positions and quaternions rounded to ``decimals`` (4:
        0.1 mm), sphere centres to ``liquid_decimals`` (3: 1 mm, a sixth of the demo's
        sphere radius; they are most of the data)."""
        return {
            "t": np.round(self.t, 4).tolist(),
            "objects": {n: np.round(a, decimals).tolist() for n, a in self.objects.items()},
            "liquid": {n: np.round(a, liquid_decimals).tolist() for n, a in self.liquid.items()},
        }

    @classmethod
    def from_dict(cls, data: Any, where: str = "track") -> PhysicsTrack:
        if not isinstance(data, Mapping):
            raise InputError(f"{where}: expected an object (t, objects, liquid), got {data!r}")
        t = _array(data.get("t"), f"{where}.t", 1)
        if len(t) and (np.diff(t) < 0).any():
            raise InputError(f"{where}.t: sample times must not decrease")
        objects: dict[str, np.ndarray] = {}
        for name, rows in _mapping(data.get("objects", {}), f"{where}.objects").items():
            a = _array(rows, f"{where}.objects.{name}", 2)
            if a.shape != (len(t), 7):
                raise InputError(
                    f"{where}.objects.{name}: expected {len(t)} rows of 7 numbers "
                    f"[x, y, z, qw, qx, qy, qz] (one per t), got shape {list(a.shape)}"
                )
            objects[name] = a
        liquid: dict[str, np.ndarray] = {}
        for name, rows in _mapping(data.get("liquid", {}), f"{where}.liquid").items():
            a = _array(rows, f"{where}.liquid.{name}", 3)
            if a.shape[0] != len(t) or a.shape[2] != 3:
                raise InputError(
                    f"{where}.liquid.{name}: expected {len(t)} samples (one per t) of [x, y, z] "
                    f"per sphere, got shape {list(a.shape)}"
                )
            liquid[name] = a
        return cls(t, MappingProxyType(objects), MappingProxyType(liquid))


@dataclass(frozen=True, eq=False)
class PhysicsRecord:
    """The replay of one solution (see the module docstring); truthy on success."""

    verdict: str
    reasons: tuple[str, ...]
    first_drift_segment: int | None
    sim_speed: float
    track: PhysicsTrack

    def __bool__(self) -> bool:
        return self.verdict == "success"

    def to_dict(self) -> dict[str, Any]:
        """Plain data, as stored under a solution record's ``physics`` key."""
        speed = self.sim_speed if math.isfinite(self.sim_speed) else 1e9  # JSON has no inf
        return {
            "verdict": self.verdict,
            "reasons": list(self.reasons),
            "first_drift_segment": self.first_drift_segment,
            "sim_speed": round(float(speed), 3),
            "track": self.track.to_dict(),
        }

    @classmethod
    def from_dict(cls, data: Any, where: str = "physics") -> PhysicsRecord:
        """A record from plain data; InputError names ``where`` (a key path) and the key."""
        if not isinstance(data, Mapping):
            raise InputError(f"{where}: expected an object, got {data!r}")
        verdict = data.get("verdict")
        if verdict not in VERDICTS:
            raise InputError(
                f"{where}.verdict: expected one of {', '.join(VERDICTS)}, got {verdict!r}"
            )
        reasons = data.get("reasons", [])
        if not isinstance(reasons, list) or not all(isinstance(r, str) for r in reasons):
            raise InputError(f"{where}.reasons: expected an array of strings, got {reasons!r}")
        first = data.get("first_drift_segment")
        if first is not None and (
            isinstance(first, bool) or not isinstance(first, int) or first < 0
        ):
            raise InputError(
                f"{where}.first_drift_segment: expected a segment index >= 0 or null, got {first!r}"
            )
        speed = data.get("sim_speed")
        if isinstance(speed, bool) or not isinstance(speed, int | float) or not speed >= 0:
            raise InputError(f"{where}.sim_speed: expected a number >= 0, got {speed!r}")
        if "track" not in data:
            raise InputError(
                f"{where}.track: expected an object (t, objects, liquid), it is missing"
            )
        return cls(
            verdict=verdict,
            reasons=tuple(reasons),
            first_drift_segment=first,
            sim_speed=float(speed),
            track=PhysicsTrack.from_dict(data["track"], f"{where}.track"),
        )


def _mapping(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise InputError(f"{where}: expected an object of names, got {value!r}")
    return value


def _array(value: Any, where: str, ndim: int) -> np.ndarray:
    """A finite float array of ``ndim`` dimensions (an empty list is one of shape (0, ...))."""
    if not isinstance(value, list):
        raise InputError(f"{where}: expected an array, got {value!r}")
    if not value:
        return np.zeros({1: (0,), 2: (0, 7), 3: (0, 0, 3)}[ndim])
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{where}: expected an array of numbers (rows of equal length)") from None
    if a.ndim != ndim or not np.isfinite(a).all():
        raise InputError(
            f"{where}: expected a {ndim}-dimensional array of finite numbers, got shape "
            f"{list(a.shape)}"
        )
    a.setflags(write=False)
    return a
