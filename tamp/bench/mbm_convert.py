"""``tamp bench mbm-convert TAR --out DIR``: MotionBenchMaker problems from MoveIt YAML into the
plain JSON sets (``mbm-plain-json/1``) that ``tamp bench mbm --data DIR`` reads.

The input is a tar archive (plain, gzip or bzip2) laid out as VAMP ships MotionBenchMaker's
Panda problems (``resources/panda/problems.tar.bz2`` in KavrakiLab/vamp):
``problems/<set>_<robot>/sceneNNNN.yaml`` (a MoveIt planning scene: ``world.collision_objects``,
each with one primitive, a box or a cylinder, and its pose) and ``requestNNNN.yaml`` (a MoveIt
motion plan request: ``start_state.joint_state`` and ``goal_constraints``, joint constraints
only). Scene and request with the same number are one problem; every set becomes
``DIR/<set>.json`` with the problems in the order of their numbers and the obstacles in the
order of the scene. The format is the one ``../shared/benchmarks/mbm/README.md`` describes
(the same header fields as the shared files). Obstacle poses compose the object's ``pose``
(when there is one) with its primitive's; positions are metres, quaternions ``xyzw`` (w >= 0),
Euler angles static XYZ (R = Rz(e2) Ry(e1) Rx(e0)), radians.

Everything is read and checked before anything is written; an error names the archive member,
the line where the YAML parser gives one, and the key. A set file is written whole (to a
temporary file, then renamed), never half. VAMP's data files are not part of the project: this
command makes them on the user's machine.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import re
import tarfile
import tempfile
from pathlib import Path

import numpy as np
import yaml

from tamp.bench.mbm_data import load_mbm_file
from tamp.errors import InputError
from tamp.solution_file.storage import write_text_beside

__all__ = ["ARM_JOINTS", "convert_archive", "main", "problem_from_yaml", "read_archive"]

log = logging.getLogger(__name__)

#: the arm joints a problem's start and goals give, in this order
ARM_JOINTS = tuple(f"panda_joint{k}" for k in range(1, 8))

_MEMBER = re.compile(
    r"^(?:\./)?problems/(?P<set>[^/]+)/(?P<kind>scene|request)(?P<index>\d+)\.yaml$"
)

#: the header of every set file (as in ../shared/benchmarks/mbm)
_HEADER = {
    "format": "mbm-plain-json/1",
    "frame": 'all poses in MoveIt planning frame "world"; robot base link panda_link0 coincides '
    "with world (virtual_joint identity, see robot_base_in_world)",
    "units": "metres, radians",
    "quat_convention": "xyzw, active rotation of the object frame w.r.t. world (ROS convention)",
    "euler_convention": "static/extrinsic XYZ ('sxyz', same as vamp/transformations.py "
    "euler_from_matrix default): R = Rz(e[2]) @ Ry(e[1]) @ Rx(e[0])",
    "box": "center + full size [dx,dy,dz] (half_extents also given)",
    "cylinder": "center, radius, length (full height) along the object frame local z axis",
    "source": "KavrakiLab/vamp resources/panda/problems.tar.bz2 (MotionBenchMaker)",
}


def _get(data, key: str, kind: type | tuple[type, ...], where: str):
    """``data[key]`` checked to be a ``kind``; InputError naming ``where`` and the key."""
    if not isinstance(data, dict) or key not in data:
        raise InputError(f"{where}: missing key {key!r}")
    value = data[key]
    if not isinstance(value, kind) or isinstance(value, bool):
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise InputError(f"{where}: {key!r} must be a {names}, got {value!r}")
    return value


def _numbers(data, key: str, length: int, where: str) -> list[float]:
    """``data[key]`` as ``length`` finite numbers."""
    value = _get(data, key, list, where)
    if len(value) != length or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in value
    ):
        raise InputError(f"{where}: {key!r} must be {length} finite numbers, got {value!r}")
    return [float(v) for v in value]


def _pose(data, where: str) -> tuple[np.ndarray, np.ndarray]:
    """A MoveIt pose (``position``, ``orientation`` as xyzw) as (p, unit quaternion xyzw)."""
    p = np.array(_numbers(data, "position", 3, where))
    quat_xyzw = np.array(_numbers(data, "orientation", 4, where))
    norm = float(np.linalg.norm(quat_xyzw))
    if not norm > 1e-9:
        raise InputError(f"{where}: 'orientation' must be a non-zero quaternion (x, y, z, w)")
    return p, quat_xyzw / norm


def _quat_mul(a_xyzw: np.ndarray, b_xyzw: np.ndarray) -> np.ndarray:
    """The Hamilton product a b of two quaternions in xyzw order."""
    ax, ay, az, aw = a_xyzw
    bx, by, bz, bw = b_xyzw
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def _matrix(quat_xyzw: np.ndarray) -> np.ndarray:
    """The rotation matrix of a unit quaternion (xyzw)."""
    x, y, z, w = quat_xyzw
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _euler_sxyz(R: np.ndarray) -> list[float]:
    """Static XYZ Euler angles (rad) of ``R`` = Rz(e2) Ry(e1) Rx(e0)."""
    cy = math.hypot(R[0, 0], R[1, 0])
    if cy > 1e-12:
        return [
            math.atan2(R[2, 1], R[2, 2]),
            math.atan2(-R[2, 0], cy),
            math.atan2(R[1, 0], R[0, 0]),
        ]
    return [math.atan2(-R[1, 2], R[1, 1]), math.atan2(-R[2, 0], cy), 0.0]


def _obstacle(entry, where: str) -> dict:
    """One MoveIt collision object (one box or cylinder primitive) as a set file's obstacle."""
    name = _get(entry, "id", str, where)
    where = f"{where} object {name!r}"
    primitives = _get(entry, "primitives", list, where)
    poses = _get(entry, "primitive_poses", list, where)
    if len(primitives) != 1 or len(poses) != 1:
        raise InputError(
            f"{where}: expected one primitive and one primitive pose, got {len(primitives)} "
            f"and {len(poses)}"
        )
    p, quat_xyzw = _pose(poses[0], f"{where} primitive_poses[0]")
    if "pose" in entry:  # the object's frame, in which the primitive is posed
        p_WO, q_WO = _pose(entry["pose"], f"{where} pose")
        p = p_WO + _matrix(q_WO) @ p
        quat_xyzw = _quat_mul(q_WO, quat_xyzw)
        quat_xyzw /= np.linalg.norm(quat_xyzw)
    if quat_xyzw[3] < 0:
        quat_xyzw = -quat_xyzw
    kind = _get(primitives[0], "type", str, f"{where} primitives[0]")
    out: dict = {"name": name, "type": kind, "center": p.tolist()}
    if kind == "box":
        size = _numbers(primitives[0], "dimensions", 3, f"{where} primitives[0]")
        if min(size) <= 0:
            raise InputError(f"{where}: box dimensions must be > 0, got {size}")
        out |= {"size": size, "half_extents": [s / 2 for s in size]}
    elif kind == "cylinder":
        length, radius = _numbers(primitives[0], "dimensions", 2, f"{where} primitives[0]")
        if length <= 0 or radius <= 0:
            raise InputError(f"{where}: cylinder dimensions [length, radius] must be > 0")
        out |= {"radius": radius, "length": length, "axis": "local z"}
    else:
        raise InputError(f"{where}: primitive type {kind!r} is not supported (box or cylinder)")
    out["quat_xyzw"] = quat_xyzw.tolist()
    out["euler_xyz"] = _euler_sxyz(_matrix(quat_xyzw))
    return out


