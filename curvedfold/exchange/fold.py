"""FOLD 1.2 (JSON): the crease pattern as key frame, the folded state in file_frames.

Key frame: ``frame_classes ["creasePattern"]``, ``frame_attributes ["2D"]``,
``frame_unit "mm"``, ``edges_assignment`` B/M/V/F (rulings are F: Origami
Simulator leaves U and J unconstrained), ``edges_foldAngle`` in degrees
(2 alpha, negative for mountains), ``faces_vertices`` counter-clockwise.
``file_frames[0]`` is the folded state (``foldedForm``, ``3D``, parent 0,
inheriting the topology). Custom keys carry curvedfold's labels.
"""

from __future__ import annotations

import json

import numpy as np

from .. import __version__
from ._common import finite_mesh, is_motion, model_name


def _round(a, nd=12):
    return [[round(float(x), nd) for x in row] for row in a]


#: outline edges shorter than this (mm) are joined in FOLD files (see
#: :meth:`curvedfold.mesh.Mesh.without_short_outline_edges`)
SHORT_EDGE_MM = 1e-2


def _mesh(model):
    return finite_mesh(model).without_short_outline_edges(SHORT_EDGE_MM)


def document(model) -> dict:
    mesh = _mesh(model)
    return {
        "file_spec": 1.2,
        "file_creator": f"curvedfold {__version__}",
        "file_classes": ["singleModel"],
        "file_title": model_name(model),
        "frame_title": "crease pattern",
        "frame_classes": ["creasePattern"],
        "frame_attributes": ["2D"],
        "frame_unit": "mm",
        "vertices_coords": _round(mesh.vertices_2d),
        "edges_vertices": mesh.edges.tolist(),
        "edges_assignment": mesh.edge_assignment.tolist(),
        "edges_foldAngle": [round(float(a), 12) for a in mesh.edge_fold_angle],
        "faces_vertices": [f.tolist() for f in mesh.faces],
        "curvedfold:edges_kind": mesh.edge_kind.tolist(),
        "curvedfold:faces_side": mesh.face_side.tolist(),
        "curvedfold:faces_kind": mesh.face_kind.tolist(),
        "file_frames": [{
            "frame_title": "folded state",
            "frame_classes": ["foldedForm"],
            "frame_attributes": ["3D"],
            "frame_unit": "mm",
            "frame_parent": 0,
            "frame_inherit": True,
            "vertices_coords": _round(mesh.vertices_3d),
        }],
    }


def motion_document(motion) -> dict:
    """Key frame: the design's crease pattern; file_frames: every frame's folded state.

    Rulings move during a motion, so a frame whose 2D pattern differs from the
    key frame carries its own topology and its 2D coordinates under
    ``curvedfold:vertices_coords_2d``.
    """
    meshes = [_mesh(m) for m in motion.meshes]
    doc = document(motion.model)
    doc["file_classes"] = ["singleModel", "animation"]
    key = _mesh(motion.model)
    frames = []
    for f, (mesh, t) in enumerate(zip(meshes, motion.t)):
        frame = {
            "frame_title": f"frame {f}",
            "frame_classes": ["foldedForm"],
            "frame_attributes": ["3D"],
            "frame_unit": "mm",
            "frame_parent": 0,
            "curvedfold:t": float(t),
            "vertices_coords": _round(mesh.vertices_3d),
        }
        same = (mesh.vertices_2d.shape == key.vertices_2d.shape
                and np.array_equal(mesh.face_indices, key.face_indices)
                and np.abs(mesh.vertices_2d - key.vertices_2d).max() <= 1e-9)
        if same:
            frame["frame_inherit"] = True
            frame["edges_foldAngle"] = [round(float(a), 12) for a in mesh.edge_fold_angle]
        else:
            frame.update({
                "frame_inherit": False,
                "curvedfold:vertices_coords_2d": _round(mesh.vertices_2d),
                "edges_vertices": mesh.edges.tolist(),
                "edges_assignment": mesh.edge_assignment.tolist(),
                "edges_foldAngle": [round(float(a), 12) for a in mesh.edge_fold_angle],
                "faces_vertices": [fv.tolist() for fv in mesh.faces],
            })
        frames.append(frame)
    doc["file_frames"] = frames
    return doc


def to_bytes(model) -> bytes:
    doc = motion_document(model) if is_motion(model) else document(model)
    return (json.dumps(doc, allow_nan=False) + "\n").encode()
