"""Robot configuration: the YAML that sits beside a URDF and says how to use the robot.

A config names the URDF (and the folders its ``package://`` meshes resolve against), the joint
groups (``arm``, ``hand``) and the one that IK, planning and Cartesian moves use unless told
otherwise (``default_group``), the end effectors (tool frame, gripper joints, open and closed
values, approach and closing axes), named poses (``ready``), velocity and acceleration limits,
joints held fixed, and a file with the link pairs that self-collision checking skips.

Paths in a config are relative to the config file, or ``pybullet_data:REL`` for a file in the
pybullet wheel's data folder (the built-in Panda uses that). Units: metres, radians, seconds,
newtons.

This module only reads and validates; :mod:`tamp.core.robot_model` builds the pinocchio model.
Every error names the config file, the line and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp.core.yaml_io import LineDict, load_yaml, where
from tamp.errors import InputError

__all__ = [
    "DisabledPair",
    "EndEffectorConfig",
    "RobotConfig",
    "ToolFrameConfig",
    "builtin_robot_path",
    "builtin_robots",
    "command_argument",
    "is_dir",
    "is_file",
    "load_robot_config",
    "resolve_path",
    "robot_config_path",
    "usable_path",
]

_ROBOTS_DIR = Path(__file__).resolve().parent.parent / "robots"


@dataclass(frozen=True)
class ToolFrameConfig:
    """A frame added to the model: ``name``, fixed to ``parent_link`` at ``xyz`` (m) and ``rpy``
    (rad, fixed-axis roll-pitch-yaw as in URDF)."""

    name: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class EndEffectorConfig:
    """A parallel gripper or any tool at the tip of a group.

    ``open`` and ``closed`` are the values of ``gripper_joints`` (m for prismatic fingers).
    ``approach_axis`` and ``closing_axis`` are unit vectors in the tool frame.
    ``max_grasp_force`` is per finger, in newtons.

    ``finger_contact``: how the finger pads touch in pybullet (the grasp trials and the
    physics replay), for what the URDF's ``<contact>`` element does not say: any of
    ``lateral_friction`` and ``spinning_friction`` (coefficients; pybullet multiplies them with
    the object's) and ``stiffness`` (N/m) with ``damping`` (N s/m) for a compliant pad. Empty:
    the URDF's values (pybullet's defaults where it has none).

    ``width_table``: for a gripper whose closing is given by a joint value per width,
    ``(width, joint values...)`` rows (m between the pads; the gripper joints' values, m or
    rad), widths strictly increasing. Empty: the width is measured from the finger geometry.
    """

    name: str
    group: str
    parent_link: str
    tool_frame: ToolFrameConfig
    links: tuple[str, ...]
    gripper_joints: tuple[str, ...]
    open: tuple[float, ...]
    closed: tuple[float, ...]
    approach_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    closing_axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    max_grasp_force: float = 70.0
    finger_contact: dict[str, float] = field(default_factory=dict)
    width_table: tuple[tuple[float, ...], ...] = ()


@dataclass(frozen=True)
class DisabledPair:
    """Two links whose collisions are never checked, and why (``adjacent``, ``always``,
    ``never``, or ``user``)."""

    link_a: str
    link_b: str
    reason: str


@dataclass(frozen=True)
class RobotConfig:
    """Everything the robot config YAML says, validated; paths are absolute."""

    name: str
    source: Path
    urdf: Path
    package_dirs: tuple[Path, ...]
    groups: dict[str, tuple[str, ...]]
    end_effectors: dict[str, EndEffectorConfig]
    named_poses: dict[str, dict[str, float]]
    velocity_limits: dict[str, float]
    acceleration_limits: dict[str, float]
    position_limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    fixed_joints: dict[str, float] = field(default_factory=dict)
    disabled_collisions_file: Path | None = None
    disabled_collisions: tuple[DisabledPair, ...] = ()
    default_group: str = "arm"

    @property
    def disabled_pairs(self) -> frozenset[frozenset[str]]:
        """The disabled link pairs as unordered pairs."""
        return frozenset(frozenset((p.link_a, p.link_b)) for p in self.disabled_collisions)


def builtin_robot_path(name: str, *, where: str | None = None) -> Path:
    """Path of a built-in robot config (``panda``).

    Raises InputError for an unknown name, listing the built-in ones; ``where`` (such as
    ``task.yaml:5 (robot)``) names the file, line and key that asked for the robot.
    """
    path = _ROBOTS_DIR / f"{name}.yaml"
    if not is_file(path):
        raise InputError(
            f"unknown built-in robot {name!r}; built in: {', '.join(builtin_robots())} "
            "(or give the path of a robot config .yaml)",
            where=where,
        )
    return path


def robot_config_path(path_or_name: str | Path, *, where: str | None = None) -> Path:
    """The robot config file meant by ``path_or_name``: a built-in robot's name (a bare word
    such as ``panda``) or the path of a config file (anything with a folder or a suffix).

    Raises InputError for an unknown built-in name or a missing file; ``where`` names the
    file, line and key that asked for it.
    """
    text = str(path_or_name)
    if "/" in text or "\\" in text or Path(text).suffix:
        path = usable_path(text, None, what="robot config path", where=where)
        if not is_file(path):
            raise InputError(f"robot config file not found: {path}", where=where)
        return path
    return builtin_robot_path(text, where=where)


def resolve_path(text: str, base: Path, *, where: str | None = None) -> Path:
    """Resolve a config path: ``pybullet_data:REL``, absolute, or relative to ``base``.

    Raises InputError, at ``where`` (``panda.yaml:3 (urdf)``), for a path that names no place:
    ``~user/...`` for an unknown user, or one with a NUL character.
    """
    if text.startswith("pybullet_data:"):
        import pybullet_data  # local import: only needed for the built-in robots

        return Path(pybullet_data.getDataPath()) / text.split(":", 1)[1]
    return usable_path(text, base, what="path", where=where)


def usable_path(
    text: str, base: Path | None = None, *, what: str = "path", where: str | None = None
) -> Path:
    """``text`` with ``~`` expanded; a relative path is made absolute against ``base`` (or the
    working folder) and resolved. InputError (``not a usable {what} ...``) when the system
    cannot do that."""
    if "\0" in text:  # no system call takes it (resolve would raise ValueError)
        raise InputError(f"not a usable {what} {text!r}: it has a NUL character", where=where)
    try:
        # expanduser: RuntimeError for ~nosuchuser; resolve: OSError (RuntimeError before
        # Python 3.13) for a loop of symbolic links
        path = Path(text).expanduser()
        if base is None:
            return path.resolve()
        return path if path.is_absolute() else (base / path).resolve()
    except (OSError, RuntimeError, ValueError) as error:
        raise InputError(f"not a usable {what} {text!r}: {error}", where=where) from None


def is_file(path: Path) -> bool:
    """``path.is_file()``, but False (not an exception) for a path the system cannot look up:
    a name too long for the file system (ENAMETOOLONG), a NUL character, no permission."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def is_dir(path: Path) -> bool:
    """``path.is_dir()``, but False (not an exception) for a path the system cannot look up
    (as :func:`is_file`)."""
    try:
        return path.is_dir()
    except (OSError, ValueError):
        return False


