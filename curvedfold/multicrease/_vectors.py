"""Small vector helpers shared by the modules of :mod:`curvedfold.multicrease`."""

from __future__ import annotations

import numpy as np

from ..segments import cross2 as _cross2  # the library's one 2D cross product

__all__ = ["_cross2", "_unit"]


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)
