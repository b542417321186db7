"""``tamp demo --out``: an output file that cannot be written is refused before planning.

(This tests ``tasks/demo.py``; it sits here only because ``tests/tasks/`` was being edited by
someone else when it was written. Move it to ``tests/tasks/test_demo.py``.)
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tamp.errors import InputError
from tasks.cli import main
from tasks.demo import check_writable


def test_an_out_folder_that_cannot_be_made_is_one_error_line_exit_2(capsys) -> None:
    """``tamp demo --out /proc/nope/x.json`` exits 2 with one line naming the path and the
    reason, before any planning (it used to plan for seconds and end in a traceback)."""
    code = main(["demo", "--out", "/proc/nope/x.json", "--no-serve"])

    captured = capsys.readouterr()
    assert 2 == code
    assert "" == captured.out  # "planning ..." would come first had it started
    assert [
        "tamp demo: error: --out /proc/nope/x.json: cannot create the folder /proc/nope: "
        "No such file or directory"
    ] == captured.err.splitlines()


def test_an_out_path_that_is_a_folder_is_refused(tmp_path: Path) -> None:
    """An existing folder given as the output file is refused by name."""
    with pytest.raises(InputError, match="is a folder, not a file"):
        check_writable(tmp_path)


def test_a_writable_out_path_is_left_as_it_was(tmp_path: Path) -> None:
    """The check makes the missing folders and leaves no file behind, nor changes one."""
    new = tmp_path / "a" / "b" / "solution.json"
    old = tmp_path / "old.json"
    old.write_text("{}")

    check_writable(new)
    check_writable(old)

    assert (True, False, "{}") == (new.parent.is_dir(), new.exists(), old.read_text())
