"""Fuzzing the task-spec reader: every mutation of a shipped spec loads, or raises an InputError
that starts with the file (``name.yaml:LINE (key.path): ...``); so does ``start_q`` and
``scene`` of a spec that loads. Never another exception, never a hang."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tamp.core.yaml_io import load_yaml
from tamp.errors import InputError
from tasks.spec import load_task_spec

SPECS = Path(__file__).resolve().parents[2] / "tasks" / "specs"
SPEC_NAMES = sorted(p.name for p in SPECS.glob("*.yaml"))
SCALE = max(1, int(os.environ.get("TAMP_FUZZ_SCALE", "1")))
FUZZ = settings(
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _plain(path: Path) -> dict:
    """The spec as plain data, read as the loader reads it (``on:`` is a key)."""
    return json.loads(json.dumps(load_yaml(path, yaml12_booleans=True)))


DOCUMENTS = {name: _plain(SPECS / name) for name in SPEC_NAMES}
TEXTS = {name: (SPECS / name).read_text(encoding="utf-8") for name in SPEC_NAMES}


def _assert_located(error: InputError, path: Path) -> None:
    """The message starts with the file (its name, or the path as given for a YAML syntax
    error), then an optional ``:line[:column]`` and ``(key.path)``, then ``": "``."""
    message = str(error)
    file = "|".join(re.escape(f) for f in (str(path), path.name))
    assert re.match(rf"^(?:{file})(?::\d+(?::\d+)?)?(?: \(.*?\))?: \S", message), message


def _load_and_use(path: Path, text: str, fuzz) -> None:
    """The law: load_task_spec, then start_q and scene, each returns or raises a located
    InputError, within the hang limit."""
    try:
        with fuzz.within():
            spec = load_task_spec(path, text=text)
    except InputError as error:
        _assert_located(error, path)
        return
    except Exception as error:
        fuzz.skip_known(error)
        raise
    try:
        with fuzz.within():
            spec.start_q()
            spec.scene()
    except InputError as error:
        _assert_located(error, path)
    except Exception as error:
        fuzz.skip_known(error)
        raise


@settings(FUZZ, max_examples=100 * SCALE)
@given(name=st.sampled_from(SPEC_NAMES), data=st.data())
def test_a_mutated_spec_document_loads_or_names_file_line_and_key(fuzz, name, data):
    """Deleted keys, wrong types, NaN, huge and negative numbers, unicode, duplicated items."""
    document = fuzz.mutate_tree(data, DOCUMENTS[name])
    text = yaml.safe_dump(document, sort_keys=False, allow_unicode=True)

    _load_and_use(SPECS / name, text, fuzz)


@settings(FUZZ, max_examples=100 * SCALE)
@given(name=st.sampled_from(SPEC_NAMES), data=st.data())
def test_a_mutated_spec_text_loads_or_names_the_file(fuzz, name, data):
    """Truncated text, a deleted span, spliced syntax, tags, control characters, deep
    nesting."""
    text = fuzz.mutate_text(data, TEXTS[name])

    _load_and_use(SPECS / name, text, fuzz)


@pytest.mark.parametrize("name", SPEC_NAMES)
def test_the_unmutated_specs_load(fuzz, name):
    """The fuzzed documents are valid before mutation (else the fuzzing would test nothing),
    also after the YAML round trip the document test makes."""
    text = yaml.safe_dump(DOCUMENTS[name], sort_keys=False, allow_unicode=True)

    spec = load_task_spec(SPECS / name, text=text)

    assert spec.start_q().shape == (spec.robot.nq,)


# ---- crashes fuzzing found, fixed: each input is now a located InputError

PICK_PLACE = TEXTS["pick_place.yaml"]
STAGES = TEXTS["pick_place_stages.yaml"]


def _alias_bomb(levels: int) -> str:
    """A stage tree of ``levels`` levels, each of nine copies (one anchor, eight aliases) of
    the level below: 1.4 kB for 8 levels, 9**7 stages once expanded."""
    node = "&a0 {type: current_state, name: s}"
    for i in range(1, levels):
        aliases = f", *a{i - 1}" * 8
        node = f"&a{i} {{type: serial, name: s, children: [{node}{aliases}]}}"
    return STAGES.split("stages:")[0] + "stages: " + node + "\n"


FIXED = {
    # RecursionError in PyYAML's composer
    "deep flow lists": (PICK_PLACE + "x: " + "[" * 3000 + "]" * 3000, r":\d+:\d+: .*nested deeper"),
    "deep block mappings": (
        "".join("  " * i + "a:\n" for i in range(2000)),
        r":\d+:\d+: .*nested deeper",
    ),
    # TypeError: unhashable type: 'list' / 'LineDict'
    "list as a key": (PICK_PLACE.replace("name: pick_place", "? [a]\n: x"), r":3:3: .*not a list"),
    "mapping as a key": (
        PICK_PLACE.replace("name: pick_place", "? {a: 1}\n: x"),
        r":3:3: .*not a mapping",
    ),
    # ValueError: Exceeds the limit (4300 digits) for integer string conversion
    "5000-digit integer": (
        PICK_PLACE.replace("seed: 0", "seed: " + "9" * 5000),
        r":\d+:\d+: .*cannot read the integer",
    ),
    # OverflowError: int too large to convert to float (schema Number)
    "integer beyond a float": (
        PICK_PLACE.replace("radius: 0.035", "radius: 1" + "0" * 400),
        r":\d+ \(objects\[1\]\.shape\.radius\): expected a finite number",
    ),
    # ValueError: embedded null byte (Path.resolve)
    "NUL in the robot config path": (
        PICK_PLACE.replace("robot: panda", 'robot: {config: "\\0.yaml"}'),
        r":5 \(robot\.config\): .*NUL",
    ),
    "NUL in the robot name": (
        PICK_PLACE.replace("robot: panda", 'robot: "a/\\0"'),
        r":5 \(robot\): .*NUL",
    ),
    "NUL in a mesh path": (
        PICK_PLACE.replace(
            "{type: cylinder, radius: 0.035, length: 0.2}", '{type: mesh, path: "\\0"}'
        ),
        r":\d+ \(objects\[1\]\.shape\): .*NUL",
    ),
    # a hang: 60 s for 8 levels, nine times longer per level (the schema walks every copy)
    "alias bomb": (_alias_bomb(8), r":\d+:\d+: .*aliases"),
}


@pytest.mark.parametrize("name", list(FIXED))
def test_inputs_that_crashed_the_reader_are_located_errors(fuzz, name):
    """Each input once raised RecursionError, TypeError, ValueError, OverflowError, or hung."""
    text, expected = FIXED[name]

    with fuzz.within(5.0), pytest.raises(InputError) as info:
        spec = load_task_spec("task.yaml", text=text)
        spec.start_q()

    assert re.match(rf"^task\.yaml{expected}", str(info.value)), str(info.value)


def test_a_control_character_is_named_with_line_and_column():
    """PyYAML's reader error (no mark, a position in the text) becomes file:line:column."""
    text = PICK_PLACE.replace("name: pick_place", "name: pick\x07place")

    with pytest.raises(InputError) as info:
        load_task_spec("task.yaml", text=text)

    assert str(info.value).startswith("task.yaml:3:11: invalid YAML: the character U+0007")


