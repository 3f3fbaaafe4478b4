"""A state of a rotational design (9.1.1): the crease's alpha and tau control values and the segment pose."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError


@dataclass(frozen=True, eq=False)
class State:
    """The crease's alpha (rad) and tau (1/mm) control values and the segment pose
    ``(rx, ry, dx, dy)``: a rotation about a horizontal axis (its rotation vector; a turn
    about the vertical axis is taken up by the symmetry) and a horizontal offset, mm."""

    alpha: np.ndarray
    tau: np.ndarray
    pose: np.ndarray

    def __post_init__(self) -> None:
        for name in ("alpha", "tau", "pose"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if self.pose.shape != (4,):
            raise GeometryError(f"expected a pose of 4 numbers (horizontal rotation vector rx, ry;"
                                f" offset dx, dy), got shape {self.pose.shape}", field="pose")
        if self.alpha.shape != self.tau.shape or self.alpha.ndim != 1:
            raise GeometryError(f"expected as many alpha as tau control values, got"
                                f" {self.alpha.shape} and {self.tau.shape}", field="tau")

    @property
    def vector(self) -> np.ndarray:
        return np.r_[self.alpha, self.tau, self.pose]

    def mix(self, other: State, w: float) -> State:
        """Linear interpolation, ``w`` = 0 this state, 1 the other."""
        return State((1 - w) * self.alpha + w * other.alpha, (1 - w) * self.tau + w * other.tau,
                     (1 - w) * self.pose + w * other.pose)
