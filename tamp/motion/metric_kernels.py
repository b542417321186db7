"""Compiled distances of the planners' metrics, for the compiled planners
(:mod:`tamp.motion.rrt_connect`, :mod:`tamp.motion.compiled_shortcut`).

The same distances as :class:`tamp.motion.metrics.Metric` measures in Python: weighted L2
(``l1=False``; unit weights for ``l2``) or weighted L1 between two group vectors, in the
group's units (rad for a revolute arm).
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["distance"]

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}


@nb.njit(**_JIT)
def distance(a, b, weights, l1):
    """The metric's distance between group vectors ``a`` and ``b`` with per-joint ``weights``:
    weighted L1 when ``l1``, else weighted L2."""
    s = 0.0
    if l1:
        for i in range(a.shape[0]):
            s += abs(a[i] - b[i]) * weights[i]
        return s
    for i in range(a.shape[0]):
        d = (a[i] - b[i]) * weights[i]
        s += d * d
    return math.sqrt(s)
