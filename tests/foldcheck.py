"""An independent FOLD 1.2 checker for the exporter tests (json + numpy, no curvedfold)."""

from __future__ import annotations

import numpy as np


def _signed_area(p):
    return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])


def check_frame_topology(doc: dict, *, strict: bool = True) -> None:
    """Array lengths, indices, CCW faces, fold-angle signs against assignments.

    ``strict``: mountains strictly negative and valleys strictly positive; a motion
    frame that is flat has creases at angle 0, so its check is not strict.
    """
    v = np.asarray(doc["vertices_coords"], dtype=float)
    ev = np.asarray(doc["edges_vertices"])
    assign = doc["edges_assignment"]
    angle = np.asarray(doc["edges_foldAngle"], dtype=float)
    assert v.ndim == 2 and v.shape[1] == 2, "key frame is 2D"
    assert ev.shape == (len(assign), 2) and len(angle) == len(assign)
    assert ev.min() >= 0 and ev.max() < len(v)
    assert set(assign) <= {"B", "M", "V", "F"}
    for a, x in zip(assign, angle):
        if a == "M":
            assert -180 <= x < 0 or (not strict and x == 0)
        elif a == "V":
            assert 0 < x <= 180 or (not strict and x == 0)
        else:
            assert x == 0
    faces = doc["faces_vertices"]
    for f in faces:
        assert len(f) >= 3 and max(f) < len(v)
        assert _signed_area(v[f]) > 0, "faces counter-clockwise"
    edge_set = {frozenset(e) for e in ev.tolist()}
    for f in faces:
        for a, b in zip(f, f[1:] + f[:1]):
            assert frozenset((a, b)) in edge_set, "face sides are edges"


def frame_isometry(coords_2d, coords_3d, faces) -> float:
    """Largest length change over all vertex pairs of every face."""
    p2 = np.asarray(coords_2d, dtype=float)
    p3 = np.asarray(coords_3d, dtype=float)
    worst = 0.0
    for f in faces:
        f = np.asarray(f)
        i, j = np.triu_indices(len(f), 1)
        d2 = np.linalg.norm(p2[f[i]] - p2[f[j]], axis=1)
        d3 = np.linalg.norm(p3[f[i]] - p3[f[j]], axis=1)
        worst = max(worst, float(np.abs(d2 - d3).max()))
    return worst


def check_fold(doc: dict, *, isometry_mm: float) -> float:
    """All checks of a FOLD document; returns the worst isometry over its folded frames."""
    assert doc["file_spec"] == 1.2
    assert doc["frame_classes"] == ["creasePattern"] and doc["frame_attributes"] == ["2D"]
    assert doc["frame_unit"] == "mm"
    check_frame_topology(doc)
    frames = doc["file_frames"]
    assert frames, "a folded frame"
    worst = 0.0
    for fr in frames:
        assert fr["frame_classes"] == ["foldedForm"] and fr["frame_attributes"] == ["3D"]
        assert fr["frame_parent"] == 0
        coords = np.asarray(fr["vertices_coords"], dtype=float)
        assert coords.shape == (len(doc["vertices_coords"]), 3)
        assert np.all(np.isfinite(coords))
        worst = max(worst, frame_isometry(doc["vertices_coords"], coords, doc["faces_vertices"]))
    assert worst <= isometry_mm, worst
    return worst
