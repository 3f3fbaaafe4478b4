"""Broad phase: pairs of axis-aligned boxes that overlap, in chunks of bounded size.

:func:`box_pairs` is the one broad phase of the library (self-collision of folded meshes,
crossings of 2D segments; i17 and i19 reuse it). It sorts the boxes along one axis and
sweeps: box ``i`` can only overlap the boxes that start before it ends on that axis. The
axis is the one with the fewest such one-axis candidates; the candidates are made and
tested on every axis a chunk of at most about ``chunk`` pairs at a time, so memory is
O(M + chunk) whatever the number of pairs (never a pairs-times-anything array), and time
is O(M log M + candidates). :func:`box_pairs_between` is the same for the pairs of two
sets (one box of each): the pieces of a symmetric model tested against each other.

Example
-------
>>> import numpy as np
>>> lo = np.array([[0.0, 0.0], [0.5, 0.5], [3.0, 3.0]])
>>> [p.tolist() for p in box_pairs(lo, lo + 1.0)]
[[[0, 1]]]
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

__all__ = ["box_pairs", "box_pairs_between", "DEFAULT_CHUNK"]

#: candidate pairs tested at once (about 16 bytes per pair per temporary array)
DEFAULT_CHUNK = 1 << 16


def _sweep(lo: np.ndarray, hi: np.ndarray, axis: int):
    order = np.argsort(lo[:, axis], kind="stable")
    start = lo[order, axis]
    end = np.searchsorted(start, hi[order, axis], side="right")  # boxes starting before i ends
    count = np.maximum(end - np.arange(len(lo)) - 1, 0)
    return order, count


def _chunks(count: np.ndarray, chunk: int):
    """``(begin, stop)`` runs of ``count`` summing to about ``chunk`` (at least one row)."""
    total = np.cumsum(count)
    begin = 0
    while begin < len(count):
        base = int(total[begin - 1]) if begin else 0
        stop = max(int(np.searchsorted(total, base + chunk, side="right")), begin + 1)
        yield begin, stop
        begin = stop


def box_pairs(lo: np.ndarray, hi: np.ndarray, *, chunk: int = DEFAULT_CHUNK) -> Iterator[np.ndarray]:
    """Yield index pairs ``(i, j)``, i < j, of boxes ``[lo, hi]`` (M, D) overlapping on every axis.

    Each yielded array is (K, 2) int64 with K at most about ``chunk`` (a single box with
    more one-axis candidates than ``chunk`` is tested on its own); boxes that only touch
    count as overlapping. Every pair is yielded exactly once, in no particular order.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    m = len(lo)
    if m < 2:
        return
    sweeps = [_sweep(lo, hi, axis) for axis in range(lo.shape[1])]
    order, count = min(sweeps, key=lambda s: int(s[1].sum()))
    lo_s, hi_s = lo[order], hi[order]
    for begin, stop in _chunks(count, chunk):
        c = count[begin:stop]
        n = int(c.sum())
        if n:
            first = np.repeat(np.arange(begin, stop), c)
            second = first + 1 + (np.arange(n) - np.repeat(np.cumsum(c) - c, c))
            ok = np.all((lo_s[second] <= hi_s[first]) & (lo_s[first] <= hi_s[second]), axis=1)
            i, j = order[first[ok]], order[second[ok]]
            yield np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1).astype(np.int64)


def _starts_within(lo_q, hi_q, lo_t, axis, side):
    """For each query box, the target boxes (sorted by start on ``axis``) that start inside it:
    at or after its start (``side="left"``) or strictly after (``"right"``), at or before its
    end. Returns the sort order of the targets, the first sorted target and the count."""
    order = np.argsort(lo_t[:, axis], kind="stable")
    start = lo_t[order, axis]
    first = np.searchsorted(start, lo_q[:, axis], side=side)
    count = np.maximum(np.searchsorted(start, hi_q[:, axis], side="right") - first, 0)
    return order, first, count


def box_pairs_between(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray, *,
                      chunk: int = DEFAULT_CHUNK) -> Iterator[np.ndarray]:
    """Yield index pairs ``(i, j)`` of boxes ``[lo_a[i], hi_a[i]]`` (M, D) and ``[lo_b[j],
    hi_b[j]]`` (K, D) that overlap on every axis, each pair once, (P, 2) int64 chunks of at
    most about ``chunk`` pairs. Two boxes overlap on an axis when one starts inside the other:
    b at or after a's start (and at or before its end), or a strictly after b's start; both
    are found by binary search in the starts sorted along the axis with the fewest such
    candidates, then tested on every axis.

    >>> lo = np.array([[0.0, 0.0], [3.0, 3.0]])
    >>> [p.tolist() for p in box_pairs_between(lo, lo + 1.0, lo + 0.5, lo + 0.6)]
    [[[0, 0], [1, 1]]]
    """
    lo_a, hi_a, lo_b, hi_b = (np.asarray(x, dtype=float) for x in (lo_a, hi_a, lo_b, hi_b))
    if not len(lo_a) or not len(lo_b):
        return
    best = None
    for axis in range(lo_a.shape[1]):
        ways = (_starts_within(lo_a, hi_a, lo_b, axis, "left"), _starts_within(lo_b, hi_b, lo_a, axis, "right"))
        n = sum(int(w[2].sum()) for w in ways)
        if best is None or n < best[0]:
            best = (n, ways)
    (order_b, first_b, count_a), (order_a, first_a, count_b) = best[1]
    for (lo_q, hi_q, lo_t, hi_t, order, first, count, swap) in (
            (lo_a, hi_a, lo_b, hi_b, order_b, first_b, count_a, False),
            (lo_b, hi_b, lo_a, hi_a, order_a, first_a, count_b, True)):
        for begin, stop in _chunks(count, chunk):
            c = count[begin:stop]
            n = int(c.sum())
            if not n:
                continue
            q = np.repeat(np.arange(begin, stop), c)
            t = order[np.repeat(first[begin:stop], c) + (np.arange(n) - np.repeat(np.cumsum(c) - c, c))]
            ok = np.all((lo_t[t] <= hi_q[q]) & (lo_q[q] <= hi_t[t]), axis=1)
            q, t = q[ok], t[ok]
            yield np.stack([t, q] if swap else [q, t], axis=1).astype(np.int64)
