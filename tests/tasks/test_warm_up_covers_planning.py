"""After :func:`tamp.warmup.warm_up`, planning compiles nothing: every compiled kernel's
signature the stages use was compiled (or loaded from numba's cache) before the clock. A fresh
process is needed to see it: in this one, other tests have compiled everything already."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import gc, json, sys
    from numba.core.registry import CPUDispatcher
    from tamp.warmup import warm_up
    from tasks.pipeline import run_pipeline
    from tasks.spec import load_task_spec

    def signatures():
        return {
            f"{o.py_func.__module__}.{o.py_func.__qualname__}": len(o.signatures)
            for o in gc.get_objects()
            if isinstance(o, CPUDispatcher)
        }

    spec = load_task_spec(sys.argv[1])
    warm_up(spec.robot)
    before = signatures()
    run = run_pipeline(spec, solutions=2, timeout=300.0, seed=0)
    after = signatures()
    new = {k: [before.get(k, 0), n] for k, n in after.items() if n != before.get(k, 0)}
    print(json.dumps({"solved": bool(run), "new": new}))
    """
)


def test_planning_after_the_warm_up_compiles_no_kernel(tmp_path, helpers, grasp_db, planned):
    """pick_pour_place (its grasps already in the database) planned in a fresh process after
    the warm-up: no compiled function gains a signature (the states' read-only joint vectors
    were compiled inside the first plan's clock before)."""
    spec = helpers.spec_copy(tmp_path, "pick_pour_place", grasp_db=grasp_db)
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(spec)],
        capture_output=True,
        text=True,
        timeout=900,  # a safety stop: the kernels are cached, a run takes seconds
        check=True,
    )
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["solved"]
    assert {} == report["new"]
