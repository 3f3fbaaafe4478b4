"""Mesh hygiene (curvedfold.hygiene): what consumers that merge, drop and triangulate need."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

import curvedfold as cf
from curvedfold import hygiene
from curvedfold.developability import face_isometry
from curvedfold.exchange import to_bytes
from curvedfold.mesh import Mesh


def square_mesh(slit: bool = False) -> Mesh:
    """A 10 mm square folded along x = 5 (a valley of 2 x 30 degrees), the crease's middle
    vertex in the middle of a straight side of each face. With ``slit`` the crease's lower
    half is open: the right face has its own vertex at (5, 0), so that half has a face on one
    side only, twice."""
    a = np.radians(30)
    p2 = [[0, 0], [5, 0], [10, 0], [10, 10], [5, 10], [0, 10], [5, 5]]
    p3 = [[5 - 5 * np.cos(a), 0, 5 * np.sin(a)], [5, 0, 0], [5 + 5 * np.cos(a), 0, 5 * np.sin(a)],
          [5 + 5 * np.cos(a), 10, 5 * np.sin(a)], [5, 10, 0], [5 - 5 * np.cos(a), 10, 5 * np.sin(a)], [5, 5, 0]]
    faces = [[0, 1, 6, 4, 5], [1, 2, 3, 4, 6]]
    edges = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 6], [6, 4]]
    assign = ["B"] * 6 + ["V", "V"]
    if slit:  # the right side of the crease's lower half is a separate vertex 7 at (5, 0)
        p2 += [[5, 0]]
        p3 += [[5, 0, 0]]
        faces = [[0, 1, 6, 4, 5], [7, 2, 3, 4, 6]]
        edges = [[0, 1], [7, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 6], [6, 4], [7, 6]]
        assign = ["B"] * 6 + ["V", "V", "V"]
    flat = np.concatenate(faces)
    return Mesh(
        vertices_2d=np.array(p2, float), vertices_3d=np.array(p3, float), face_indices=flat,
        face_offsets=np.r_[0, np.cumsum([len(f) for f in faces])], face_side=np.array(["L", "R"]),
        face_crease=np.zeros(2, int), face_kind=np.array(["flat", "flat"]),
        face_plane=np.array([f[:3] for f in faces]), face_between_rulings=np.zeros(2, bool),
        edges=np.array(edges), edge_assignment=np.array(assign),
        edge_kind=np.array(["outline" if s == "B" else "crease" for s in assign]),
        edge_crease=np.array([-1 if s == "B" else 0 for s in assign]),
        edge_fold_angle=np.array([60.0 if s == "V" else 0.0 for s in assign]),
        vertex_interior=np.array([False] * 6 + [True] * (len(p2) - 6)))


def test_straight_corners_are_triangulated_without_zero_area_triangles():
    mesh = square_mesh()
    before = hygiene.figures(mesh)
    assert before["straight_corners"] == 2
    clean = hygiene.clean(mesh)
    after = hygiene.figures(clean)
    assert set(clean.face_sizes) == {3} and clean.n_faces == 6
    assert after["straight_corners"] == 0 and after["thinnest_triangle_mm"] > 2.0
    assert after["droppable_vertices"] == 0 and after["one_face_creases"] == 0
    # the triangulation's edges are F, fold angle 0; the crease keeps its vertex and angle
    diag = clean.edge_kind == "diagonal"
    assert diag.sum() == 4 and set(clean.edge_assignment[diag]) == {"F"}
    assert np.all(clean.edge_fold_angle[diag] == 0)
    deg = np.bincount(clean.edges.ravel())
    assert deg[6] >= 4
    np.testing.assert_allclose(clean.vertices_3d, mesh.vertices_3d)
    assert face_isometry(clean).max() < 1e-12


def test_a_one_face_crease_becomes_a_cut():
    mesh = square_mesh(slit=True)
    assert hygiene.figures(mesh)["one_face_creases"] == 2
    clean = hygiene.clean(mesh)
    assert hygiene.figures(clean)["one_face_creases"] == 0
    slit = clean.edge_kind == "slit"
    assert slit.sum() == 2 and set(clean.edge_assignment[slit]) == {"B"}
    # the slit's sides stay separate vertices, however close (0 mm) they are
    assert len(clean.vertices_2d) == len(mesh.vertices_2d)


def test_short_edges_merge_without_moving_any_vertex_further_than_the_minimum():
    from pathlib import Path

    model = cf.load_spec(Path(cf.__file__).parent / "examples" / "three-creases.toml")
    mesh = model.mesh()
    f0 = hygiene.figures(mesh)
    assert f0["shortest_edge_mm"] < 0.1      # bunched ruling ends on the outline
    for m in (0.5, 1.0):
        clean = hygiene.clean(mesh, min_edge_mm=m)
        f1 = hygiene.figures(clean)
        assert f1["shortest_edge_mm"] >= m and f1["straight_corners"] == 0
        assert f1["droppable_vertices"] == 0 and f1["one_face_creases"] == 0
        # every vertex of the model is within the minimum of one of the file's
        from scipy.spatial import cKDTree

        d, _ = cKDTree(clean.vertices_2d).query(mesh.vertices_2d)
        assert d.max() < m
        # and the folded state stays isometric to its pattern (stated: 1e-3 mm)
        assert face_isometry(clean).max() < 1e-3
    assert hygiene.clean(mesh, min_edge_mm=0.0).n_faces >= mesh.n_faces


def test_flat_state_is_the_pattern_after_hygiene(one_crease):
    mesh = one_crease.mesh()
    flat_mesh = mesh.with_vertices_3d(np.c_[mesh.vertices_2d, np.zeros(len(mesh.vertices_2d))])
    clean = hygiene.clean(flat_mesh)
    np.testing.assert_allclose(clean.vertices_3d[:, :2], clean.vertices_2d, atol=1e-12)
    assert np.all(clean.vertices_3d[:, 2] == 0)


def test_fold_and_svg_files_carry_the_hygienic_mesh(one_crease, tmp_path):
    doc = json.loads(to_bytes(one_crease, "fold"))
    p = np.asarray(doc["vertices_coords"])
    e = np.asarray(doc["edges_vertices"])
    assert np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1).min() >= 0.5
    assert doc["curvedfold:min_edge_mm"] == 0.5
    assert all(len(f) == 3 for f in doc["faces_vertices"])
    doc1 = json.loads(to_bytes(one_crease, "fold", min_edge_mm=1.0))
    p1, e1 = np.asarray(doc1["vertices_coords"]), np.asarray(doc1["edges_vertices"])
    assert np.linalg.norm(p1[e1[:, 0]] - p1[e1[:, 1]], axis=1).min() >= 1.0
    svg = to_bytes(one_crease, "svg").decode()
    assert svg.count("<line ") == len(e)


def test_every_edge_folds_to_its_own_dihedral_angle_in_the_folded_state(one_crease):
    """The file's fold angles are its folded state's: a consumer that folds every edge to its
    edges_foldAngle (Origami Simulator; F edges to 0) rests in curvedfold's 3D. The rulings carry
    the surfaces' bending (about 0.7 degrees each on one-crease) and are M/V with that angle,
    kind still "ruling"; the sign of every fold angle matches its assignment (FOLD)."""
    doc = json.loads(to_bytes(one_crease, "fold"))
    mesh = hygiene.clean(one_crease.mesh())
    angle = hygiene.dihedral_angles(mesh)
    fold = np.asarray(doc["edges_foldAngle"])
    asg = np.asarray(doc["edges_assignment"])
    kind = np.asarray(doc["curvedfold:edges_kind"])
    inner = asg != "B"
    assert np.isfinite(angle[inner]).all()
    crease = kind == "crease"
    # a crease keeps 2 alpha of the smooth model: the discrete dihedral is within 0.1 deg (0.06 at
    # the half-length end segments, 0.003 elsewhere)
    assert np.abs(fold[crease] - angle[crease]).max() < 0.1
    rest = inner & ~crease
    bent = rest & (asg != "F")
    assert np.abs(fold[bent] - angle[bent]).max() < 1e-9
    assert np.abs(angle[rest & (asg == "F")]).max() < hygiene.FLAT_DEG
    ruling = kind == "ruling"
    assert set(asg[ruling]) == {"M", "V"} and 0.5 < np.abs(fold[ruling]).mean() < 1.0
    assert (fold[asg == "M"] < 0).all() and (fold[asg == "V"] > 0).all() and (fold[asg == "F"] == 0).all()


def test_cli_min_edge_option(tmp_path):
    from pathlib import Path

    from curvedfold.cli import main

    spec = Path(cf.__file__).parent / "examples" / "one-crease.toml"
    res = CliRunner().invoke(main, ["build", str(spec), "-o", str(tmp_path), "--format", "fold",
                                    "--min-edge", "2", "-q"])
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "one-crease.fold").read_text())
    p, e = np.asarray(doc["vertices_coords"]), np.asarray(doc["edges_vertices"])
    assert np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1).min() >= 2.0
    assert doc["curvedfold:min_edge_mm"] == 2.0
    bad = CliRunner().invoke(main, ["build", str(spec), "-o", str(tmp_path), "--min-edge", "-1"])
    assert bad.exit_code == 2


@pytest.mark.slow  # about 30 s: posing a rotational design
@pytest.mark.parametrize("n", [3])
def test_rotational_segments_become_one_sheet(n):
    from test_rotational import design, folded, posed  # the rotational tests' small designs

    d = design(n=n, samples=30)
    state = posed(d, folded())
    mesh = d.whole_mesh(state)
    assert hygiene.figures(mesh)["one_face_creases"] > 0
    welded = hygiene.weld(mesh)
    assert hygiene.figures(welded)["one_face_creases"] == 0
    boundary = welded.edge_kind == "boundary"
    assert boundary.any() and set(welded.edge_assignment[boundary]) <= {"M", "V"}
    # one connected sheet
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nv = len(welded.vertices_2d)
    g = coo_matrix((np.ones(len(welded.edges)), (welded.edges[:, 0], welded.edges[:, 1])), shape=(nv, nv))
    assert connected_components(g, directed=False)[0] == 1
    # shared vertices at the midpoint of their positions on the segments
    assert welded.shared
    for v, ps in welded.shared.items():
        np.testing.assert_allclose(welded.vertices_3d[v], ps.mean(0), atol=1e-12)
    clean = hygiene.clean(mesh)
    f = hygiene.figures(clean)
    assert f["one_face_creases"] == 0 and f["droppable_vertices"] == 0 and f["shortest_edge_mm"] >= 0.5
