"""Mesh hygiene: crease patterns that real consumers fold and cut (DESIGN.md, Mesh hygiene).

Origami Simulator, cutters and the FOLD library read curvedfold's SVG and FOLD files. They
merge vertices closer than a few tenths of a millimetre, drop a vertex with two edges that
turn by less than about 8 degrees, triangulate every face themselves (a vertex in the middle
of a straight side becomes a zero-area triangle), and make a crease only where an M/V edge has
a face on each side. :func:`clean` makes a mesh that survives all of that, in four steps,
each a function of its own:

1. :func:`weld` -- one sheet. The rotational designs' segments share their boundary creases in
   the crease pattern: coincident boundary vertices become one, a vertex of one side lying on
   an edge of the other is inserted there, so every boundary crease has a face on each side.
   In the folded state the neighbours have a gap between them; a shared vertex is placed at
   the **midpoint** of its positions on the segments (each position of the separate-vertex
   model is kept in :attr:`Mesh.shared`, written to FOLD as a custom key).
2. :func:`cut_slits` -- a crease edge with a face on one side only (the slit of an added
   crease that ends on a flat face) becomes a cut: a ``B`` edge of kind ``"slit"``, its two
   sides separate vertices (never a one-face crease).
3. :func:`merge_short_edges` -- no edge shorter than ``min_edge_mm`` (0.5 mm by default): its
   two ends become one vertex, the one that matters more staying where it is (a crease end on
   the outline, then another crease vertex, a corner of the paper, a ruling end on the
   outline), with its own 2D and 3D positions, so the faces around it stay isometric to the
   pattern up to the distance moved times the bending there.
4. :func:`triangulate` -- every face split into triangles by ``F`` edges (kind
   ``"diagonal"``, fold angle 0), choosing among all triangulations of the face the one whose
   thinnest triangle is thickest (largest smallest altitude), so no straight corner gives a
   zero-area triangle, no nearly straight vertex is left with two edges, and no sliver is made
   that the face's own shape does not force.
5. :func:`bend_angles` -- every edge that is flat in the pattern but bent in the folded state
   (a ruling: the surface between two rulings is a plane, so the surface's bending is carried
   by the ruling edges, a fraction of a degree each) gets its 3D dihedral angle as its fold
   angle and ``M`` or ``V`` by its sign (FOLD: the sign of a fold angle matches its
   assignment); its kind stays (``"ruling"``, ``"diagonal"``). An edge bent by less than
   FLAT_DEG stays ``F`` with fold angle 0. So every edge's fold angle is the folded state's own dihedral angle, and
   a consumer that folds to the file's angles (Origami Simulator) has curvedfold's folded state
   as a rest state; written ``F``, Origami Simulator pulls the rulings flat (target angle 0).

:func:`figures` measures what the steps are for: shortest edge, smallest face angle, thinnest
triangle, straight corners, droppable vertices, one-face creases.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .mesh import Mesh

__all__ = ["MIN_EDGE_MM", "FLAT_DEG", "clean", "weld", "cut_slits", "merge_short_edges", "triangulate",
           "bend_angles", "dihedral_angles", "figures"]

#: the default shortest edge of an exported crease pattern, mm (Origami Simulator merges SVG
#: vertices closer than 0.3 mm, and its solver's time step follows the shortest edge)
MIN_EDGE_MM = 0.5
#: coincident vertices of neighbouring rotational segments, mm
WELD_MM = 1e-6
#: a vertex with two edges turning by less than this (degrees) is dropped by Origami
#: Simulator (|cos + 1| < 0.01, about 8.1 degrees); corners straighter than this are "straight"
STRAIGHT_DEG = 10.0
#: an edge of the pattern bent by less than this in the folded state (degrees) is flat: F, 0
FLAT_DEG = 1e-3


def clean(mesh: Mesh, *, min_edge_mm: float = MIN_EDGE_MM) -> Mesh:
    """The mesh as consumers need it: welded, slits cut, short edges merged, triangulated, and
    every bent edge's fold angle its dihedral angle in the folded state."""
    return bend_angles(triangulate(merge_short_edges(cut_slits(weld(mesh)), min_edge_mm=min_edge_mm)))


# -- helpers -------------------------------------------------------------------------------

def _rings(mesh: Mesh) -> list[list[int]]:
    return [list(map(int, r)) for r in mesh.faces]


