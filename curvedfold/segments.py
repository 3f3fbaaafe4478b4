"""2D segments: the one intersection kernel of the library, and all crossing pairs of a set.

:func:`cross2` is the 2D cross product; :func:`intersection_params` is the one
segment-intersection kernel (elementwise, broadcasting over any leading axes): for
segments ``p0 + t d0`` and ``p1 + u d1`` the parameters ``t``, ``u`` of the common point
and the denominator ``d0 x d1`` (0 for parallel segments, where ``t`` and ``u`` are NaN or
inf). :func:`segment_crossings` finds every crossing pair of a set of segments with the
chunked broad phase (:func:`curvedfold.broadphase.box_pairs`), so memory is linear in the
segments and the pairs found, never all pairs at once.

.. math::  t = \\frac{(p_1 - p_0) \\times d_1}{d_0 \\times d_1}, \\qquad
           u = \\frac{(p_1 - p_0) \\times d_0}{d_0 \\times d_1}
"""

from __future__ import annotations

import numpy as np

from .broadphase import box_pairs

__all__ = ["cross2", "intersection_params", "segment_crossings", "crossings_between"]


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The 2D cross product ``a_x b_y - a_y b_x`` of ``(..., 2)`` arrays, (...)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def intersection_params(p0: np.ndarray, d0: np.ndarray, p1: np.ndarray, d1: np.ndarray):
    """``(t, u, den)`` with ``p0 + t d0 = p1 + u d1`` for the lines of ``(..., 2)`` arrays.

    ``den = d0 x d1``; where it is 0 (parallel) ``t`` and ``u`` are not finite, without
    a warning. Callers test ``0 < t < 1`` and ``0 < u < 1`` for a crossing of the segments.
    """
    den = cross2(d0, d1)
    w = p1 - p0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = cross2(w, d1) / den
        u = cross2(w, d0) / den
    return t, u, den


def segment_crossings(a: np.ndarray, b: np.ndarray, *, tol: float = 1e-9) -> np.ndarray:
    """Pairs ``(i, j)``, i < j, of segments ``a_i b_i`` (M, 2) that cross at interior points, (K, 2).

    The intersection must lie strictly inside both segments (by more than ``tol`` of their
    parameter), so segments sharing an end point are not counted. Rows sorted.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if len(a) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    found = []
    for pairs in box_pairs(np.minimum(a, b), np.maximum(a, b)):
        i, j = pairs[:, 0], pairs[:, 1]
        found.append(pairs[_crossing(a[i], b[i], a[j], b[j], tol)])
    if not found:
        return np.zeros((0, 2), dtype=np.int64)
    out = np.concatenate(found)
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def _crossing(a0, b0, a1, b1, tol):
    t, u, den = intersection_params(a0, b0 - a0, a1, b1 - a1)
    return (np.abs(den) > 1e-15) & (t > tol) & (t < 1 - tol) & (u > tol) & (u < 1 - tol)


def crossings_between(a0: np.ndarray, b0: np.ndarray, a1: np.ndarray, b1: np.ndarray, *,
                      tol: float = 1e-9) -> np.ndarray:
    """Pairs ``(i, j)`` of a segment ``a0_i b0_i`` of one set (M, 2) and ``a1_j b1_j`` of
    another (K, 2) that cross at interior points of both, (P, 2), rows sorted.

    Through the same chunked broad phase as :func:`segment_crossings`, on the boxes of
    both sets at once (pairs within one set are dropped before the kernel).
    """
    a0, b0, a1, b1 = (np.asarray(x, dtype=float).reshape(-1, 2) for x in (a0, b0, a1, b1))
    m = len(a0)
    if m == 0 or len(a1) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    a, b = np.concatenate([a0, a1]), np.concatenate([b0, b1])
    found = []
    for pairs in box_pairs(np.minimum(a, b), np.maximum(a, b)):
        pairs = pairs[(pairs[:, 0] < m) & (pairs[:, 1] >= m)]  # i < j: the first set's is i
        i, j = pairs[:, 0], pairs[:, 1]
        found.append(np.stack([i, j - m], axis=1)[_crossing(a[i], b[i], a[j], b[j], tol)])
    if not found:
        return np.zeros((0, 2), dtype=np.int64)
    out = np.concatenate(found)
    return out[np.lexsort((out[:, 1], out[:, 0]))]
