"""Fold motions: moving rulings, batched frames, exports, self-collision."""

import json

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

import curvedfold as cf
from curvedfold.cli import main
from curvedfold.collision import self_intersections
from curvedfold.developability import face_isometry
from curvedfold.exchange import export, to_bytes
from designs import DESIGNS, make_crease
from foldcheck import check_frame_topology, frame_isometry


def model_of(mode="2d", design=0, samples=80, **kw):
    return cf.FoldModel(cf.Paper.rectangle(200.0, 200.0),
                        (make_crease(mode, DESIGNS[mode][design], samples, **kw),), name="m")


def test_frame_zero_is_the_static_build_and_the_end_is_flat():
    model = model_of()
    motion = model.motion(frames=15, to="flat")
    m0, ms = motion.mesh(0), model.mesh()
    np.testing.assert_allclose(m0.vertices_3d, ms.vertices_3d, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(m0.face_indices, ms.face_indices)
    end = motion.mesh(14)
    np.testing.assert_allclose(end.vertices_3d[:, 2], 0.0, atol=1e-9)
    np.testing.assert_allclose(end.vertices_3d[:, :2], end.vertices_2d, atol=1e-9)
    assert motion.reports()[0].to_dict() == model.report().to_dict()


def test_frames_are_computed_through_the_leading_axis():
    motion = model_of().motion(frames=7)
    assert motion.frames.batch_shape == (7,)
    assert motion.frames.crease.X.shape == (7, 80, 3)
    assert motion.frames.strips.x3d.shape[0] == 7
    alphas = [r.alpha_max_deg for r in motion.reports()]
    assert np.all(np.diff(alphas) < 0) and alphas[-1] == 0.0


@pytest.mark.parametrize("mode", list(DESIGNS))
def test_every_frame_is_isometric_at_second_order(mode):
    worst = []
    for n in (41, 81):
        motion = model_of(mode, 0, n).motion(frames=6, to="flat")
        per_frame = [face_isometry(m).max() for m in motion.meshes]
        assert per_frame == pytest.approx([r.isometry_max for r in motion.reports()], rel=1e-9, abs=1e-14)
        worst.append(max(per_frame))
    assert worst[0] / worst[1] >= 3.5, worst


def test_rulings_move_when_alpha_varies_and_stay_when_it_does_not():
    moving = model_of().motion(frames=11)
    assert moving.ruling_transition[5].max() > 1.0
    c = cf.Crease.from_2d(k2d=[0.0065] * 2, alpha=[0.6] * 2, tau=[0.0] * 2, length=260.0, samples=60,
                          start=(-14.0, 17.0), heading=np.radians(50))
    still = cf.FoldModel(cf.Paper.rectangle(200, 200), (c,)).motion(frames=11)
    assert still.ruling_transition.max() < 1e-9
    still_f = cf.FoldModel(cf.Paper.rectangle(200, 200), (c,)).motion(frames=11, to="folded",
                                                                       alpha_max=np.radians(60))
    assert still_f.ruling_transition.max() < 1e-9


def test_flat_end_uses_the_limit_of_the_rulings():
    motion = model_of().motion(frames=41)
    left = motion.frames.rulings[0].beta
    # the flat frame's rulings continue the last folded frames smoothly
    step = np.abs(left[-1] - left[-2]).max()
    assert step < 2 * np.abs(left[-2] - left[-3]).max() + 1e-12


def test_no_jumps_between_consecutive_frames():
    steps = {}
    for frames in (21, 41):
        motion = model_of().motion(frames=frames)
        st = motion.frames.strips
        # the same slots in every frame: crease vertices and ruling ends on the paper throughout
        p = np.arange(int(st.a.max()) + 1, int(st.b.min()) + 2)
        slots = np.r_[p, st.left(p), st.right(p)]
        v = st.x3d[:, slots]
        steps[frames] = np.linalg.norm(np.diff(v, axis=0), axis=-1).max()
    # the largest step scales like 1 / frames (no pose swing, no jump)
    assert steps[21] * 20 == pytest.approx(steps[41] * 40, rel=0.15)
    assert steps[21] < 20.0


def test_folding_towards_alpha_max():
    motion = model_of().motion(frames=9, to="folded", alpha_max=np.radians(70))
    assert motion.reports()[-1].alpha_max_deg == pytest.approx(70.0)
    assert motion.reports()[-1].alpha_min_deg == pytest.approx(70.0)
    with pytest.raises(cf.GeometryError, match="alpha_max"):
        model_of().motion(frames=9, to="folded", alpha_max=np.radians(20))


def _segment_hits_triangle(p, q, tri, eps=1e-9):
    """Independent check (Moller-Trumbore): does segment pq cross triangle's interior?"""
    d = q - p
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    h = np.cross(d, e2)
    det = e1 @ h
    if abs(det) < 1e-12:
        return False
    s = p - tri[0]
    u = (s @ h) / det
    qv = np.cross(s, e1)
    v = (d @ qv) / det
    t = (e2 @ qv) / det
    return eps < u and eps < v and u + v < 1 - eps and eps < t < 1 - eps


def test_designed_self_intersection_is_caught_and_confirmed():
    c = cf.Crease.from_2d(k2d=[0.00625, 0.00714, 0.00667, 0.00625], alpha=np.radians([82] * 4),
                          tau=[0.0] * 4, length=260.0, samples=60, start=(-14.0, 17.0),
                          heading=np.radians(50))
    model = cf.FoldModel(cf.Paper.rectangle(200, 200), (c,))
    mesh = model.mesh()
    pairs = self_intersections(mesh)
    assert len(pairs) > 0
    report = model.report(collisions=True)
    assert report.collisions == len(pairs) and not report.ok
    tri, owner = mesh.triangles, mesh.triangle_face
    p = mesh.vertices_3d
    for f, g in pairs[:10]:
        ta = [p[t] for t in tri[owner == f]]
        tb = [p[t] for t in tri[owner == g]]
        confirmed = any(_segment_hits_triangle(x[i], x[(i + 1) % 3], y)
                        for x, y in [(a, b) for a in ta for b in tb] + [(b, a) for a in ta for b in tb]
                        for i in range(3))
        assert confirmed, (f, g)


def test_clean_design_has_no_collision_in_any_frame():
    motion = model_of().motion(frames=8)
    assert all(len(c) == 0 for c in motion.collisions)
    assert motion.first_collision_frame is None
    assert model_of().report(collisions=True).collisions == 0


def test_animated_glb_validates_and_trimesh_reads_the_base(tmp_path):
    from test_exchange import validate_glb

    for to in ("flat", "folded"):
        motion = model_of("3d", 0, 60).motion(frames=6, to=to, alpha_max=np.radians(60))
        path = export(motion, tmp_path / f"m-{to}.motion.glb")
        doc = trimesh.load(path, process=False)
        issues = validate_glb(path)
        assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]
        gl = json.loads(path.read_bytes()[20:20 + int.from_bytes(path.read_bytes()[12:16], "little")])
        assert len(gl["animations"]) == 1
        if motion.constant_topology:
            assert "targets" in gl["meshes"][0]["primitives"][0]
        else:
            assert len(gl["meshes"]) == 6
        geom = list(doc.geometry.values())[0]
        m0 = motion.mesh(0)
        np.testing.assert_allclose(geom.vertices, m0.vertices_3d[m0.triangles].reshape(-1, 3) * 1e-3, atol=1e-7)
    flat = model_of(samples=100).motion(frames=20)
    assert flat.constant_topology  # morph targets
    path = export(flat, tmp_path / "flat.motion.glb")
    assert validate_glb(path)["numErrors"] == 0


