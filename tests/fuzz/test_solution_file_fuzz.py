"""Fuzzing the solution-file reader, and the writer's promises: a mutated solution file reads,
or raises an InputError naming the file and the JSON path (``$.solutions[0]...``) or the JSON
syntax error; a written file is readable by others (``0o666`` less the umask); a failed write
leaves nothing behind and keeps the file that was there."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import stages.record
from stages.record import read_solution_file
from tamp.core.yaml_io import load_yaml
from tamp.errors import InputError

SPEC = Path(__file__).resolve().parents[2] / "tasks" / "specs" / "pick_place.yaml"
SCALE = max(1, int(os.environ.get("TAMP_FUZZ_SCALE", "1")))
FUZZ = settings(
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@pytest.fixture(scope="session")
def planned(tmp_path_factory):
    """pick_place planned once (seed 0, one solution, a private grasp database) and its
    solution file: (run, path, text, document)."""
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    folder = tmp_path_factory.mktemp("fuzz_solution")
    data = json.loads(json.dumps(load_yaml(SPEC, yaml12_booleans=True)))
    data["planning"]["grasp_database"] = str(folder / "grasps")
    spec_path = folder / SPEC.name
    spec_path.write_text(yaml.safe_dump(data, sort_keys=False))
    run = run_pipeline(load_task_spec(spec_path), solutions=1, timeout=120.0, seed=0)
    path = run.write(folder / "pick_place.json")
    text = path.read_text(encoding="utf-8")
    return run, path, text, json.loads(text)


@pytest.fixture(scope="session")
def scratch(tmp_path_factory) -> Path:
    """Where each example writes its mutated file (one name, overwritten)."""
    return tmp_path_factory.mktemp("fuzz_solution_reads") / "mutated.json"


def _read_and_check(path: Path, fuzz) -> None:
    """The law: the file reads, or the InputError starts with the file and then a JSON path
    (``$`` or ``$.key[i]...``) or says the JSON is not valid; within the hang limit."""
    try:
        with fuzz.within():
            read_solution_file(path)
    except InputError as error:
        message = str(error)
        pattern = rf"^{re.escape(str(path))}: (\$[^ ]*: |not valid JSON: )\S"
        assert re.match(pattern, message), message
    except Exception as error:
        fuzz.skip_known(error)
        raise


@settings(FUZZ, max_examples=100 * SCALE)
@given(data=st.data())
def test_a_mutated_solution_document_reads_or_names_the_json_path(fuzz, planned, scratch, data):
    """Deleted keys, wrong types, NaN and infinities (as JSON numbers), numbers beyond a float,
    negative ids, unicode, duplicated items, deep nesting; mutated within one top-level
    section, so the scenes, states, stages and solutions are reached as often as the header."""
    _, _, _, document = planned
    section = data.draw(st.sampled_from(sorted(document)), label="section")
    mutated = dict(document)
    mutated[section] = fuzz.mutate_tree(data, document[section])
    if data.draw(st.booleans(), label="also the root"):
        mutated = fuzz.mutate_tree(data, mutated, max_mutations=1)
    scratch.write_text(json.dumps(mutated, allow_nan=True), encoding="utf-8")

    _read_and_check(scratch, fuzz)


@settings(FUZZ, max_examples=100 * SCALE)
@given(data=st.data())
def test_a_mutated_solution_text_reads_or_names_the_file(fuzz, planned, scratch, data):
    """Truncated text, a deleted span, spliced syntax, control characters, a 5000-digit
    number, nesting deeper than the JSON decoder's recursion."""
    _, _, text, _ = planned
    scratch.write_text(fuzz.mutate_text(data, text), encoding="utf-8")

    _read_and_check(scratch, fuzz)


def test_a_file_that_is_not_utf8_names_the_file(fuzz, planned, scratch):
    """Bytes that are not UTF-8 (a Latin-1 file) are an InputError, not a UnicodeDecodeError."""
    _, _, text, _ = planned
    scratch.write_bytes(text.replace('"pick_place"', '"pick_pläce"').encode("latin-1"))

    with pytest.raises(InputError, match=re.escape(str(scratch))):
        read_solution_file(scratch)


@pytest.mark.parametrize(
    ("umask", "mode"),
    [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)],
)
def test_the_written_file_has_the_mode_of_any_new_file(planned, tmp_path, umask, mode):
    """0o666 less the umask: 0o644 with the usual umask, readable by the viewer and by
    others (mkstemp's 0o600 was private), and still private under a private umask."""
    run, _, _, _ = planned
    previous = os.umask(umask)
    try:
        path = run.write(tmp_path / "solution.json")
    finally:
        os.umask(previous)

    assert mode == path.stat().st_mode & 0o777


def _unserialisable(*_args, **_kwargs) -> dict:
    return {"format": stages.record.FORMAT, "solutions": [], "bad": object()}


def _with_nan(*_args, **_kwargs) -> dict:
    return {"format": stages.record.FORMAT, "solutions": [], "cost": float("nan")}


@pytest.mark.parametrize("document", [_unserialisable, _with_nan], ids=["object", "nan"])
def test_a_document_that_cannot_be_written_leaves_no_file(planned, tmp_path, monkeypatch, document):
    """A document json cannot write (an object; NaN, which strict JSON has not) raises before
    anything reaches the folder: no output file, no temporary file."""
    run, _, _, _ = planned
    monkeypatch.setattr(stages.record, "solution_document", document)

    with pytest.raises((TypeError, ValueError)):
        run.write(tmp_path / "solution.json")

    assert [] == list(tmp_path.iterdir())


