"""The costs of an added crease (8.1.3): Cost_A Eq. (7.1), Cost_tau Eq. (7.2), Cost_beta Eq. (7.3) and the crossing pairs."""

from __future__ import annotations

import numpy as np

from ..developability import crossing_areas
from ..rulings import segment_crossings
from .design import Surface
from .geometry import AddedGeometry


def cost_area(geo: AddedGeometry) -> float:
    """Cost_A Eq. (7.1): total area, mm^2, of the triangles ``I Y_i Y_i+1`` between neighbouring
    outer rulings that cross at ``I`` (``Y`` their ends)."""
    return _surface_cost_a(geo.outer)


def cost_tau(geo: AddedGeometry) -> float:
    """Cost_tau Eq. (7.2): mean |tau - tau^Rj| over the added crease's rulings, 1/mm (torsion
    of the crease it lies on, at the same rulings, against the added crease's)."""
    return float(np.mean(np.abs(geo.tau_inner - geo.tau)))


def cost_beta(geo: AddedGeometry) -> float:
    """Cost_beta Eq. (7.3): mean |beta_L - beta_R| of the added crease, radians."""
    return float(np.mean(np.abs(geo.beta_in - geo.beta_out)))


def cost_pairs(geo: AddedGeometry) -> float:
    """Number of crossing pairs among all the outer rulings (not only neighbours; beyond
    the thesis: Cost_A is zero for rulings that cross far from their neighbours)."""
    return float(len(crossing_pairs(geo.outer)))


def crossing_pairs(surface: Surface) -> np.ndarray:
    """Pairs (i, j) of rulings of a surface that cross in 2D (every pair tested), (M, 2)."""
    pairs = segment_crossings(surface.origin_2d, surface.end_2d)
    if len(pairs):  # rulings of one knot vertex share their origin: not a crossing
        pairs = pairs[surface.vertex[pairs[:, 0]] != surface.vertex[pairs[:, 1]]]
    return pairs


#: cost names of specs and of :func:`optimize`: Cost_A Eq. (7.1), Cost_tau Eq. (7.2), Cost_beta
#: Eq. (7.3), and the number of crossing pairs
COSTS = {"crossing": cost_area, "torsion": cost_tau, "beta": cost_beta, "pairs": cost_pairs}


def _surface_cost_a(o: Surface) -> float:
    """Cost_A, Eq. (7.1), of a surface's rulings: neighbours that cross (not two of one fan)."""
    fan = o.vertex[:-1] == o.vertex[1:]
    return float(crossing_areas(o.origin_2d[:-1], o.end_2d[:-1], o.origin_2d[1:], o.end_2d[1:], ~fan).sum())
