"""Random generators from what callers pass: one rule for every seeded function."""

from __future__ import annotations

import numpy as np

from tamp.errors import InputError

__all__ = ["as_generator"]


def as_generator(rng: np.random.Generator | int | None, what: str = "rng") -> np.random.Generator:
    """``rng`` itself when it is a numpy Generator; a new one seeded with it when it is a seed
    (an integer >= 0) or None (fresh entropy); InputError naming ``what`` otherwise."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is not None and (
        isinstance(rng, bool) or not isinstance(rng, int | np.integer) or rng < 0
    ):
        raise InputError(f"{what} must be a numpy Generator or a seed >= 0, got {rng!r}")
    return np.random.default_rng(rng)