def test_a_write_that_fails_halfway_keeps_the_old_file(planned, tmp_path, monkeypatch):
    """A disk that fills up halfway through the write: the file that was there is kept as it
    was, and the half-written temporary file is removed."""
    run, _, _, _ = planned
    path = run.write(tmp_path / "solution.json")
    before = path.read_bytes()
    real_fdopen = os.fdopen

    class FullDisk:
        def __init__(self, handle) -> None:
            self.handle = handle

        def __enter__(self):
            return self

        def __exit__(self, *exc) -> None:
            self.handle.close()

        def write(self, text: str) -> int:
            self.handle.write(text[: len(text) // 2])
            self.handle.flush()
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fdopen", lambda *a, **k: FullDisk(real_fdopen(*a, **k)))

    with pytest.raises(OSError, match="No space left"):
        run.write(path)

    assert before == path.read_bytes()
    assert [path] == list(tmp_path.iterdir())


def test_a_read_only_folder_gets_no_file(planned, tmp_path, monkeypatch):
    """A folder the user may not write to: PermissionError, and nothing is created. (Root
    writes anyway, so as root the refusal is simulated where the file is created.)"""
    run, _, _, _ = planned
    folder = tmp_path / "read_only"
    folder.mkdir()
    folder.chmod(0o555)
    if hasattr(os, "geteuid") and os.geteuid() == 0:

        def refuse(*_args, **_kwargs):
            raise PermissionError(13, "Permission denied")

        monkeypatch.setattr(os, "open", refuse)
    try:
        with pytest.raises(PermissionError):
            run.write(folder / "solution.json")

        assert [] == list(folder.iterdir())
    finally:
        folder.chmod(0o755)


def test_the_unmutated_file_reads(planned):
    """The fuzzed file is valid before mutation (else the fuzzing would test nothing)."""
    _, path, _, document = planned

    solution = read_solution_file(path)

    assert len(document["solutions"]) == len(solution.solutions) >= 1


# ---- crashes fuzzing found, fixed: each input is now a located InputError


def _first_trajectory(document: dict) -> dict:
    return next(
        s["trajectory"] for s in document["solutions"][0]["segments"] if s["kind"] == "trajectory"
    )


def _set(document: dict, name: str) -> str:
    """Mutate ``document`` in place as the case ``name`` says; return the expected JSON path."""
    huge = 10**400  # a JSON integer beyond the largest float
    if name == "q beyond a float":
        document["initial"]["q"][0] = huge
        return r"\$\.initial\.q\[0\]: expected a finite number, got an integer of \d+ bits"
    if name == "trajectory position beyond a float":
        _first_trajectory(document)["positions"][0][0] = huge
        return r"\$\.solutions\[0\]\.segments\[\d+\]\.trajectory\.positions: expected an array"
    if name == "box size beyond a float":
        document["scenes"][0]["objects"][0]["shape"]["size"][0] = huge
        return r"\$\.scenes\[0\]: not a valid scene: OverflowError"
    if name == "mass beyond a float":
        document["scenes"][0]["objects"][0]["mass"] = huge
        return r"\$\.scenes\[0\]: not a valid scene: OverflowError"
    raise AssertionError(name)


@pytest.mark.parametrize(
    "name",
    [
        "q beyond a float",
        "trajectory position beyond a float",
        "box size beyond a float",
        "mass beyond a float",
    ],
)
def test_numbers_beyond_a_float_are_located_errors(planned, scratch, name):
    """Each once raised OverflowError (float(10**400)) from the reader, numpy or Scene."""
    _, _, _, document = planned
    mutated = json.loads(json.dumps(document))
    expected = _set(mutated, name)
    scratch.write_text(json.dumps(mutated), encoding="utf-8")

    with pytest.raises(InputError) as info:
        read_solution_file(scratch)

    assert re.match(rf"^{re.escape(str(scratch))}: {expected}", str(info.value)), info.value


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),  # RecursionError
        ('{"format": ' + "9" * 5000 + "}", "Exceeds the limit"),  # ValueError (int digits)
    ],
    ids=["deep nesting", "5000-digit number"],
)
def test_json_the_decoder_cannot_read_is_a_located_error(scratch, text, expected):
    """Each once escaped json.loads as RecursionError or ValueError."""
    scratch.write_text(text, encoding="utf-8")

    with pytest.raises(InputError) as info:
        read_solution_file(scratch)

    assert str(info.value).startswith(f"{scratch}: not valid JSON: ")
    assert expected in str(info.value)


def test_a_path_with_a_nul_is_an_input_error():
    """read_solution_file("a\\0b") once raised ValueError (embedded null byte)."""
    with pytest.raises(InputError, match="cannot read solution file"):
        read_solution_file("a\0b.json")


def test_a_huge_quaternion_is_normalised_not_zeroed():
    """A pose with wxyz [1e300, 1e300, 0, 0] (90 degrees about x, unnormalised): in
    tamp/core/transforms.py rotation_from_quat_wxyz, np.linalg.norm overflowed to inf, the
    quaternion became (0, 0, 0, 0) and the rotation the identity, silently."""
    from tamp.core.transforms import rotation_from_quat_wxyz

    with np.errstate(over="ignore"):
        R = rotation_from_quat_wxyz([1e300, 1e300, 0.0, 0.0])

    assert np.allclose([[1, 0, 0], [0, 0, -1], [0, 1, 0]], R, atol=1e-12), R
