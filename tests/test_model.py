"""Meshes and developability: convergence orders, the sign trap, topology, crossings."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import curvedfold as cf
import curvedfold.model as model_module
from curvedfold.developability import face_flatness, face_isometry
from curvedfold.rulings import ruling_angles, segment_crossings
from designs import DESIGNS, make_crease


def figures(model):
    mesh = model.mesh()
    sel = mesh.face_between_rulings
    return face_isometry(mesh).max(), face_flatness(mesh)[sel].max()


def signed_area(p):
    return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])


@pytest.mark.parametrize("mode", list(DESIGNS))
@pytest.mark.parametrize("design", range(3))
def test_isometry_and_flatness_converge_at_second_order(mode, design, paper200):
    iso, flat = [], []
    for n in (41, 81):  # twice the vertices, half the step
        m = cf.FoldModel(paper200, (make_crease(mode, DESIGNS[mode][design], n),))
        assert m.report().crossings == 0
        i, f = figures(m)
        iso.append(i)
        flat.append(f)
    assert iso[0] / iso[1] >= 3.5, iso
    assert flat[0] / flat[1] >= 3.5, flat
    assert iso[1] < 1e-3 and flat[1] < 1e-3


def test_isometry_sees_a_wrong_sign_of_tau(paper200, monkeypatch):
    """The trap of DESIGN.md: a wrong sign keeps the angle sum small; isometry sees it."""
    def run(n):
        m = cf.FoldModel(paper200, (make_crease("2d", DESIGNS["2d"][0], n),))
        r = m.report()
        return r.angle_sum_max, r.isometry_max

    good = [run(n) for n in (51, 101)]
    monkeypatch.setattr(model_module, "ruling_angles", lambda k, t, a, d: ruling_angles(k, -t, a, d))
    wrong = [run(n) for n in (51, 101)]
    assert wrong[1][0] < 10 * good[1][0]          # the angle sum does not notice
    assert wrong[1][1] > 100 * good[1][1]         # isometry does
    assert wrong[0][1] / wrong[1][1] < 2.5        # and it is only first order
    assert good[0][1] / good[1][1] > 3.5


def test_report_of_the_bundled_design_meets_the_thesis_figures(one_crease):
    r = one_crease.report()
    assert r.angle_sum_max <= 8.8e-5 and r.flatness_max <= 0.0063
    assert r.ok and r.crossings == 0
    assert 30 < r.alpha_min_deg < r.alpha_max_deg < 36


def test_faces_are_counter_clockwise_and_tile_the_sheet(one_crease, paper200):
    mesh = one_crease.mesh()
    areas = np.array([signed_area(mesh.vertices_2d[f]) for f in mesh.faces])
    assert np.all(areas > 0)
    assert abs(areas.sum() - paper200.area) < 1e-8
    # every interior edge borders two faces, every outline edge one
    count = {}
    for f in mesh.faces:
        for a, b in zip(f, np.roll(f, -1)):
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    edges = {(min(a, b), max(a, b)): k for (a, b), k in zip(mesh.edges, mesh.edge_kind)}
    assert set(count) == set(edges)
    for key, n in count.items():
        assert n == (1 if edges[key] == "outline" else 2), (key, edges[key])
    outline = mesh.edges[mesh.edge_kind == "outline"]
    perim = np.linalg.norm(mesh.vertices_2d[outline[:, 0]] - mesh.vertices_2d[outline[:, 1]], axis=1).sum()
    assert abs(perim - paper200.perimeter) < 1e-8


def test_crease_ending_inside_is_extended_with_flat_faces(paper200):
    c = cf.Crease.from_2d(k2d=[0.008, 0.009], alpha=np.radians([30, 34]), tau=[0.0005, -0.0005],
                          length=100.0, samples=60, start=(50.0, 90.0), heading=np.radians(20))
    model = cf.FoldModel(paper200, (c,))
    mesh = model.mesh()
    flat = mesh.face_kind == "flat"
    assert flat.sum() == 4  # two per end
    assert face_flatness(mesh)[flat].max() < 1e-12
    assert face_isometry(mesh)[flat].max() < 1e-10
    ext = mesh.edges[mesh.edge_kind == "extension"]
    assert len(ext) == 2
    on_outline = ~mesh.vertex_interior[ext].all(axis=1)
    assert on_outline.all()
    assert model.report().isometry_max < 1e-3


def test_crease_leaving_the_paper_is_cut_at_the_outline(one_crease):
    mesh = one_crease.mesh()
    assert (mesh.face_kind == "flat").sum() == 0
    crease_edges = mesh.edges[mesh.edge_kind == "crease"]
    ends = [v for v in np.unique(crease_edges) if not mesh.vertex_interior[v]]
    assert len(ends) == 2
    for v in ends:  # the cut points lie on the outline
        x, y = mesh.vertices_2d[v]
        assert min(abs(x), abs(x - 200), abs(y), abs(y - 200)) < 1e-9


@pytest.mark.parametrize("outline", [
    [[0, 0], [220, 0], [220, 120], [120, 200], [0, 180]],                # convex pentagon
    [[0, 0], [200, 0], [200, 200], [110, 200], [110, 150], [0, 150]],    # non-convex
])
def test_any_simple_polygon(outline):
    paper = cf.Paper.polygon(outline)
    iso = []
    for n in (41, 81):
        m = cf.FoldModel(paper, (make_crease("2d", DESIGNS["2d"][0], n),))
        mesh = m.mesh()
        areas = np.array([signed_area(mesh.vertices_2d[f]) for f in mesh.faces])
        assert np.all(areas > 0) and abs(areas.sum() - paper.area) < 1e-8
        iso.append(m.report().isometry_max)
    assert iso[0] / iso[1] >= 3.5


def test_paper_corners_become_rigid_polygon_faces(one_crease):
    mesh = one_crease.mesh()
    big = np.flatnonzero(mesh.face_sizes >= 5)
    assert big.size >= 2  # the sheet's corners sit in polygon faces
    assert face_isometry(mesh)[big].max() < 1e-3


def test_segment_crossings_exact_cases():
    a = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [5.0, 5.0]])
    b = np.array([[1.0, 1.0], [0.0, 1.0], [1.0, 2.0], [6.0, 6.0]])
    assert segment_crossings(a, b).tolist() == [[0, 1]]
    touching = segment_crossings(np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([[1.0, 1.0], [1.0, 1.0]]))
    assert touching.size == 0


def test_designed_crossing_is_detected_and_fails_the_verdict(paper200):
    # concave side far longer than the radius of curvature: the rulings cross
    c = cf.Crease.from_2d(k2d=[0.00625, 0.00714, 0.00667, 0.00625], alpha=np.radians([25, 30, 40, 35]),
                          tau=[0, 0.001, 0, -0.001], length=260.0, samples=60, start=(-10.0, 175.0))
    model = cf.FoldModel(paper200, (c,))
    r = model.report()
    assert r.crossings > 0 and r.crossing_area > 0
    assert not r.ok and any("crossing" in f for f in r.failures)
    assert set(model.crossings[:, 0]) <= {0, 1}


def test_batched_model_rulings_match_members(paper200):
    k2d = np.array([[0.00625, 0.00714, 0.00667], [0.006, 0.0068, 0.0065]])
    c = cf.Crease.from_2d(k2d=k2d, alpha=np.radians([30, 33, 35]), tau=[0, 0.0005, 0],
                          length=260.0, samples=40, start=(-14, 17), heading=np.radians(50))
    batch = cf.FoldModel(paper200, (c,))
    with pytest.raises(cf.GeometryError, match="model\\[i\\]"):
        batch.mesh()
    for i in range(2):
        np.testing.assert_allclose(batch.rulings[0].length[i], batch[i].rulings[0].length[...], atol=1e-12)
        assert batch[i].report().crossings == 0


#: the generated cases of test_random_smooth_designs_never_give_nan_or_a_traceback that must be built (not rejected) for it to count (derandomized: the
#: same cases every run)
MIN_BUILT_RANDOM_SMOOTH_DESIGNS_NEVER_GIVE_NAN_OR_A_TRACEBACK = 5


def test_random_smooth_designs_never_give_nan_or_a_traceback():
    built = []

    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
    @given(
        k2d=st.lists(st.floats(0.002, 0.02), min_size=2, max_size=6),
        alpha=st.lists(st.floats(1.0, 85.0), min_size=2, max_size=6),
        tau=st.lists(st.floats(-0.003, 0.003), min_size=2, max_size=6),
        sign=st.sampled_from([1.0, -1.0]),
        start=st.tuples(st.floats(-30, 100), st.floats(-30, 100)),
        heading=st.floats(-180, 180),
        length=st.floats(30, 400),
        samples=st.integers(5, 120),
    )
    def case(k2d, alpha, tau, sign, start, heading,
                                                                  length, samples):
        paper = cf.Paper.rectangle(200.0, 200.0)
        try:
            c = cf.Crease.from_2d(k2d=sign * np.array(k2d), alpha=np.radians(alpha), tau=tau,
                                  length=length, samples=samples, start=start, heading=np.radians(heading))
            model = cf.FoldModel(paper, (c,))
            mesh = model.mesh()
            report = model.report()
        except cf.CurvedFoldError:
            return
        built.append(1)
        assert np.all(np.isfinite(mesh.vertices_3d)) and np.all(np.isfinite(mesh.vertices_2d))
        values = [v for v in report.to_dict().values() if isinstance(v, float)]
        assert np.all(np.isfinite(values))

    case()
    assert len(built) >= MIN_BUILT_RANDOM_SMOOTH_DESIGNS_NEVER_GIVE_NAN_OR_A_TRACEBACK, f"only {len(built)} generated cases were built"


def _reference_figures(model):
    """The report's figures recomputed on the compact mesh, by the mesh-based functions."""
    from curvedfold.developability import angle_sum_errors

    mesh = model.mesh()
    return dict(angle=np.abs(angle_sum_errors(mesh)).max(), flat=face_flatness(mesh).max(),
                iso=face_isometry(mesh).max())


