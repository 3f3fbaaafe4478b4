"""Several creases on one sheet (thesis chapter 8): added B-spline creases, costs,
optimisation, trimming, ends, motion, exports, spec errors."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest
import shapely
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import curvedfold as cf
import curvedfold.multicrease as mc
from curvedfold.developability import angle_sum_errors, face_flatness, face_isometry
from curvedfold.errors import GeometryError, SpecError
from curvedfold.exchange import export
from curvedfold.multicrease import AddedCrease, Sheet, Trim, added_geometry, fit_bspline
from curvedfold.spec import read_spec_data, spec_from_dict
from foldcheck import check_fold
from test_exchange import fold_library_check, validate_glb

PAPER = cf.Paper.rectangle(200.0, 200.0)


def example(name: str) -> dict:
    path = resources.files("curvedfold") / "examples" / f"{name}.toml"
    return read_spec_data(path)[0]


def three_creases(samples: int = 100, **motion) -> Sheet:
    data = example("three-creases")
    data["crease"][0]["samples"] = samples
    return spec_from_dict(data, source="three-creases.toml").model()


def cone(samples: int, alpha_deg: float = 30.0) -> cf.FoldModel:
    """A circular primary crease, constant alpha, no torsion: a cone on each side."""
    c = cf.Crease.from_2d(k2d=[0.004] * 4, alpha=np.radians([alpha_deg] * 4), tau=[0.0] * 4,
                          length=240.0, samples=samples, start=(-20.0, 140.0), heading=0.0)
    return cf.FoldModel(PAPER, (c,))


def concentric(radius: float = 190.0, phi=(-10.0, 75.0)) -> np.ndarray:
    """Points of a circle concentric with :func:`cone`'s crease (its centre is (-20, -110))."""
    p = np.radians(np.linspace(*phi, 40))
    return np.array([-20.0, -110.0]) + radius * np.c_[np.sin(p), np.cos(p)]


def surface(model, side="right"):
    return mc._primary_surfaces(model)[(0, side)]


# -- the B-spline ---------------------------------------------------------------------------------

def test_fit_keeps_the_ends_and_a_straight_line_stays_straight():
    c = fit_bspline([[0.0, 10.0], [50.0, 20.0], [100.0, 30.0]])
    assert c.shape == (6, 2)
    np.testing.assert_allclose(c[0], [0, 10]) and np.testing.assert_allclose(c[-1], [100, 30])
    # every control point on the line y = 10 + x / 5
    np.testing.assert_allclose(c[:, 1], 10 + c[:, 0] / 5, atol=1e-9)
    assert np.all(np.diff(c[:, 0]) > 0)
    np.testing.assert_array_equal(mc.KNOTS, [0, 0, 0, 0, 1, 2, 3, 3, 3, 3])


def test_fit_reproduces_a_drawn_curve():
    pts = concentric()
    curve = mc.bspline(fit_bspline(pts))(np.linspace(0, 3, 400))
    gap = shapely.LineString(pts).hausdorff_distance(shapely.LineString(curve))
    assert gap < 0.05  # mm, on an arc of 280 mm


def test_fit_needs_two_points():
    with pytest.raises(GeometryError, match="at least 2 distinct points"):
        fit_bspline([[1.0, 2.0], [1.0, 2.0]])


# -- exact cases ---------------------------------------------------------------------------------

def test_concentric_crease_on_a_cone_is_a_valley_with_radial_inner_rulings():
    """On a cone, a concentric circle is a valley of the same folding angle (the classic
    alternating pattern); the six-point B-spline is not quite a circle, so within its
    fitting error."""
    g = added_geometry(1, AddedCrease.from_points(concentric(), on=0, side="right"),
                       surface(cone(200)), PAPER)
    assert g.assignment == "valley"
    np.testing.assert_allclose(np.degrees(g.alpha), -30.0, atol=1.0)
    np.testing.assert_allclose(np.degrees(g.beta_in), 90.0, atol=0.1)
    # the geodesic curvature of the lifted curve is the 2D curvature (isometry)
    assert g.geodesic_error < 1e-5 * np.abs(g.k2d).max()
    assert g.end_kind == ("cut", "cut")


