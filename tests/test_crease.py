"""Crease modes: exact cases, round trips between modes, batches, bad input."""

import numpy as np
import pytest

import curvedfold as cf
from designs import DESIGNS, make_crease


def circle(samples=80, alpha=0.5, radius=150.0, **kw):
    return cf.Crease.from_2d(k2d=[1 / radius] * 2, alpha=[alpha] * 2, tau=[0.0, 0.0],
                             length=200.0, samples=samples, start=(20.0, 180.0), heading=0.0, **kw)


def test_circle_with_constant_alpha_has_radial_rulings_and_cones(paper200):
    crease = circle()
    centre = np.array([20.0, 180.0]) + 150.0 * np.array([0.0, -1.0])  # start + R N2d
    np.testing.assert_allclose(np.linalg.norm(crease.X2d - centre, axis=1), 150.0, atol=1e-9)
    model = cf.FoldModel(paper200, (crease,))
    left, right = model.rulings
    np.testing.assert_allclose(left.beta, np.pi / 2, atol=1e-12)
    np.testing.assert_allclose(right.beta, np.pi / 2, atol=1e-12)
    for r in (left, right):  # every ruling line passes through the circle's centre
        rel = centre - r.origin_2d
        dist = np.abs(rel[:, 0] * r.direction_2d[:, 1] - rel[:, 1] * r.direction_2d[:, 0])
        assert dist.max() < 1e-7  # mm: the integration error along 200 mm
    # cones: the 3D ruling lines of each side meet in one apex
    for r in (left, right):
        d, o = r.direction_3d, r.origin_3d
        proj = np.eye(3) - d[:, :, None] * d[:, None, :]
        apex = np.linalg.solve(proj.sum(0), np.einsum("nij,nj->i", proj, o))
        miss = np.linalg.norm(np.einsum("nij,nj->ni", proj, apex - o), axis=1)
        assert miss.max() < 1e-6
    # cone apex distance: the 3D rulings from X reach the apex after R (the 2D distance)
    apex_len = np.linalg.norm(apex - right.origin_3d, axis=1)
    np.testing.assert_allclose(apex_len, 150.0, rtol=1e-6)


def test_mode_2d_derives_k_from_k2d_and_alpha():
    c = make_crease("2d", DESIGNS["2d"][0], 60)
    np.testing.assert_allclose(c.k * np.cos(c.alpha), c.k2d, rtol=1e-14)
    assert np.all(c.tau != 0) or np.any(c.tau != 0)


def test_flat_crease_lands_on_its_pattern(paper200):
    c = cf.Crease.from_2d(k2d=[0.00625, 0.00714, 0.00667], alpha=[0.0] * 3, tau=[0.0] * 3,
                          length=260.0, start=(-14.0, 17.0), heading=np.radians(50), samples=100)
    mesh = cf.FoldModel(paper200, (c,)).mesh()
    np.testing.assert_allclose(mesh.vertices_3d[:, :2], mesh.vertices_2d, rtol=0, atol=1e-12)
    assert np.all(mesh.vertices_3d[:, 2] == 0.0)


def test_flat_sheet_with_torsion_is_rejected():
    with pytest.raises(cf.GeometryError, match="tau = 0"):
        cf.Crease.from_2d(k2d=[0.01] * 2, alpha=[0.0] * 2, tau=[0.001] * 2, length=100.0)


def _curve_error(a: cf.Crease, b: cf.Crease) -> float:
    return max(np.abs(a.X2d - b.X2d).max(), np.abs(a.X - b.X).max())


@pytest.mark.parametrize("design", range(3))
def test_round_trip_2d_to_3d_and_curves(design):
    errors = {"3d": [], "curves": []}
    for n in (40, 80):
        c = make_crease("2d", DESIGNS["2d"][design], n)
        place = dict(length=c.length, samples=n, start=c.start, heading=c.heading)
        c3 = cf.Crease.from_3d(k=c.k, tau=c.tau, alpha=c.alpha, **place)
        cc = cf.Crease.from_curves(k2d=c.k2d, k=c.k, tau=c.tau, **place)
        errors["3d"].append(_curve_error(c, c3))
        errors["curves"].append(_curve_error(c, cc))
        np.testing.assert_allclose(cc.alpha, c.alpha, atol=1e-12)
    for mode, (e1, e2) in errors.items():
        assert e1 < 0.05, mode
        assert e2 < e1 / 3.5, (mode, e1, e2)  # at least second order


@pytest.mark.parametrize("design", range(3))
def test_ruling_mode_reproduces_its_ruling_angles(design, paper200):
    d = DESIGNS["rulings"][design]
    c = make_crease("rulings", d, 90)
    left, right = cf.FoldModel(paper200, (c,)).rulings
    u = np.linspace(0, 1, 90)
    from scipy.interpolate import CubicSpline

    for beta, key in ((left.beta, "beta_left_deg"), (right.beta, "beta_right_deg")):
        ctrl = np.radians(d[key])
        want = CubicSpline(np.linspace(0, 1, len(ctrl)), ctrl)(u)
        np.testing.assert_allclose(beta, want, atol=1e-12)
    np.testing.assert_allclose(c.alpha[c.middle], np.radians(d["alpha_deg"]), atol=1e-15)
    # (6.14): (ln sin alpha)' = alpha' / tan(alpha): check by differencing the closed form
    lsa = np.log(np.sin(c.alpha))
    dl = np.gradient(lsa, c.s)
    np.testing.assert_allclose(dl[2:-2], (c.dalpha / np.tan(c.alpha))[2:-2], atol=2e-6)


