"""tamp batch: many specs into one folder, restartable, nothing written half; on a local Ray of
2 CPUs a worker that dies is retried and gives the same solutions."""

from __future__ import annotations

import json

import pytest

from tasks.batch import CRASH_ONCE_ENV, main, make_jobs, run_batch


def _specs(tmp_path, helpers, grasp_db, count: int = 2):
    out = []
    for i in range(count):
        folder = tmp_path / f"specs{i}"
        folder.mkdir()
        out.append(helpers.spec_copy(folder, "pick_place", grasp_db=grasp_db))
    return out


def test_a_batch_plans_what_is_missing_and_reports_errors(tmp_path, helpers, grasp_db, capsys):
    """Two copies of pick_place (names made unique) and a spec with a typo, in this process:
    the good ones are solved and their files written, the bad one is an error naming the
    file, line and key; run again, nothing is planned; with one file removed, only it is."""
    good = _specs(tmp_path, helpers, grasp_db)
    bad = tmp_path / "bad.yaml"
    bad.write_text(good[0].read_text().replace("movable: true", "movabel: true", 1))
    out = tmp_path / "results"

    code = main([*map(str, good), str(bad), "--out", str(out), "--local", "--solutions", "1"])

    assert 1 == code  # not everything solved
    summary = json.loads((out / "summary.json").read_text())["jobs"]
    assert ["pick_place", "pick_place-2", "bad"] == [e["name"] for e in summary]
    assert ["solved", "solved", "error"] == [e["status"] for e in summary]
    assert "bad.yaml:" in summary[2]["message"] and "movabel" in summary[2]["message"]
    assert summary[0]["best_cost_s"] == summary[1]["best_cost_s"]  # same spec, same seed
    assert json.loads((out / "pick_place.json").read_text())["format"].startswith("tamp-solution")
    assert "| pick_place | solved | 1 |" in (out / "summary.md").read_text()
    assert not list(out.glob(".*part"))  # nothing written half

    jobs = make_jobs([*good, bad], solutions=1)
    planned = []
    import tasks.batch as batch

    original = batch.plan_job
    try:
        batch.plan_job = lambda job: planned.append(job.name) or original(job)
        run_batch(jobs, out, local=True)
        assert [] == planned
        (out / "pick_place-2.json").unlink()
        run_batch(jobs, out, local=True)
        assert ["pick_place-2"] == planned
    finally:
        batch.plan_job = original
    assert (out / "pick_place-2.json").is_file()


def test_a_dead_worker_is_retried_on_a_local_ray(tmp_path, helpers, grasp_db, monkeypatch):
    """A local Ray of 2 CPUs; the first job's worker kills itself once: Ray retries it, both
    specs are solved with the same best cost."""
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'tamp[ray]'")
    marker = tmp_path / "crashed"
    monkeypatch.setenv(CRASH_ONCE_ENV, str(marker))
    jobs = make_jobs(_specs(tmp_path, helpers, grasp_db), solutions=1)
    try:
        entries = run_batch(jobs, tmp_path / "results", workers=2, retries=2)
    finally:
        ray.shutdown()

    assert marker.exists()  # a worker did die
    assert ["solved", "solved"] == [e["status"] for e in entries]
    assert entries[0]["best_cost_s"] == entries[1]["best_cost_s"]
    assert len({e["worker"] for e in entries}) >= 1
