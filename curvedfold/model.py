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
from .developability import DevelopabilityReport, Tolerance, strip_figures
from .errors import GeometryError
from .geometry import as_shape
from .mesh import Mesh
from .paper import Paper
from .rulings import Ruling, directions_2d, directions_3d, ruling_angles
from .strips import Strips, build_strips

__all__ = ["FoldModel", "METHODS"]

METHODS = ("analytic", "exact")


def _fan(beta: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Ruling angles of section (i) interpolated between the rulings on its two sides.

    The exact construction folds any ruling pattern without crossings, but cannot
    merge section (i) into flat faces (a flat face cannot hold a curved crease stretch
    and fold along it); the perpendicular rulings of (i) would cross their tilted
    neighbours, a fan between the last rulings outside (i) does not.
    """
    beta = np.array(np.broadcast_to(beta, np.broadcast_shapes(beta.shape, inside.shape)))
    inside = np.broadcast_to(inside, beta.shape)
    for index in np.ndindex(*beta.shape[:-1]):
        row, mask = beta[index], inside[index]
        idx = np.arange(len(row))
        keep = ~mask
        if keep.sum() >= 2 and mask.any():
            inner = mask & (idx > idx[keep].min()) & (idx < idx[keep].max())
            row[inner] = np.interp(idx[inner], idx[keep], row[keep])
    return beta


def _members(mask: np.ndarray) -> list[tuple]:
    """Batch indices where ``mask`` holds (``[()]`` or ``[]`` for a single model)."""
    mask = np.asarray(mask)
    if not mask.any():
        return []
    return [index for index in np.ndindex(*mask.shape) if mask[index]]


def _mesh_figures(figures: dict, index, mesh: Mesh) -> None:
    """Overwrite member ``index`` of the report figures by those of its compact mesh."""
    from .developability import angle_sum_errors, face_flatness, face_isometry

    # (6.19) is taken at the crease vertices that carry rulings: not inside a merged face
    interior = np.flatnonzero(mesh.vertex_interior)
    ruled = np.zeros(len(mesh.vertices_2d), dtype=bool)
    ruled[mesh.edges[mesh.edge_kind == "ruling"].ravel()] = True
    ang = np.abs(angle_sum_errors(mesh))[ruled[interior]]
    flat = face_flatness(mesh)
    sel = mesh.face_between_rulings
    for key, values in (("angle_sum", ang), ("flatness", flat[sel]),
                        ("flatness_left", flat[sel & (mesh.face_side == "L")]),
                        ("flatness_right", flat[sel & (mesh.face_side == "R")])):
        figures[f"{key}_avg"][index] = values.mean() if values.size else 0.0
        figures[f"{key}_max"][index] = values.max() if values.size else 0.0
    figures["flatness_max"][index] = flat.max() if flat.size else 0.0
    figures["isometry_max"][index] = face_isometry(mesh).max()
    figures["faces"][index] = mesh.n_faces
    figures["vertices"][index] = len(mesh.vertices_2d)


def _deviation(st: Strips, an: Strips) -> np.ndarray:
    """Largest distance between two strips' vertices over the slots in the mesh, (...)."""
    n = st.samples
    slot = np.arange(n + 2)
    path = (slot >= st.a[..., None]) & (slot <= st.b[..., None] + 2)
    ends = (slot > st.a[..., None]) & (slot < st.b[..., None] + 2)
    corners = st.corner_side >= 0
    used = np.concatenate([path, ends, ends, corners], axis=-1)
    d = np.sqrt(((st.x3d - an.x3d) ** 2).sum(-1))
    return np.where(used, d, 0.0).max(-1)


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
    #: "analytic" (the ruling model, thesis 6.1) or "exact" (its 2D pattern folded rigidly,
    #: every face planar and congruent; see curvedfold.exact)
    method: str = "analytic"

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise GeometryError(f"expected one of {', '.join(METHODS)}, got {self.method!r}",
                                field="mesh.method")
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
        if c.flat.any():  # flat sheet: any ruling works (DESIGN.md); take the given ones
            flat = c.flat[..., None]
            beta_l = np.where(flat, self.flat_beta[0], beta_l)
            beta_r = np.where(flat, self.flat_beta[1], beta_r)
        if self.method == "exact" and c.mode == "rectified" and c.eliminated.any():
            beta_l, beta_r = (_fan(beta, c.eliminated) for beta in (beta_l, beta_r))
        mirror = np.array([1.0, 1.0, -1.0]) if c.assignment == "valley" else np.ones(3)
        t, n, b = (np.asarray(v) * mirror for v in (c.T, c.N, c.B))  # back to the mountain frame
        inside = self.paper.contains(c.X2d)
        d2 = [directions_2d(beta, c.T2d, c.N2d, side) for side, beta in (("left", beta_l), ("right", beta_r))]
        # both sides cast against the outline in one call
        shape = np.broadcast_shapes(d2[0].shape, d2[1].shape)
        length, param = self.paper.cast(np.asarray(c.X2d)[..., None, :, :],
                                        np.stack([as_shape(d, shape) for d in d2], -3))
        if (inside[..., None, :] & ~np.isfinite(length)).any():
            raise GeometryError("a ruling finds no outline to end on", field="paper")
        length = np.where(inside[..., None, :], length, 0.0)
        param = np.where(inside[..., None, :], param, 0.0)
        out = []
        for k, (side, beta) in enumerate((("left", beta_l), ("right", beta_r))):
            d3 = directions_3d(beta, c.alpha, t, n, b, side) * mirror
            out.append(Ruling(side, beta, c.X2d, c.X, d2[k], d3, length[..., k, :], inside,
                              param[..., k, :]))
        return out[0], out[1]

    def _require_single(self, what: str) -> None:
        if self.batch_shape:
            raise GeometryError(
                f"{what} needs one model, got a batch of shape {self.batch_shape}; use model[i]"
                " (or reports() for the whole batch)")

    @cached_property
    def exact(self):
        """The exact construction: ``(left, right, x3d, t3d, margin)`` (see :mod:`curvedfold.exact`)."""
        from .exact import fold_exactly

        c = self.crease
        left, right = self.rulings
        x, rl, rr, t, margin = fold_exactly(c.X2d, c.T2d, left.direction_2d, right.direction_2d,
                                            c.X, c.T, left.direction_3d, right.direction_3d, c.middle)
        if c.flat.any():  # the flat sheet is its pattern, exactly (cones tangent everywhere)
            flat = c.flat[..., None, None]
            x, t = np.where(flat, c.X, x), np.where(flat, c.T, t)
            rl = np.where(flat, left.direction_3d, rl)
            rr = np.where(flat, right.direction_3d, rr)
            margin = np.where(c.flat, 0.0, margin)
        rulings = [replace(r, origin_3d=x, direction_3d=d) for r, d in ((left, rl), (right, rr))]
        return rulings[0], rulings[1], x, t, margin

    @cached_property
    def analytic_strips(self) -> Strips:
        """The quad strips of the analytic construction (batched fixed-slot arrays)."""
        left, right = self.rulings
        return build_strips(self.crease, left, right, self.paper, crease_id=0,
                            eliminate=self.method == "analytic")

    @cached_property
    def strips(self) -> Strips:
        """The quad strips of every member as fixed-slot arrays (batched), by ``method``."""
        if self.method == "analytic":
            return self.analytic_strips
        # A flat face cannot hold a curved stretch of crease and fold along it: the exact
        # construction keeps rulings in rectification's section (i) (a fan, see _fan).
        left, right, x, t, _ = self.exact
        return build_strips(self.crease, left, right, self.paper, crease_id=0, x3d=x, t3d=t,
                            eliminate=False)

    def mesh(self, index=(), *, method: str | None = None) -> Mesh:
        """The mesh of the crease pattern and the folded state (DESIGN.md, Mesh).

        For a batched model, ``index`` picks the member; ``method`` overrides the
        model's construction ("analytic" or "exact").
        """
        if method is not None and method != self.method:
            return self.replace(method=method).mesh(index)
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
        figures = {k: np.array(v) for k, v in strip_figures(st).items()}  # writable, 0-d too
        if self.method == "exact":
            an = self.analytic_strips
            figures["exact_deviation_mm"] = _deviation(st, an)
            figures["exact_margin"] = np.broadcast_to(self.exact[4], st.batch_shape)
        undefined = as_shape(self.crease.undefined, st.batch_shape + (self.crease.samples,))
        k = np.arange(self.crease.samples)
        on = (k >= st.a[..., None]) & (k <= st.b[..., None])
        figures["undefined_rulings"] = (undefined & on).sum(-1)
        figures["undefined_at"] = np.full(st.batch_shape, "", dtype=object)
        for index in _members(figures["undefined_rulings"] > 0):
            figures["undefined_at"][index] = self.crease.where_undefined(index)
        figures["faces"] = np.array(2 * (st.b - st.a + 2))
        figures["vertices"] = np.array(3 * (st.b - st.a + 1) + 2 + (st.corner_side >= 0).sum(-1))
        for index in _members(st.removed.any(-1)):
            _mesh_figures(figures, index, st.mesh(index))  # merged flat faces: the compact mesh's
        tol = tolerance or self.tolerance
        shape = st.batch_shape
        columns = {key: (v.ravel() if v.shape == shape else np.broadcast_to(v, shape).ravel()).tolist()
                   for key, v in figures.items()}
        out = [DevelopabilityReport.from_row({key: col[i] for key, col in columns.items()},
                                             name=self.name, samples=self.crease.samples, tolerance=tol)
               for i in range(int(np.prod(st.batch_shape, dtype=int)))]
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