@pytest.mark.parametrize("mode", list(DESIGNS))
def test_slot_figures_equal_the_mesh_figures(mode, paper200):
    for design in DESIGNS[mode]:
        model = cf.FoldModel(paper200, (make_crease(mode, design, 70),))
        r, ref = model.report(), _reference_figures(model)
        assert (r.faces, r.vertices) == (model.mesh().n_faces, len(model.mesh().vertices_2d))
        assert r.angle_sum_max == pytest.approx(ref["angle"], rel=1e-9, abs=1e-15)
        assert r.flatness_max == pytest.approx(ref["flat"], rel=1e-9, abs=1e-15)
        assert r.isometry_max == pytest.approx(ref["iso"], rel=1e-9, abs=1e-15)


def _slot_and_mesh_figures_agree_bit_for_bit(model):
    from curvedfold.developability import _mesh_rings, strip_face_figures

    st = model.strips
    excess, flat, iso = strip_face_figures(st)
    for index in np.ndindex(*st.batch_shape):
        mesh, used, _, _ = st._compact(index)
        e_m, f_m, i_m = _mesh_rings(mesh)
        a, b = int(st.a[index]), int(st.b[index])
        assert np.array_equal(flat[index][:, a: b + 2].ravel(), f_m)    # faces: left a..b+1, then right
        assert np.array_equal(iso[index][:, a: b + 2].ravel(), i_m)
        slot = {int(s): v for v, s in enumerate(used)}
        assert [excess[index][p] for p in range(a + 1, b + 2)] == [e_m[slot[p]] for p in range(a + 1, b + 2)]


