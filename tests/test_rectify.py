"""Rectification at inflections (thesis chapter 7): sections, blends, torsion, meshes."""

from importlib import resources

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import curvedfold as cf
from curvedfold.cli import main
from curvedfold.developability import face_flatness, face_isometry
from curvedfold.rectify import Rectify, total_torsion

PAPER = cf.Paper.rectangle(200.0, 200.0)


def s_crease(samples=100, **rect):
    c = cf.Crease.from_2d(k2d=[0.008, 0.004, -0.004, -0.008], alpha=np.radians([30, 32, 34, 36]),
                          tau=[0.0003] * 4, length=300.0, samples=samples, start=(-20.0, 60.0),
                          heading=np.radians(20.0))
    return c.rectified(Rectify(**rect)) if rect is not None else c


def two_inflections(samples=100):
    c = cf.Crease.from_2d(k2d=[0.003, -0.003, -0.003, 0.003], alpha=np.radians([33.0] * 4),
                          tau=[0.0002] * 4, length=240.0, samples=samples, start=(-20.0, 130.0),
                          heading=np.radians(-15.0))
    return c.rectified()


def test_alpha_constant_and_tau_zero_across_section_i():
    c = s_crease()
    (a, b), = c.rectification.sections()
    assert 0 < b - a < 10.0
    u = np.linspace(a, b, 201) / 300.0
    p = c.params_at(u)
    assert np.ptp(p["alpha"]) == 0.0 and np.all(p["tau"] == 0.0) and np.all(p["dalpha"] == 0.0)
    inside = (c.s >= a) & (c.s <= b)
    assert inside.any() and np.all(c.tau[inside] == 0.0) and np.ptp(c.alpha[inside]) == 0.0


def test_blends_are_c1_at_the_section_ends():
    c = s_crease()
    base = c.base
    L = 300.0
    for s0, s1, what in c.rectification.section_ii():
        for s_end in (s0, s1):
            if s_end in (0.0, L):
                continue
            eps = 1e-7
            u = np.array([s_end - eps, s_end + eps]) / L
            p = c.params_at(u)
            if what == "alpha":
                assert abs(p["alpha"][1] - p["alpha"][0]) < 1e-8
                assert abs(p["dalpha"][1] - p["dalpha"][0]) < 1e-6
            else:
                g = p["tau"] / p["k"]
                assert abs(g[1] - g[0]) < 1e-8 * max(1.0, abs(g[0]))
    # the far ends meet the original graph
    for s0, s1, what in c.rectification.section_ii():
        if what == "alpha":
            for s_end in (s0, s1):
                u = np.array([s_end]) / L
                inside = any(a <= s_end <= b for a, b in c.rectification.sections())
                if not inside:
                    assert c.params_at(u)["alpha"][0] == pytest.approx(base.params_at(u)["alpha"][0], abs=1e-12)


def test_total_torsion_is_preserved_and_curvature_unchanged():
    c = s_crease()
    before, after = total_torsion(c.base), total_torsion(c)
    assert after == pytest.approx(before, rel=1e-12)
    # an independent quadrature of the rectified tau
    cuts = sorted({0.0, 300.0, *[x for sec in c.rectification.sections() for x in sec],
                   *[x for s0, s1, _ in c.rectification.section_ii() for x in (s0, s1)]})
    indep = sum(quad(lambda s: float(c.params_at(np.array([s / 300.0]))["tau"][0]), a, b,
                     epsabs=1e-14, epsrel=1e-12)[0] for a, b in zip(cuts[:-1], cuts[1:]))
    assert indep == pytest.approx(before, rel=1e-9)
    np.testing.assert_array_equal(c.k2d, c.base.k2d)
    np.testing.assert_array_equal(c.X2d, c.base.X2d)


def test_straight_crease_with_constant_alpha_is_a_rigid_hinge():
    c = cf.Crease.from_2d(k2d=[0.0, 0.0], alpha=[0.5, 0.5], tau=[0.0, 0.0], length=250.0, samples=40,
                          start=(-10.0, 90.0), heading=0.1)
    for crease in (c, c.rectified()):
        model = cf.FoldModel(PAPER, (crease,))
        mesh = model.mesh()
        assert face_flatness(mesh).max() < 1e-12 and face_isometry(mesh).max() < 1e-12
        r = model.report()
        assert r.ok and r.undefined_rulings == 0
    hinge = cf.FoldModel(PAPER, (c.rectified(),)).mesh()
    assert hinge.n_faces == 2 and set(hinge.face_kind) == {"flat"}


