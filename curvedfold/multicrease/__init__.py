"""Several creases on one sheet: added B-spline creases, costs, optimisation, trimming (chapter 8).

The primary crease (crease 0) is a :class:`~curvedfold.model.FoldModel`.
An *added* crease lies on one side of a crease already on the sheet, on the
developable surface there, and makes a new surface beyond it (8.1.2):

1. Its 2D curve is a cubic B-spline with six control points and the knot
   vector {0,0,0,0,1,2,3,3,3,3}; a free-form polyline is fitted by least
   squares (its ends kept), see :func:`fit_bspline`.
2. It is discretised at its intersections with the rulings of the surface it
   lies on (Newton on the exact spline), so every vertex ``Y_i`` sits on a
   ruling ``O_i + s_i r_i`` of that surface and its 3D position is exactly
   ``O3_i + s_i r3_i``: the lifted 3D curve lies on the surface.
3. Its Frenet frame, curvature and torsion come from the 3D vertices as a
   function of the spline parameter, by local quartic fits (five vertices,
   unequal spacing): tangent to fourth order, curvature to third, torsion to
   second. This replaces the thesis's three-vertex formulas Eqs. (6.1)-(6.5),
   which are first order on unequal spacing.
4. Folding angle (8.1.2 asks for the angle between N and the inner rulings
   projected to the normal plane; this is the same angle, written without a
   projection): with ``N_s`` the unit vector in the inner surface normal to T
   pointing to the right of the added crease and ``n_s = T x N_s``, the
   curvature vector splits into ``k cos(alpha) = kappa . N_s`` (the geodesic
   curvature, which must equal the 2D curvature of the spline: a check,
   reported as ``geodesic_error``) and ``k sin(alpha) = +- kappa . n_s`` (the
   normal curvature; + where the inner side is the crease's left). So
   ``alpha = atan(k_n / k2d)`` with the sign of DESIGN.md (alpha > 0 is a
   mountain, seen from the front), and k sin(alpha), the denominator of
   Eqs. (2.8), (2.9), is the normal curvature itself. Everything is computed in
   the physical frame (a valley primary is already mirrored), where Eq. (2.8) to
   Eq. (2.11) hold unchanged.
5. The inner ruling angle is exact (the inner surface's ruling reversed,
   8.1.2: ``r_L^Rj = -r_Ri``); adding Eqs. (2.8) and (2.9) gives the outer one,
   ``cot beta_out = 2 tau / (k sin alpha) - cot beta_in``; 3D outer rulings
   by Eqs. (2.10), (2.11), 2D ones as in DESIGN.md, cast to the outline. Where k sin(alpha) = 0
   (the sheet flat there) the outer rulings continue the inner ones.
6. Knots: the cubic B-spline's third derivative jumps at t = 1 and 2, so the
   torsion and the outer ruling angle jump there (by tens of degrees for a
   spline that only approximates a circle). A vertex at each knot carries two
   outer rulings, the left and right limits, and the planar fan between them
   (the smooth surface's cone at that point is a planar sector: both limits
   lie in the outer tangent plane there). Its inner side gets a ruling too,
   interpolated between its two neighbours from a point on the inner crease's
   chord, so its angle sum closes. A crossing within 2 % of a spacing of a
   knot carries the fan itself. Knots and cut ends sit on the smooth lifted
   curve (the polynomial fit), not on the chordal mesh: the outer rulings are
   made for the curve, and a point on a chord would be off it by the chord's
   sag, a first-order angle defect.
A crease's mountain or valley is not a free choice here: the inner surface
and the 2D curve fix alpha. A spec's ``assignment`` for an added crease is
checked against it.

Crease ends (8.1.1): where the spline crosses the outline between two rulings
of its surface, the crease is cut there. Where it ends inside the sheet, it is
extended straight along its end tangent to the outline, as in the core
(``"extension"``); where it runs past the last ruling of its surface, over a
flat end face of the crease it lies on, it goes on there (``"flat"``). In both
cases the outer side there is one flat face (the plane of the last outer
ruling and the end tangent), the inner side stays the surface it lies on, and
the two do not meet: the mesh gets a slit along that stretch and
:attr:`AddedGeometry.gaps` measures it (figure 8-5 (c)). Faces on both sides
stay isometric to their pieces of the sheet.

Assembly: the sheet starts as the primary's mesh. Each added crease cuts the
faces of its surface along its 2D path (faces clipped with shapely, new
vertices snapped to the path's vertices or interpolated on the edge they lie
on), drops what lies beyond, and adds its own strip: one quad per pair of
neighbouring outer rulings, end faces, paper corners placed by the face's
rigid map. Creases are processed in the order given; each must lie on a
surface already built. Trims (8.1.4) come first: the sheet is cut along them
(the side away from the primary crease's middle removed) and everything is cast
onto what is left, so rulings end on the trim and no face is cut afterwards.

Costs (8.1.3): :func:`cost_area` Eq. (7.1), :func:`cost_tau` Eq. (7.2),
:func:`cost_beta` Eq. (7.3), and :func:`cost_pairs` (every crossing pair, which
Cost_A misses when rulings cross far from their neighbours); :func:`try_move`
(input mode ii) and :func:`optimize` (mode iii: the thesis's local search, or
a scipy method), both per crease on its surface.

Limits. A fan at a knot of an added crease is planar; a further crease that
crosses it could not fold there (its normal curvature is 0 on the fan), which
is not modelled: the derivative fits stop at the fan and the report fails the
design, naming the crease (``fans_crossed``). The sheet is built one design at a time (a motion loops over frames in
Python); the primary's own construction stays batched.
"""

from .bspline import DEGREE, KNOTS, N_CONTROL, T_END, bspline, fit_bspline
from .costs import COSTS, _surface_cost_a, cost_area, cost_beta, cost_pairs, cost_tau, crossing_pairs
from .crossings import _outline_hits, _ruling_crossings, _samples, _segments_cross, outline_param
from .derivatives import _local_derivatives, _poly_at
from .design import AddedCrease, Surface, Trim, _primary_surfaces
from .geometry import (
    _SNAP,
    AddedGeometry,
    _crease_frame,
    _interpolated_ruling,
    _near_plane,
    added_geometry,
)
from .assembly import _add_crease, _Assembly, _flat_polygons, _polygons, _signed_area, _trim_path
from .optimise import _ALPHA_LIMIT, Optimisation, _costs_of, optimize, try_move
from .report import SheetReport, _sheet_report
from .motion import SheetMotion
from .sheet import Sheet, SheetBuild
from ._vectors import _cross2, _unit

__all__ = [
    "KNOTS", "fit_bspline", "bspline", "AddedCrease", "Trim", "Surface", "AddedGeometry",
    "added_geometry", "cost_area", "cost_tau", "cost_beta", "COSTS",
]