def _edge_faces(rings) -> dict[tuple[int, int], list[int]]:
    out: dict[tuple[int, int], list[int]] = {}
    for f, r in enumerate(rings):
        for a, b in zip(r, r[1:] + r[:1]):
            out.setdefault((min(a, b), max(a, b)), []).append(f)
    return out


def _rebuild(mesh: Mesh, rings, target: np.ndarray, vertices_2d, vertices_3d, edges, edge_rows,
             shared=None) -> Mesh:
    """A mesh with vertex ``v`` replaced by ``target[v]`` everywhere, unused vertices dropped,
    degenerate faces and edges dropped, duplicated edges kept once."""
    n_v = len(vertices_2d)
    new_rings, keep_face = [], []
    for r in rings:
        t = [int(target[v]) for v in r]
        t = [v for i, v in enumerate(t) if v != t[i - 1]] if len(t) > 1 else t
        if len(t) >= 3 and len(set(t)) == len(t):
            new_rings.append(t)
            keep_face.append(True)
        else:
            keep_face.append(False)
    keep_face = np.array(keep_face, dtype=bool)
    e = target[edges]
    # an edge made twice (the two sides of a collapsed face): a crease where it has a face on
    # each side, the outline where it has one (the face between crease and outline is gone)
    n_faces = _edge_faces(new_rings)
    inner = {"M": 0, "V": 0, "F": 1, "B": 2}
    outer = {"B": 0, "M": 1, "V": 1, "F": 2}
    order = np.argsort([(inner if len(n_faces.get((min(a, b), max(a, b)), ())) > 1 else outer).get(s, 3)
                        for s, (a, b) in zip(mesh.edge_assignment[edge_rows], e)], kind="stable")
    seen, keep_edge = set(), []
    for k in order:
        a, b = int(e[k, 0]), int(e[k, 1])
        key = (min(a, b), max(a, b))
        if a != b and key not in seen:
            seen.add(key)
            keep_edge.append(k)
    keep_edge = np.sort(np.array(keep_edge, dtype=np.int64))
    used = np.zeros(n_v, dtype=bool)
    for r in new_rings:
        used[r] = True
    used[e[keep_edge].ravel()] = True
    remap = np.cumsum(used) - 1
    rows = edge_rows[keep_edge]
    fp = target[mesh.face_plane[keep_face]]
    plane = np.array([_plane_of(fp_i, r) for fp_i, r in zip(fp, new_rings)], dtype=np.int64).reshape(-1, 3)
    if shared:
        shared = {int(remap[target[v]]): p for v, p in shared.items() if used[target[v]]}
    return Mesh(
        vertices_2d=vertices_2d[used], vertices_3d=vertices_3d[used],
        face_indices=remap[np.concatenate(new_rings)].astype(np.int64) if new_rings else np.zeros(0, np.int64),
        face_offsets=np.r_[0, np.cumsum([len(r) for r in new_rings])].astype(np.int64),
        face_side=mesh.face_side[keep_face], face_crease=mesh.face_crease[keep_face],
        face_kind=mesh.face_kind[keep_face], face_plane=remap[plane],
        face_between_rulings=mesh.face_between_rulings[keep_face],
        edges=remap[e[keep_edge]].astype(np.int64), edge_assignment=mesh.edge_assignment[rows],
        edge_kind=mesh.edge_kind[rows], edge_crease=mesh.edge_crease[rows],
        edge_fold_angle=mesh.edge_fold_angle[rows],
        vertex_interior=_interior(mesh.vertex_interior, target, n_v)[used], shared=shared)


def _interior(interior, target, n_v):
    out = np.ones(n_v, dtype=bool)
    np.logical_and.at(out, target, interior)
    return out


def _plane_of(fp, ring) -> list[int]:
    """The face's plane vertices, three distinct ones of the face."""
    fp = [int(v) for v in fp]
    if len(set(fp)) == 3 and all(v in ring for v in fp):
        return fp
    out = [v for v in dict.fromkeys(fp) if v in ring]
    out += [v for v in ring if v not in out]
    return out[:3]


# -- 1. weld -----------------------------------------------------------------------------