@pytest.mark.parametrize("make", [s_crease, two_inflections])
def test_rectified_mesh_is_isometric_at_second_order(make):
    iso = []
    for n in (50, 100):
        model = cf.FoldModel(PAPER, (make(samples=n),))
        r = model.report()
        assert r.crossings == 0 and r.undefined_rulings == 0
        assert len(model.crease.rectification.sections()) == (2 if make is two_inflections else 1)
        assert np.all(np.isfinite(model.mesh().vertices_3d))
        iso.append(r.isometry_max)
    assert iso[0] / iso[1] >= 3.5, iso


def test_eliminated_rulings_leave_one_flat_face_per_side():
    model = cf.FoldModel(PAPER, (s_crease(),))
    mesh = model.mesh()
    (a, b), = model.crease.rectification.sections()
    merged = [f for f in range(mesh.n_faces) if mesh.face_sizes[f] > 5 and mesh.face_kind[f] == "flat"]
    assert len(merged) == 2
    kept = cf.FoldModel(PAPER, (s_crease(eliminate=False),)).mesh()
    assert (mesh.edge_kind == "ruling").sum() < (kept.edge_kind == "ruling").sum()
    report = model.report()
    assert (report.faces, report.vertices) == (mesh.n_faces, len(mesh.vertices_2d))


def test_bundled_s_crease_meets_the_thesis_figures(tmp_path):
    path = tmp_path / "s.toml"
    path.write_bytes((resources.files("curvedfold") / "examples" / "s-crease.toml").read_bytes())
    model = cf.load_spec(path)
    r = model.report()
    assert r.angle_sum_avg <= 7.1e-6 and r.angle_sum_max <= 1.5e-5       # Table 7-1
    assert r.flatness_avg <= 0.00208 and r.flatness_max <= 0.00927      # Table 7-2
    assert r.ok
    for n in (40, 60, 80, 100):
        assert model.replace(creases=(model.crease.replace(samples=n),)).report().crossings == 0
    text = path.read_text().replace("rectify = {", "norectify = {")
    text = "\n".join(l for l in text.splitlines() if not l.startswith("norectify"))
    plain = tmp_path / "plain.toml"
    plain.write_text(text)
    report = cf.load_spec(plain).report()
    assert not report.ok and (report.undefined_rulings > 0 or report.crossings > 0)


def test_motion_rectifies_every_frame():
    model = cf.FoldModel(PAPER, (s_crease(samples=100),))
    motion = model.motion(frames=5)
    fc = motion.frames.crease
    assert fc.mode == "rectified"
    for f in range(4):
        (a, b), = fc.rectification.sections((f,))
        inside = (fc.s[f] >= a) & (fc.s[f] <= b) if fc.s.ndim > 1 else (fc.s >= a) & (fc.s <= b)
        assert np.ptp(fc.alpha[f][inside]) == 0.0 and np.all(fc.tau[f][inside] == 0.0)
    assert all(r.crossings == 0 for r in motion.reports())
    end = motion.mesh(4)
    np.testing.assert_allclose(end.vertices_3d[:, 2], 0.0, atol=1e-9)


#: the generated cases of test_inflected_creases_never_give_nan that must be built (not rejected) for it to count (derandomized: the
#: same cases every run)
MIN_BUILT_INFLECTED_CREASES_NEVER_GIVE_NAN = 10


def test_inflected_creases_never_give_nan():
    built = []

    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
    @given(k0=st.floats(0.002, 0.015), k1=st.floats(-0.015, -0.002),
           alpha=st.lists(st.floats(5.0, 70.0), min_size=2, max_size=5),
           tau=st.lists(st.floats(-0.002, 0.002), min_size=2, max_size=5),
           samples=st.integers(10, 120), rectify=st.booleans())
    def case(k0, k1, alpha, tau, samples, rectify):
        try:
            c = cf.Crease.from_2d(k2d=[k0, k1], alpha=np.radians(alpha), tau=tau, length=260.0,
                                  samples=samples, start=(-14.0, 100.0), heading=0.2)
            if rectify:
                c = c.rectified()
            model = cf.FoldModel(PAPER, (c,))
            mesh = model.mesh()
            r = model.report()
        except cf.CurvedFoldError:
            return
        built.append(1)
        assert np.all(np.isfinite(mesh.vertices_3d))
        assert all(np.isfinite(v) for v in r.to_dict().values() if isinstance(v, float))

    case()
    assert len(built) >= MIN_BUILT_INFLECTED_CREASES_NEVER_GIVE_NAN, f"only {len(built)} generated cases were built"


