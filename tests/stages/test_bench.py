"""The stage benchmark's trees: the search they make is pinned (a change of the framework's
bookkeeping must not change which solutions it makes), and ``tamp bench stages`` reports."""

from __future__ import annotations

import json

from stages.bench import build_alternatives_chain, build_solutions_chain, main


def test_alternatives_chain_search_is_pinned() -> None:
    """10 Alternatives of 10 mocks, 1000 solutions: the same steps, the same solutions made
    (partial ones included), and the same cheapest and dearest task solutions as always."""
    task = build_alternatives_chain()

    result = task.plan(1000)

    assert (100, 1000, 17220) == (result.steps, len(result.solutions), len(task.all_solutions))
    assert (0.0, 1.5, 855.0) == (result.costs[0], result.costs[-1], sum(result.costs))
    assert [183, 186, 373, 563] == [s.id for s in result.solutions[:4]]


def test_solutions_chain_search_is_pinned() -> None:
    """One mock per stage making 10 solutions per state, 1000 solutions: pinned likewise."""
    task = build_solutions_chain(max_calls=1000)

    result = task.plan(1000)

    assert (100, 1000, 9110) == (result.steps, len(result.solutions), len(task.all_solutions))
    assert (0.0, 1.5, 855.0) == (result.costs[0], result.costs[-1], sum(result.costs))
    assert [92, 94, 192, 292] == [s.id for s in result.solutions[:4]]


def test_bench_json_line(capsys) -> None:  # type: ignore[no-untyped-def]
    """``--json`` ends with one JSON object holding the figures and the machine's load."""
    assert 0 == main(["--json", "--solutions", "20", "--repeat", "1"])

    figures = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert 20 == figures["solutions"]
    assert figures["overhead_us_per_solution"] > 0.0
    assert "load_1min" in figures
