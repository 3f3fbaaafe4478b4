"""Every exporter read back by an independent reader."""

import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh

import curvedfold as cf
from curvedfold.exchange import export, to_bytes
from foldcheck import check_fold

VALIDATOR_JS = Path(__file__).parent / "tools" / "validate_gltf.js"


def node_env(package: str = "gltf-validator"):
    """Environment whose NODE_PATH holds ``package`` (skip, or fail under CI, without it)."""
    node = shutil.which("node")
    candidates = [os.environ.get("CURVEDFOLD_NODE_PATH", ""),
                  str(Path(__file__).resolve().parents[1] / ".ci" / "node" / "node_modules")]
    npm = shutil.which("npm")
    if npm:
        out = subprocess.run([npm, "root", "-g"], capture_output=True, text=True)
        candidates.append(out.stdout.strip())
    for c in candidates:
        if node and c and (Path(c) / package).is_dir():
            return {**os.environ, "NODE_PATH": c}
    reason = (f"node with the npm package {package} is not installed (.ci/run installs it"
              " into .ci/node)")
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(reason)
    pytest.skip(reason)


def validate_glb(path: Path) -> dict:
    env = node_env("gltf-validator")
    out = subprocess.run(["node", str(VALIDATOR_JS), str(path)], capture_output=True, text=True,
                         env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[0])["issues"]


def fold_library_check(paths) -> list[dict]:
    """The FOLD library's reading of FOLD files (tests/tools/check_fold.js)."""
    env = node_env("fold")
    out = subprocess.run(["node", str(Path(__file__).parent / "tools" / "check_fold.js"), *map(str, paths)],
                         capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    return [json.loads(line) for line in out.stdout.splitlines()]


def test_fold_library_reads_static_and_motion_files(one_crease, tmp_path):
    paths = [export(one_crease, tmp_path / "m.fold"),
             export(one_crease.motion(frames=4), tmp_path / "m.motion.fold")]
    results = fold_library_check(paths)
    assert [r["frames"] for r in results] == [2, 5]
    for r in results:
        assert r["faces_not_found"] == 0
        assert r["worst_isometry"] < 1e-4


def test_obj_keeps_quads_groups_and_uv(one_crease, tmp_path):
    path = export(one_crease, tmp_path / "m.obj")
    mesh = one_crease.mesh()
    text = path.read_text()
    assert text.startswith("# curvedfold OBJ") and "units: mm" in text
    faces = [l.split()[1:] for l in text.splitlines() if l.startswith("f ")]
    assert len(faces) == mesh.n_faces
    assert sum(len(f) == 4 for f in faces) > 0.9 * len(faces)
    assert "g L_crease0" in text and "g R_crease0" in text
    tm = trimesh.load(path, process=False, maintain_order=True, force="mesh")
    np.testing.assert_allclose(tm.vertices, mesh.vertices_3d, atol=1e-6)
    assert len(tm.faces) == len(mesh.triangles)
    uv = np.array([l.split()[1:] for l in text.splitlines() if l.startswith("vt ")], dtype=float)
    assert uv.min() >= -1e-12 and uv.max() <= 1 + 1e-12
    np.testing.assert_allclose(uv * 200.0, mesh.vertices_2d, atol=1e-6)


def test_glb_reads_back_in_trimesh_and_validates(one_crease, tmp_path):
    path = export(one_crease, tmp_path / "m.glb")
    mesh = one_crease.mesh()
    scene = trimesh.load(path, process=False)
    geom = list(scene.geometry.values())[0]
    tri = mesh.triangles
    np.testing.assert_allclose(geom.vertices, mesh.vertices_3d[tri].reshape(-1, 3) * 1e-3, atol=1e-7)
    issues = validate_glb(path)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]