def _joint_goal(constraints, where: str) -> list[float]:
    """The arm goal of one MoveIt goal constraint (joint constraints for every arm joint)."""
    joints = _get(constraints, "joint_constraints", list, where)
    values = {}
    for k, c in enumerate(joints):
        here = f"{where} joint_constraints[{k}]"
        position = _get(c, "position", (int, float), here)
        if not math.isfinite(position):
            raise InputError(f"{here}: 'position' must be a finite number, got {position!r}")
        values[_get(c, "joint_name", str, here)] = float(position)
    missing = [j for j in ARM_JOINTS if j not in values]
    if missing:
        raise InputError(f"{where}: no joint constraint for {', '.join(missing)}")
    return [values[j] for j in ARM_JOINTS]


def problem_from_yaml(scene, request, index: int, where: str = "problem") -> dict:
    """One problem of a set file from a MoveIt planning scene and motion plan request (parsed
    YAML). ``where`` names the problem in errors."""
    world = _get(scene, "world", dict, f"{where} scene")
    objects = _get(world, "collision_objects", list, f"{where} scene world")
    state = _get(request, "start_state", dict, f"{where} request")
    joint_state = _get(state, "joint_state", dict, f"{where} request start_state")
    names = _get(joint_state, "name", list, f"{where} request start_state joint_state")
    positions = _numbers(
        joint_state, "position", len(names), f"{where} request start_state joint_state"
    )
    start_of = dict(zip(names, positions, strict=True))
    missing = [j for j in ARM_JOINTS if j not in start_of]
    if missing:
        raise InputError(f"{where} request start_state: no position for {', '.join(missing)}")
    base = {"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}
    transforms = state.get("multi_dof_joint_state", {}).get("transforms") or []
    if transforms:
        here = f"{where} request start_state multi_dof_joint_state transforms[0]"
        base = {
            "translation": _numbers(transforms[0], "translation", 3, here),
            "rotation": _numbers(transforms[0], "rotation", 4, here),
        }
    goals = _get(request, "goal_constraints", list, f"{where} request")
    if not goals:
        raise InputError(f"{where} request: 'goal_constraints' is empty")
    meta_keys = ("planner_id", "group_name", "allowed_planning_time", "num_planning_attempts")
    return {
        "index": index,
        "start": [start_of[j] for j in ARM_JOINTS],
        "goals": [
            _joint_goal(g, f"{where} request goal_constraints[{k}]") for k, g in enumerate(goals)
        ],
        "fixed_joints": {j: v for j, v in start_of.items() if j not in ARM_JOINTS},
        "robot_base_in_world": base,
        "obstacles": [
            _obstacle(o, f"{where} scene collision_objects[{k}]") for k, o in enumerate(objects)
        ],
        "request_meta": {k: request[k] for k in meta_keys if k in request},
    }


def _load_yaml(text: bytes, where: str):
    """Parse one archive member's YAML; InputError naming the member and line on bad YAML."""
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        return yaml.load(text, Loader=loader)  # (a safe loader: plain data only)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        raise InputError(f"{where}{line}: invalid YAML: {error}") from None


def read_archive(tar_path: str | Path, sets: list[str] | None = None) -> dict[str, dict]:
    """Every set of the archive (or the named ones) as a set file's JSON object, by set name
    (the folder name without its ``_panda`` suffix). Raises InputError for a missing or bad
    archive, a member outside the layout, a scene without its request (or the reverse), or bad
    content."""
    tar_path = Path(tar_path)
    if not tar_path.is_file():
        raise InputError(f"MotionBenchMaker archive not found: {tar_path}")
    found: dict[str, dict[int, dict[str, object]]] = {}
    seen: set[str] = set()  # every set in the archive, wanted or not
    try:
        with tarfile.open(tar_path, "r:*") as tar:
            for member in tar:
                if not member.isfile():
                    continue
                match = _MEMBER.match(member.name)
                if match is None:
                    raise InputError(
                        f"{tar_path}: member {member.name!r} is not "
                        "problems/<set>_panda/{scene,request}NNNN.yaml"
                    )
                folder = match["set"]
                if not folder.endswith("_panda"):
                    raise InputError(
                        f"{tar_path}: member {member.name!r}: only Panda sets (<set>_panda)"
                    )
                name = folder.removesuffix("_panda")
                seen.add(name)
                if sets and name not in sets:
                    continue
                stream = tar.extractfile(member)
                data = _load_yaml(stream.read(), f"{tar_path}:{member.name}")
                slot = found.setdefault(name, {}).setdefault(int(match["index"]), {})
                slot[match["kind"]] = (data, member.name)
    except (tarfile.TarError, EOFError, OSError) as error:
        raise InputError(f"{tar_path}: not a readable tar archive: {error}") from None
    missing = sorted(set(sets or ()) - set(found))
    if missing:
        raise InputError(
            f"{tar_path}: no set(s) {', '.join(missing)}; sets: {', '.join(sorted(seen)) or '-'}"
        )
    out = {}
    for name in sorted(found):
        problems = []
        for index in sorted(found[name]):
            slot = found[name][index]
            for kind in ("scene", "request"):
                if kind not in slot:
                    other = next(iter(slot.values()))[1]
                    raise InputError(f"{tar_path}: {other} has no {kind}{index:04d}.yaml beside it")
            scene, scene_member = slot["scene"]
            request, request_member = slot["request"]
            problems.append(
                problem_from_yaml(
                    scene, request, index, f"{tar_path}:{scene_member} / {request_member}"
                )
            )
        out[name] = {
            "format": _HEADER["format"],
            "robot": "panda",
            "set": name,
            "joint_names": list(ARM_JOINTS),
            **{k: v for k, v in _HEADER.items() if k != "format"},
            "problems": problems,
        }
    return out


def convert_archive(
    tar_path: str | Path, out_dir: str | Path, sets: list[str] | None = None
) -> dict[str, int]:
    """Convert the archive's sets (or the named ones) into ``out_dir/<set>.json``; returns the
    number of problems written per set. Each file is read back with
    :func:`tamp.bench.mbm_data.load_mbm_file` before it replaces anything."""
    data = read_archive(tar_path, sets)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"--out {out_dir} exists and is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    counts = {}
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=".mbm-convert-") as scratch:
        for name, content in data.items():
            trial = Path(scratch) / f"{name}.json"
            trial.write_text(json.dumps(content), encoding="utf-8")
            counts[name] = len(load_mbm_file(trial))  # what tamp bench mbm will read
        for name, content in data.items():
            write_text_beside(out_dir / f"{name}.json", json.dumps(content))
            log.debug("%s: %d problems -> %s", name, counts[name], out_dir / f"{name}.json")
    return counts


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="tamp bench mbm-convert", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "tar", type=Path, help="the problems archive (e.g. VAMP's problems.tar.bz2)"
    )
    parser.add_argument("--out", type=Path, required=True, help="folder for the <set>.json files")
    parser.add_argument("--sets", help="comma-separated set names (default: every set)")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    args = parser.parse_args(argv)
    sets = [s.strip() for s in args.sets.split(",") if s.strip()] if args.sets else None
    counts = convert_archive(args.tar, args.out, sets)
    for name, count in counts.items():
        print(f"{name}: {count} problems -> {args.out / (name + '.json')}")
    if args.json:
        print(json.dumps({"out": str(args.out), "sets": counts}))
    return 0
