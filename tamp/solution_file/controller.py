"""How a segment of a solution is to be driven: one controller per motion phase.

A :class:`Controller` travels with a :class:`~stages.solution.SubTrajectory` into the solution
file (a segment's ``controller`` entry, docs/solution_file.md) and tells whoever executes the
plan (the physics replay, ``tasks/replay.py``; a real robot's driver) how to follow the
segment's joint trajectory:

- ``position``: the joints track the trajectory's positions and velocities, stiffly, up to
  their effort limits (transit, transfer, lift, retreat);
- ``effort``: the joints push in the direction the trajectory moves them with at most
  ``force`` each (N for a prismatic joint, N·m for a revolute one) and keep pushing after the
  segment until a later segment drives them: a gripper closed by force squeezes what it holds,
  whatever its exact size;
- ``compliant``: a joint-space impedance, ``tau = ID(q, qd, qdd_plan) + K (q_plan - q) +
  D (qd_plan - qd)``, with ``stiffness`` K (N·m/rad or N/m) and ``damping`` D (N·m·s/rad or
  N·s/m), a number for every joint of the segment or one per joint in the trajectory's order:
  an approach that ends in contact (lowering an object onto a table) yields instead of
  pressing with the joints' full torque.

A segment without a controller is executed as before controllers existed (the replay's
defaults, docs/replay.md). :meth:`Controller.from_dict` validates plain data and raises
:class:`~tamp.errors.InputError` naming the key path and what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from tamp.errors import InputError

__all__ = ["CONTROLLER_TYPES", "Controller"]

#: The controller types, as written in a solution file.
CONTROLLER_TYPES = ("position", "effort", "compliant")


def _positive(value: Any, where: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: expected a number > 0 ({unit}), got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise InputError(f"{where}: expected a finite number > 0 ({unit}), got {value!r}")
    return float(value)


def _gains(value: Any, where: str, unit: str) -> float | tuple[float, ...]:
    """A positive number, or a non-empty list of positive numbers (one per joint)."""
    if isinstance(value, Sequence) and not isinstance(value, str):
        if not value:
            raise InputError(f"{where}: expected a number > 0 or one per joint ({unit}), got []")
        return tuple(_positive(v, f"{where}[{i}]", unit) for i, v in enumerate(value))
    return _positive(value, where, unit)


@dataclass(frozen=True)
class Controller:
    """How a segment is driven (see the module docstring). Build one with
    :meth:`position`, :meth:`effort` or :meth:`compliant`.

    ``force`` (effort only) is the most each joint pushes with, N or N·m; ``stiffness`` and
    ``damping`` (compliant only) are one number for every joint or one per joint of the
    segment's trajectory, in N·m/rad (N/m) and N·m·s/rad (N·s/m).
    """

    type: str
    force: float | None = None
    stiffness: float | tuple[float, ...] | None = None
    damping: float | tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        # validated in one place, whichever way the value was made
        checked = Controller._checked(self.to_dict(), "controller")
        object.__setattr__(self, "force", checked[0])
        object.__setattr__(self, "stiffness", checked[1])
        object.__setattr__(self, "damping", checked[2])

    @classmethod
    def position(cls) -> Controller:
        """Track positions and velocities stiffly, up to the joints' effort limits."""
        return cls("position")

    @classmethod
    def effort(cls, force: float) -> Controller:
        """Push with at most ``force`` per joint (N or N·m), on after the segment ends."""
        return cls("effort", force=force)

    @classmethod
    def compliant(
        cls, stiffness: float | Sequence[float], damping: float | Sequence[float]
    ) -> Controller:
        """Joint-space impedance with ``stiffness`` (N·m/rad) and ``damping`` (N·m·s/rad)."""
        return cls(
            "compliant",
            stiffness=stiffness if isinstance(stiffness, int | float) else tuple(stiffness),
            damping=damping if isinstance(damping, int | float) else tuple(damping),
        )

    def check_joints(self, joints: int, where: str = "controller") -> None:
        """Raise InputError when per-joint gains do not have ``joints`` entries."""
        for name in ("stiffness", "damping"):
            value = getattr(self, name)
            if isinstance(value, tuple) and len(value) != joints:
                raise InputError(
                    f"{where}.{name}: {len(value)} values for a trajectory of {joints} joint(s)"
                )

    def gains(self, joints: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(stiffness, damping) per joint for a trajectory of ``joints`` joints (compliant)."""
        if self.type != "compliant":
            raise InputError(f"a {self.type} controller has no stiffness or damping")
        self.check_joints(joints)

        def per_joint(value: float | tuple[float, ...] | None) -> tuple[float, ...]:
            assert value is not None
            return value if isinstance(value, tuple) else (float(value),) * joints

        return per_joint(self.stiffness), per_joint(self.damping)

    def to_dict(self) -> dict[str, Any]:
        """Plain data, as written in a solution file."""
        d: dict[str, Any] = {"type": self.type}
        if self.force is not None:
            d["force"] = self.force
        for name in ("stiffness", "damping"):
            value = getattr(self, name)
            if value is not None:
                d[name] = list(value) if isinstance(value, tuple) else value
        return d

    @classmethod
    def from_dict(cls, data: Any, where: str = "controller") -> Controller:
        """A controller from plain data; InputError names ``where`` (a key path) and the key."""
        force, stiffness, damping = cls._checked(data, where)
        return cls(data["type"], force=force, stiffness=stiffness, damping=damping)

    @staticmethod
    def _checked(
        data: Any, where: str
    ) -> tuple[float | None, float | tuple[float, ...] | None, float | tuple[float, ...] | None]:
        if not isinstance(data, Mapping):
            raise InputError(f"{where}: expected an object with a 'type', got {data!r}")
        kind = data.get("type")
        if kind not in CONTROLLER_TYPES:
            raise InputError(
                f"{where}.type: expected one of {', '.join(CONTROLLER_TYPES)}, got {kind!r}"
            )
        allowed = {"position": {"type"}, "effort": {"type", "force"}}.get(
            kind, {"type", "stiffness", "damping"}
        )
        extra = sorted(k for k, v in data.items() if k not in allowed and v is not None)
        if extra:
            raise InputError(
                f"{where}: a {kind} controller takes {', '.join(sorted(allowed))}; "
                f"got {', '.join(map(str, extra))}"
            )
        if kind == "position":
            return None, None, None
        if kind == "effort":
            if data.get("force") is None:
                raise InputError(f"{where}.force: an effort controller needs a force (N or N·m)")
            return _positive(data["force"], f"{where}.force", "N or N·m"), None, None
        for name in ("stiffness", "damping"):
            if data.get(name) is None:
                raise InputError(f"{where}.{name}: a compliant controller needs a {name}")
        return (
            None,
            _gains(data["stiffness"], f"{where}.stiffness", "N·m/rad or N/m"),
            _gains(data["damping"], f"{where}.damping", "N·m·s/rad or N·s/m"),
        )
