"""Wavefront OBJ: faces kept as polygons (rulings stay visible as edges).

``v`` is the folded state (mm), ``vt`` the 2D crease pattern normalised to
the paper's bounding box, one ``g`` group per side and crease
(``L_crease0``, ``R_crease0``), and a ``#`` header with units.
"""

from __future__ import annotations

import io

import numpy as np

from ._common import finite_mesh, model_name, normalised_uv


def to_bytes(model) -> bytes:
    mesh = finite_mesh(model)
    uv = normalised_uv(mesh, model.paper)
    out = io.StringIO()
    xmin, ymin, xmax, ymax = model.paper.bounds
    out.write(f"# curvedfold OBJ: {model_name(model)}\n")
    out.write("# units: mm; v = folded state, vt = crease pattern normalised to the paper's\n")
    out.write(f"# bounding box x {xmin:g}..{xmax:g} mm, y {ymin:g}..{ymax:g} mm\n")
    out.write(f"# {len(mesh.vertices_3d)} vertices, {mesh.n_faces} faces\n")
    out.write(f"o {model_name(model)}\n")
    np.savetxt(out, mesh.vertices_3d, fmt="v %.10g %.10g %.10g")
    np.savetxt(out, uv, fmt="vt %.10g %.10g")
    faces = mesh.faces
    for crease in np.unique(mesh.face_crease):
        for side in ("L", "R"):
            sel = np.flatnonzero((mesh.face_side == side) & (mesh.face_crease == crease))
            if sel.size == 0:
                continue
            out.write(f"g {side}_crease{crease}\n")
            for f in sel:
                out.write("f " + " ".join(f"{v + 1}/{v + 1}" for v in faces[f]) + "\n")
    return out.getvalue().encode()
