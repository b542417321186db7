"""The typed planner registry: one entry per planner, the capability sets derived from it."""

from __future__ import annotations

import inspect

import pytest

from tamp.errors import InputError
from tamp.motion import planning
from tamp.motion.ompl_adapter import OMPL_PLANNERS


def test_the_planner_names_and_their_order_are_the_registry_s() -> None:
    """PLANNERS lists the registry in order: the compiled RRT-Connect, OMPL's twelve, EST and
    BiEST (the order the benchmarks and the conformance test walk)."""
    expected = ("rrt_connect", *OMPL_PLANNERS, "est", "biest")

    assert expected == planning.PLANNERS == tuple(planning.REGISTRY)
    assert len(planning.PLANNERS) == 15


def test_the_capability_sets_follow_the_declarations() -> None:
    """OPTIMIZING and NONDETERMINISTIC are what the entries declare (OMPL's from
    OMPL_PLANNERS); only the compiled RRT-Connect tries the straight lines itself."""
    assert planning.OPTIMIZING == {
        "prm_star",
        "rrt_star",
        "informed_rrt_star",
        "bit_star",
        "aorrtc",
    }
    assert planning.NONDETERMINISTIC == {"prm", "prm_star"}
    assert [n for n, s in planning.REGISTRY.items() if s.tries_line] == ["rrt_connect"]


@pytest.mark.parametrize("name", planning.PLANNERS)
def test_every_backend_takes_the_protocol_s_arguments(name: str) -> None:
    """Each backend's signature has the Backend protocol's parameters (and ``direct`` when it
    tries the lines itself), and its options are a frozenset of names."""
    spec = planning.planner_spec(name)
    parameters = inspect.signature(spec.solve).parameters
    wanted = set(inspect.signature(planning.Backend.__call__).parameters) - {"self"}

    assert wanted <= set(parameters)
    assert ("direct" in parameters) == spec.tries_line
    assert isinstance(spec.options, frozenset)
    assert spec.options == planning.planner_options(name)


def test_an_unknown_planner_is_refused_with_the_list() -> None:
    """A name outside the registry is an InputError that lists the planners."""
    with pytest.raises(InputError, match="unknown planner 'rrt_conect'; planners: rrt_connect"):
        planning.planner_spec("rrt_conect")