def test_svg_colours_opacity_and_scale(one_crease, tmp_path):
    from curvedfold.hygiene import clean

    path = export(one_crease, tmp_path / "m.svg")
    mesh = clean(one_crease.mesh())
    root = ET.parse(path).getroot()
    ns = {"s": "http://www.w3.org/2000/svg"}
    assert root.get("width") == "200mm" and root.get("height") == "200mm"
    assert [float(x) for x in root.get("viewBox").split()] == [0, 0, 2000, 2000]
    colours = {"#000000": "B", "#FF0000": "M", "#0000FF": "V", "#FFFF00": "F"}
    seen = {"B": 0, "M": 0, "V": 0, "F": 0}
    ends = np.c_[mesh.vertices_2d[mesh.edges[:, 0]], mesh.vertices_2d[mesh.edges[:, 1]]]
    expected = np.c_[ends[:, 0] * 10, (200 - ends[:, 1]) * 10, ends[:, 2] * 10, (200 - ends[:, 3]) * 10]
    for g in root.iter("{http://www.w3.org/2000/svg}g"):
        kind = colours[g.get("stroke")]
        for line in g.findall("s:line", ns):
            seen[kind] += 1
            xy = np.array([float(line.get(k)) for k in ("x1", "y1", "x2", "y2")])
            edge = np.argmin(np.abs(expected - xy).max(axis=1))
            assert np.abs(expected[edge] - xy).max() < 1e-3
            assert mesh.edge_assignment[edge] == kind
            if kind in "MV":
                angle = mesh.edge_fold_angle[edge]
                assert abs(float(line.get("stroke-opacity")) - abs(angle) / 180) < 1e-5
                assert 0 < float(line.get("stroke-opacity")) < 1
    counts = {k: int((mesh.edge_assignment == k).sum()) for k in seen}
    assert seen == counts and counts["M"] > 0 and counts["F"] > 0


def test_fold_lengths_orientation_signs_and_isometry(one_crease, tmp_path):
    path = export(one_crease, tmp_path / "m.fold")
    doc = json.loads(path.read_text())
    worst = check_fold(doc, isometry_mm=1e-3)
    # mesh hygiene (short edges merged, faces triangulated) moves vertices by less than 0.5 mm
    # where the surface barely bends: the file stays isometric to within twice the model's figure
    assert worst <= 2 * one_crease.report().isometry_max
    assert all(len(f) == 3 for f in doc["faces_vertices"])
    assert "F" in doc["edges_assignment"] and "U" not in doc["edges_assignment"]


def test_valley_fold_angles_are_positive(paper200, tmp_path):
    from designs import DESIGNS, make_crease

    model = cf.FoldModel(paper200, (make_crease("2d", DESIGNS["2d"][0], 50, assignment="valley"),))
    doc = json.loads(to_bytes(model, "fold"))
    check_fold(doc, isometry_mm=1e-2)
    angles = [a for a, s in zip(doc["edges_foldAngle"], doc["edges_assignment"]) if s == "V"]
    assert angles and min(angles) > 0


def test_report_json_matches_the_report(one_crease, tmp_path):
    path = export(one_crease, tmp_path / "m.json")
    data = json.loads(path.read_text())
    assert data == json.loads(json.dumps(one_crease.report().to_dict()))
    text = one_crease.report().to_text()
    assert f"{data['angle_sum_max']:.3e}" in text and f"{data['isometry_max']:.3e}" in text


def test_unknown_extension_and_no_partial_file(one_crease, tmp_path, monkeypatch):
    with pytest.raises(cf.ExportError, match="unknown extension"):
        export(one_crease, tmp_path / "m.stl")
    bad = one_crease.mesh().with_vertices_3d(np.full_like(one_crease.mesh().vertices_3d, np.nan))
    monkeypatch.setattr(cf.FoldModel, "mesh", lambda self: bad)
    for ext in (".obj", ".glb", ".svg", ".fold"):
        with pytest.raises(cf.ExportError, match="non-finite"):
            export(one_crease, tmp_path / f"nan{ext}")
    assert list(tmp_path.iterdir()) == []