def test_a_document_that_is_not_a_mapping_is_named_as_the_root():
    """The key path of the whole document is ``$`` (it was an empty ``()``)."""
    with pytest.raises(InputError) as info:
        load_task_spec("task.yaml", text="[1, 2]")

    assert str(info.value).startswith("task.yaml ($): expected a mapping, got a list")


def test_a_number_with_an_exponent_is_a_number():
    """``35e-3`` is a number, as in YAML 1.2 and JSON (YAML 1.1 read a string and the error
    said "expected a number, got a string '35e-3'")."""
    spec = load_task_spec("task.yaml", text=PICK_PLACE.replace("radius: 0.035", "radius: 35e-3"))

    assert 0.035 == spec.object("bottle").shape.radius


def test_a_too_long_mesh_path_is_a_located_error():
    """shape {type: mesh, path: aaa...(300).stl}: tamp/core/shapes.py's Path.is_file raised
    OSError ENAMETOOLONG (it swallows only "not found" errors) before any InputError."""
    text = PICK_PLACE.replace(
        "{type: cylinder, radius: 0.035, length: 0.2}", "{type: mesh, path: " + "a" * 300 + ".stl}"
    )

    with pytest.raises(InputError, match=r"^task\.yaml:\d+ \(objects\[1\]\.shape\): "):
        load_task_spec(SPECS / "task.yaml", text=text)


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "1e999", "-1e999"])
@pytest.mark.parametrize(
    ("old", "new", "key_path"),
    [
        ("radius: 0.035", "radius: {}", "objects[1].shape.radius"),
        ("xy: [0.5, -0.2]", "xy: [{}, -0.2]", "objects[1].pose.xy[0]"),
        ("mass: 0.5", "mass: {}", "objects[1].mass"),
        ("timeout: 60", "timeout: {}", "planning.timeout"),
        ("start: ready", "start: {{panda_joint1: {}}}", "start.panda_joint1"),
    ],
)
def test_nan_and_infinity_are_refused_where_they_are(value, old, new, key_path):
    """No number of a spec may be NaN or infinite (1e999 reads as infinity)."""
    text = PICK_PLACE.replace(old, new.format(value))

    with pytest.raises(InputError) as info:
        load_task_spec("task.yaml", text=text)

    assert re.match(
        rf"^task\.yaml:\d+ \({re.escape(key_path)}\): expected a finite number", str(info.value)
    ), info.value
