"""The compiled motion check told that its end is free (``end_free``, as the planners call it
after checking a new end alone): the same verdicts as a check that evaluates the end itself,
with fewer states."""

from __future__ import annotations

import numba as nb
import numpy as np

from tamp.core.collision import CollisionChecker, kernels

from .conftest import cluttered_scene


@nb.njit
def planner_scratch(F, I, GF, GI):
    """What a compiled planner holds across its motion checks: the unpacked model and exact
    shapes, the state scratch, the state clock and a motion scratch of 8192 grid states."""
    model = kernels.unpack_model(F, I)
    exact = kernels.unpack_exact(GF, GI)
    work = kernels.make_scratch(model)
    clock = np.zeros(1, dtype=np.int64)
    return model, exact, work, clock, kernels.motion_work(model, 8192, 8192)


@nb.njit
def _check_all(Q0, Q1, levers, resolution, continuous, F, I, GF, GI, padding, end_free, codes,
               states):  # fmt: skip
    """motion_compiled on every motion ``Q0[m] -> Q1[m]`` with one scratch, as a planner holds
    it; the code and the states checked of each into ``codes`` and ``states``."""
    model, exact, work, clock, scratch = planner_scratch(F, I, GF, GI)
    found, queue, ivals, ctrl, tcur, undecided, out, rates = scratch
    qa = Q0[0].copy()
    qb = Q1[0].copy()
    for m in range(Q0.shape[0]):
        for j in range(qa.shape[0]):
            qa[j] = Q0[m, j]
            qb[j] = Q1[m, j]
        code, _, _ = kernels.motion_compiled(
            qa, qb, levers, resolution, continuous, model, exact, padding, found, queue, ivals,
            ctrl, tcur, undecided, out, rates, work, clock, end_free, -1.0,
        )  # fmt: skip
        codes[m] = code
        states[m] = ctrl[kernels.CTRL_CHECKED]


def _motions(panda, count: int = 300) -> tuple[CollisionChecker, np.ndarray, np.ndarray]:
    """A checker in a cluttered scene and ``count`` motions of the arm between free states
    (seeded), each at most 1 rad long per joint."""
    checker = CollisionChecker(panda, cluttered_scene(seed=3, count=12))
    rng = np.random.default_rng(7)
    lower, upper = panda.lower, panda.upper
    Q0, Q1 = [], []
    while len(Q0) < count:
        q0 = lower + (upper - lower) * rng.random(len(lower))
        q1 = np.clip(q0 + rng.uniform(-1.0, 1.0, len(lower)), lower, upper)
        if checker.is_valid(q0) and checker.is_valid(q1):
            Q0.append(q0)
            Q1.append(q1)
    return checker, np.array(Q0), np.array(Q1)


def _run(checker, Q0, Q1, continuous: bool, end_free: bool) -> tuple[np.ndarray, np.ndarray]:
    world = checker.world
    codes = np.zeros(len(Q0), dtype=np.int64)
    states = np.zeros(len(Q0), dtype=np.int64)
    _check_all(
        Q0, Q1, world.levers_for(checker.robot.lower, checker.robot.upper), 0.01, continuous,
        world.filter_floats, world.filter_ints, world.exact_floats, world.exact_ints,
        checker.motion_margin(continuous), end_free, codes, states,
    )  # fmt: skip
    return codes, states


def test_a_discrete_check_told_its_end_is_free_gives_the_same_verdicts_with_fewer_states(
    panda,
) -> None:
    """300 motions between free states, checked at a 1 cm grid: every verdict the same with
    and without ``end_free``, both verdicts occur, and ``end_free`` checks fewer states in
    all."""
    checker, Q0, Q1 = _motions(panda)

    codes, states = _run(checker, Q0, Q1, continuous=False, end_free=False)
    codes_free, states_free = _run(checker, Q0, Q1, continuous=False, end_free=True)

    assert codes.tolist() == codes_free.tolist()
    assert {kernels.MOTION_FREE, kernels.MOTION_COLLIDING} == set(codes.tolist())
    assert states_free.sum() < states.sum()


def test_a_continuous_check_ignores_end_free(panda) -> None:
    """A continuous check needs the end's clearance: ``end_free`` changes neither its verdicts
    nor the states it checks."""
    checker, Q0, Q1 = _motions(panda, count=60)

    codes, states = _run(checker, Q0, Q1, continuous=True, end_free=False)
    codes_free, states_free = _run(checker, Q0, Q1, continuous=True, end_free=True)

    assert codes.tolist() == codes_free.tolist()
    assert states.tolist() == states_free.tolist()