def weld(mesh: Mesh, *, tol: float = WELD_MM) -> Mesh:
    """Neighbouring pieces joined along their ``"boundary"`` creases (rotational segments).

    Only one-face M/V edges of kind ``"boundary"`` take part. A vertex of one side lying on an
    edge of the other (closer than ``tol`` in 2D) is inserted into that edge's face, so the
    side gains a vertex; coincident vertices become one. A shared vertex's 3D position is the
    midpoint (mean) of its positions on the pieces (on a piece where it was inserted, the point
    of that piece's 3D edge at the same fraction); the separate positions are kept in
    :attr:`Mesh.shared` (vertex -> (k, 3) positions)."""
    rings = _rings(mesh)
    ef = _edge_faces(rings)
    e = mesh.edges
    one = np.array([len(ef.get((min(a, b), max(a, b)), ())) == 1 for a, b in e], dtype=bool)
    open_ = np.flatnonzero(one & (mesh.edge_kind == "boundary") & np.isin(mesh.edge_assignment, ["M", "V"]))
    if not len(open_):
        return mesh
    from scipy.spatial import cKDTree

    p2, p3 = mesh.vertices_2d, mesh.vertices_3d
    cand = np.unique(e[open_])
    tree = cKDTree(p2[cand])
    extra: dict[int, list[np.ndarray]] = {}
    new_edges, new_rows, drop = [], [], set()
    for k in open_:
        a, b = int(e[k, 0]), int(e[k, 1])
        d = p2[b] - p2[a]
        length = float(np.hypot(*d))
        if length <= tol:
            continue
        near = cand[tree.query_ball_point((p2[a] + p2[b]) / 2, length / 2 + tol)]
        t = (p2[near] - p2[a]) @ d / length ** 2
        off = np.abs((p2[near, 0] - p2[a, 0]) * d[1] - (p2[near, 1] - p2[a, 1]) * d[0]) / length
        inside = (off < tol) & (t * length > tol) & ((1 - t) * length > tol)
        if not inside.any():
            continue
        order = np.argsort(t[inside])
        mids, ts = near[inside][order], t[inside][order]
        for v, tv in zip(mids, ts):
            extra.setdefault(int(v), []).append(p3[a] + tv * (p3[b] - p3[a]))
        chain = [a, *map(int, mids), b]
        f = ef[(min(a, b), max(a, b))][0]
        r = rings[f]
        i = next(i for i in range(len(r)) if {r[i], r[(i + 1) % len(r)]} == {a, b})
        ins = chain[1:-1] if r[i] == a else chain[-2:0:-1]
        rings[f] = r[: i + 1] + ins + r[i + 1:]
        drop.add(k)
        for u, w in zip(chain, chain[1:]):
            new_edges.append((u, w))
            new_rows.append(k)
    rows = np.r_[[k for k in range(len(e)) if k not in drop], new_rows].astype(np.int64)
    edges = np.vstack([e[[k for k in range(len(e)) if k not in drop]], np.array(new_edges, dtype=np.int64).reshape(-1, 2)])
    # coincident vertices -> one (the lowest index), 3D at the mean of every position
    parent = np.arange(len(p2))
    for i, j in tree.query_pairs(tol):
        ri, rj = _find(parent, cand[i]), _find(parent, cand[j])
        parent[max(ri, rj)] = min(ri, rj)
    target = np.array([_find(parent, v) for v in range(len(p2))])
    members: dict[int, list[np.ndarray]] = {}
    for v in np.unique(np.r_[cand]):
        members.setdefault(int(target[v]), []).append(p3[v])
        members[int(target[v])] += extra.get(int(v), [])
    v3 = p3.copy()
    shared = dict(mesh.shared or {})
    for v, ps in members.items():
        if len(ps) > 1:
            ps = np.array(ps)
            v3[v] = ps.mean(0)
            shared[v] = ps
    return _rebuild(mesh, rings, target, p2, v3, edges, rows, shared=shared)


def _find(parent, v):
    while parent[v] != v:
        parent[v] = parent[parent[v]]
        v = parent[v]
    return v


# -- 2. slits ----------------------------------------------------------------------------

def cut_slits(mesh: Mesh) -> Mesh:
    """Every M/V edge with a face on one side only becomes a cut (``B``, kind ``"slit"``)."""
    ef = _edge_faces(_rings(mesh))
    one = np.array([len(ef.get((min(a, b), max(a, b)), ())) < 2 for a, b in mesh.edges], dtype=bool)
    slit = one & np.isin(mesh.edge_assignment, ["M", "V"])
    if not slit.any():
        return mesh
    return replace(mesh, edge_assignment=np.where(slit, "B", mesh.edge_assignment),
                   edge_kind=np.where(slit, "slit", mesh.edge_kind),
                   edge_fold_angle=np.where(slit, 0.0, mesh.edge_fold_angle),
                   edge_crease=np.where(slit, -1, mesh.edge_crease))