def test_flat_sheet_stays_flat():
    """alpha = 0: the added crease does not fold, every vertex stays at (x, y, 0)."""
    sheet = Sheet(cone(80, alpha_deg=0.0), (AddedCrease.from_points(concentric(), on=0, side="right"),))
    mesh = sheet.mesh()
    # (to the accuracy of the tangent fitted to the lifted curve: 1e-6 mm)
    np.testing.assert_allclose(mesh.vertices_3d[:, :2], mesh.vertices_2d, atol=1e-6)
    np.testing.assert_allclose(mesh.vertices_3d[:, 2], 0.0, atol=1e-6)
    g = sheet.geometries[0]
    np.testing.assert_allclose(g.alpha, 0.0, atol=1e-12)
    # flat: the outer rulings continue the inner ones straight across the crease
    np.testing.assert_allclose(g.beta_out, np.pi - g.beta_in, atol=1e-9)


def test_outer_rulings_start_on_the_outer_side():
    sheet = three_creases()
    for g in sheet.geometries:
        n_dir = -1.0 if g.crease.side == "left" else 1.0   # outer side: left (-N2d) or right (+N2d)
        assert np.all(n_dir * np.einsum("ij,ij->i", g.outer.direction_2d, g.N2d) > 0)
        assert np.all((g.beta_out > 0) & (g.beta_out < np.pi))


# -- developability and convergence ------------------------------------------------------------------

@pytest.fixture(scope="module")
def study():
    return {n: three_creases(n) for n in (100, 150, 200)}


def test_three_creases_is_isometric_at_second_order(study):
    iso = {n: face_isometry(s.mesh()).max() for n, s in study.items()}
    assert iso[100] < 1e-4
    # order log(e1 / e2) / log(n2 / n1) of at least 2 on both steps
    assert np.log(iso[100] / iso[150]) / np.log(1.5) > 2.0, iso
    assert np.log(iso[150] / iso[200]) / np.log(200 / 150) > 2.0, iso


def test_three_creases_meets_the_thesis_tables_at_three_folding_states():
    """Tables 8-1, 8-2 worst cases at the design and two further folded states."""
    motion = three_creases().motion(frames=3, to="folded", alpha_max=np.radians(55.0))
    for report in motion.reports():
        for c in report.creases[1:]:
            assert c["angle_sum_max_deg"] <= 0.00178, c
            assert c["flatness_outside_max"] <= 0.87, c
            assert c["flatness_inside_max"] <= 0.019, c
            assert c["crossings"] == 0 and c["crossing_area"] == 0.0
        assert report.ok, report.failures


def test_sheet_figures_are_the_mesh_figures(study):
    sheet = study[100]
    mesh, report = sheet.mesh(), sheet.report()
    assert report.isometry_max == pytest.approx(face_isometry(mesh).max())
    assert report.angle_sum_max == pytest.approx(np.abs(angle_sum_errors(mesh)).max())
    assert report.flatness_max == pytest.approx(face_flatness(mesh)[mesh.face_between_rulings].max())
    assert [c["crease"] for c in report.creases] == [0, 1, 2]
    assert report.faces == mesh.n_faces


def test_the_sheet_tiles_the_paper(study):
    """Faces cover the sheet once: their 2D areas add up to the paper's."""
    mesh = study[100].mesh()
    area = sum(shapely.Polygon(mesh.vertices_2d[f]).area for f in mesh.faces)
    assert area == pytest.approx(PAPER.area, rel=1e-9)
    assert shapely.union_all([shapely.Polygon(mesh.vertices_2d[f]) for f in mesh.faces]).area == pytest.approx(PAPER.area, rel=1e-9)


def test_wrong_torsion_sign_is_caught(monkeypatch):
    """The trap of DESIGN.md for the outer rulings: flipping tau in (2.8) + (2.9) keeps the
    sheet self-consistent in 3D but breaks isometry to the pattern."""
    good = face_isometry(three_creases().mesh()).max()
    frame = mc.geometry._crease_frame

    def flipped(side, d1, d2, d3, *rest):
        return frame(side, d1, d2, -d3, *rest)

    monkeypatch.setattr(mc.geometry, "_crease_frame", flipped)
    bad = face_isometry(three_creases().mesh()).max()
    assert bad > 50 * good


