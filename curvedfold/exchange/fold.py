"""FOLD 1.2 (JSON): the crease pattern as key frame, the folded state in file_frames.

Key frame: ``frame_classes ["creasePattern"]``, ``frame_attributes ["2D"]``,
``frame_unit "mm"``, ``edges_assignment`` B/M/V/F, ``edges_foldAngle`` in degrees
(positive valley, negative mountain; a crease's is 2 alpha), ``faces_vertices``
counter-clockwise. Every edge's fold angle is its dihedral angle in the folded state
(``file_frames[0]``): the rulings, which carry the bending of the surfaces between them, are
``M``/``V`` with their own small angles (kind ``ruling`` in ``curvedfold:edges_kind``; F only
where flat), since Origami Simulator folds every edge to its ``edges_foldAngle`` (F edges to 0)
and leaves U and J unconstrained.
``file_frames[0]`` is the folded state (``foldedForm``, ``3D``, parent 0,
inheriting the topology). Custom keys carry curvedfold's labels.

Every frame's mesh goes through :func:`curvedfold.hygiene.clean` first (DESIGN.md, Mesh
hygiene; docs/origami-simulator.md): one sheet, slits as cuts (``B``), no edge shorter than
``min_edge_mm`` (0.5 mm by default, ``curvedfold:min_edge_mm``), every face a triangle (the
triangulation's edges are ``F``, kind ``diagonal``), so a consumer that triangulates or merges
nearby vertices (Origami Simulator) reads the file's own vertices, edges and faces. Where
pieces that share vertices in the pattern do not meet in the folded state (the segments of a
rotational design), the folded frame places a shared vertex at the midpoint of its positions
and lists each position under ``curvedfold:shared_vertices`` (the separate-vertex model).
"""

from __future__ import annotations

import json

import numpy as np

from .. import __version__
from ._common import finite_mesh, is_motion, model_name


def _round(a, nd=12):
    return [[round(float(x), nd) for x in row] for row in a]


#: the shortest edge written to FOLD files is never below this (mm): the FOLD library cannot
#: order edges a fraction of a micrometre long, whatever ``min_edge_mm`` asks
SHORT_EDGE_MM = 1e-2


def _mesh(model, min_edge_mm=None):
    from ..hygiene import MIN_EDGE_MM, clean

    m = MIN_EDGE_MM if min_edge_mm is None else float(min_edge_mm)
    return clean(finite_mesh(model), min_edge_mm=max(m, SHORT_EDGE_MM))


def _shared(mesh) -> dict:
    if not mesh.shared:
        return {}
    vs = sorted(mesh.shared)
    gap = max(float(np.linalg.norm(p - p.mean(0), axis=1).max() * 2) for p in mesh.shared.values())
    return {"curvedfold:shared_vertices": {
        "placement": "midpoint: a vertex shared by pieces that do not meet in this state is"
                     " placed at the mean of its positions on the pieces",
        "largest_gap_mm": round(gap, 9), "vertices": vs,
        "positions": [_round(mesh.shared[v]) for v in vs]}}


def document(model, *, min_edge_mm=None) -> dict:
    mesh = _mesh(model, min_edge_mm)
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
        "curvedfold:min_edge_mm": max(SHORT_EDGE_MM, mesh_min_edge(min_edge_mm)),
        "file_frames": [{
            "frame_title": "folded state",
            "frame_classes": ["foldedForm"],
            "frame_attributes": ["3D"],
            "frame_unit": "mm",
            "frame_parent": 0,
            "frame_inherit": True,
            "vertices_coords": _round(mesh.vertices_3d),
            **_shared(mesh),
        }],
    }


def mesh_min_edge(min_edge_mm) -> float:
    from ..hygiene import MIN_EDGE_MM

    return MIN_EDGE_MM if min_edge_mm is None else float(min_edge_mm)


def motion_document(motion, *, min_edge_mm=None) -> dict:
    """Key frame: the design's crease pattern; file_frames: every frame's folded state.

    Rulings move during a motion, so a frame whose 2D pattern differs from the
    key frame carries its own topology and its 2D coordinates under
    ``curvedfold:vertices_coords_2d``.
    """
    meshes = [_mesh(m, min_edge_mm) for m in motion.meshes]
    doc = document(motion.model, min_edge_mm=min_edge_mm)
    doc["file_classes"] = ["singleModel", "animation"]
    key = _mesh(motion.model, min_edge_mm)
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
            **_shared(mesh),
        }
        same = (mesh.vertices_2d.shape == key.vertices_2d.shape
                and np.array_equal(mesh.face_indices, key.face_indices)
                and np.abs(mesh.vertices_2d - key.vertices_2d).max() <= 1e-9)
        if same:
            frame["frame_inherit"] = True
            frame["edges_foldAngle"] = [round(float(a), 12) for a in mesh.edge_fold_angle]
            if not np.array_equal(mesh.edge_assignment, key.edge_assignment):
                # a ruling bent the other way or not at all in this frame (hygiene.bend_angles)
                frame["edges_assignment"] = mesh.edge_assignment.tolist()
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


def to_bytes(model, *, min_edge_mm=None) -> bytes:
    """FOLD bytes of a model or a motion; ``min_edge_mm``: the shortest edge (default
    :data:`curvedfold.hygiene.MIN_EDGE_MM`)."""
    doc = (motion_document(model, min_edge_mm=min_edge_mm) if is_motion(model)
           else document(model, min_edge_mm=min_edge_mm))
    return (json.dumps(doc, allow_nan=False) + "\n").encode()