# -- 3. short edges ----------------------------------------------------------------------

def _vertex_rank(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """How much a vertex matters, and which vertices are corners of the paper.

    Rank 4 a crease end on the outline, 3 another crease vertex, 2 a paper corner, 1 another
    outline vertex (a ruling end), 0 other. A vertex on a crease is shared by the faces on both
    sides of a fold, and its 3D position is right for both; a corner's or a ruling end's only
    for the faces on its own side. So a crease vertex stays where it is and the other vertex
    comes to it (the outline then cuts a corner or dents by less than the minimum edge); the
    other way round the faces across the crease would be off by the distance times the fold
    angle."""
    n = len(mesh.vertices_2d)
    e, asg, kind = mesh.edges, mesh.edge_assignment, mesh.edge_kind
    outline = asg == "B"
    crease = np.isin(asg, ["M", "V"])
    on_out = np.zeros(n, bool)
    on_out[e[outline].ravel()] = True
    on_crease = np.zeros(n, bool)
    on_crease[e[crease].ravel()] = True
    # corners: an outline vertex whose two outline edges turn
    corner = np.zeros(n, bool)
    ob = e[outline & (kind != "slit")]
    nb: dict[int, list[int]] = {}
    for a, b in ob:
        nb.setdefault(int(a), []).append(int(b))
        nb.setdefault(int(b), []).append(int(a))
    p = mesh.vertices_2d
    for v, (u, w, *_) in ((v, ns) for v, ns in nb.items() if len(ns) >= 2):
        d1, d2 = p[u] - p[v], p[w] - p[v]
        c = d1 @ d2 / (np.linalg.norm(d1) * np.linalg.norm(d2) + 1e-300)
        corner[v] = c > -np.cos(np.radians(1.0))
    rank = np.select([on_crease & on_out, on_crease, corner, on_out], [4, 3, 2, 1], 0)
    return rank, corner


def merge_short_edges(mesh: Mesh, *, min_edge_mm: float = MIN_EDGE_MM) -> Mesh:
    """No edge shorter than ``min_edge_mm`` (2D). Vertices joined by short edges form groups;
    in each group the vertices are taken in order of importance (see the module docstring,
    then by index) and one is kept unless a kept vertex of its group lies closer than
    ``min_edge_mm``, in which case it becomes that (nearest) kept vertex, which keeps its 2D and
    3D positions. So no vertex moves by more than ``min_edge_mm`` (a run of bunched ruling ends
    thins out to one every ``min_edge_mm`` instead of collapsing whole). Slit edges are never
    collapsed (their sides stay apart); two paper corners closer than that stay."""
    if min_edge_mm <= 0:
        return mesh
    e, p2 = mesh.edges, mesh.vertices_2d
    length = np.linalg.norm(p2[e[:, 0]] - p2[e[:, 1]], axis=1)
    short = np.flatnonzero((length < min_edge_mm) & (mesh.edge_kind != "slit"))
    if not len(short):
        return mesh
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(p2)
    graph = coo_matrix((np.ones(len(short)), (e[short, 0], e[short, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    rank, corner = _vertex_rank(mesh)
    target = np.arange(n)
    in_short = np.zeros(n, dtype=bool)
    in_short[e[short].ravel()] = True
    groups: dict[int, list[int]] = {}
    for v in np.flatnonzero(in_short):
        groups.setdefault(int(label[v]), []).append(int(v))
    for members in groups.values():
        kept: list[int] = []
        for v in sorted(members, key=lambda v: (-rank[v], v)):
            if kept:
                d = np.linalg.norm(p2[kept] - p2[v], axis=1)
                j = int(np.argmin(d))
                if d[j] < min_edge_mm and not (corner[v] and corner[kept[j]]):
                    target[v] = kept[j]
                    continue
            kept.append(v)
    return _rebuild(mesh, _rings(mesh), target, p2, mesh.vertices_3d, e, np.arange(len(e)),
                    shared=mesh.shared)


# -- 4. triangulation --------------------------------------------------------------------

def _altitudes(p, i, j, k):
    """Smallest altitude of triangles (p[i], p[j], p[k]) (signed: negative if clockwise)."""
    a, b, c = p[i], p[j], p[k]
    cross = (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
    longest = np.maximum(np.maximum(np.hypot(*(b - a).T), np.hypot(*(c - b).T)), np.hypot(*(a - c).T))
    return cross / np.maximum(longest, 1e-300)


def _best_triangulation(p: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles (local indices) of the counter-clockwise polygon ``p (n, 2)`` maximising the
    smallest altitude, by dynamic programming over the diagonals (n^3 / 6 triangles)."""
    n = len(p)
    if n == 3:
        return [(0, 1, 2)]
    ii, jj, kk = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    q = np.full((n, n, n), -np.inf)  # q[i, j, k]: triangle (i, k, j), i < k < j
    ok = (ii < kk) & (kk < jj)
    q[ok] = _altitudes(p, ii[ok], kk[ok], jj[ok])
    # a triangle holding another vertex of the polygon is not part of a triangulation
    if n > 4:   # every usable triangle against every vertex, a chunk of triangles at a time
        ti, tj, tk = np.nonzero(ok & (q > 0))
        others = np.arange(n)
        step = max(1, (1 << 18) // n)
        for s in range(0, len(ti), step):
            i, j, k = ti[s:s + step], tj[s:s + step], tk[s:s + step]
            inside = (others != i[:, None]) & (others != j[:, None]) & (others != k[:, None])
            for u, w in ((i, k), (k, j), (j, i)):
                cr = ((p[w, 0] - p[u, 0])[:, None] * (p[None, :, 1] - p[u, 1][:, None])
                      - (p[w, 1] - p[u, 1])[:, None] * (p[None, :, 0] - p[u, 0][:, None]))
                inside &= cr > 1e-12
            bad = inside.any(axis=1)
            q[i[bad], j[bad], k[bad]] = -np.inf
    best = np.full((n, n), np.inf)
    arg = np.zeros((n, n), dtype=int)
    for i in range(n - 1):
        best[i, i + 1] = np.inf
    for span in range(2, n):
        for i in range(n - span):
            j = i + span
            ks = np.arange(i + 1, j)
            vals = np.minimum(np.minimum(best[i, ks], best[ks, j]), q[i, j, ks])
            m = int(np.argmax(vals))
            best[i, j], arg[i, j] = vals[m], ks[m]
    out: list[tuple[int, int, int]] = []
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        k = arg[i, j]
        out.append((i, k, j))
        stack += [(i, k), (k, j)]
    return out


def triangulate(mesh: Mesh) -> Mesh:
    """Every face of more than three vertices split into triangles by new ``F`` edges (kind
    ``"diagonal"``, fold angle 0); face labels copied to each triangle. 2D and 3D positions are
    unchanged."""
    sizes = mesh.face_sizes
    if not len(sizes) or sizes.max() <= 3:
        return mesh
    rings = _rings(mesh)
    p2 = mesh.vertices_2d
    tris, src, diag = [], [], []
    for f, r in enumerate(rings):
        for a, b, c in (_best_triangulation(p2[r]) if len(r) > 3 else [(0, 1, 2)]):
            tris.append((r[a], r[b], r[c]))
            src.append(f)
            for u, w in ((a, b), (b, c), (a, c)):
                if (w - u) % len(r) not in (1, len(r) - 1):
                    diag.append((min(r[u], r[w]), max(r[u], r[w])))
    diag = np.array(sorted(set(diag)), dtype=np.int64).reshape(-1, 2)
    src = np.array(src, dtype=np.int64)
    tris = np.array(tris, dtype=np.int64)
    n_d = len(diag)
    return replace(
        mesh, face_indices=tris.ravel(), face_offsets=np.arange(0, 3 * len(tris) + 1, 3, dtype=np.int64),
        face_side=mesh.face_side[src], face_crease=mesh.face_crease[src], face_kind=mesh.face_kind[src],
        face_plane=tris, face_between_rulings=mesh.face_between_rulings[src],
        edges=np.vstack([mesh.edges, diag]),
        edge_assignment=np.r_[mesh.edge_assignment, np.full(n_d, "F")],
        edge_kind=np.r_[mesh.edge_kind, np.full(n_d, "diagonal")],
        edge_crease=np.r_[mesh.edge_crease, np.full(n_d, -1)].astype(np.int64),
        edge_fold_angle=np.r_[mesh.edge_fold_angle, np.zeros(n_d)])


# -- 5. bend angles ----------------------------------------------------------------------

def dihedral_angles(mesh: Mesh) -> np.ndarray:
    """The fold angle (degrees, FOLD's sign: positive valley, negative mountain) of every edge
    in the folded state: the signed angle between the 3D normals of its two faces (oriented
    counter-clockwise in the pattern), NaN for an edge without a face on each side. A face's
    normal is that of its first three vertices (the faces are triangles after
    :func:`triangulate`)."""
    rings = _rings(mesh)
    p = mesh.vertices_3d
    left: dict[tuple[int, int], int] = {}
    for f, r in enumerate(rings):
        for a, b in zip(r, r[1:] + r[:1]):
            left[(a, b)] = f
    tri = np.array([r[:3] for r in rings], dtype=np.int64).reshape(-1, 3)
    n = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    out = np.full(len(mesh.edges), np.nan)
    for k, (a, b) in enumerate(mesh.edges.tolist()):
        f1, f2 = left.get((a, b)), left.get((b, a))
        if f1 is None or f2 is None:
            continue
        e = p[b] - p[a]
        e = e / max(float(np.linalg.norm(e)), 1e-300)
        # the face left of a->b turning towards the face right of it: positive = valley
        out[k] = -np.degrees(np.arctan2(np.cross(n[f1], n[f2]) @ e, n[f1] @ n[f2]))
    return out


def bend_angles(mesh: Mesh, *, flat_deg: float = FLAT_DEG) -> Mesh:
    """Every ``F`` edge with a face on each side gets its dihedral angle in the folded state
    (:func:`dihedral_angles`) as its fold angle, and ``M``/``V`` by the sign, where it is bent
    by ``flat_deg`` or more; its kind is kept (``"ruling"``, ``"diagonal"``: a diagonal of a
    face that is not planar in the folded state, up to 5 degrees where short edges were
    merged near the creases of three-creases and added-optimize, carries that bend too)."""
    if not len(mesh.edges):
        return mesh
    angle = dihedral_angles(mesh)
    bent = (mesh.edge_assignment == "F") & np.isfinite(angle) & (np.abs(np.nan_to_num(angle)) >= flat_deg)
    if not bent.any():
        return mesh
    return replace(mesh, edge_assignment=np.where(bent, np.where(angle < 0, "M", "V"), mesh.edge_assignment),
                   edge_fold_angle=np.where(bent, angle, mesh.edge_fold_angle))


# -- figures -----------------------------------------------------------------------------

def figures(mesh: Mesh) -> dict:
    """What hygiene is for, measured on a mesh's crease pattern (2D):

    ``shortest_edge_mm``; ``smallest_angle_deg`` (any face corner); ``thinnest_triangle_mm``
    (smallest altitude of the triangles a consumer makes: the mesh's own triangulation);
    ``straight_corners`` (face corners within STRAIGHT_DEG of 180 degrees);
    ``droppable_vertices`` (two edges turning by less than STRAIGHT_DEG); ``one_face_creases``
    (M/V edges without a face on each side)."""
    p = mesh.vertices_2d
    e = mesh.edges
    length = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)
    angles = []
    for r in mesh.faces:
        q = p[r]
        u, w = np.roll(q, 1, axis=0) - q, np.roll(q, -1, axis=0) - q
        cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
        angles.append(np.degrees(np.arctan2(np.abs(cross), (u * w).sum(1))))
    angles = np.concatenate(angles) if angles else np.zeros(0)
    t = mesh.triangles
    alt = _altitudes(p, t[:, 0], t[:, 1], t[:, 2]) if len(t) else np.zeros(0)
    deg = np.bincount(e.ravel(), minlength=len(p))
    droppable = 0
    for v in np.flatnonzero(deg == 2):
        u, w = e[(e == v).any(1)]
        a, b = (u[u != v][0], w[w != v][0])
        d1, d2 = p[a] - p[v], p[b] - p[v]
        c = d1 @ d2 / (np.linalg.norm(d1) * np.linalg.norm(d2))
        droppable += c < -np.cos(np.radians(STRAIGHT_DEG))
    ef = _edge_faces(_rings(mesh))
    mv = np.isin(mesh.edge_assignment, ["M", "V"])
    one = sum(len(ef.get((min(a, b), max(a, b)), ())) < 2 for (a, b) in e[mv])
    return {"shortest_edge_mm": float(length.min()) if len(length) else float("nan"),
            "smallest_angle_deg": float(angles.min()) if len(angles) else float("nan"),
            "thinnest_triangle_mm": float(np.abs(alt).min()) if len(alt) else float("nan"),
            "straight_corners": int((angles > 180.0 - STRAIGHT_DEG).sum()),
            "droppable_vertices": int(droppable), "one_face_creases": int(one)}