def long_arc(radius: float, phi=(-15.0, 70.0), reach: float = 400.0) -> np.ndarray:
    """A concentric arc continued straight far beyond the sheet: the spline's middle span
    covers the sheet, so its knots (and the fans they make) lie off it."""
    p = concentric(radius, phi)
    d0, d1 = mc._unit(p[0] - p[1]), mc._unit(p[-1] - p[-2])
    return np.vstack([p[0] + reach * d0, p, p[-1] + reach * d1])


@pytest.mark.parametrize("samples", [100, 200])
def test_two_added_creases_on_one_side(samples):
    first = AddedCrease.from_points(long_arc(200.0), on=0, side="right")
    second = AddedCrease.from_points(long_arc(165.0), on=1, side="right")
    sheet = Sheet(cone(samples), (first, second))
    report = sheet.report()
    assert [c["on"] for c in report.creases] == [None, 0, 1]
    g1, g2 = sheet.geometries
    assert g1.assignment == "valley" and g2.assignment == "mountain"   # alternating, as folded
    assert g2.inner is g1.outer          # the second lies on the first's outer surface
    assert report.crossings == 0
    assert report.isometry_max < (1e-5 if samples == 100 else 1.5e-6)
    assert max(c["angle_sum_max_deg"] for c in report.creases[1:]) < 1e-4


def test_a_crease_across_a_fan_is_reported():
    """A knot of an added crease makes a planar fan of rulings on its outer surface; a further
    crease crossing it could not fold there, which is not modelled: the verdict says so."""
    first = AddedCrease.from_points(concentric(200.0, (-15, 70)), on=0, side="right")
    second = AddedCrease.from_points(concentric(160.0, (-5, 62)), on=1, side="right")
    report = Sheet(cone(100), (first, second)).report()
    assert report.creases[2]["fans_crossed"] > 0
    assert any("fan" in f for f in report.failures)


# -- ends --------------------------------------------------------------------------------------------

def test_an_end_inside_the_sheet_is_extended_and_its_gap_reported(tmp_path):
    model = cone(100)
    pts = concentric(190.0, (10.0, 60.0))          # starts inside the sheet
    sheet = Sheet(model, (AddedCrease.from_points(pts, on=0, side="right"),))
    g = sheet.geometries[0]
    assert g.end_kind[0] == "extension"
    assert 0.05 < g.gaps[0] < 1.0 and g.gaps[1] == 0.0
    report = sheet.report()
    assert report.gap_max == pytest.approx(g.gaps[0])
    assert any("gap" in f for f in report.failures)
    # both sides of the slit stay isometric to their pieces of the sheet
    assert report.isometry_max < 1e-3
    # the start of the crease: two vertices at one 2D point, apart by the gap in 3D
    mesh = sheet.mesh()
    start = np.flatnonzero(np.linalg.norm(mesh.vertices_2d - g.x2d[0], axis=1) < 1e-9)
    assert len(start) == 2
    assert np.linalg.norm(np.subtract(*mesh.vertices_3d[start])) == pytest.approx(g.gaps[0], rel=0.2)
    # the FOLD library still finds every face from the edges and 2D coordinates
    (res,) = fold_library_check([export(sheet, tmp_path / "slit.fold")])
    assert res["faces_not_found"] == 0 and res["worst_isometry"] < 1e-3


# -- costs and optimisation -----------------------------------------------------------------------------

def test_costs_match_their_definitions():
    g = added_geometry(1, AddedCrease.from_points(concentric(), on=0, side="right"),
                       surface(cone(100)), PAPER)
    assert mc.cost_tau(g) == pytest.approx(np.mean(np.abs(g.tau_inner - g.tau)))
    assert mc.cost_beta(g) == pytest.approx(np.mean(np.abs(g.beta_in - g.beta_out)))
    # a cone's inner crease has no torsion: Cost_tau is the added crease's mean |tau|
    assert mc.cost_tau(g) == pytest.approx(np.mean(np.abs(g.tau)))


