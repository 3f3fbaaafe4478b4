"""A sheet with its primary crease, added creases and trims: :class:`Sheet`."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import split

from ..errors import GeometryError
from ..mesh import Mesh
from ..model import FoldModel
from ..motion import fold_motion
from ..paper import Paper
from ._vectors import _unit
from .assembly import _add_crease, _Assembly, _trim_path
from .crossings import _segments_cross
from .design import AddedCrease, Trim, _primary_surfaces
from .geometry import AddedGeometry, added_geometry
from .motion import SheetMotion
from .optimise import Optimisation, optimize
from .report import SheetReport, _sheet_report


@dataclass(frozen=True, eq=False)
class SheetBuild:
    """A sheet as built (:meth:`Sheet.build`)."""

    mesh: Mesh
    #: the added creases computed on their surfaces, in order (crease 1, 2, ...)
    geometries: tuple[AddedGeometry, ...]
    #: what each added crease's ``optimize`` did (None where it had none)
    optimisations: tuple[Optimisation | None, ...]
    #: crease index -> the mesh's vertex ids along that crease
    paths: dict[int, np.ndarray]


@dataclass(frozen=True, eq=False)
class Sheet:
    """A sheet with its primary crease (a :class:`~curvedfold.model.FoldModel`), added
    creases and trims: one mesh, one report, one set of exports.

    Examples
    --------
    >>> import curvedfold as cf
    >>> from curvedfold.multicrease import AddedCrease, Sheet
    >>> crease = cf.Crease.from_2d(k2d=[0.004] * 2, alpha=[0.5] * 2, tau=[0.0] * 2,
    ...                            length=240.0, samples=60, start=(-20.0, 140.0))
    >>> model = cf.FoldModel(cf.Paper.rectangle(200.0, 200.0), (crease,))
    >>> arc = [[-20 + 190 * np.sin(p), -110 + 190 * np.cos(p)] for p in np.radians(range(-10, 80, 5))]
    >>> sheet = Sheet(model, (AddedCrease.from_points(arc, on=0, side="right"),))
    >>> sheet.geometries[0].assignment
    'valley'
    """

    model: FoldModel
    added: tuple[AddedCrease, ...] = ()
    trims: tuple[Trim, ...] = ()
    #: per added crease, the ``flat_limit`` of :func:`added_geometry` (a motion's flat end)
    flat_limits: tuple = ()
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def paper(self):
        return self.model.paper

    @property
    def tolerance(self):
        return self.model.tolerance

    @property
    def creases(self) -> tuple:
        return self.model.creases

    @property
    def crease(self):
        """The primary crease."""
        return self.model.crease

    @cached_property
    def primary(self):
        """The primary's FoldModel on the trimmed sheet (the model itself without trims)."""
        return self.model if not self.trims else self.model.replace(paper=self.trimmed_paper)

    @cached_property
    def trimmed_paper(self):
        """The sheet that is left after the trims (the paper itself without any)."""
        paper = self.model.paper
        if not self.trims:
            return paper
        region = Polygon(paper.outline)
        crease = self.model.crease
        x_mid = Point(np.asarray(crease.X2d)[crease.middle])
        for k, trim in enumerate(self.trims):
            fp = f"trim[{k}].points"
            path = _trim_path(paper, trim.points, fp)
            d0, d1 = _unit(path[0] - path[1]), _unit(path[-1] - path[-2])
            far = 1e-6 * float(np.hypot(*np.subtract(paper.bounds[2:], paper.bounds[:2])))
            line = LineString(np.vstack([path[0] + far * d0, path, path[-1] + far * d1]))
            pieces = [g for g in split(region, line).geoms if g.area > 0]
            if len(pieces) < 2:
                continue  # the trim lies beyond an earlier one: nothing more to remove
            region = min(pieces, key=lambda g: g.distance(x_mid))
            if region.distance(x_mid) > 0:
                raise GeometryError("the trim removes the middle of the primary crease",
                                    field=fp)
        coords = np.asarray(region.exterior.coords)[:-1]
        try:
            return Paper.polygon(coords)
        except GeometryError as err:
            raise GeometryError(err.detail, field="trim") from err

    def build(self, *, progress=None) -> SheetBuild:
        """The sheet built (once; later calls return the same result): its mesh, the added
        creases computed on their surfaces, what each one's ``optimize`` did.

        An added crease with ``optimize`` settings is optimised here (:func:`optimize`);
        ``progress(crease_index, evaluations, max_evaluations)`` is called now and then
        while it runs. Raises :class:`~curvedfold.errors.GeometryError` naming the crease
        or trim (``crease[2].points``) that cannot be built.
        """
        if "build" not in self._cache:
            self._cache["build"] = _build_sheet(self, progress)
        return self._cache["build"]

    @property
    def geometries(self) -> tuple[AddedGeometry, ...]:
        """The added creases as computed on their surfaces, in order (crease 1, 2, ...)."""
        return self.build().geometries

    @property
    def optimisations(self) -> tuple:
        """What each added crease's ``optimize`` did (None where it had none)."""
        return self.build().optimisations

    def mesh(self, index=(), *, method=None):
        """The whole sheet as one :class:`~curvedfold.mesh.Mesh`."""
        if method is not None and method != self.model.method:
            return self.replace(model=self.model.replace(method=method)).mesh()
        return self.build().mesh

    def replace(self, **changes) -> "Sheet":
        return replace(self, **changes)

    def optimized(self) -> "Sheet":
        """This sheet with every added crease at its optimised control points (no
        ``optimize`` left): what a motion folds."""
        added = tuple(replace(a, control_points=g.control_points, optimize=None)
                      for a, g in zip(self.added, self.geometries))
        return replace(self, added=added)

    def report(self, *, tolerance=None, collisions: bool = False) -> "SheetReport":
        """Developability of the whole sheet, and per crease (Tables 8-1, 8-2)."""
        return _sheet_report(self, tolerance or self.tolerance, collisions)

    def motion(self, *, frames: int = 20, to: str = "flat", alpha_max: float = np.radians(89.0)):
        """The fold motion of the whole sheet (8.1.1): the primary crease's alpha and tau
        are interpolated as in :func:`curvedfold.motion.fold_motion`; the added creases'
        3D curves, folding angles and outer rulings are recomputed in every frame."""
        primary = fold_motion(self.model, frames=frames, to=to, alpha_max=alpha_max)
        design = self.optimized()
        return SheetMotion(model=design, frames=primary.frames, t=primary.t, to=primary.to,
                           alpha_max=primary.alpha_max, primary=primary)


