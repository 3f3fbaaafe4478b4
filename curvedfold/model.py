"""FoldModel: a sheet with its crease, the rulings on both sides, and its mesh.

The data flow of DESIGN.md: Crease -> Ruling (left, right) -> Mesh -> report.
A model may carry leading batch axes through its crease; the rulings are then
batched too, and :meth:`FoldModel.mesh` / :meth:`FoldModel.report` work on one
member at a time (``model[i]``) because members may differ in topology.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from .crease import Crease
from .developability import DevelopabilityReport, Tolerance, overlap_area, strip_figures
from .errors import GeometryError
from .mesh import Mesh
from .paper import Paper
from .rulings import Ruling, directions_2d, directions_3d, ruling_angles
from .strips import Strips, build_strips

__all__ = ["FoldModel"]


@dataclass(frozen=True, eq=False)
class FoldModel:
    """One sheet folded along one curved crease.

    Examples
    --------
    >>> import curvedfold as cf
    >>> crease = cf.Crease.from_2d(k2d=[0.004, 0.004], alpha=[0.4, 0.4], tau=[0.0, 0.0],
    ...                            length=150.0, samples=40, start=(25.0, 120.0))
    >>> model = cf.FoldModel(cf.Paper.rectangle(200.0, 200.0), (crease,))
    >>> model.report().crossings
    0
    """

    paper: Paper
    creases: tuple[Crease, ...]
    name: str = "model"
    tolerance: Tolerance = field(default_factory=Tolerance)
    #: ruling angles (left, right), scalars or (..., N), used where the sheet is flat
    flat_beta: tuple = (np.pi / 2, np.pi / 2)

    def __post_init__(self) -> None:
        if len(self.creases) != 1:
            raise GeometryError(
                f"expected exactly one crease, got {len(self.creases)}; several creases on"
                " one sheet are not supported yet", field="crease")

    @property
    def crease(self) -> Crease:
        """The (primary) crease."""
        return self.creases[0]

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.crease.batch_shape

    def __getitem__(self, index) -> "FoldModel":
        return replace(self, creases=tuple(c[index] for c in self.creases))

    def replace(self, **changes) -> "FoldModel":
        return replace(self, **changes)

    @cached_property
    def rulings(self) -> tuple[Ruling, Ruling]:
        """Left and right rulings, clipped to the paper outline."""
        c = self.crease
        beta_l, beta_r = ruling_angles(c.k, c.tau, c.alpha, c.dalpha)
        if np.any(c.flat):  # flat sheet: any ruling works (DESIGN.md); take the given ones
            flat = c.flat[..., None]
            beta_l = np.where(flat, self.flat_beta[0], beta_l)
            beta_r = np.where(flat, self.flat_beta[1], beta_r)
        mirror = np.array([1.0, 1.0, -1.0]) if c.assignment == "valley" else np.ones(3)
        t, n, b = (np.asarray(v) * mirror for v in (c.T, c.N, c.B))  # back to the mountain frame
        inside = self.paper.contains(c.X2d)
        out = []
        for side, beta in (("left", beta_l), ("right", beta_r)):
            d2 = directions_2d(beta, c.T2d, c.N2d, side)
            d3 = directions_3d(beta, c.alpha, t, n, b, side) * mirror
            length, param = self.paper.cast(c.X2d, d2)
            if np.any(inside & ~np.isfinite(length)):
                raise GeometryError("a ruling finds no outline to end on", field="paper")
            length = np.where(inside, length, 0.0)
            param = np.where(inside, param, 0.0)
            out.append(Ruling(side, beta, c.X2d, c.X, d2, d3, length, inside, param))
        return out[0], out[1]

    def _require_single(self, what: str) -> None:
        if self.batch_shape:
            raise GeometryError(
                f"{what} needs one model, got a batch of shape {self.batch_shape}; use model[i]"
                " (or reports() for the whole batch)")

    @cached_property
    def strips(self) -> Strips:
        """The quad strips of every member as fixed-slot arrays (batched)."""
        left, right = self.rulings
        return build_strips(self.crease, left, right, self.paper, crease_id=0)

    def mesh(self, index=()) -> Mesh:
        """The mesh of the crease pattern and the folded state (DESIGN.md, Mesh).

        For a batched model, ``index`` picks the member.
        """
        if index == ():
            self._require_single("mesh()")
            return self._mesh
        return self.strips.mesh(index)

    @cached_property
    def _mesh(self) -> Mesh:
        return self.strips.mesh(())

    @cached_property
    def crossings(self) -> np.ndarray:
        """Crossing ruling pairs ``(side, i, j)`` (side 0 left, 1 right; sample indices), (M, 3)."""
        self._require_single("crossings")
        side, p, q = np.nonzero(self.strips.crossing)
        return np.c_[side, p - 1, q - 1].astype(np.int64)

    def reports(self, *, tolerance: Tolerance | None = None) -> list[DevelopabilityReport]:
        """Reports of every member, flattened in C order (one per model for a single model)."""
        st = self.strips
        figures = strip_figures(st)
        tol = tolerance or self.tolerance
        out = []
        for index in np.ndindex(*self.batch_shape):
            crossings = int(figures["crossings"][index])
            area = 0.0
            n_faces = 2 * int(st.b[index] - st.a[index] + 2)
            n_vertices = 3 * int(st.b[index] - st.a[index] + 1) + 2 + int((st.corner_side[index] >= 0).sum())
            if crossings:
                mesh = st.mesh(index)
                area = overlap_area(mesh, "L") + overlap_area(mesh, "R")
            out.append(DevelopabilityReport.from_figures(
                figures, index, name=self.name, samples=self.crease.samples, faces=n_faces,
                vertices=n_vertices, crossing_area=area, tolerance=tol))
        return out

    def report(self, *, tolerance: Tolerance | None = None,
               collisions: bool = False) -> DevelopabilityReport:
        """Developability figures and verdict (against the model's tolerance by default).

        With ``collisions=True`` the report also counts faces of the folded
        state that pass through each other, and fails on any.
        """
        self._require_single("report()")
        report = self.reports(tolerance=tolerance)[0]
        if collisions:
            from .collision import self_intersections

            report = replace(report, collisions=int(len(self_intersections(self._mesh))))
        return report

    def motion(self, *, frames: int = 20, to: str = "flat", alpha_max: float = np.radians(89.0)):
        """The fold motion from this design to flat (``to="flat"``) or towards ``alpha_max``.

        Returns a :class:`~curvedfold.motion.FoldMotion` whose models carry a
        leading frame axis (thesis 6.2.3).
        """
        from .motion import fold_motion

        return fold_motion(self, frames=frames, to=to, alpha_max=alpha_max)
