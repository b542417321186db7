"""Random generators from what callers pass: one rule for every seeded function."""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.random.bit_generator import ISeedSequence

from tamp.errors import InputError

__all__ = ["as_generator", "seeded_generator"]


def as_generator(rng: np.random.Generator | int | None, what: str = "rng") -> np.random.Generator:
    """``rng`` itself when it is a numpy Generator; a new one seeded with it when it is a seed
    (an integer >= 0) or None (fresh entropy); InputError naming ``what`` otherwise."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is not None and (
        isinstance(rng, bool) or not isinstance(rng, int | np.integer) or rng < 0
    ):
        raise InputError(f"{what} must be a numpy Generator or a seed >= 0, got {rng!r}")
    return np.random.default_rng() if rng is None else seeded_generator(int(rng))


# NumPy's SeedSequence constants (numpy/random/bit_generator.pyx), as unsigned 64-bit values
# that each step masks to 32 bits
_M32 = np.uint64(0xFFFFFFFF)
_INIT_A = np.uint64(0x43B0D7E5)
_MULT_A = np.uint64(0x931E8875)
_INIT_B = np.uint64(0x8B51F9DD)
_MULT_B = np.uint64(0x58F38DED)
_MIX_L = np.uint64(0xCA01F9DD)
_MIX_R = np.uint64(0x4973F715)
_SHIFT = np.uint64(16)


@nb.njit(cache=True, nogil=True)
def _seed_state(seed, out):
    """``SeedSequence(seed).generate_state(4, np.uint64)`` into ``out`` (4,) uint64, for a
    ``seed`` (uint64) below 2**64: the entropy pool of its two 32-bit words (one when it fits
    in 32 bits), then the state drawn from the pool, as NumPy computes them."""
    words = np.empty(2, dtype=np.uint64)
    words[0] = seed & _M32
    words[1] = seed >> np.uint64(32)
    n_words = 2 if words[1] != 0 else 1
    pool = np.empty(4, dtype=np.uint64)
    h = _INIT_A
    for i in range(4):  # hashmix of each word (0 past the entropy)
        v = words[i] if i < n_words else np.uint64(0)
        v = (v ^ h) & _M32
        h = (h * _MULT_A) & _M32
        v = (v * h) & _M32
        pool[i] = v ^ (v >> _SHIFT)
    for s in range(4):
        for d in range(4):
            if s != d:
                v = (pool[s] ^ h) & _M32  # hashmix(pool[s])
                h = (h * _MULT_A) & _M32
                v = (v * h) & _M32
                v = v ^ (v >> _SHIFT)
                r = (_MIX_L * pool[d] - _MIX_R * v) & _M32  # mix(pool[d], v)
                pool[d] = r ^ (r >> _SHIFT)
    h = _INIT_B
    for k in range(8):  # eight 32-bit words, little-endian pairs of the four uint64
        v = (pool[k % 4] ^ h) & _M32
        h = (h * _MULT_B) & _M32
        v = (v * h) & _M32
        v = v ^ (v >> _SHIFT)
        if k % 2 == 0:
            out[k // 2] = v
        else:
            out[k // 2] |= v << np.uint64(32)


class _DrawnState(ISeedSequence):
    """A seed sequence whose state is already drawn (what PCG64 asks of it)."""

    __slots__ = ("state",)

    def __init__(self, state: np.ndarray) -> None:
        self.state = state

    def generate_state(self, n_words: int, dtype: type = np.uint32) -> np.ndarray:
        if n_words != 4 or np.dtype(dtype) != np.uint64:
            raise ValueError("a drawn state gives PCG64's four 64-bit words only")
        return self.state


def seeded_generator(seed: int) -> np.random.Generator:
    """``np.random.default_rng(seed)`` for an integer ``seed`` >= 0 (the same generator, the
    same stream), made in 7 us instead of 30 for a seed below 2**64: the seed sequence's state
    comes from one compiled call instead of NumPy's Python-level hashing (a plan makes one)."""
    if not 0 <= seed < 2**64:
        return np.random.default_rng(seed)
    state = np.empty(4, dtype=np.uint64)
    _seed_state(np.uint64(seed), state)
    return np.random.Generator(np.random.PCG64(_DrawnState(state)))
