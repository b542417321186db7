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
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp.core.schema import (
    Field,
    Fields,
    ListOf,
    MapOf,
    Number,
    String,
    Vector,
    json_schema,
    validate,
)
from tamp.core.yaml_io import LineDict, load_yaml, where
from tamp.errors import InputError

__all__ = [
    "FINGER_CONTACT_KEYS",
    "ROBOT_CONFIG_SCHEMA",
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
    "robot_config_json_schema",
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
# The schema (tamp.core.schema: the same declarative validation as task specs) and the checks
# between keys; every error names the file, the line and the key.

#: The keys of an end effector's ``finger_contact`` (all optional; lower bound of each).
FINGER_CONTACT_KEYS = ("lateral_friction", "spinning_friction", "stiffness", "damping")

_NAME = String(non_empty=True)
_NAMES = ListOf(_NAME)
_JOINT_VALUES = MapOf(Number(), key=_NAME)

_TOOL_FRAME = Fields(
    {
        "name": Field(
            _NAME, "name of the tool frame (a new frame on the parent link)", required=True
        ),
        "xyz": Field(Vector(3), "its position in the parent link's frame", required=True, unit="m"),
        "rpy": Field(
            Vector(3),
            "its roll, pitch, yaw in the parent link's frame",
            [0.0, 0.0, 0.0],
            unit="rad",
        ),
    },
    name="tool frame",
)
_FINGER_CONTACT = Fields(
    {
        "lateral_friction": Field(Number(minimum=0.0), "the pads' friction coefficient"),
        "spinning_friction": Field(Number(minimum=0.0), "their torsional friction", unit="m"),
        "stiffness": Field(
            Number(minimum=0.0, exclusive_minimum=True),
            "contact stiffness (with damping)",
            unit="N/m",
        ),
        "damping": Field(Number(minimum=0.0), "contact damping (with stiffness)", unit="N·s/m"),
    },
    name="finger contact",
    description="The pads' contact in the physics trials and replay (pybullet's contact "
    "parameters); without it, the URDF's.",
)
_END_EFFECTOR = Fields(
    {
        "group": Field(_NAME, "the joint group of its gripper joints", required=True),
        "parent_link": Field(_NAME, "the arm link the gripper is mounted on", required=True),
        "tool_frame": Field(_TOOL_FRAME, "the tool frame (TCP)", required=True),
        "links": Field(_NAMES, "the gripper's links (they may touch a grasped object)", []),
        "gripper_joints": Field(_NAMES, "the joints that open and close it", required=True),
        "open": Field(ListOf(Number()), "open values, one per gripper joint", required=True),
        "closed": Field(ListOf(Number()), "closed values, one per gripper joint", required=True),
        "approach_axis": Field(
            Vector(3), "the direction the tool approaches along (tool frame)", [0.0, 0.0, 1.0]
        ),
        "closing_axis": Field(
            Vector(3), "the direction the fingers close along (tool frame)", [0.0, 1.0, 0.0]
        ),
        "max_grasp_force": Field(
            Number(minimum=0.0, exclusive_minimum=True),
            "the most the gripper squeezes",
            70.0,
            unit="N",
        ),
        "finger_contact": Field(_FINGER_CONTACT, "the pads' contact parameters"),
        "width_table": Field(
            ListOf(ListOf(Number()), min_items=2),
            "rows [width, value per gripper joint]: the closing as joint values per width "
            "(widths >= 0, strictly increasing)",
        ),
    },
    name="end effector",
)
ROBOT_CONFIG_SCHEMA = Fields(
    {
        "name": Field(_NAME, "the robot's name", required=True),
        "urdf": Field(
            _NAME, "the URDF file (relative to this file, or pybullet_data:REL)", required=True
        ),
        "package_dirs": Field(
            _NAMES, "folders that package:// meshes resolve against (default: the URDF's)"
        ),
        "groups": Field(MapOf(_NAMES, key=_NAME), "joint groups: name -> joints", required=True),
        "default_group": Field(
            _NAME, "the group IK, planning and Cartesian moves use (default: arm, or the only one)"
        ),
        "end_effectors": Field(MapOf(_END_EFFECTOR, key=_NAME), "end effectors by name", {}),
        "named_poses": Field(MapOf(_JOINT_VALUES, key=_NAME), "poses: name -> joint values", {}),
        "velocity_limits": Field(
            MapOf(Number(minimum=0.0, exclusive_minimum=True), key=_NAME),
            "joint velocity limits overriding the URDF's (rad/s or m/s)",
            {},
        ),
        "acceleration_limits": Field(
            MapOf(Number(minimum=0.0, exclusive_minimum=True), key=_NAME),
            "joint acceleration limits (rad/s² or m/s²)",
            {},
        ),
        "position_limits": Field(
            MapOf(Vector(2), key=_NAME),
            "joint position limits [lower, upper] overriding the URDF's",
            {},
        ),
        "fixed_joints": Field(_JOINT_VALUES, "joints held at a value (rad or m)", {}),
        "disabled_collisions_file": Field(
            _NAME,
            "the file of link pairs self-collision checking skips (tamp robot self-collisions)",
        ),
        "disabled_collisions": Field(
            ListOf(ListOf(String())),
            "more pairs to skip: [link_a, link_b] or [link_a, link_b, reason]",
            [],
        ),
    },
    name="robot config",
)
_DISABLED_PAIRS_SCHEMA = Fields(
    {
        "disabled_collisions": Field(
            ListOf(ListOf(String())), "[link_a, link_b, reason] pairs", required=True
        )
    },
    name="disabled collisions",
)


class _At:
    """Errors about a key of a validated mapping of one file: ``file:line (key.path)``."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def where(self, mapping: Any, key: Any, key_path: str) -> str:
        return where(self.path, mapping, key, key_path)

    def fail(self, mapping: Any, key: Any, key_path: str, message: str) -> InputError:
        return InputError(message, where=self.where(mapping, key, key_path))


def _unit(values: Sequence[float], at: _At, parent: Any, key: str, kp: str) -> tuple:
    """``values`` (finite) scaled to length 1; InputError for a zero (or nearly zero) vector.

    The vector is first divided by its largest component, so that the norm of a huge vector
    (1e300, 1e300, 0) does not overflow nor a tiny one underflow.
    """
    largest = max(abs(v) for v in values)
    scaled = [v / largest for v in values] if largest > 0 else list(values)
    length = math.hypot(*scaled)  # between 1 and sqrt(3), unless the vector is zero
    if largest * length < 1e-9:  # the true norm (an overflow to inf is harmless here)
        raise at.fail(parent, key, kp, f"expected a non-zero direction, got {list(values)}")
    return tuple(v / length for v in scaled)


def _end_effector(at: _At, name: str, data: LineDict, kp: str) -> EndEffectorConfig:
    """An end effector from its validated mapping, with the checks between its keys."""
    gripper_joints = tuple(data["gripper_joints"])
    values = {}
    for key in ("open", "closed"):
        if len(data[key]) != len(gripper_joints):
            raise at.fail(
                data,
                key,
                f"{kp}.{key}",
                f"expected {len(gripper_joints)} numbers (one per gripper joint), "
                f"got {len(data[key])}",
            )
        values[key] = tuple(data[key])
    tool = data["tool_frame"]
    return EndEffectorConfig(
        name=name,
        group=data["group"],
        finger_contact=_finger_contact(at, data, f"{kp}.finger_contact"),
        width_table=_width_table(at, data, f"{kp}.width_table", len(gripper_joints)),
        parent_link=data["parent_link"],
        tool_frame=ToolFrameConfig(tool["name"], tuple(tool["xyz"]), tuple(tool["rpy"])),
        links=tuple(data["links"]),
        gripper_joints=gripper_joints,
        open=values["open"],
        closed=values["closed"],
        approach_axis=_unit(
            data["approach_axis"], at, data, "approach_axis", f"{kp}.approach_axis"
        ),  # type: ignore[arg-type]
        closing_axis=_unit(data["closing_axis"], at, data, "closing_axis", f"{kp}.closing_axis"),  # type: ignore[arg-type]
        max_grasp_force=data["max_grasp_force"],
    )


def _finger_contact(at: _At, data: LineDict, kp: str) -> dict[str, float]:
    """The given ``finger_contact`` values; ``stiffness`` comes with ``damping``."""
    contact = data["finger_contact"]
    if contact is None:
        return {}
    values = {key: contact[key] for key in FINGER_CONTACT_KEYS if contact[key] is not None}
    if ("stiffness" in values) != ("damping" in values):
        given = "stiffness" if "stiffness" in values else "damping"
        raise at.fail(
            data, "finger_contact", kp, f"{given} needs the other of stiffness and damping"
        )
    return values


def _width_table(at: _At, data: LineDict, kp: str, joints: int) -> tuple[tuple[float, ...], ...]:
    """The ``width_table`` rows ``[width, value per gripper joint]``: widths (m, >= 0)
    strictly increasing."""
    rows = data["width_table"]
    if rows is None:
        return ()
    table: list[tuple[float, ...]] = []
    for i, row in enumerate(rows):
        # a list has no line numbers: the errors name the key's line and the row's index
        if len(row) != 1 + joints:
            raise at.fail(
                data,
                "width_table",
                f"{kp}[{i}]",
                f"expected [width, {', '.join(['joint value'] * joints)}] (numbers), got {row!r}",
            )
        values = tuple(row)
        if values[0] < 0 or (table and values[0] <= table[-1][0]):
            raise at.fail(
                data,
                "width_table",
                f"{kp}[{i}]",
                f"widths must be >= 0 and strictly increasing, got {values[0]} after "
                f"{table[-1][0] if table else 'nothing'}",
            )
        table.append(values)
    return tuple(table)


def _pairs(
    at: _At, data: LineDict, lengths: tuple[int, ...], shape: str, default_reason: str
) -> list[DisabledPair]:
    """``data["disabled_collisions"]`` (lists of link names) as pairs; each entry has one of
    ``lengths`` names (the third is the reason)."""
    pairs = []
    for i, entry in enumerate(data["disabled_collisions"]):
        if len(entry) not in lengths:
            raise at.fail(
                data,
                "disabled_collisions",
                f"disabled_collisions[{i}]",
                f"expected {shape}, got {entry!r}",
            )
        reason = entry[2] if len(entry) == 3 else default_reason
        pairs.append(DisabledPair(entry[0], entry[1], reason))
    return pairs


def read_disabled_pairs(path: Path) -> tuple[DisabledPair, ...]:
    """Read a disabled-collisions file (as written by :mod:`tamp.core.collision.self_collision`)."""
    data = validate(_DISABLED_PAIRS_SCHEMA, load_yaml(path), path)
    return tuple(_pairs(_At(path), data, (3,), "[link_a, link_b, reason]", ""))


def _default_group(
    at: _At, data: LineDict, groups: dict[str, tuple[str, ...]], ee_groups: set[str]
) -> str:
    """The group named by ``default_group``; without the key, ``arm`` when there is one, else
    the only group that is no end effector's (or the first group when all are). InputError
    (at the key) when that is ambiguous."""
    group = data["default_group"]
    if group is not None:
        if group not in groups:
            raise at.fail(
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
    raise at.fail(
        data,
        "groups",
        "default_group",
        "no group is called 'arm': name the group that IK, planning and Cartesian moves use "
        f"with default_group (one of: {', '.join(groups)})",
    )


def robot_config_json_schema() -> dict[str, Any]:
    """The JSON Schema of a robot config file (for YAML editors)."""
    return json_schema(
        ROBOT_CONFIG_SCHEMA, title="tamp robot config", schema_id="tamp-robot-config"
    )


def load_robot_config(
    path_or_name: str | Path, *, where: str | None = None, missing_pairs_ok: bool = False
) -> RobotConfig:
    """Load a robot config from a YAML file, or a built-in robot by name (``"panda"``).

    Validated by :data:`ROBOT_CONFIG_SCHEMA` (``tamp.core.schema``, as task specs are): raises
    :class:`~tamp.errors.InputError` naming file, line and key for a missing key, a value of the
    wrong type, an unknown key (with the nearest known one), or a URDF / package folder /
    disabled-collisions file that does not exist (``missing_pairs_ok`` lets the last one be
    absent: ``tamp robot self-collisions`` is about to write it). Joint and link names are
    checked against the URDF later, by :class:`~tamp.core.robot_model.RobotModel`. An unknown
    built-in name or a missing config file is reported at ``where``, the place
    (``task.yaml:5 (robot)``) that asked for the robot, when the caller gives it.
    """
    path = robot_config_path(path_or_name, where=where)
    raw = load_yaml(path)
    if not isinstance(raw, dict):
        raise InputError(f"{path}: expected a mapping at the top level")
    data = validate(ROBOT_CONFIG_SCHEMA, raw, path)
    at = _At(path)
    base = path.parent

    urdf = resolve_path(data["urdf"], base, where=at.where(data, "urdf", "urdf"))
    if not is_file(urdf):
        raise at.fail(data, "urdf", "urdf", f"URDF file not found: {urdf}")
    package_dirs = []
    if data["package_dirs"] is not None:
        for entry in data["package_dirs"]:
            folder = resolve_path(entry, base, where=at.where(data, "package_dirs", "package_dirs"))
            if not is_dir(folder):
                raise at.fail(data, "package_dirs", "package_dirs", f"folder not found: {folder}")
            package_dirs.append(folder)
    else:
        package_dirs.append(urdf.parent)

    groups = {str(g): tuple(joints) for g, joints in data["groups"].items()}
    if not groups:
        raise at.fail(data, "groups", "groups", "expected at least one joint group")

    end_effectors = {}
    ee_data = data["end_effectors"]
    for ee_name, entry in ee_data.items():
        kp = f"end_effectors.{ee_name}"
        ee = _end_effector(at, str(ee_name), entry, kp)
        if ee.group not in groups:
            raise at.fail(
                entry,
                "group",
                f"{kp}.group",
                f"unknown group {ee.group!r}; groups: {', '.join(groups)}",
            )
        end_effectors[str(ee_name)] = ee

    position_limits: dict[str, tuple[float, float]] = {}
    limits_data = data["position_limits"]
    for joint, (lo, hi) in limits_data.items():
        if not lo < hi:
            raise at.fail(
                limits_data,
                joint,
                f"position_limits.{joint}",
                f"lower {lo} is not below upper {hi}",
            )
        position_limits[str(joint)] = (lo, hi)

    disabled: list[DisabledPair] = []
    disabled_file = None
    key = "disabled_collisions_file"
    if data[key] is not None:
        disabled_file = resolve_path(data[key], base, where=at.where(data, key, key))
        if is_file(disabled_file):
            disabled.extend(read_disabled_pairs(disabled_file))
        elif not missing_pairs_ok:
            raise at.fail(
                data,
                key,
                key,
                f"file not found: {disabled_file} (generate it with: tamp robot "
                f"self-collisions {command_argument(path)})",
            )
    disabled.extend(
        _pairs(at, data, (2, 3), "[link_a, link_b] or [link_a, link_b, reason]", "user")
    )

    def joint_values(key: str) -> dict[str, float]:
        return {str(joint): value for joint, value in data[key].items()}

    return RobotConfig(
        name=data["name"],
        source=path,
        urdf=urdf,
        package_dirs=tuple(package_dirs),
        groups=groups,
        end_effectors=end_effectors,
        named_poses={
            str(p): {str(j): v for j, v in values.items()}
            for p, values in data["named_poses"].items()
        },
        velocity_limits=joint_values("velocity_limits"),
        acceleration_limits=joint_values("acceleration_limits"),
        position_limits=position_limits,
        fixed_joints=joint_values("fixed_joints"),
        disabled_collisions_file=disabled_file,
        disabled_collisions=tuple(disabled),
        default_group=_default_group(at, data, groups, {ee.group for ee in end_effectors.values()}),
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
