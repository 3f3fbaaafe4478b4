"""Self-collision: faces of a folded mesh that pass through each other (thesis 10.2).

Broad phase: axis-aligned boxes of the mesh's triangles, sort and sweep
(:func:`curvedfold.broadphase.box_pairs`, chunked: memory linear in the mesh
whatever the number of candidate pairs). Narrow phase: the
separating-axis test for two triangles, vectorised over the candidate pairs,
with the two normals, the nine edge-edge cross products and the six in-plane
edge normals as axes (the last make coplanar and nearly coplanar pairs exact).
Two triangles collide when no axis separates them by more than ``tol``: a
pair that only touches does not count. Faces that share a vertex are
neighbours, not collisions, and two triangles of one face are never tested.
A cyclically symmetric model (the n segments of a rotational design) is tested as copy 0
against itself and against copies 1..n/2 only (:func:`cyclic_intersections`).
"""

from __future__ import annotations

import numpy as np

from .broadphase import box_pairs, box_pairs_between
from .geometry import cross
from .mesh import Mesh

__all__ = ["triangle_pairs_overlapping", "self_intersections", "cyclic_intersections", "cyclic_count",
           "box_pairs", "neighbour_face_keys"]


def _span(axis: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Projections of the three vertices of ``tri (M, 3, 3)`` on ``axis (M, 3)``: min, max."""
    d = [tri[:, v, 0] * axis[:, 0] + tri[:, v, 1] * axis[:, 1] + tri[:, v, 2] * axis[:, 2]
         for v in range(3)]
    return np.minimum(np.minimum(d[0], d[1]), d[2]), np.maximum(np.maximum(d[0], d[1]), d[2])


def _separated_on(axis, a, b, tol, scale):
    length = np.sqrt(np.einsum("ij,ij->i", axis, axis))
    usable = length > 1e-12 * scale**2
    unit = axis / np.where(usable, length, 1.0)[:, None]
    lo_a, hi_a = _span(unit, a)
    lo_b, hi_b = _span(unit, b)
    return usable & (np.maximum(lo_a - hi_b, lo_b - hi_a) > -tol)


def triangle_pairs_overlapping(a: np.ndarray, b: np.ndarray, *, tol: float) -> np.ndarray:
    """Whether triangles ``a[i]`` and ``b[i]`` (M, 3, 3) intersect by more than ``tol``, (M,).

    The axes are tried cheapest first (the two normals separate most pairs);
    only pairs not yet separated go on to the next axis.
    """
    scale = 1.0 + max(float(np.abs(a).max(initial=0.0)), float(np.abs(b).max(initial=0.0)))
    live = np.arange(len(a))
    ea_all = np.roll(a, -1, axis=1) - a
    eb_all = np.roll(b, -1, axis=1) - b
    na_all = cross(ea_all[:, 0], ea_all[:, 1])
    nb_all = cross(eb_all[:, 0], eb_all[:, 1])
    axes = [lambda ea, eb, na, nb: na, lambda ea, eb, na, nb: nb]
    axes += [lambda ea, eb, na, nb, i=i, j=j: cross(ea[:, i], eb[:, j]) for i in range(3) for j in range(3)]
    axes += [lambda ea, eb, na, nb, i=i: cross(na, ea[:, i]) for i in range(3)]
    axes += [lambda ea, eb, na, nb, i=i: cross(nb, eb[:, i]) for i in range(3)]
    for make in axes:
        if live.size == 0:
            break
        axis = make(ea_all[live], eb_all[live], na_all[live], nb_all[live])
        live = live[~_separated_on(axis, a[live], b[live], tol, scale)]
    hit = np.zeros(len(a), dtype=bool)
    hit[live] = True
    return hit


def neighbour_face_keys(mesh: Mesh) -> np.ndarray:
    """Sorted keys ``f * F + g`` (f < g) of the face pairs of ``mesh`` that share a vertex, (K,).

    Built per vertex from the faces around it, so memory is the number of such pairs
    (about 10 per face in a strip mesh), not faces times vertices.
    """
    n_faces = mesh.n_faces
    face = np.repeat(np.arange(n_faces, dtype=np.int64), mesh.face_sizes)
    vertex = np.asarray(mesh.face_indices, dtype=np.int64)
    order = np.lexsort((face, vertex))
    v_s, f_s = vertex[order], face[order]
    group_end = np.searchsorted(v_s, v_s, side="right")
    count = group_end - np.arange(len(v_s)) - 1
    n = int(count.sum())
    first = np.repeat(np.arange(len(v_s)), count)
    second = first + 1 + (np.arange(n) - np.repeat(np.cumsum(count) - count, count))
    a, b = f_s[first], f_s[second]
    keep = a != b
    a, b = a[keep], b[keep]
    return np.unique(np.minimum(a, b) * n_faces + np.maximum(a, b))


def _in_sorted(keys: np.ndarray, table: np.ndarray) -> np.ndarray:
    if len(table) == 0:
        return np.zeros(len(keys), dtype=bool)
    at = np.minimum(np.searchsorted(table, keys), len(table) - 1)
    return table[at] == keys


def _face_keys_hit(pa, owner_a, pb, owner_b, candidates, n_faces, tol, neighbours=None) -> np.ndarray:
    """Sorted unique keys ``f * n_faces + g`` of the face pairs whose triangles ``pa[i]`` and
    ``pb[j]`` pass through each other, over the candidate triangle pairs ``(i, j)`` (an
    iterable of (K, 2) arrays); with ``neighbours`` (one mesh: ``pa is pb``) the keys are
    ``f < g``, and faces in ``neighbours`` or equal are never tested."""
    found = []
    for pairs in candidates:
        fa, fb = owner_a[pairs[:, 0]], owner_b[pairs[:, 1]]
        if neighbours is not None:
            keys = np.minimum(fa, fb) * n_faces + np.maximum(fa, fb)
            test = (fa != fb) & ~_in_sorted(keys, neighbours)
            if not test.any():
                continue
            pairs, keys = pairs[test], keys[test]
        else:
            keys = fa * n_faces + fb
        hit = triangle_pairs_overlapping(pa[pairs[:, 0]], pb[pairs[:, 1]], tol=tol)
        found.append(np.unique(keys[hit]))
    return np.unique(np.concatenate(found)) if found else np.zeros(0, dtype=np.int64)


def _pairs_of(keys: np.ndarray, n_faces: int) -> np.ndarray:
    return np.stack([keys // n_faces, keys % n_faces], axis=1).astype(np.int64).reshape(-1, 2)


def self_intersections(mesh: Mesh, *, tol: float = 1e-9, chunk: int | None = None) -> np.ndarray:
    """Face pairs ``(f, g)``, f < g, of ``mesh`` whose 3D faces pass through each other, (K, 2).

    ``tol`` (mm) is how deep two faces must interpenetrate to count. Candidate triangle
    pairs come from :func:`box_pairs` ``chunk`` at a time; faces sharing a vertex
    (:func:`neighbour_face_keys`) and two triangles of one face are never tested.
    """
    p = mesh.vertices_3d[mesh.triangles]                          # (T, 3, 3)
    owner = np.asarray(mesh.triangle_face, dtype=np.int64)
    kw = {} if chunk is None else {"chunk": chunk}
    keys = _face_keys_hit(p, owner, p, owner, box_pairs(p.min(axis=1) - tol, p.max(axis=1) + tol, **kw),
                          mesh.n_faces, tol, neighbour_face_keys(mesh))
    return _pairs_of(keys, mesh.n_faces)


def cyclic_intersections(mesh: Mesh, copies: np.ndarray, *, tol: float = 1e-9,
                         chunk: int | None = None) -> dict[int, np.ndarray]:
    """Colliding face pairs of a model made of ``n`` copies of ``mesh`` that is cyclically
    symmetric (a rotational design: copy ``i + d`` lies to copy ``i`` as copy ``d`` to copy
    0, indices mod n), its copies sharing no vertex. ``copies (n, V, 3)``: the 3D vertices of
    each copy. Returns, for each offset ``d`` in 0..n//2, the face pairs ``(f, g)`` of copy 0
    (face f) and copy d (face g) that pass through each other deeper than ``tol`` (mm):
    within copy 0 as :func:`self_intersections` finds them (f < g), and between copy 0 and
    copy d. Only these n//2 + 1 pairs of copies are tested, each pruned by the copies'
    boxes and then by :func:`box_pairs_between` on the triangles' boxes; the whole model
    has :func:`cyclic_count` of them.
    """
    copies = np.asarray(copies, dtype=float)
    n = len(copies)
    tri = mesh.triangles
    owner = np.asarray(mesh.triangle_face, dtype=np.int64)
    n_faces = mesh.n_faces
    kw = {} if chunk is None else {"chunk": chunk}
    p0 = copies[0][tri]
    lo0, hi0 = p0.min(axis=1) - tol, p0.max(axis=1) + tol
    out = {0: _pairs_of(_face_keys_hit(p0, owner, p0, owner, box_pairs(lo0, hi0, **kw), n_faces, tol,
                                       neighbour_face_keys(mesh)), n_faces)}
    box0 = (lo0.min(axis=0), hi0.max(axis=0))
    for d in range(1, n // 2 + 1):
        pd = copies[d][tri]
        lo, hi = pd.min(axis=1) - tol, pd.max(axis=1) + tol
        if np.any(lo.min(axis=0) > box0[1]) or np.any(box0[0] > hi.max(axis=0)):
            out[d] = np.zeros((0, 2), dtype=np.int64)
            continue
        keys = _face_keys_hit(p0, owner, pd, owner, box_pairs_between(lo0, hi0, lo, hi, **kw), n_faces, tol)
        out[d] = _pairs_of(keys, n_faces)
    return out


def cyclic_count(pairs: dict[int, np.ndarray], n: int) -> int:
    """Colliding face pairs of the whole cyclic model of ``n`` copies from
    :func:`cyclic_intersections`' pairs: n times those within copy 0 and those between
    copies at offset d < n/2 (each such pair of copies occurs n times), n/2 times those at
    d = n/2 (n even: copy i and copy i + n/2 are the same pair as copy i + n/2 and copy i)."""
    return sum(len(v) * (n // 2 if 2 * d == n else n) for d, v in pairs.items())