# --------------------------------------------------------------------------------------------
# Validation helpers: each names the file, the line and the key.


class _Reader:
    def __init__(self, path: Path) -> None:
        self.path = path

    def at(self, mapping: Any, key: Any, key_path: str) -> str:
        """The place of ``key`` in ``mapping``: ``file:line (key.path)``."""
        return where(self.path, mapping, key, key_path)

    def fail(self, mapping: Any, key: Any, key_path: str, message: str) -> InputError:
        return InputError(message, where=self.at(mapping, key, key_path))

    def mapping(self, parent: Any, key: str, key_path: str, *, required: bool = True) -> LineDict:
        if key not in parent:
            if required:
                raise self.fail(parent, key, key_path, "missing required key")
            return LineDict()
        value = parent[key]
        if value is None:
            return LineDict()
        if not isinstance(value, dict):
            raise self.fail(parent, key, key_path, f"expected a mapping, got {value!r}")
        return value  # type: ignore[return-value]

    def string(self, parent: Any, key: str, key_path: str) -> str:
        if key not in parent:
            raise self.fail(parent, key, key_path, "missing required key")
        value = parent[key]
        if not isinstance(value, str) or not value:
            raise self.fail(parent, key, key_path, f"expected a non-empty string, got {value!r}")
        return value

    def number(self, parent: Any, key: Any, key_path: str, *, positive: bool = False) -> float:
        value = parent[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(parent, key, key_path, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(parent, key, key_path, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(parent, key, key_path, f"expected a positive number, got {value!r}")
        return float(value)

    def numbers(self, parent: Any, key: str, key_path: str, length: int | None = None) -> tuple:
        if key not in parent:
            raise self.fail(parent, key, key_path, "missing required key")
        value = parent[key]
        if not isinstance(value, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        ):
            raise self.fail(parent, key, key_path, f"expected a list of numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise self.fail(parent, key, key_path, f"expected {length} numbers, got {len(value)}")
        return tuple(float(v) for v in value)

    def strings(self, parent: Any, key: str, key_path: str) -> tuple[str, ...]:
        if key not in parent:
            raise self.fail(parent, key, key_path, "missing required key")
        value = parent[key]
        if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
            raise self.fail(parent, key, key_path, f"expected a list of names, got {value!r}")
        return tuple(value)

    def no_unknown_keys(self, mapping: Any, allowed: set[str], key_path: str) -> None:
        for key in mapping:
            if key not in allowed:
                raise self.fail(
                    mapping,
                    key,
                    f"{key_path}.{key}" if key_path else str(key),
                    f"unknown key {key!r}; expected one of: {', '.join(sorted(allowed))}",
                )


_TOP_KEYS = {
    "name",
    "urdf",
    "package_dirs",
    "groups",
    "end_effectors",
    "named_poses",
    "velocity_limits",
    "acceleration_limits",
    "position_limits",
    "fixed_joints",
    "disabled_collisions_file",
    "disabled_collisions",
    "default_group",
}
_EE_KEYS = {
    "group",
    "parent_link",
    "tool_frame",
    "links",
    "gripper_joints",
    "open",
    "closed",
    "approach_axis",
    "closing_axis",
    "max_grasp_force",
    "finger_contact",
    "width_table",
}
#: The keys of an end effector's ``finger_contact`` (all optional; lower bound of each).
FINGER_CONTACT_KEYS = ("lateral_friction", "spinning_friction", "stiffness", "damping")


def _unit(values: tuple[float, ...], reader: _Reader, parent: Any, key: str, kp: str) -> tuple:
    """``values`` (finite) scaled to length 1; InputError for a zero (or nearly zero) vector.

    The vector is first divided by its largest component, so that the norm of a huge vector
    (1e300, 1e300, 0) does not overflow nor a tiny one underflow.
    """
    largest = max(abs(v) for v in values)
    scaled = [v / largest for v in values] if largest > 0 else list(values)
    length = math.hypot(*scaled)  # between 1 and sqrt(3), unless the vector is zero
    if largest * length < 1e-9:  # the true norm (an overflow to inf is harmless here)
        raise reader.fail(parent, key, kp, f"expected a non-zero direction, got {list(values)}")
    return tuple(v / length for v in scaled)


def _read_end_effector(reader: _Reader, name: str, data: LineDict, kp: str) -> EndEffectorConfig:
    reader.no_unknown_keys(data, _EE_KEYS, kp)
    tool = reader.mapping(data, "tool_frame", f"{kp}.tool_frame")
    reader.no_unknown_keys(tool, {"name", "xyz", "rpy"}, f"{kp}.tool_frame")
    tool_frame = ToolFrameConfig(
        name=reader.string(tool, "name", f"{kp}.tool_frame.name"),
        xyz=reader.numbers(tool, "xyz", f"{kp}.tool_frame.xyz", 3),
        rpy=reader.numbers(tool, "rpy", f"{kp}.tool_frame.rpy", 3)
        if "rpy" in tool
        else (0.0, 0.0, 0.0),
    )
    gripper_joints = reader.strings(data, "gripper_joints", f"{kp}.gripper_joints")
    opened = reader.numbers(data, "open", f"{kp}.open", len(gripper_joints))
    closed = reader.numbers(data, "closed", f"{kp}.closed", len(gripper_joints))
    approach = (
        _unit(
            reader.numbers(data, "approach_axis", f"{kp}.approach_axis", 3),
            reader,
            data,
            "approach_axis",
            f"{kp}.approach_axis",
        )
        if "approach_axis" in data
        else (0.0, 0.0, 1.0)
    )
    closing = (
        _unit(
            reader.numbers(data, "closing_axis", f"{kp}.closing_axis", 3),
            reader,
            data,
            "closing_axis",
            f"{kp}.closing_axis",
        )
        if "closing_axis" in data
        else (0.0, 1.0, 0.0)
    )
    force = (
        reader.number(data, "max_grasp_force", f"{kp}.max_grasp_force", positive=True)
        if "max_grasp_force" in data
        else 70.0
    )
    return EndEffectorConfig(
        name=name,
        group=reader.string(data, "group", f"{kp}.group"),
        finger_contact=_read_finger_contact(reader, data, f"{kp}.finger_contact"),
        width_table=_read_width_table(reader, data, f"{kp}.width_table", len(gripper_joints)),
        parent_link=reader.string(data, "parent_link", f"{kp}.parent_link"),
        tool_frame=tool_frame,
        links=reader.strings(data, "links", f"{kp}.links") if "links" in data else (),
        gripper_joints=gripper_joints,
        open=opened,
        closed=closed,
        approach_axis=approach,  # type: ignore[arg-type]
        closing_axis=closing,  # type: ignore[arg-type]
        max_grasp_force=force,
    )


def _read_finger_contact(reader: _Reader, data: LineDict, kp: str) -> dict[str, float]:
    """The ``finger_contact`` mapping: non-negative numbers, ``stiffness`` positive and given
    together with ``damping``."""
    if "finger_contact" not in data:
        return {}
    contact = reader.mapping(data, "finger_contact", kp)
    reader.no_unknown_keys(contact, set(FINGER_CONTACT_KEYS), kp)
    values = {}
    for key in contact:
        value = reader.number(contact, key, f"{kp}.{key}", positive=key == "stiffness")
        if value < 0:
            raise reader.fail(contact, key, f"{kp}.{key}", f"expected a number >= 0, got {value}")
        values[str(key)] = value
    if ("stiffness" in values) != ("damping" in values):
        given = "stiffness" if "stiffness" in values else "damping"
        raise reader.fail(
            data, "finger_contact", kp, f"{given} needs the other of stiffness and damping"
        )
    return values


def _read_width_table(
    reader: _Reader, data: LineDict, kp: str, joints: int
) -> tuple[tuple[float, ...], ...]:
    """The ``width_table`` rows ``[width, value per gripper joint]``: at least two, widths
    (m, >= 0) strictly increasing."""
    if "width_table" not in data:
        return ()
    rows = data["width_table"]
    if not isinstance(rows, list) or len(rows) < 2:
        raise reader.fail(
            data, "width_table", kp, f"expected a list of at least two rows, got {rows!r}"
        )
    table = []
    for i, row in enumerate(rows):
        # a list has no line numbers: the errors name the key's line and the row's index
        if (
            not isinstance(row, list)
            or len(row) != 1 + joints
            or not all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in row
            )
        ):
            raise reader.fail(
                data,
                "width_table",
                f"{kp}[{i}]",
                f"expected [width, {', '.join(['joint value'] * joints)}] (numbers), got {row!r}",
            )
        values = tuple(float(v) for v in row)
        if values[0] < 0 or (table and values[0] <= table[-1][0]):
            raise reader.fail(
                data,
                "width_table",
                f"{kp}[{i}]",
                f"widths must be >= 0 and strictly increasing, got {values[0]} after "
                f"{table[-1][0] if table else 'nothing'}",
            )
        table.append(values)
    return tuple(table)


def _read_joint_values(
    reader: _Reader, data: LineDict, kp: str, *, positive: bool = False
) -> dict[str, float]:
    return {
        str(joint): reader.number(data, joint, f"{kp}.{joint}", positive=positive) for joint in data
    }


def read_disabled_pairs(path: Path) -> tuple[DisabledPair, ...]:
    """Read a disabled-collisions file (as written by :mod:`tamp.core.self_collision`)."""
    data = load_yaml(path)
    reader = _Reader(path)
    if not isinstance(data, dict) or "disabled_collisions" not in data:
        raise InputError(f"{path}: expected a mapping with the key 'disabled_collisions'")
    entries = data["disabled_collisions"] or []
    if not isinstance(entries, list):
        raise reader.fail(data, "disabled_collisions", "disabled_collisions", "expected a list")
    pairs = []
    for i, entry in enumerate(entries):
        if not (
            isinstance(entry, list) and len(entry) == 3 and all(isinstance(e, str) for e in entry)
        ):
            raise reader.fail(
                data,
                "disabled_collisions",
                f"disabled_collisions[{i}]",
                f"expected [link_a, link_b, reason], got {entry!r}",
            )
        pairs.append(DisabledPair(entry[0], entry[1], entry[2]))
    return tuple(pairs)


def _default_group(
    reader: _Reader, data: LineDict, groups: dict[str, tuple[str, ...]], ee_groups: set[str]
) -> str:
    """The group named by ``default_group``; without the key, ``arm`` when there is one, else
    the only group that is no end effector's (or the first group when all are). InputError
    (at the key) when that is ambiguous."""
    if "default_group" in data:
        group = reader.string(data, "default_group", "default_group")
        if group not in groups:
            raise reader.fail(
                data,
                "default_group",
                "default_group",
                f"unknown group {group!r}; groups: {', '.join(groups)}",
            )
        return group
    if "arm" in groups:
        return "arm"
    candidates = [g for g in groups if g not in ee_groups]
    if len(candidates) == 1:
        return candidates[0]
    if not candidates:  # a gripper alone: its own group is all there is
        return next(iter(groups))
    raise reader.fail(
        data,
        "groups",
        "default_group",
        "no group is called 'arm': name the group that IK, planning and Cartesian moves use "
        f"with default_group (one of: {', '.join(groups)})",
    )


def load_robot_config(
    path_or_name: str | Path, *, where: str | None = None, missing_pairs_ok: bool = False
) -> RobotConfig:
    """Load a robot config from a YAML file, or a built-in robot by name (``"panda"``).

    Raises :class:`~tamp.errors.InputError` naming file, line and key for a missing key, a value
    of the wrong type, an unknown key, or a URDF / package folder / disabled-collisions file that
    does not exist (``missing_pairs_ok`` lets the last one be absent: ``tamp robot
    self-collisions`` is about to write it). Joint and
    link names are checked against the URDF later, by :class:`~tamp.core.robot_model.RobotModel`.
    An unknown built-in name or a missing config file is reported at ``where``, the place
    (``task.yaml:5 (robot)``) that asked for the robot, when the caller gives it.
    """
    path = robot_config_path(path_or_name, where=where)
    data = load_yaml(path)
    reader = _Reader(path)
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a mapping at the top level")
    reader.no_unknown_keys(data, _TOP_KEYS, "")
    base = path.parent
    name = reader.string(data, "name", "name")

    urdf = resolve_path(
        reader.string(data, "urdf", "urdf"), base, where=reader.at(data, "urdf", "urdf")
    )
    if not is_file(urdf):
        raise reader.fail(data, "urdf", "urdf", f"URDF file not found: {urdf}")
    package_dirs = []
    if "package_dirs" in data:
        for entry in reader.strings(data, "package_dirs", "package_dirs"):
            folder = resolve_path(
                entry, base, where=reader.at(data, "package_dirs", "package_dirs")
            )
            if not is_dir(folder):
                raise reader.fail(
                    data, "package_dirs", "package_dirs", f"folder not found: {folder}"
                )
            package_dirs.append(folder)
    else:
        package_dirs.append(urdf.parent)

    groups_data = reader.mapping(data, "groups", "groups")
    groups = {str(g): reader.strings(groups_data, g, f"groups.{g}") for g in groups_data}
    if not groups:
        raise reader.fail(data, "groups", "groups", "expected at least one joint group")

    ee_data = reader.mapping(data, "end_effectors", "end_effectors", required=False)
    end_effectors = {}
    for ee_name in ee_data:
        entry = reader.mapping(ee_data, ee_name, f"end_effectors.{ee_name}")
        ee = _read_end_effector(reader, str(ee_name), entry, f"end_effectors.{ee_name}")
        if ee.group not in groups:
            raise reader.fail(
                entry,
                "group",
                f"end_effectors.{ee_name}.group",
                f"unknown group {ee.group!r}; groups: {', '.join(groups)}",
            )
        end_effectors[str(ee_name)] = ee

    poses_data = reader.mapping(data, "named_poses", "named_poses", required=False)
    named_poses = {
        str(p): _read_joint_values(
            reader, reader.mapping(poses_data, p, f"named_poses.{p}"), f"named_poses.{p}"
        )
        for p in poses_data
    }
    velocity = _read_joint_values(
        reader,
        reader.mapping(data, "velocity_limits", "velocity_limits", required=False),
        "velocity_limits",
        positive=True,
    )
    acceleration = _read_joint_values(
        reader,
        reader.mapping(data, "acceleration_limits", "acceleration_limits", required=False),
        "acceleration_limits",
        positive=True,
    )
    position_limits: dict[str, tuple[float, float]] = {}
    limits_data = reader.mapping(data, "position_limits", "position_limits", required=False)
    for joint in limits_data:
        lo, hi = reader.numbers(limits_data, joint, f"position_limits.{joint}", 2)
        if not lo < hi:
            raise reader.fail(
                limits_data,
                joint,
                f"position_limits.{joint}",
                f"lower {lo} is not below upper {hi}",
            )
        position_limits[str(joint)] = (lo, hi)
    fixed = _read_joint_values(
        reader, reader.mapping(data, "fixed_joints", "fixed_joints", required=False), "fixed_joints"
    )

    disabled: list[DisabledPair] = []
    disabled_file = None
    if "disabled_collisions_file" in data:
        key = "disabled_collisions_file"
        disabled_file = resolve_path(
            reader.string(data, key, key), base, where=reader.at(data, key, key)
        )
        if is_file(disabled_file):
            disabled.extend(read_disabled_pairs(disabled_file))
        elif not missing_pairs_ok:
            raise reader.fail(
                data,
                key,
                key,
                f"file not found: {disabled_file} (generate it with: tamp robot "
                f"self-collisions {command_argument(path)})",
            )
    if "disabled_collisions" in data:
        entries = data["disabled_collisions"] or []
        if not isinstance(entries, list):
            raise reader.fail(data, "disabled_collisions", "disabled_collisions", "expected a list")
        for i, entry in enumerate(entries):
            if not (
                isinstance(entry, list)
                and len(entry) in (2, 3)
                and all(isinstance(e, str) for e in entry)
            ):
                raise reader.fail(
                    data,
                    "disabled_collisions",
                    f"disabled_collisions[{i}]",
                    f"expected [link_a, link_b] or [link_a, link_b, reason], got {entry!r}",
                )
            disabled.append(
                DisabledPair(entry[0], entry[1], entry[2] if len(entry) == 3 else "user")
            )

    return RobotConfig(
        name=name,
        source=path,
        urdf=urdf,
        package_dirs=tuple(package_dirs),
        groups=groups,
        end_effectors=end_effectors,
        named_poses=named_poses,
        velocity_limits=velocity,
        acceleration_limits=acceleration,
        position_limits=position_limits,
        fixed_joints=fixed,
        disabled_collisions_file=disabled_file,
        disabled_collisions=tuple(disabled),
        default_group=_default_group(
            reader, data, groups, {ee.group for ee in end_effectors.values()}
        ),
    )


def command_argument(config_path: Path) -> str:
    """How a command line names the robot of ``config_path``: its built-in name when it is a
    built-in config (``panda``), else the config file's path (absolute)."""
    path = Path(config_path).resolve()
    if path.parent == _ROBOTS_DIR and "_" not in path.stem:
        return path.stem
    return str(path)


def builtin_robots() -> tuple[str, ...]:
    """The names of the built-in robots (``panda``, ``xarm6``), sorted."""
    return tuple(sorted(p.stem for p in _ROBOTS_DIR.glob("*.yaml") if "_" not in p.stem))
