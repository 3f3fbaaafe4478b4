"""Broad phase: pairs of axis-aligned boxes that overlap, in chunks of bounded size.

:func:`box_pairs` is the one broad phase of the library (self-collision of folded meshes,
crossings of 2D segments; i17 and i19 reuse it). It sorts the boxes along one axis and
sweeps: box ``i`` can only overlap the boxes that start before it ends on that axis. The
axis is the one with the fewest such one-axis candidates; the candidates are made and
tested on every axis a chunk of at most about ``chunk`` pairs at a time, so memory is
O(M + chunk) whatever the number of pairs (never a pairs-times-anything array), and time
is O(M log M + candidates).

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

__all__ = ["box_pairs", "DEFAULT_CHUNK"]

#: candidate pairs tested at once (about 16 bytes per pair per temporary array)
DEFAULT_CHUNK = 1 << 16


def _sweep(lo: np.ndarray, hi: np.ndarray, axis: int):
    order = np.argsort(lo[:, axis], kind="stable")
    start = lo[order, axis]
    end = np.searchsorted(start, hi[order, axis], side="right")  # boxes starting before i ends
    count = np.maximum(end - np.arange(len(lo)) - 1, 0)
    return order, count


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
    total = np.cumsum(count)
    begin = 0
    while begin < m:
        base = int(total[begin - 1]) if begin else 0
        stop = max(int(np.searchsorted(total, base + chunk, side="right")), begin + 1)
        c = count[begin:stop]
        n = int(c.sum())
        if n:
            first = np.repeat(np.arange(begin, stop), c)
            second = first + 1 + (np.arange(n) - np.repeat(np.cumsum(c) - c, c))
            ok = np.all((lo_s[second] <= hi_s[first]) & (lo_s[first] <= hi_s[second]), axis=1)
            i, j = order[first[ok]], order[second[ok]]
            yield np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1).astype(np.int64)
        begin = stop
