"""seeded_generator: NumPy's default_rng for an integer seed, made faster, the same stream."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.seeds import seeded_generator


@pytest.mark.parametrize(
    "seed",
    [
        0,
        1,
        7,
        12345,
        2**31,
        2**32 - 1,
        2**32,
        2**32 + 1,
        2**40 + 7,
        2**63,
        2**64 - 1,
        2**64,
        10**30,
    ],
)
def test_the_same_stream_as_default_rng(seed: int) -> None:
    ours, numpys = seeded_generator(seed), np.random.default_rng(seed)
    assert ours.bit_generator.state == numpys.bit_generator.state
    assert (ours.random(64) == numpys.random(64)).all()
    assert (ours.standard_normal(16) == numpys.standard_normal(16)).all()


def test_the_same_stream_for_many_seeds() -> None:
    seeds = np.random.default_rng(3).integers(0, 2**63, size=500).tolist() + list(range(500))
    for seed in seeds:
        assert seeded_generator(seed).bit_generator.state == (
            np.random.default_rng(seed).bit_generator.state
        ), seed


def test_numpy_integers_of_a_range_of_one_draws_nothing() -> None:
    # the compiled RRT-Connect skips Generator.integers when there is one goal (every row's
    # goal is 0) and relies on it leaving the stream where it was
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    assert (a.integers(1, size=100) == 0).all()
    assert a.random() == b.random()