def test_cost_area_is_the_triangle_between_crossing_neighbours():
    o = np.array([[0.0, 0.0], [10.0, 0.0]])
    d = mc._unit(np.array([[1.0, 1.0], [-1.0, 1.0]]))
    srf = mc.Surface(crease=1, side="right", origin_2d=o, origin_3d=np.c_[o, [0, 0]],
                     direction_2d=d, direction_3d=np.c_[d, [0, 0]], length=np.array([20.0, 20.0]),
                     tau=np.zeros(2), vertex=np.array([1, 2]))
    # rulings meet at (5, 5); ends at (14.14, 14.14) and (-4.14, 14.14)
    end = o + 20.0 * d
    u, w = end[0] - [5, 5], end[1] - [5, 5]
    expected = 0.5 * abs(u[0] * w[1] - u[1] * w[0])
    assert mc._surface_cost_a(srf) == pytest.approx(expected)
    assert len(mc.crossing_pairs(srf)) == 1


@pytest.fixture(scope="module")
def optimised():
    return spec_from_dict(example("added-optimize"), source="added-optimize.toml").model()


def test_optimisation_removes_the_crossings(optimised):
    opt = optimised.optimisations[0]
    assert opt.before > 0 and opt.after == 0.0
    assert opt.then == "pairs" and opt.then_before > 0 and opt.then_after == 0.0
    assert opt.evaluations > 10
    report = optimised.report()
    assert report.creases[1]["crossing_area"] == 0.0 and report.crossings == 0
    assert report.creases[1]["optimisation"]["before"] == opt.before
    # the sheet was built with the optimised control points
    np.testing.assert_array_equal(optimised.geometries[0].control_points, opt.control_points)
    assert "optimised (local" in report.to_text()


def test_try_move_refuses_a_move_that_raises_the_cost(optimised):
    crease = optimised.optimized().added[0]
    inner = surface(optimised.model)
    assert mc.cost_area(added_geometry(1, crease, inner, PAPER)) == 0.0
    # moving an inner control point far makes rulings cross: refused
    same, moved = mc.try_move(crease, inner, PAPER, point=2, delta=(0.0, 25.0), cost="crossing")
    assert not moved and same is crease
    # a tiny move that keeps Cost_A at 0 is taken
    new, moved = mc.try_move(crease, inner, PAPER, point=2, delta=(1e-4, 0.0), cost="crossing")
    assert moved and np.allclose(new.control_points[2], crease.control_points[2] + [1e-4, 0])


def test_scipy_optimisation_lowers_the_cost():
    data = example("added-optimize")
    spec = spec_from_dict(data, source="x.toml")
    ac = spec.added[0]
    inner = surface(spec.model().model)
    res = mc.optimize(ac, inner, PAPER, cost="crossing", method="Nelder-Mead", max_evaluations=300)
    assert res.method == "Nelder-Mead" and 0 < res.evaluations <= 310
    assert res.after < res.before


# -- trimming ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("points, removed", [
    ([[120.0, 0.0], [200.0, 80.0]], [[120.0, 0.0], [200.0, 80.0], [200.0, 0.0]]),
    ([[0.0, 140.0], [100.0, 185.0], [200.0, 140.0]],
     [[0.0, 140.0], [100.0, 185.0], [200.0, 140.0], [200.0, 200.0], [0.0, 200.0]]),
])
def test_trim_removes_exactly_the_area_beyond_the_curve(points, removed):
    base = three_creases()
    sheet = Sheet(base.model, base.added, (Trim(np.array(points)),))
    mesh = sheet.mesh()
    polys = [shapely.Polygon(mesh.vertices_2d[f]) for f in mesh.faces]
    gone = shapely.Polygon(removed)
    assert sum(p.area for p in polys) == pytest.approx(PAPER.area - gone.area, rel=1e-9)
    kept = shapely.Polygon(PAPER.outline).difference(gone)
    assert shapely.union_all(polys).symmetric_difference(kept).area < 1e-6
    assert face_isometry(mesh).max() < 1e-3
    # the cut is outline now: boundary edges along the trim
    on_trim = [e for e, a in zip(mesh.edges, mesh.edge_assignment)
               if a == "B" and shapely.LineString(points).distance(shapely.Point(mesh.vertices_2d[e].mean(0))) < 1e-6]
    assert on_trim


