"""How far a folded model is from a sphere (or any target surface of revolution).

The sphere metric of an origami sphere (thesis chapter 9; issue 19): the curved creases
and the *visible* curved surfaces of the folded state measured against a target sphere.

* :func:`fit_sphere` is the least-squares sphere through points: the algebraic fit
  ``|x|^2 = 2 c.x + d`` (linear, exact for points on a sphere) refined by Gauss-Newton on
  the geometric distances ``|x - c| - r``; ``on_axis=True`` keeps the centre on the
  vertical axis (a rotationally symmetric model has its best sphere there).
* A face of a rotational design is part of a *flap* when it lies against a neighbouring
  segment: every vertex of it within ``flap_mm`` of the neighbour's surface
  (:func:`curvedfold.closest.point_mesh_distance`). Flaps are left out of the metric ("every face that is not
  part of a flap folded flat against its neighbour"); everything else is visible.
* :func:`sphere_metric` samples segment 0's visible faces (vertices and triangle
  centroids; rotational symmetry makes every segment alike for a sphere centred on the
  axis) and reports the fitted sphere (radius, centre height), the distance to the target
  sphere (radius ``target_radius``, centre on the axis at the height that fits best; the
  fitted sphere when no target is given) as RMS and largest, also relative to the radius,
  and the share of flap faces.
* :func:`chord_bound`, :func:`lune_bound` and :func:`ruling_bound` are exact lower bounds
  on the largest distance, relative to the radius, that a surface holding straight
  rulings can reach: a straight segment whose ends subtend the angle theta at the
  sphere's centre has a point within ``rho cos(theta / 2)`` of the centre (rho the
  farther end's distance), so no sphere of that centre is nearer to all its points than
  ``tan^2(theta / 4)`` of its radius (docs/spheres.md).
"""

from __future__ import annotations

import math

import numpy as np

from ..closest import point_mesh_distance

__all__ = ["fit_sphere", "sphere_distance", "flap_faces", "visible_points", "sphere_metric",
           "chord_bound", "lune_bound", "ruling_bound"]


def fit_sphere(points: np.ndarray, *, on_axis: bool = False, radius: float | None = None,
               iterations: int = 20) -> tuple[np.ndarray, float]:
    """The least-squares sphere ``(centre (3,), radius)`` through ``points (n, 3)``.

    .. math:: \\min_{c, r} \\sum_i (|x_i - c| - r)^2

    started from the algebraic fit. ``on_axis``: the centre on the z axis (only its height
    is fitted). ``radius``: the radius is fixed and only the centre fitted.
    """
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3 or len(x) < 4:
        raise ValueError(f"expected points of shape (n >= 4, 3), got {x.shape}")
    free = [2] if on_axis else [0, 1, 2]
    a = np.c_[2 * x[:, free], np.ones(len(x))]
    b = np.einsum("ij,ij->i", x, x)
    # |x - c|^2 = r^2  <=>  |x|^2 = 2 c.x + (r^2 - |c|^2): linear in c and d = r^2 - |c|^2
    sol = np.linalg.lstsq(a, b, rcond=None)[0]
    c = np.zeros(3)
    c[free] = sol[:-1]
    r = math.sqrt(max(sol[-1] + float(c @ c), 1e-12)) if radius is None else float(radius)
    for _ in range(iterations):
        d = x - c
        dist = np.linalg.norm(d, axis=1)
        u = d / np.maximum(dist, 1e-300)[:, None]
        res = dist - r
        cols = [-u[:, free]] + ([] if radius is not None else [-np.ones((len(x), 1))])
        jac = np.hstack(cols)
        step = np.linalg.lstsq(jac, -res, rcond=None)[0]
        c[free] += step[: len(free)]
        if radius is None:
            r += step[-1]
        if np.max(np.abs(step)) < 1e-12 * max(r, 1.0):
            break
    return c, float(r)


