"""The compiled motion check seeded with a state its caller has just classified (``seed_t``,
as the planners pass the end they check alone and the shortcutter its midpoint): the pairs
that state's distance bounds prove free along the whole motion are not tested again, and the
verdicts are those of the unseeded check."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from tamp.core.collision import kernels

from .test_motion_end_free import _motions, planner_scratch


@nb.njit
def _check_all(Q0, Q1, levers, resolution, continuous, F, I, GF, GI, padding, seed_t, codes,
               states, seeded):  # fmt: skip
    """motion_compiled on every motion ``Q0[m] -> Q1[m]`` with one scratch; with ``seed_t``
    >= 0 the state at that fraction is classified first, alone, as the planners do. The code,
    the states checked and the pairs the seed state proves free along the whole motion into
    ``codes``, ``states`` and ``seeded``."""
    model, exact, work, clock, scratch = planner_scratch(F, I, GF, GI)
    found, queue, ivals, ctrl, tcur, undecided, out, rates = scratch
    n_pairs = model.p_a.shape[0]
    cache_t = np.zeros(n_pairs)
    cache_tau = np.zeros(n_pairs)
    cache_ok = np.zeros(n_pairs, dtype=np.bool_)
    qa = Q0[0].copy()
    qb = Q1[0].copy()
    qs = Q0[0].copy()
    for m in range(Q0.shape[0]):
        for j in range(qa.shape[0]):
            qa[j] = Q0[m, j]
            qb[j] = Q1[m, j]
            qs[j] = Q0[m, j] + seed_t * (Q1[m, j] - Q0[m, j])
        if seed_t >= 0.0:
            clock[0] += 1
            status, _ = kernels.evaluate_state(
                qs, model, exact, True, padding, rates, False, undecided, work, clock[0], 0.0,
                qs, qs,
            )  # fmt: skip
            if status != kernels.FREE:
                codes[m] = kernels.MOTION_COLLIDING
                continue
            # what the seed proves, counted apart from the check (which goes on remembering)
            kernels.motion_rates(
                qa, qb, levers, model, rates, work.T, work.axes, work.contrib, work.body,
                work.mark,
            )  # fmt: skip
            cache_ok[:] = False
            kernels._seed_whole_motion(seed_t, rates, work.gap, cache_t, cache_tau, cache_ok)
            seeded[m] = cache_ok.sum()
        code, _, _ = kernels.motion_compiled(
            qa, qb, levers, resolution, continuous, model, exact, padding, found, queue, ivals,
            ctrl, tcur, undecided, out, rates, work, clock, False, seed_t,
        )  # fmt: skip
        codes[m] = code
        states[m] = ctrl[kernels.CTRL_CHECKED]


def _run(checker, Q0, Q1, continuous: bool, seed_t: float):
    world = checker.world
    codes = np.zeros(len(Q0), dtype=np.int64)
    states = np.zeros(len(Q0), dtype=np.int64)
    seeded = np.zeros(len(Q0), dtype=np.int64)
    _check_all(
        Q0, Q1, world.levers_for(checker.robot.lower, checker.robot.upper), 0.01, continuous,
        world.filter_floats, world.filter_ints, world.exact_floats, world.exact_ints,
        checker.motion_margin(continuous), seed_t, codes, states, seeded,
    )  # fmt: skip
    return codes, states, seeded


@pytest.mark.parametrize("continuous", [True, False])
@pytest.mark.parametrize("seed_t", [1.0, 0.5])
def test_a_seeded_motion_check_gives_the_verdicts_of_an_unseeded_one(
    panda, continuous: bool, seed_t: float
) -> None:
    """Motions between free states in a cluttered scene: the same verdict for every motion
    with the seed state (the end, or the midpoint) and without; both verdicts occur; the seed
    proves a share of the pairs free along the motion; and no more states are checked in all
    (a pair left out never shortens a state's clearance)."""
    checker, Q0, Q1 = _motions(panda, count=120)

    codes, states, _ = _run(checker, Q0, Q1, continuous, -1.0)
    codes_s, states_s, seeded = _run(checker, Q0, Q1, continuous, seed_t)

    assert codes_s.tolist() == codes.tolist()
    assert {kernels.MOTION_FREE, kernels.MOTION_COLLIDING} == set(codes.tolist())
    passed = codes == kernels.MOTION_FREE
    assert states_s[passed].sum() <= states[passed].sum()
    assert seeded.mean() > 0.1 * checker.world.n_pairs


def test_the_seed_marks_a_pair_only_when_no_state_of_the_motion_can_reach_it() -> None:
    """A pair's bound at the seed state must exceed what the motion's travel bound lets its
    distance shrink between the seed and the motion's farther end."""
    gaps = np.array([0.30, 0.30, 0.10, -0.10, 0.20])
    rates = np.array([0.50, 0.25, 0.0, 0.0, 0.40])
    cache_t = np.zeros(5)
    cache_tau = np.zeros(5)
    for seed_t, expected in ((1.0, [False, True, True, False, False]),
                             (0.5, [True, True, True, False, False]),
                             (0.25, [False, True, True, False, False])):  # fmt: skip
        cache_ok = np.zeros(5, dtype=np.bool_)
        kernels._seed_whole_motion(seed_t, rates, gaps, cache_t, cache_tau, cache_ok)
        assert cache_ok.tolist() == expected, seed_t
        assert (cache_tau[cache_ok] >= 1.0).all()


@nb.njit
def _gaps_both_ways(Q0, Q1, levers, F, I, GF, GI, padding, status, gaps):
    """Each state ``Q1[m]`` classified alone (no clearance, as a planner checks a new end) and
    then as the first state of the motion ``Q0[m] -> Q1[m]`` (with its clearance, nothing
    cached): the statuses into ``status[m]`` and the pairs' distance bounds into ``gaps[m]``."""
    model, exact, work, clock, scratch = planner_scratch(F, I, GF, GI)
    undecided, rates = scratch.undecided, scratch.rates
    for m in range(Q0.shape[0]):
        q0 = Q0[m].copy()
        q1 = Q1[m].copy()
        work.gap[:] = np.nan  # so that a bound the state does not write shows
        clock[0] += 1
        status[m, 0], _ = kernels.evaluate_state(
            q1, model, exact, True, padding, rates, False, undecided, work, clock[0], 0.0, q1, q1
        )
        gaps[m, 0] = work.gap
        kernels.motion_rates(
            q0, q1, levers, model, rates, work.T, work.axes, work.contrib, work.body, work.mark
        )
        kernels.body_accelerations(
            q0, q1, levers, model.j_parent, model.j_kind, model.b_joint, work.speed
        )
        work.cache_ok[:] = False
        clock[0] += 1
        status[m, 1], _ = kernels.evaluate_state(
            q1, model, exact, True, padding, rates, True, undecided, work, clock[0], 1.0, q0, q1
        )
        gaps[m, 1] = work.gap


def test_a_state_alone_leaves_the_distance_bounds_a_motion_state_leaves(panda) -> None:
    """A state classified without its clearance (where the bookkeeping of the clearance is
    skipped) gives the status of the state classified with it and writes every pair's distance
    bound (m), which the seed reads: the same bounds bit for bit wherever the spheres decide
    (GJK, which stops early when no clearance is asked for, may give another bound, positive
    in both); free and colliding states both occur."""
    checker, Q0, Q1 = _motions(panda, count=120)
    rng = np.random.default_rng(11)
    Q1 = Q1.copy()
    Q1[::2] = Q0[::2] + rng.uniform(0.0, 1.0, (len(Q0[::2]), 1)) * (Q1[::2] - Q0[::2])
    world = checker.world
    status = np.zeros((len(Q0), 2), dtype=np.int64)
    gaps = np.zeros((len(Q0), 2, world.n_pairs))
    _gaps_both_ways(
        Q0, Q1, world.levers_for(checker.robot.lower, checker.robot.upper), world.filter_floats,
        world.filter_ints, world.exact_floats, world.exact_ints, checker.motion_margin(False),
        status, gaps,
    )  # fmt: skip
    assert status[:, 0].tolist() == status[:, 1].tolist()
    assert {kernels.FREE, kernels.COLLIDING} <= set(status[:, 0].tolist())
    free = status[:, 0] == kernels.FREE
    alone, with_clearance = gaps[free, 0], gaps[free, 1]
    assert not np.isnan(alone).any()
    same = alone == with_clearance
    assert same.mean() > 0.9
    assert (alone[~same] > 0.0).all() and (with_clearance[~same] > 0.0).all()
