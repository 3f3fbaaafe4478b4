"""The parameters of a crease along its arc length, as plotted (thesis figure 6-5 (c),
and 8.1.1 for an added crease): k, k2d, tau (1/mm), alpha, beta_L, beta_R (degrees)."""

from __future__ import annotations

import numpy as np

from .crease import Crease
from .multicrease import AddedGeometry
from .rulings import ruling_angles

__all__ = ["UNITS", "crease_series", "added_series"]

#: the plotted parameters and their units, in the order of the panels
UNITS = {"k": "1/mm", "k2d": "1/mm", "tau": "1/mm", "alpha": "deg", "beta_L": "deg", "beta_R": "deg"}


def crease_series(crease: Crease) -> dict[str, np.ndarray]:
    """A crease's parameters at its samples; the ruling angles by Eqs. (2.8), (2.9)."""
    p = crease.params
    bl, br = ruling_angles(p["k"], p["tau"], p["alpha"], p["dalpha"])
    return {"k": p["k"], "k2d": p["k2d"], "tau": p["tau"], "alpha": np.degrees(p["alpha"]),
            "beta_L": np.degrees(bl), "beta_R": np.degrees(br)}


def added_series(geo: AddedGeometry) -> dict[str, np.ndarray]:
    """An added crease's parameters at its outer rulings (physical frame: alpha < 0 is a
    valley)."""
    return {"k": geo.k, "k2d": geo.k2d, "tau": geo.tau, "alpha": np.degrees(geo.alpha),
            "beta_L": np.degrees(geo.beta_left), "beta_R": np.degrees(geo.beta_right)}