def test_multi_frame_fold_passes_the_checks_frame_by_frame(tmp_path):
    motion = model_of().motion(frames=6)
    doc = json.loads(to_bytes(motion, "fold"))
    assert "animation" in doc["file_classes"]
    check_frame_topology(doc)
    assert len(doc["file_frames"]) == 6
    for f, frame in enumerate(doc["file_frames"]):
        assert frame["frame_classes"] == ["foldedForm"] and frame["frame_parent"] == 0
        if frame["frame_inherit"]:
            coords2d, faces = doc["vertices_coords"], doc["faces_vertices"]
        else:
            coords2d, faces = frame["curvedfold:vertices_coords_2d"], frame["faces_vertices"]
            check_frame_topology({"vertices_coords": coords2d, **{k: frame[k] for k in (
                "edges_vertices", "edges_assignment", "edges_foldAngle", "faces_vertices")}},
                strict=f < 5)
        assert frame_isometry(coords2d, frame["vertices_coords"], faces) < 1e-3
    assert doc["file_frames"][0]["frame_inherit"] is True
    assert doc["file_frames"][3]["frame_inherit"] is False  # its rulings moved


def test_filmstrip_and_tables(tmp_path):
    import xml.etree.ElementTree as ET

    motion = model_of().motion(frames=4)
    root = ET.fromstring(to_bytes(motion, "svg"))
    frames = [g for g in root.iter("{http://www.w3.org/2000/svg}g") if (g.get("id") or "").startswith("frame")]
    assert len(frames) == 4
    data = json.loads(to_bytes(motion, "report"))
    assert data["frames"] == 4 and len(data["frame_reports"]) == 4
    assert data["frame_reports"][0]["transition_left_deg"] == 0.0
    csv = to_bytes(motion, "report_csv").decode().splitlines()
    assert len(csv) == 5 and csv[0].startswith("frame,t,")