@pytest.mark.parametrize("table, path", [
    ("{ threshold = 0.0 }", "crease[0].rectify.threshold"),
    ("{ threshold = -1.0 }", "crease[0].rectify.threshold"),
    ("{ width_i_mm = 200.0 }", "crease[0].rectify.width_i_mm"),
    ("{ alhpa = true }", "crease[0].rectify.alhpa"),
    ("{ bezier = 0.7 }", "crease[0].rectify.bezier"),
    ("7", "crease[0].rectify"),
])
def test_bad_rectify_input_names_the_field(tmp_path, table, path):
    text = (resources.files("curvedfold") / "examples" / "s-crease.toml").read_text()
    bad = tmp_path / "bad.toml"
    lines = [l if not l.startswith("rectify =") else f"rectify = {table}" for l in text.splitlines()]
    bad.write_text("\n".join(lines))
    result = CliRunner().invoke(main, ["check", str(bad)])
    assert result.exit_code == 2, result.output
    line = [l for l in result.output.splitlines() if l.startswith("error:")]
    assert len(line) == 1 and path in line[0], line


def test_plot_draws_before_after_and_sections(tmp_path):
    import xml.etree.ElementTree as ET

    path = tmp_path / "s.toml"
    path.write_bytes((resources.files("curvedfold") / "examples" / "s-crease.toml").read_bytes())
    out = tmp_path / "s.params.svg"
    result = CliRunner().invoke(main, ["plot", str(path), "-o", str(out), "--frames", "4"])
    assert result.exit_code == 0, result.output
    root = ET.parse(out).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    panels = [g for g in root.iter(f"{ns}g") if (g.get("class") or "").startswith("panel")]
    assert [p.get("class").split()[1] for p in panels] == ["k", "k2d", "tau", "alpha", "beta_L", "beta_R"]
    shaded = [r for r in root.iter(f"{ns}rect") if (r.get("class") or "").startswith("section")]
    assert {r.get("class") for r in shaded} == {"section-i", "section-ii"}
    assert len(panels[0].findall(f"{ns}polyline")) == 2 + 3  # before, after, three more frames
    one = CliRunner().invoke(main, ["example", "one-crease", "-o", str(tmp_path)])
    assert one.exit_code == 0
    assert CliRunner().invoke(main, ["plot", str(tmp_path / "one-crease.toml"), "-o",
                                     str(tmp_path / "o.svg")]).exit_code == 0


def test_rectification_in_mode_3d_keeps_k_and_in_mode_curves_only_tau():
    c3 = cf.Crease.from_3d(k=[0.009, 0.004, -0.004, -0.009], tau=[0.0003] * 4,
                           alpha=np.radians([30, 32, 34, 36]), length=300.0, samples=100,
                           start=(-20.0, 60.0), heading=np.radians(20.0))
    r3 = c3.rectified()
    np.testing.assert_array_equal(r3.k, c3.k)
    assert not np.array_equal(r3.k2d, c3.k2d)  # k2d = k cos(alpha) follows the new alpha
    np.testing.assert_allclose(r3.k2d, r3.k * np.cos(r3.alpha), rtol=1e-14)
    assert total_torsion(r3) == pytest.approx(total_torsion(c3), rel=1e-12)
    k2d = np.array([0.008, 0.004, -0.004, -0.008])
    cc = cf.Crease.from_curves(k2d=k2d, k=k2d / np.cos(np.radians(33.0)), tau=[0.0003] * 4,
                               length=300.0, samples=100, start=(-20.0, 60.0), heading=np.radians(20.0))
    with pytest.raises(cf.GeometryError, match="rectify.alpha = false"):
        cc.rectified()
    rc = cc.rectified(Rectify(alpha=False))
    np.testing.assert_array_equal(rc.alpha, cc.alpha)
    (a, b), = rc.rectification.sections()
    assert np.all(rc.tau[(rc.s >= a) & (rc.s <= b)] == 0.0)
