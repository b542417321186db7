"""The solution file's format module imports only the kernel, and the old names still work."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
OURS = ("stages", "tasks", "grasping", "symbolic", "web_viewer")


def _loaded_by(statement: str) -> set[str]:
    """The packages of ours (top-level names) that ``statement`` loads in a fresh interpreter."""
    code = (
        f"import sys\n{statement}\n"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({OURS!r})))"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    return set(json.loads(out.stdout.strip().splitlines()[-1].replace("'", '"')))


def test_reading_a_solution_file_loads_no_stage_framework():
    """``tamp.solution_file`` (types, reader, validation, add_physics) imports only ``tamp``."""
    expected: set[str] = set()

    assert expected == _loaded_by("import tamp.solution_file")


def test_the_viewer_loads_only_the_format():
    """The viewer's application (and ``tamp view``'s command) load the format, not the stage
    framework; only the live view of a planning task needs the framework's writer."""
    expected = {"web_viewer"}

    assert expected == _loaded_by("import web_viewer.app, web_viewer.cli")


def test_stages_record_reexports_the_format():
    """Existing callers of ``stages.record``, ``stages.trajectory``, ``stages.controller``
    and ``stages.physics_record`` get the format's own classes and functions."""
    import stages
    import stages.controller
    import stages.physics_record
    import stages.record
    import stages.trajectory
    import tamp.solution_file as fmt

    for name in fmt.__all__:
        if hasattr(stages.record, name):
            assert getattr(stages.record, name) is getattr(fmt, name), name
    assert stages.record.read_solution_file is fmt.read_solution_file
    assert stages.record.add_physics is fmt.add_physics
    assert stages.trajectory.Marker is fmt.Marker
    assert stages.trajectory.SceneChange is fmt.SceneChange
    assert stages.Controller is fmt.Controller
    assert stages.controller.Controller is fmt.Controller
    assert stages.physics_record.PhysicsRecord is fmt.PhysicsRecord


def test_a_bad_document_names_the_json_path():
    """The reader's errors name the source, the JSON path and what was expected."""
    from tamp.errors import InputError
    from tamp.solution_file import parse_solution_document

    with pytest.raises(InputError) as error:
        parse_solution_document({"format": "tamp-solution/1", "task": 3}, "mem.json")

    assert "mem.json" in str(error.value)
    assert "$.task" in str(error.value)
