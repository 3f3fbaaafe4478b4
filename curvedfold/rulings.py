"""Rulings: angles (Eqs. (2.8), (2.9)), 3D directions (Eqs. (2.10), (2.11)), 2D directions
(DESIGN.md), lengths, crossings.

With the top-side Frenet frame of DESIGN.md and beta in (0, pi) measured from T:

.. math::

    \\cot\\beta_L = \\frac{\\tau - \\alpha'}{k \\sin\\alpha}, \\qquad
    \\cot\\beta_R = \\frac{\\tau + \\alpha'}{k \\sin\\alpha}

    r^{2D}_L = \\cos\\beta_L T_{2D} - \\sin\\beta_L N_{2D}, \\qquad
    r^{2D}_R = \\cos\\beta_R T_{2D} + \\sin\\beta_R N_{2D}

    r_L = \\cos\\beta_L T - \\sin\\beta_L \\cos\\alpha N + \\sin\\beta_L \\sin\\alpha B

    r_R = \\cos\\beta_R T + \\sin\\beta_R \\cos\\alpha N + \\sin\\beta_R \\sin\\alpha B
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .segments import segment_crossings  # the one 2D segment-intersection kernel (re-exported)

__all__ = [
    "ruling_angles",
    "angles_from_cotangent",
    "directions_2d",
    "directions_3d",
    "Ruling",
    "segment_crossings",
]


def ruling_angles(k, tau, alpha, dalpha) -> tuple[np.ndarray, np.ndarray]:
    """beta_L, beta_R in (0, pi) from Eqs. (2.8), (2.9); arrays broadcast, shape (...).

    Computed as ``atan2(|k sin a|, sign(k sin a) (tau -+ alpha'))``, which is the
    arccotangent of the quotient without dividing by k sin(alpha). A circle folded at a
    constant angle without torsion has radial rulings (a cone), and torsion slants both
    sides the same way:

    >>> bl, br = ruling_angles(0.01, 0.0, 0.5, 0.0)
    >>> float(np.degrees(bl)), float(np.degrees(br))
    (90.0, 90.0)
    >>> bl, br = ruling_angles(0.01, 0.01 * np.sin(0.5), 0.5, 0.0)
    >>> round(float(np.degrees(bl)), 9), round(float(np.degrees(br)), 9)
    (45.0, 45.0)
    """
    return angles_from_cotangent(k * np.sin(alpha), tau, dalpha)


def angles_from_cotangent(y, tau, dalpha) -> tuple[np.ndarray, np.ndarray]:
    """beta_L, beta_R in (0, pi) with ``cot beta = (tau -+ alpha') / y``.

    ``y`` is ``k sin(alpha)`` for (2.8, 2.9), or ``k2d alpha`` for their limit at a
    flat sheet. 0 / 0 (a straight, untwisted stretch with constant alpha, as
    rectification makes it) gives the limit, a ruling perpendicular to the crease.
    """
    sgn = np.where(y < 0, -1.0, 1.0)
    left, right = sgn * (tau - dalpha), sgn * (tau + dalpha)
    return (np.where((y == 0) & (left == 0), np.pi / 2, np.arctan2(np.abs(y), left)),
            np.where((y == 0) & (right == 0), np.pi / 2, np.arctan2(np.abs(y), right)))


def directions_2d(beta, T2d, N2d, side: str) -> np.ndarray:
    """Unit 2D ruling directions (..., N, 2) of ``side`` ("left" or "right")."""
    sign = -1.0 if side == "left" else 1.0
    return np.cos(beta)[..., None] * T2d + sign * np.sin(beta)[..., None] * N2d


def directions_3d(beta, alpha, T, N, B, side: str) -> np.ndarray:
    """Unit 3D ruling directions (..., N, 3) of ``side`` in the mountain frame, Eqs. (2.10), (2.11)."""
    sign = -1.0 if side == "left" else 1.0
    sb = np.sin(beta)[..., None]
    return (np.cos(beta)[..., None] * T + sign * sb * np.cos(alpha)[..., None] * N
            + sb * np.sin(alpha)[..., None] * B)


@dataclass(frozen=True, eq=False)
class Ruling:
    """The rulings of one side of one crease, one per crease vertex.

    ``length`` is zero at crease vertices outside the paper (``inside`` False);
    ``end_2d`` and ``end_3d`` are ``origin + length * direction``.
    """

    side: str
    beta: np.ndarray          # (..., N) rad
    origin_2d: np.ndarray     # (..., N, 2)
    origin_3d: np.ndarray     # (..., N, 3)
    direction_2d: np.ndarray  # (..., N, 2)
    direction_3d: np.ndarray  # (..., N, 3)
    length: np.ndarray        # (..., N) mm
    inside: np.ndarray        # (..., N) bool
    end_param: np.ndarray     # (..., N) outline parameter of the end (0 where not inside)

    @cached_property
    def end_2d(self) -> np.ndarray:
        return self.origin_2d + self.length[..., None] * self.direction_2d

    @cached_property
    def end_3d(self) -> np.ndarray:
        return self.origin_3d + self.length[..., None] * self.direction_3d

    @cached_property
    def crossings(self) -> np.ndarray:
        """Index pairs ``(i, j)``, i < j, of rulings of this side that cross in 2D, (M, 2).

        Every pair is tested, not only neighbours; rulings that only touch at
        their ends on the outline do not count. Single (unbatched) rulings only.
        """
        idx = np.flatnonzero(self.inside)
        pairs = segment_crossings(self.origin_2d[idx], self.end_2d[idx])
        return idx[pairs]