def test_trimming_shortens_rulings_and_can_remove_crossings():
    data = example("added-optimize")
    del data["crease"][1]["optimize"]                 # as drawn: its outer rulings cross
    sheet = spec_from_dict(data, source="x.toml").model()
    before = sheet.report().crossings
    assert before > 0
    # the rulings inside the arch converge near the bottom edge: trim that strip away
    trimmed = Sheet(sheet.model, sheet.added, (Trim(np.array([[0.0, 6.0], [200.0, 6.0]])),))
    assert trimmed.report().crossings < before
    # the trim comes before the rulings are cast: every face stays a fold of its piece
    assert face_isometry(trimmed.mesh()).max() < 1e-3
    assert PAPER.area - trimmed.trimmed_paper.area == pytest.approx(200 * 6.0)


# -- motion ----------------------------------------------------------------------------------------------

def test_motion_recomputes_the_added_creases_every_frame():
    motion = three_creases(60).motion(frames=4, to="flat")
    sheets = motion.sheets
    a0, a1 = sheets[0].geometries[0].alpha, sheets[1].geometries[0].alpha
    assert np.abs(a1).max() < np.abs(a0).max()      # unfolding
    np.testing.assert_allclose(sheets[-1].mesh().vertices_3d[:, 2], 0.0, atol=1e-9)
    for mesh in motion.meshes:
        assert face_isometry(mesh).max() < 2e-3
    summary = motion.summary(collisions=False)
    assert set(summary["first_crossing_frame_of_added"]) == {"crease[1]", "crease[2]"}
    # unfolding makes the rulings inside crease 2 cross (the thesis saw this too, 8.2.3)
    assert summary["first_crossing_frame_of_added"]["crease[2]"] is not None


def test_flat_end_of_a_motion_takes_the_limit_of_the_outer_rulings():
    """At the flat frame k sin(alpha) = 0: the outer rulings continue those of the frames
    before it (the limit along the path), not the inner rulings straight across."""
    sheets = three_creases(100).motion(frames=21, to="flat").sheets
    last, before = sheets[-1].geometries[0], sheets[-2].geometries[0]
    t_last = last.t[last.outer.vertex]
    t_before = before.t[before.outer.vertex]
    single = np.bincount(before.outer.vertex)[before.outer.vertex] == 1   # not a knot's fan
    near = np.interp(t_last, t_before[single], before.beta_out[single])
    keep = np.bincount(last.outer.vertex)[last.outer.vertex] == 1
    assert np.degrees(np.abs(last.beta_out - near)[keep]).max() < 0.5
    straight = np.pi - last.beta_in
    assert np.degrees(np.abs(straight - near)[keep]).max() > 5.0


# -- exports ----------------------------------------------------------------------------------------------

def test_exports_pass_the_independent_readers(tmp_path):
    sheet = three_creases()
    paths = {ext: export(sheet, tmp_path / f"s.{ext}") for ext in ("obj", "glb", "svg", "fold")}
    issues = validate_glb(paths["glb"])
    assert issues["numErrors"] == 0
    doc = json.loads(paths["fold"].read_text())
    assert check_fold(doc, isometry_mm=1e-3) < 1e-3
    (res,) = fold_library_check([paths["fold"]])
    assert res["faces_not_found"] == 0 and res["worst_isometry"] < 1e-3
    mesh = sheet.mesh()
    assert sorted(set(doc["edges_assignment"])) == ["B", "F", "M", "V"]
    assert doc["edges_assignment"].count("V") > 0
    obj = trimesh.load(paths["obj"], force="mesh", process=False)
    assert len(obj.vertices) == len(mesh.vertices_3d)
    groups = [line for line in paths["obj"].read_text().splitlines() if line.startswith("g ")]
    assert {"g L_crease0", "g R_crease0", "g L_crease1", "g R_crease2"} <= set(groups)


def test_motion_exports(tmp_path):
    motion = three_creases(60).motion(frames=3, to="folded", alpha_max=np.radians(50.0))
    glb, fold = export(motion, tmp_path / "m.motion.glb"), export(motion, tmp_path / "m.motion.fold")
    assert validate_glb(glb)["numErrors"] == 0
    (res,) = fold_library_check([fold])
    assert res["frames"] == 4 and res["faces_not_found"] == 0 and res["worst_isometry"] < 2e-3