def _build_sheet(sheet: Sheet, progress) -> SheetBuild:
    """Build a sheet (:meth:`Sheet.build`): the primary's mesh, then each added crease
    optimised where it asks to be, computed on its surface and cut into the mesh."""
    # Trims (8.1.4) make the sheet smaller before anything is cast onto it: every ruling
    # then ends on the trimmed outline, so no face is cut afterwards (a face whose rulings
    # cross would have no consistent fold after a cut).
    model = sheet.primary
    paper = model.paper
    asm = _Assembly(paper, model.mesh())
    surfaces = _primary_surfaces(model)
    carried: dict = {}
    geos, opts = [], []
    for j, ac in enumerate(sheet.added, start=1):
        fp = f"crease[{j}]"
        if not (isinstance(ac.on, (int, np.integer)) and 0 <= ac.on < j):
            raise GeometryError(f"expected the index of an earlier crease (0 to {j - 1}), got"
                                f" {ac.on!r}", field=f"{fp}.on")
        key = (int(ac.on), ac.side)
        if key in carried:
            raise GeometryError(f"crease[{ac.on}]'s {ac.side} surface already carries"
                                f" crease[{carried[key]}]; a crease beyond it lies on that one"
                                f" (on = {carried[key]})", field=f"{fp}.on")
        if key not in surfaces:
            other = "left" if ac.side == "right" else "right"
            raise GeometryError(f"crease[{ac.on}] has no surface of its own on its {ac.side}"
                                f" side (that side faces the crease it lies on); expected"
                                f" side = {other!r}", field=f"{fp}.side")
        inner = surfaces[key]
        faces = asm.faces_of(*key)
        if ac.optimize:
            settings = dict(ac.optimize)
            if progress is not None:
                limit = settings.get("max_evaluations", 4000)
                settings["progress"] = lambda n, j=j, limit=limit: progress(j, n, limit)
            res = optimize(ac, inner, paper, index=j, cost=settings.pop("cost", "crossing"),
                           **settings)
            opts.append(res)
            ac = replace(ac, control_points=res.control_points, optimize=None)
        else:
            opts.append(None)
        limit = sheet.flat_limits[j - 1] if j - 1 < len(sheet.flat_limits) else None
        geo = added_geometry(j, ac, inner, paper, lift=lambda p, f=faces: asm.lift(p, f),
                             others=(asm.seg_a, asm.seg_b, asm.seg_crease), flat_limit=limit,
                             field_path=fp)
        hit = _segments_cross(geo.x2d, asm.seg_a, asm.seg_b)
        if len(hit):
            raise GeometryError(f"the crease crosses crease[{asm.seg_crease[int(hit[0, 1])]}]",
                                field=f"{fp}.points")
        _add_crease(asm, geo, faces)
        carried[key] = j
        surfaces[(j, ac.side)] = geo.outer
        geos.append(geo)
    mesh, remap = asm.mesh()
    paths = {j: remap[ids][remap[ids] >= 0] for j, ids in asm.paths.items()}
    return SheetBuild(mesh=mesh, geometries=tuple(geos), optimisations=tuple(opts), paths=paths)
