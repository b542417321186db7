"""Numba's on-disk cache and modules that call another module's compiled code."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

CALLER = """
import numba as nb
import callee
from tamp.core import jit_cache

@nb.njit(cache=True)
def twice():
    return 2 * callee.value()

jit_cache.refresh(__name__, (callee,))
"""

CALLEE = """
import numba as nb

@nb.njit(cache=True)
def value():
    return {value}
"""


def _run(folder: Path) -> int:
    env = {**os.environ, "PYTHONPATH": str(folder)}
    out = subprocess.run(
        [sys.executable, "-c", "import caller; print(caller.twice())"],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return int(out.stdout.strip().splitlines()[-1])


def test_a_cached_caller_sees_its_callee_change(tmp_path: Path) -> None:
    """A compiled function cached on disk runs the new code of a compiled function it calls
    from another module once that module changes (numba alone keeps the old one)."""
    (tmp_path / "caller.py").write_text(textwrap.dedent(CALLER))
    (tmp_path / "callee.py").write_text(textwrap.dedent(CALLEE.format(value=1)))
    assert 2 == _run(tmp_path)
    assert 2 == _run(tmp_path)  # from the cache
    (tmp_path / "callee.py").write_text(textwrap.dedent(CALLEE.format(value=5)))
    assert 10 == _run(tmp_path)