# -- spec errors ---------------------------------------------------------------------------------------------

def bad(change) -> str:
    data = example("three-creases")
    change(data)
    with pytest.raises(SpecError) as err:
        spec_from_dict(data, source="three.toml").model()
    message = str(err.value)
    assert "\n" not in message and message.startswith("three.toml: ")
    return message


def test_bad_added_creases_name_the_field():
    def index(d):
        d["crease"][1]["on"] = 5
    assert "crease[1].on: expected the index of an earlier crease" in bad(index)

    def few(d):
        d["crease"][2].pop("control_points")
        d["crease"][2]["points"] = [[10.0, 10.0]]
    assert "crease[2].points: expected a list of at least 2 points" in bad(few)

    def off_surface(d):  # drawn on the primary's left side but said to lie on its right
        d["crease"][1]["side"] = "right"
    message = bad(off_surface)
    assert "crease[1]." in message

    def crosses(d):  # crease 2 drawn across the primary crease
        d["crease"][2]["control_points"] = [[60, -5], [70, 40], [90, 90], [110, 140], [120, 170], [130, 205]]
    message = bad(crosses)
    assert "crease[2]." in message and ("leaves" in message or "crosses" in message)

    def both(d):
        d["crease"][1]["points"] = [[0, 0], [1, 1]]
    assert "either points" in bad(both)

    def first_added(d):
        d["crease"][0] = d["crease"][1]
    assert "crease[0].mode" in bad(first_added)

    def assignment(d):
        d["crease"][1]["assignment"] = "mountain"
    assert "crease[1].assignment: on this surface the crease folds as a valley" in bad(assignment)

    def trim(d):
        d["trim"] = [{"points": [[0, 0]]}]
    assert "trim[0].points" in bad(trim)

    def cost(d):
        d["crease"][1]["optimize"] = {"cost": "beauty"}
    assert "crease[1].optimize.cost: expected one of" in bad(cost)


def test_reused_surface_is_refused():
    model = cone(60)
    a = AddedCrease.from_points(concentric(200.0, (-15, 70)), on=0, side="right")
    with pytest.raises(GeometryError, match="already carries crease\\[1\\]") as err:
        Sheet(model, (a, a)).mesh()
    assert err.value.field == "crease[2].on"


def test_a_valley_primary_mirrors_the_whole_sheet():
    """DESIGN.md: a valley is the mirror image through z = 0; the added creases' folds
    follow, so mountains and valleys swap on every crease."""
    data = example("three-creases")
    for c in data["crease"][1:]:
        del c["assignment"]
    mountain = spec_from_dict(data, source="m.toml").model()
    data["crease"][0]["assignment"] = "valley"
    valley = spec_from_dict(data, source="v.toml").model()
    assert [g.assignment for g in mountain.geometries] == ["valley", "valley"]
    assert [g.assignment for g in valley.geometries] == ["mountain", "mountain"]
    a, b = mountain.mesh(), valley.mesh()
    np.testing.assert_allclose(b.vertices_2d, a.vertices_2d, atol=1e-12)
    np.testing.assert_allclose(b.vertices_3d, a.vertices_3d * [1.0, 1.0, -1.0], atol=1e-9)
    np.testing.assert_allclose(b.edge_fold_angle, -a.edge_fold_angle, atol=1e-9)


def test_added_creases_on_the_exact_primary():
    data = example("three-creases")
    data["mesh"] = {"method": "exact"}
    sheet = spec_from_dict(data, source="e.toml").model()
    assert sheet.model.method == "exact"
    report = sheet.report()
    assert report.ok and report.isometry_max < 1e-4
    # the primary's faces away from the added creases are the exact construction's: planar
    # to rounding (those cut by an added crease hold its points on the smooth curve)
    mesh = sheet.mesh()
    paths = sheet.build().paths
    on_added = np.zeros(len(mesh.vertices_2d), dtype=bool)
    on_added[np.concatenate([paths[1], paths[2]])] = True
    touches = np.add.reduceat(on_added[mesh.face_indices], mesh.face_offsets[:-1]) > 0
    untouched = mesh.face_between_rulings & (mesh.face_crease == 0) & ~touches
    assert untouched.sum() > 20
    assert face_flatness(mesh)[untouched].max() < 1e-9


