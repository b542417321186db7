"""Shared fixtures of the task-layer tests: the shipped task specs, copied with a private
grasp database, and each planned once (fixed seed)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from tamp.core.yaml_io import load_yaml

SPECS = Path(__file__).resolve().parents[2] / "tasks" / "specs"


def _read(path: Path) -> dict:
    """A spec as plain data, read as the loader reads it (``on:`` is a key, not a boolean)."""
    return json.loads(json.dumps(load_yaml(path, yaml12_booleans=True)))


def spec_copy(folder: Path, name: str, *, grasp_db: Path, **changes) -> Path:
    """``tasks/specs/<name>.yaml`` written to ``folder`` with ``planning.grasp_database`` set
    and the top-level keys in ``changes`` replaced."""
    data = _read(SPECS / f"{name}.yaml")
    data.setdefault("planning", {})["grasp_database"] = str(grasp_db)
    data.update(changes)
    out = folder / f"{name}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


@pytest.fixture(scope="session")
def grasp_db(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("task_grasps")


@pytest.fixture(scope="session")
def planned(tmp_path_factory, grasp_db):
    """Both shipped tasks planned through the pipeline (seed 0, 2 solutions), their solution
    files written: name -> (run, solution file path)."""
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    folder = tmp_path_factory.mktemp("task_specs")
    out = {}
    for name in ("pick_place", "pick_pour_place"):
        spec = load_task_spec(spec_copy(folder, name, grasp_db=grasp_db))
        # the budget is a safety stop only: the run ends when 2 solutions are found
        run = run_pipeline(spec, solutions=2, timeout=300.0, seed=0)
        out[name] = (run, run.write(folder / f"{name}.json"))
    return out


@pytest.fixture(scope="session")
def helpers():
    class _Helpers:
        spec_copy = staticmethod(spec_copy)
        SPECS = SPECS
        read = staticmethod(_read)

    return _Helpers
