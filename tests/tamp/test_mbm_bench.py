"""``tamp bench mbm``'s planner options (``--option KEY=VALUE``)."""

from __future__ import annotations

import pytest

from tamp.bench import mbm
from tamp.bench.mbm_data import benchmarks_dir


def test_a_bad_option_is_refused_by_name(capsys) -> None:
    """An option without ``=`` or with a value that is not a number stops the bench with a
    message that quotes it, before any problem is planned."""
    for bad in ("line_share", "line_share=much", "=0.4"):
        with pytest.raises(SystemExit):
            mbm.main(["--option", bad])
        assert f"--option expects KEY=NUMBER, got {bad!r}" in capsys.readouterr().err


def test_the_options_reach_the_planner_and_the_report() -> None:
    """The options are the planner's: they are reported, and one the planner does not know is
    refused with the planner's own message."""
    if not (benchmarks_dir() / "mbm").is_dir():
        pytest.skip(f"MotionBenchMaker data not found in {benchmarks_dir() / 'mbm'}")
    figures = mbm.run(sets=["box"], limit=2, planner_options={"line_share": 0.4})
    assert figures["planner_options"] == {"line_share": 0.4}
    assert figures["all"]["solved"] == 2 and figures["all"]["path_valid"] == 2
    from tamp.errors import InputError

    with pytest.raises(InputError, match="no option"):
        mbm.run(sets=["box"], limit=1, planner_options={"nope": 1.0})