@pytest.mark.parametrize("mode", list(DESIGNS))
def test_figures_read_off_the_slots_are_the_mesh_figures_bit_for_bit(mode, paper200):
    """strip_face_figures (quads sliced from the slots, faces with paper corners as rings)
    gives the numbers face_figures gives on each member's compact mesh, exactly: end
    triangles, corners in end and inner faces, a batch and a pentagon sheet."""
    for design in DESIGNS[mode]:
        _slot_and_mesh_figures_agree_bit_for_bit(cf.FoldModel(paper200, (make_crease(mode, design, 30),)))
    d = DESIGNS[mode][0]
    pentagon = cf.Paper.polygon([[0, 0], [200, 0], [200, 200], [120, 230], [0, 200]])
    _slot_and_mesh_figures_agree_bit_for_bit(cf.FoldModel(pentagon, (make_crease(mode, d, 25),)))
    inside = make_crease(mode, d, 25, length=150.0, start=(30.0, 40.0))   # extended at both ends
    model = cf.FoldModel(paper200, (inside,))
    assert not model.strips.start_cut and not model.strips.end_cut
    _slot_and_mesh_figures_agree_bit_for_bit(model)


def test_figures_of_a_batch_read_off_the_slots_are_the_mesh_figures(paper200):
    base = DESIGNS["2d"][0]
    alpha = np.radians(base["alpha_deg"]) + np.linspace(-0.02, 0.02, 4)[:, None]
    c = cf.Crease.from_2d(k2d=base["k2d"], alpha=alpha, tau=base["tau"], length=260.0, samples=24,
                          start=(-14.0, 17.0), heading=np.radians(50.0))
    _slot_and_mesh_figures_agree_bit_for_bit(cf.FoldModel(paper200, (c,)))


@pytest.mark.parametrize("seed", range(6))
def test_crossings_by_outline_order_equal_segment_tests(seed, paper200):
    rng = np.random.default_rng(seed)
    c = cf.Crease.from_2d(k2d=rng.uniform(0.004, 0.009, 4), alpha=np.radians(rng.uniform(20, 45, 4)),
                          tau=rng.uniform(-0.002, 0.002, 4), length=260.0, samples=50,
                          start=(-10.0, rng.uniform(20, 180)), heading=rng.uniform(-0.5, 0.5))
    try:
        model = cf.FoldModel(paper200, (c,))
        model.mesh()
    except cf.CurvedFoldError:
        pytest.skip("design does not lie on the sheet")
    left, right = model.rulings
    pairs = {(0, *p) for p in left.crossings.tolist()} | {(1, *p) for p in right.crossings.tolist()}
    assert pairs == {tuple(p) for p in model.crossings.tolist()}
