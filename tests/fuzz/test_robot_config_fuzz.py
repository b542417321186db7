"""Fuzzing the robot-config reader: a mutated copy of the Panda's config loads, or raises an
InputError that starts with the file (``panda.yaml:LINE (key.path): ...``); never another
exception, never a hang."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tamp.core.robot_config import load_robot_config
from tamp.core.yaml_io import load_yaml
from tamp.errors import InputError

ROBOTS = Path(__file__).resolve().parents[2] / "tamp" / "robots"
CONFIG = ROBOTS / "panda.yaml"
TEXT = CONFIG.read_text(encoding="utf-8")
DOCUMENT = json.loads(json.dumps(load_yaml(CONFIG)))
SCALE = max(1, int(os.environ.get("TAMP_FUZZ_SCALE", "1")))
FUZZ = settings(
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@pytest.fixture(scope="session")
def config_path(tmp_path_factory) -> Path:
    """Where each example writes its config: beside a copy of the files it names by a
    relative path (the URDF is named ``pybullet_data:...``, valid anywhere)."""
    folder = tmp_path_factory.mktemp("fuzz_robot")
    shutil.copy(ROBOTS / "panda_disabled_collisions.yaml", folder)
    return folder / CONFIG.name


def _load_and_check(path: Path, text: str, fuzz) -> None:
    """The law: it loads, or the InputError starts with the file (its name, or its path for
    a whole-file error), an optional ``:line[:column]`` and ``(key.path)``, then ``": "``."""
    path.write_text(text, encoding="utf-8")
    try:
        with fuzz.within():
            load_robot_config(path)
    except InputError as error:
        message = str(error)
        file = "|".join(re.escape(f) for f in (str(path), path.name))
        assert re.match(rf"^(?:{file})(?::\d+(?::\d+)?)?(?: \(.*?\))?: \S", message), message
    except Exception as error:
        fuzz.skip_known(error)
        raise


@settings(FUZZ, max_examples=100 * SCALE)
@given(data=st.data())
def test_a_mutated_config_document_loads_or_names_file_line_and_key(fuzz, config_path, data):
    """Deleted keys (the urdf too), wrong types, NaN, huge and negative limits, unicode joint
    names, duplicated items, deep nesting."""
    document = fuzz.mutate_tree(data, DOCUMENT)
    text = yaml.safe_dump(document, sort_keys=False, allow_unicode=True)

    _load_and_check(config_path, text, fuzz)


@settings(FUZZ, max_examples=100 * SCALE)
@given(data=st.data())
def test_a_mutated_config_text_loads_or_names_the_file(fuzz, config_path, data):
    """Truncated text, a deleted span, spliced syntax, tags, control characters, deep
    nesting."""
    _load_and_check(config_path, fuzz.mutate_text(data, TEXT), fuzz)


def test_the_unmutated_config_loads(config_path):
    """The fuzzed config is valid before mutation, also after the YAML round trip."""
    config_path.write_text(yaml.safe_dump(DOCUMENT, sort_keys=False), encoding="utf-8")

    config = load_robot_config(config_path)

    assert "panda" == config.name


# ---- bugs found by fuzzing, fixed in tamp/core/robot_config.py: the minimal reproducers


def _panda_with(config_path: Path, old: str, new: str) -> Path:
    assert old in TEXT
    config_path.write_text(TEXT.replace(old, new), encoding="utf-8")
    return config_path


URDF = "urdf: pybullet_data:franka_panda/panda.urdf"


def test_an_unknown_users_home_is_a_located_error(config_path):
    """urdf: ~nosuchuser/panda.urdf: Path.expanduser raised RuntimeError ("Could not
    determine home directory"); so did package_dirs, disabled_collisions_file and a robot
    name such as ~nosuchuser/panda given to load_robot_config or in a task spec."""
    path = _panda_with(config_path, URDF, "urdf: ~nosuchuser/panda.urdf")

    with pytest.raises(InputError, match=r"^panda\.yaml:\d+ \(urdf\): "):
        load_robot_config(path)


def test_a_nul_in_a_path_is_a_located_error(config_path):
    """urdf: "\\0.urdf": Path.resolve raised ValueError ("embedded null byte"); so did
    package_dirs and disabled_collisions_file."""
    path = _panda_with(config_path, URDF, 'urdf: "\\0.urdf"')

    with pytest.raises(InputError, match=r"^panda\.yaml:\d+ \(urdf\): "):
        load_robot_config(path)


def test_a_too_long_file_name_is_a_located_error(config_path):
    """urdf: aaa...(300).urdf: Path.is_file raised OSError ENAMETOOLONG (it swallows only
    "not found" errors); so did package_dirs, disabled_collisions_file, a robot name of 300
    letters (builtin_robot_path) and, in a task spec, a mesh path (tamp/core/shapes.py)."""
    path = _panda_with(config_path, URDF, "urdf: " + "a" * 300 + ".urdf")

    with pytest.raises(InputError, match=r"^panda\.yaml:\d+ \(urdf\): "):
        load_robot_config(path)


def test_a_huge_axis_is_normalised_not_zeroed(config_path):
    """approach_axis: [1e300, 1e300, 0]: the norm overflowed to inf and the axis loaded as
    (0, 0, 0), a direction the config otherwise refuses."""
    path = _panda_with(
        config_path, "approach_axis: [0.0, 0.0, 1.0]", "approach_axis: [1.0e+300, 1.0e+300, 0.0]"
    )

    axis = load_robot_config(path).end_effectors["hand"].approach_axis

    assert math.hypot(*axis) == pytest.approx(1.0)