def test_batch_through_leading_axis_equals_members():
    designs = [DESIGNS["2d"][0], dict(DESIGNS["2d"][0], alpha_deg=[33, 31, 35, 30])]
    k2d = np.array([d["k2d"] for d in designs])
    alpha = np.radians([d["alpha_deg"] for d in designs])
    tau = np.array([d["tau"] for d in designs])
    batch = cf.Crease.from_2d(k2d=k2d, alpha=alpha, tau=tau, length=260.0, samples=50,
                              start=(-14.0, 17.0), heading=np.radians(50.0))
    assert batch.X.shape == (2, 50, 3) and batch.k.shape == (2, 50)
    for i, d in enumerate(designs):
        single = make_crease("2d", d, 50)
        np.testing.assert_allclose(batch.X[i], single.X, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch[i].tau, single.tau, rtol=0, atol=1e-15)
    assert not np.allclose(batch.X[0], batch.X[1])


def test_valley_is_the_mirror_of_the_mountain(paper200):
    m = cf.FoldModel(paper200, (make_crease("2d", DESIGNS["2d"][0], 60),)).mesh()
    v = cf.FoldModel(paper200, (make_crease("2d", DESIGNS["2d"][0], 60, assignment="valley"),)).mesh()
    np.testing.assert_array_equal(v.vertices_2d, m.vertices_2d)
    np.testing.assert_allclose(v.vertices_3d, m.vertices_3d * [1, 1, -1], atol=1e-12)
    np.testing.assert_array_equal(v.edge_fold_angle, -m.edge_fold_angle)
    assert set(v.edge_assignment[v.edge_kind == "crease"]) == {"V"}
    assert set(m.edge_assignment[m.edge_kind == "crease"]) == {"M"}


def test_mountain_folds_towards_the_back():
    c = circle()
    assert np.allclose(c.B[c.middle], [0, 0, -1])
    model = cf.FoldModel(cf.Paper.rectangle(200, 200), (c,))
    left, right = model.rulings
    assert np.all(left.direction_3d[:, 2] < 0) and np.all(right.direction_3d[:, 2] < 0)


@pytest.mark.parametrize("kwargs, field, message", [
    (dict(k2d=[0.01, 0.01], alpha=[0.5, -0.2], tau=[0, 0]), "alpha", "0 < alpha < 90"),
    (dict(k2d=[0.01, 0.01], alpha=[0.5, 1.7], tau=[0, 0]), "alpha", "0 < alpha < 90"),
    (dict(k2d=[0.01], alpha=[0.5, 0.5], tau=[0, 0]), "k2d", "at least 2 control values"),
])
def test_bad_crease_parameters_name_the_field(kwargs, field, message):
    with pytest.raises(cf.GeometryError, match=message) as err:
        cf.Crease.from_2d(length=100.0, samples=30, **kwargs)
    assert err.value.field == field


def test_curves_mode_rejects_k2d_larger_than_k():
    with pytest.raises(cf.GeometryError, match="k2d / k"):
        cf.Crease.from_curves(k2d=[0.01, 0.01], k=[0.009, 0.012], tau=[0, 0], length=100.0)


def test_curves_mode_takes_the_limit_where_k2d_and_k_vanish_together():
    # At an inflection k2d / k is 0/0; which side of zero each lands on is rounding (it differs
    # between machines), so within rounding of zero alpha is the limit k2d' / k'. Here k's zero is
    # 1e-13 away from k2d's, so between them the plain ratio is negative or 0.
    k2d = np.array([0.008, 0.004, -0.004, -0.008])
    for offset in (0.0, 1e-13, -1e-13):
        c = cf.Crease.from_curves(k2d=k2d, k=k2d / np.cos(np.radians(33.0)) + offset,
                                  tau=[0.0003] * 4, length=300.0, samples=100)
        p = c.params_at(np.array([0.5 - 1e-12, 0.5, 0.5 + 1e-12]))
        np.testing.assert_allclose(np.degrees(p["alpha"]), 33.0, atol=1e-6)
        assert np.all(np.isfinite(p["dalpha"]))
        np.testing.assert_allclose(p["dalpha"], 0.0, atol=1e-6)


def test_inflection_marks_undefined_rulings_instead_of_nan():
    c = cf.Crease.from_2d(k2d=[0.01, -0.01], alpha=[0.5, 0.6], tau=[0.0, 0.001], length=100.0, samples=31)
    assert c.undefined.any() and not c.undefined.all()
    assert c.where_undefined().endswith("mm")
    left, right = cf.FoldModel(cf.Paper.rectangle(200, 200), (c.replace(start=(50.0, 100.0)),)).rulings
    assert np.all(np.isfinite(left.beta)) and np.all(np.isfinite(right.direction_3d))
