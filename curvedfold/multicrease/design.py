"""What a multi-crease design is made of: added creases, trims, and the rulings of one side of a crease (:class:`Surface`)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from ..errors import GeometryError
from .bspline import N_CONTROL, fit_bspline


@dataclass(frozen=True, eq=False)
class AddedCrease:
    """An added crease as designed: the surface it lies on and its B-spline.

    ``on`` is the index of the crease whose surface it lies on (0 the primary),
    ``side`` "left" or "right" of that crease. ``assignment`` (optional) is
    checked against the fold the geometry gives. ``optimize`` (optional):
    ``{"cost": "crossing", "then": "torsion", "method": "local"}``.
    """

    on: int
    side: str
    control_points: np.ndarray
    assignment: str | None = None
    optimize: dict | None = None

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise GeometryError(f"expected 'left' or 'right', got {self.side!r}", field="side")
        c = np.array(self.control_points, dtype=float)
        if c.shape != (N_CONTROL, 2) or not np.all(np.isfinite(c)):
            raise GeometryError(f"expected {N_CONTROL} finite control points [x, y], got shape {c.shape}",
                                field="control_points")
        c.setflags(write=False)
        object.__setattr__(self, "control_points", c)

    @classmethod
    def from_points(cls, points, *, on: int = 0, side: str = "right", **kw) -> "AddedCrease":
        """An added crease fitted to a free-form polyline (see :func:`fit_bspline`)."""
        return cls(on=on, side=side, control_points=fit_bspline(points), **kw)

    def moved(self, index: int, delta) -> "AddedCrease":
        """This crease with control point ``index`` moved by ``delta`` (mm)."""
        c = np.array(self.control_points)
        c[index] += np.asarray(delta, dtype=float)
        return replace(self, control_points=c)


@dataclass(frozen=True, eq=False)
class Trim:
    """A free-form trimming curve (8.1.4): the sheet beyond it, on the side away
    from the primary crease, is removed. A polyline, extended straight at both
    ends to the outline."""

    points: np.ndarray

    def __post_init__(self) -> None:
        p = np.array(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2 or not np.all(np.isfinite(p)):
            raise GeometryError(f"expected at least 2 finite points [x, y], got shape {p.shape}",
                                field="points")
        p.setflags(write=False)
        object.__setattr__(self, "points", p)


def side_letter(side: str) -> str:
    """The mesh's face label of a side: "L" for "left", "R" for "right"."""
    return "L" if side == "left" else "R"


@dataclass(frozen=True, eq=False)
class Surface:
    """The rulings of one side of one crease on the sheet, in crease order.

    ``origin_*`` are crease vertices, ``direction_*`` unit rulings, ``length``
    the ruling length in the sheet (2D = 3D); ``tau`` the torsion of the
    crease at each origin (mountain form for the primary) and ``vertex`` the
    index of that crease vertex.
    """

    crease: int
    side: str
    origin_2d: np.ndarray
    origin_3d: np.ndarray
    direction_2d: np.ndarray
    direction_3d: np.ndarray
    length: np.ndarray
    tau: np.ndarray
    vertex: np.ndarray

    @property
    def letter(self) -> str:
        return side_letter(self.side)

    @cached_property
    def end_2d(self) -> np.ndarray:
        return self.origin_2d + self.length[:, None] * self.direction_2d

    @cached_property
    def end_3d(self) -> np.ndarray:
        return self.origin_3d + self.length[:, None] * self.direction_3d


def _primary_surfaces(model) -> dict:
    """The primary crease's two surfaces as :class:`Surface` (the mesh's rulings)."""
    c = model.crease
    if model.method == "exact":
        left, right = model.exact[0], model.exact[1]
    else:
        left, right = model.rulings
    keep = np.asarray(left.inside) & ~np.asarray(c.eliminated if model.method == "analytic"
                                                 else np.zeros(c.samples, dtype=bool))
    tau = np.asarray(c.tau) * (1.0 if c.assignment == "mountain" else -1.0)  # physical torsion
    out = {}
    for side, r in (("left", left), ("right", right)):
        out[(0, side)] = Surface(
            crease=0, side=side, origin_2d=np.asarray(r.origin_2d)[keep],
            origin_3d=np.asarray(r.origin_3d)[keep], direction_2d=np.asarray(r.direction_2d)[keep],
            direction_3d=np.asarray(r.direction_3d)[keep], length=np.asarray(r.length)[keep],
            tau=np.broadcast_to(tau, keep.shape)[keep], vertex=np.flatnonzero(keep))
    return out