def test_motion_cli_and_spec_table(tmp_path):
    runner = CliRunner()
    assert runner.invoke(main, ["example", "one-crease", "-o", str(tmp_path)]).exit_code == 0
    spec = tmp_path / "one-crease.toml"
    out = tmp_path / "out"
    result = runner.invoke(main, ["motion", str(spec), "--frames", "5", "-o", str(out)])
    assert result.exit_code == 0, result.output
    for ext in ("glb", "fold", "svg", "json", "csv"):
        assert (out / f"one-crease.motion.{ext}").stat().st_size > 0
    assert "5 frames to flat" in result.output
    again = runner.invoke(main, ["motion", str(spec), "--frames", "5", "-o", str(out)])
    assert again.exit_code == 2 and "--overwrite" in again.output
    bad = runner.invoke(main, ["motion", str(spec), "--frames", "1", "-o", str(out)])
    assert bad.exit_code == 2
    bad = runner.invoke(main, ["motion", str(spec), "--alpha-max-deg", "90", "-o", str(out)])
    assert bad.exit_code == 2

    text = spec.read_text()
    for table, path in [('[motion]\nframes = 1\n', "motion.frames"),
                        ('[motion]\nalpha_max_deg = 90.0\n', "motion.alpha_max_deg"),
                        ('[motion]\nframe = 10\n', "motion.frame"),
                        ('[motion]\nto = "folded"\nalpha_max_deg = 20.0\n', "motion.alpha_max_deg")]:
        bad_spec = tmp_path / "bad.toml"
        bad_spec.write_text(text + "\n" + table)
        result = runner.invoke(main, ["check", str(bad_spec)])
        assert result.exit_code == 2, (table, result.output)
        line = [l for l in result.output.splitlines() if l.startswith("error:")]
        assert len(line) == 1 and path in line[0], (table, line)

    good = tmp_path / "with-motion.toml"
    good.write_text(text + '\n[motion]\nframes = 4\nto = "flat"\n')
    result = runner.invoke(main, ["check", str(good)])
    assert result.exit_code == 0 and "4 frames to flat" in result.output
    result = runner.invoke(main, ["build", str(good), "-o", str(tmp_path / "b")])
    assert result.exit_code == 0
    assert (tmp_path / "b" / "one-crease.motion.glb").exists()
    colliding = tmp_path / "colliding.toml"
    colliding.write_text(text + '\n[motion]\nframes = 6\nto = "folded"\nalpha_max_deg = 88.0\n')
    result = runner.invoke(main, ["check", str(colliding)])
    assert result.exit_code == 1 and "collide" in result.output


def _glb_frames(path):
    """Every frame of an animated GLB as (3D mm, 2D mm) triangle soups, read with plain numpy."""
    data = path.read_bytes()
    n_json = int.from_bytes(data[12:16], "little")
    doc = json.loads(data[20:20 + n_json])
    blob = data[20 + n_json + 8:]

    def accessor(i):
        a = doc["accessors"][i]
        v = doc["bufferViews"][a["bufferView"]]
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[a["type"]]
        arr = np.frombuffer(blob, dtype="<f4", count=a["count"] * width, offset=v["byteOffset"])
        return arr.reshape(a["count"], width).astype(float)

    box = doc["asset"]["extras"]["curvedfold"]

    def to_mm(uv):
        return np.c_[box["xmin"] + uv[:, 0] * box["width"], box["ymin"] + (1 - uv[:, 1]) * box["height"]]

    prim = doc["meshes"][0]["primitives"][0]
    pos, tex = accessor(prim["attributes"]["POSITION"]), accessor(prim["attributes"]["TEXCOORD_0"])
    frames = [(pos * 1e3, to_mm(tex))]
    for t in prim.get("targets", []):
        frames.append(((pos + accessor(t["POSITION"])) * 1e3, to_mm(tex + accessor(t["TEXCOORD_0"]))))
    return frames


def test_every_glb_frame_is_isometric_to_its_own_pattern(tmp_path):
    motion = model_of(samples=100).motion(frames=12)
    assert motion.constant_topology
    path = export(motion, tmp_path / "m.motion.glb")
    frames = _glb_frames(path)
    assert len(frames) == 12
    for f, (p3, p2) in enumerate(frames):
        tri3, tri2 = p3.reshape(-1, 3, 3), p2.reshape(-1, 3, 2)
        for i, j in ((0, 1), (1, 2), (0, 2)):
            d3 = np.linalg.norm(tri3[:, i] - tri3[:, j], axis=1)
            d2 = np.linalg.norm(tri2[:, i] - tri2[:, j], axis=1)
            assert np.abs(d3 - d2).max() < 2e-4, f  # float32 in the file
        np.testing.assert_allclose(p2, motion.mesh(f).vertices_2d[motion.mesh(f).triangles].reshape(-1, 2),
                                   atol=1e-4)