def sphere_distance(points: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    """Unsigned distance of each point (n, 3) to the sphere, (n,)."""
    return np.abs(np.linalg.norm(np.asarray(points) - centre, axis=1) - radius)


def _segment(design, state, mesh=None):
    seg = mesh if mesh is not None else design.segment(state).mesh()
    return seg, design.place(seg.vertices_3d, state.pose, 0)


def flap_faces(design, state, *, mesh=None, flap_mm: float | None = None) -> np.ndarray:
    """Faces (F,) of segment 0 that lie against a neighbouring segment: every vertex within
    ``flap_mm`` (the design's gap bound by default) of segment 1's or segment n-1's surface."""
    seg, p0 = _segment(design, state, mesh)
    tol = design.gap_bound if flap_mm is None else flap_mm
    tri = seg.triangles
    near = np.full(len(p0), np.inf)
    for other in (1, design.n - 1):
        q = design.place(seg.vertices_3d, state.pose, other)
        near = np.minimum(near, point_mesh_distance(p0, q[tri])[0])
    close = near <= tol
    o = seg.face_offsets
    return np.array([bool(np.all(close[seg.face_indices[o[f]:o[f + 1]]])) for f in range(seg.n_faces)])


def visible_points(design, state, *, mesh=None, flap_mm: float | None = None,
                   flap: np.ndarray | None = None) -> tuple[np.ndarray, dict]:
    """Sample points (vertices and triangle centroids) of segment 0's visible faces, placed,
    and ``{"flap_faces", "faces"}``; ``flap``: :func:`flap_faces` when at hand."""
    seg, p0 = _segment(design, state, mesh)
    flap = flap if flap is not None else flap_faces(design, state, mesh=seg, flap_mm=flap_mm)
    keep_tri = ~flap[seg.triangle_face]
    tri = seg.triangles[keep_tri]
    verts = np.unique(tri)
    pts = np.vstack([p0[verts], p0[tri].mean(axis=1)])
    return pts, {"flap_faces": int(flap.sum()), "faces": int(seg.n_faces)}


def sphere_metric(design, state, *, target_radius: float | None = None, mesh=None,
                  flap_mm: float | None = None) -> dict:
    """The sphere metric of a rotational design's state (module docstring): ``fit_radius_mm``,
    ``fit_centre_z_mm``, ``target_radius_mm``, ``target_centre_z_mm``, ``rms_mm``, ``max_mm``,
    ``rms_rel``, ``max_rel`` (over the radius), ``ruling_bound_rel`` (:func:`ruling_bound`
    at the target's centre: the least ``max_rel`` any radius could give these rulings),
    ``flap_faces``, ``faces``. ``target_radius``
    None: the target is the fitted sphere itself."""
    mesh = mesh if mesh is not None else design.segment(state).mesh()
    flap = flap_faces(design, state, mesh=mesh, flap_mm=flap_mm)
    pts, counts = visible_points(design, state, mesh=mesh, flap=flap)
    c_fit, r_fit = fit_sphere(pts, on_axis=True)
    if target_radius is None:
        c_t, r_t = c_fit, r_fit
    else:
        c_t, r_t = fit_sphere(pts, on_axis=True, radius=float(target_radius))
    d = sphere_distance(pts, c_t, r_t)
    rms, top = float(np.sqrt(np.mean(d ** 2))), float(d.max())
    return {"fit_radius_mm": r_fit, "fit_centre_z_mm": float(c_fit[2]), "target_radius_mm": r_t,
            "target_centre_z_mm": float(c_t[2]), "rms_mm": rms, "max_mm": top,
            "rms_rel": rms / r_t, "max_rel": top / r_t,
            "ruling_bound_rel": ruling_bound(design, state, c_t, mesh=mesh, flap=flap), **counts}


def chord_bound(theta) -> np.ndarray:
    """``tan^2(theta / 4)``: the least largest distance, over the sphere's radius, of the
    points of a straight segment whose ends subtend ``theta`` (radians, 0..pi) at the
    sphere's centre, for every radius. Proof: with ends at distances a, b <= rho from the
    centre, the segment's point on the bisector of the angle lies at
    ``2ab cos(theta/2) / (a + b) <= rho cos(theta/2)``; all points within R +- d of the
    centre need ``(R + d) cos(theta/2) >= R - d``, i.e. ``d / R >= tan^2(theta / 4)``; a
    chord of a sphere of radius rho, seen from its centre, reaches it (R = rho (1 + cos) / 2)."""
    return np.tan(np.asarray(theta, dtype=float) / 4.0) ** 2


def lune_bound(n: int, parts: int = 1) -> float:
    """:func:`chord_bound` of a lune of angle 2 pi / n whose surface holds a straight ruling
    from one edge to the other in the equator's plane (e.g. the horizontal rulings of an
    n-gonal sweep, ori-revo's smooth limit), or across each of ``parts`` equal parts when
    creases divide it along meridians: ``tan^2(pi / (2 n parts))``. 7.2 % for n = 6, 10.6 %
    for 5, 4.0 % for 8; 1.7 %, 2.5 % and 1.0 % with one crease along the lune's middle."""
    if n < 2 or parts < 1:
        raise ValueError(f"expected n >= 2 and parts >= 1, got {n} and {parts}")
    return float(chord_bound(2.0 * math.pi / (n * parts)))


def ruling_bound(design, state, centre, *, mesh=None, flap_mm: float | None = None,
                 flap: np.ndarray | None = None) -> float:
    """The largest :func:`chord_bound` of a ruling of segment 0's visible faces (its ends'
    angle at ``centre``): no sphere centred there has all the visible surfaces within a
    smaller share of its radius (a lower bound on :func:`sphere_metric`'s ``max_rel`` with
    that centre, up to the metric's sampling, which has the rulings' ends but not their
    middles). ``flap``: :func:`flap_faces` when at hand."""
    seg, p0 = _segment(design, state, mesh)
    flap = flap if flap is not None else flap_faces(design, state, mesh=seg, flap_mm=flap_mm)
    o, fi = seg.face_offsets, seg.face_indices
    seen = set()
    for f in np.flatnonzero(~flap):
        ring = fi[o[f]:o[f + 1]].tolist()
        seen.update((min(a, b), max(a, b)) for a, b in zip(ring, ring[1:] + ring[:1]))
    e = seg.edges[seg.edge_kind == "ruling"]
    e = np.array([r for r in e.tolist() if (min(r), max(r)) in seen]).reshape(-1, 2)
    if not len(e):
        return 0.0
    u, v = p0[e[:, 0]] - centre, p0[e[:, 1]] - centre
    cos = np.einsum("ij,ij->i", u, v) / np.maximum(np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-300)
    return float(chord_bound(np.arccos(np.clip(cos, -1.0, 1.0))).max())


def motion_sphere_rows(motion, *, target_radius: float | None = None) -> list[dict | None]:
    """:func:`sphere_metric` of every frame of a :class:`~curvedfold.rotational.RotationalMotion`
    (None for the flat frame, which is no sphere)."""
    out = []
    for frame in motion.frames:
        if not np.any(frame.state.alpha):
            out.append(None)
            continue
        out.append(sphere_metric(motion.design, frame.state, target_radius=target_radius,
                                 mesh=frame.segment.mesh()))
    return out
