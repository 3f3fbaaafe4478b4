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

from .. import __version__
from ._common import finite_mesh, model_name


def _round(a, nd=12):
    return [[round(float(x), nd) for x in row] for row in a]


def document(model) -> dict:
    mesh = finite_mesh(model)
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


def to_bytes(model) -> bytes:
    return (json.dumps(document(model), allow_nan=False) + "\n").encode()
