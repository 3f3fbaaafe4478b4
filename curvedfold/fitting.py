"""Robust least squares over a model's free control values and its rigid pose.

The machinery that :mod:`curvedfold.rgbd.fit` (a capture's dots and cloud) and
:mod:`curvedfold.target` (points or a mesh, ``curvedfold fit``) share:

* :func:`free_fields`: the control values a fit may change while the crease stays where
  it is on the sheet (mode "2d": alpha and tau; "curves": k and tau; "rulings": beta_L,
  beta_R and alpha at the middle);
* :class:`Controls`: those values packed into one vector (the spec's values are the
  start), the model rebuilt from a vector, their scales (angles 0.05 rad, curvatures and
  torsions 5e-4 /mm) and the prior that the fit keeps the design's shape along the crease:
  the change of the second differences of each field's control values from the design's,
  over ``smooth_deg`` (angles) or ``smooth_curvature`` (1/mm);
* :func:`kabsch`: the least-squares rotation and translation between point pairs;
* :func:`solve`: ``scipy.optimize.least_squares`` (trust region, soft-L1 loss so that
  stray points cannot pull the fit) over ``[controls, rotation vector, translation]``.

A caller supplies the data residuals (a function of the rebuilt model's mesh and the
pose) and appends :meth:`Controls.prior`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import GeometryError
from .geometry import rigid_fit, rotation_from_vector

__all__ = ["Controls", "free_fields", "kabsch", "rotation_vector", "solve"]

_FREE = {"2d": ("alpha", "tau"), "curves": ("k", "tau"), "rulings": ("beta_left", "beta_right")}


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle) of a rotation matrix (3, 3)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_rotvec()


def free_fields(crease) -> tuple[str, ...]:
    """The control fields a fit may change without moving the crease on the sheet."""
    base = crease.base if crease.mode in ("rectified", "frames") else crease
    if base.mode not in _FREE:
        raise GeometryError(f"a fit keeps the printed crease, so it needs a crease given by its 2D "
                            f"curvature (mode '2d', 'curves' or 'rulings'), got mode '{base.mode}'",
                            field="crease[0].mode")
    return _FREE[base.mode]


def kabsch(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and translation minimising ``|R a + t - b|`` over point pairs ``(n, 3)``
    (:func:`curvedfold.geometry.rigid_fit`)."""
    return rigid_fit(a, b)


def build(model, crease, fields, values):
    """``model`` with its crease's ``fields`` set to ``values`` (one array per field, and
    alpha at the middle last for mode "rulings")."""
    if crease.mode == "rulings" or (crease.mode == "rectified" and crease.base.mode == "rulings"):
        *ctrl, alpha_mid = values
        alpha_mid = float(np.ravel(alpha_mid)[0])
    else:
        ctrl, alpha_mid = values, None
    base = crease.base if crease.mode == "rectified" else crease
    controls = dict(base.controls)
    controls.update(zip(fields, ctrl))
    changes = {"controls": controls}
    if alpha_mid is not None:
        changes["alpha_mid"] = alpha_mid
    new = crease.replace(**changes)
    return model.replace(creases=(new,))


def split(values, sizes, rulings):
    """The packed control values as one array per field (and alpha_mid last for "rulings")."""
    return np.split(values, np.cumsum(sizes) if rulings else np.cumsum(sizes)[:-1])


@dataclass(frozen=True, eq=False)
class Controls:
    """The free control values of a one-crease model, packed (module docstring)."""

    model: object
    smooth_deg: float = 1.0
    smooth_curvature: float = 5e-4

    def __post_init__(self) -> None:
        if not hasattr(self.model, "creases") or len(self.model.creases) != 1:
            raise GeometryError("a fit needs a model with one crease (no added creases)", field="crease")
        if self.crease.mode == "frames":
            raise GeometryError("fit a design, not a motion frame", field="crease")
        free_fields(self.crease)

    @property
    def crease(self):
        return self.model.creases[0]

    @property
    def base(self):
        c = self.crease
        return c.base if c.mode == "rectified" else c

    @cached_property
    def fields(self) -> tuple[str, ...]:
        return free_fields(self.crease)

    @cached_property
    def design_values(self) -> list[np.ndarray]:
        return [np.asarray(self.base.controls[f], dtype=float) for f in self.fields]

    @property
    def sizes(self) -> list[int]:
        return [len(v) for v in self.design_values]

    @property
    def rulings(self) -> bool:
        return self.base.mode == "rulings"

    @cached_property
    def start(self) -> np.ndarray:
        """The design's control values, packed."""
        extra = [np.atleast_1d(float(self.base.alpha_mid))] if self.rulings else []
        return np.concatenate(self.design_values + extra)

    @property
    def names(self) -> list[str]:
        """A name per packed value, ``alpha[0]`` ... (and ``alpha_mid``)."""
        out = [f"{f}[{i}]" for f, s in zip(self.fields, self.sizes) for i in range(s)]
        return out + (["alpha_mid"] if self.rulings else [])

    @cached_property
    def is_angle(self) -> np.ndarray:
        return np.concatenate([np.full(s, f.startswith(("alpha", "beta"))) for f, s in zip(self.fields, self.sizes)]
                              + ([np.array([True])] if self.rulings else []))

    @property
    def scale(self) -> np.ndarray:
        """Typical sizes of the packed values: 0.05 rad for angles, 5e-4 /mm otherwise."""
        return np.where(self.is_angle, 0.05, 5e-4)

    def unpack(self, values: np.ndarray) -> list[np.ndarray]:
        return split(np.asarray(values, dtype=float), self.sizes, self.rulings)

    def build(self, values: np.ndarray):
        """The model with the packed control values ``values``."""
        return build(self.model, self.crease, self.fields, self.unpack(values))

    def as_dict(self, values: np.ndarray) -> dict:
        """The packed values by field (``alpha_mid`` a float)."""
        parts = self.unpack(values)
        out = dict(zip(self.fields, parts[:len(self.fields)]))
        if self.rulings:
            out["alpha_mid"] = float(parts[-1][0])
        return out

    @property
    def n_prior(self) -> int:
        return sum(max(s - 2, 0) for s in self.sizes)

    def prior(self, values: np.ndarray) -> np.ndarray:
        """The design's shape along the crease: change of each field's second differences."""
        sig = [np.radians(self.smooth_deg) if f.startswith(("alpha", "beta")) else self.smooth_curvature
               for f in self.fields]
        parts = self.unpack(values)
        r = [(np.diff(v, 2) - np.diff(v0, 2)) / s for v, v0, s in zip(parts, self.design_values, sig) if len(v) > 2]
        return np.concatenate(r) if r else np.zeros(0)


def solve(residuals, p0: np.ndarray, scale: np.ndarray, *, max_evaluations: int = 400,
          f_scale: float = 2.0, bounds=(-np.inf, np.inf), ftol: float = 1e-8):
    """``least_squares`` with the soft-L1 loss over packed controls and a pose (a rotation
    vector and a translation, mm) from ``p0``; ``scale`` the typical size of each value;
    ``ftol`` scipy's relative cost reduction at which it stops."""
    from scipy.optimize import least_squares

    return least_squares(residuals, p0, x_scale=scale, loss="soft_l1", f_scale=f_scale,
                         max_nfev=max_evaluations, method="trf", bounds=bounds, ftol=ftol)


def pose_matrix(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(R, t)`` of a packed pose ``(rx, ry, rz, tx, ty, tz)``."""
    return rotation_from_vector(np.asarray(p[:3], dtype=float)), np.asarray(p[3:6], dtype=float)