#: the generated cases of test_random_added_creases_build_or_say_why that must be built (not rejected) for it to count (derandomized: the
#: same cases every run)
MIN_BUILT_RANDOM_ADDED_CREASES_BUILD_OR_SAY_WHY = 4


def test_random_added_creases_build_or_say_why():
    built = []

    @settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
    @given(offset=st.floats(35.0, 65.0), bend=st.floats(-12.0, 12.0), side=st.sampled_from(["left", "right"]))
    def case(offset, bend, side):
        """An added crease drawn as an offset of the primary, bent by a random amount: either a
        one-line error naming the crease, or a sheet whose coordinates are finite, whose faces
        cover the paper once and which is isometric to its pattern wherever no rulings cross."""
        model = spec_from_dict(example("one-crease"), source="one.toml").model()
        x, n2 = model.crease.X2d, model.crease.N2d
        sign = -1.0 if side == "left" else 1.0
        s = np.linspace(0.0, 1.0, len(x))
        pts = x + sign * (offset + bend * np.sin(np.pi * s))[:, None] * n2
        inside = np.flatnonzero(PAPER.contains(pts))
        if len(inside) < 10:
            return
        pts = pts[max(inside[0] - 4, 0): inside[-1] + 5]
        try:
            sheet = Sheet(model, (AddedCrease.from_points(pts, on=0, side=side),))
            mesh, report = sheet.mesh(), sheet.report()
        except GeometryError as err:
            assert err.field.startswith("crease[1]") and "\n" not in str(err)
            return
        built.append(1)
        assert np.all(np.isfinite(mesh.vertices_3d))
        if report.crossings == 0 and not report.creases[1]["fans_crossed"]:
            area = sum(shapely.Polygon(mesh.vertices_2d[f]).area for f in mesh.faces)
            assert area == pytest.approx(PAPER.area, rel=1e-9)
            assert report.isometry_max < 1e-3

    case()
    assert len(built) >= MIN_BUILT_RANDOM_ADDED_CREASES_BUILD_OR_SAY_WHY, f"only {len(built)} generated cases were built"


def test_optimisation_reports_progress_to_a_hook():
    calls = []
    spec = spec_from_dict(example("added-optimize"), source="x.toml")
    assert not calls and "built" not in spec._sheet   # reading a spec builds nothing
    sheet = spec.model(progress=lambda crease, done, limit: calls.append((crease, done, limit)))
    assert spec.model() is sheet                       # built once
    assert calls and all(c == 1 and lim == 4000 for c, _, lim in calls)
    assert [d for _, d, _ in calls] == sorted(d for _, d, _ in calls)
    assert calls[-1][1] <= sheet.optimisations[0].evaluations


def test_the_sheet_mesh_does_not_depend_on_the_last_bits_of_its_input():
    """Crease 1 of three-creases leaves the sheet 1e-15 mm inside the outline, so the cut runs
    along the face's outline edge within rounding; the overlay's stray point there was a vertex
    or not depending on the last bit of the input (and of the machine's arithmetic: 179 or 180
    vertices at 40 samples). Points off the cut line are not vertices."""
    data = example("three-creases")
    data["crease"][0]["samples"] = 40
    counts, flatness = set(), []
    rng = np.random.default_rng(0)
    for _ in range(8):
        d = json.loads(json.dumps(data))
        d["crease"][0]["alpha_deg"][0] += float(rng.normal(scale=1e-8))
        for crease in d["crease"][1:]:
            crease["control_points"] = (np.asarray(crease["control_points"])
                                        + rng.normal(scale=1e-9, size=(6, 2))).tolist()
        sheet = spec_from_dict(d, source="three-creases.toml").model()
        mesh = sheet.mesh()
        counts.add((len(mesh.vertices_2d), mesh.n_faces))
        flatness.append(sheet.report().flatness_avg)
    assert len(counts) == 1, counts
    np.testing.assert_allclose(flatness, flatness[0], rtol=1e-6)
