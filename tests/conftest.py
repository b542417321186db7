"""Fixtures and settings of the whole test suite."""

from __future__ import annotations

import os

# The stage workers run at normal priority in the tests: at idle priority (the default on a
# machine with fewer cores than workers plus one, stages.worker_pool.PRIORITIES) a worker gets
# no CPU time while other programs keep every core busy, and the tests that count which jobs
# ran in the workers would then depend on how busy the machine is. The idle priority has
# tests of its own (tests/stages/test_stage_workers.py), which choose it.
os.environ.setdefault("TAMP_WORKER_PRIORITY", "normal")
