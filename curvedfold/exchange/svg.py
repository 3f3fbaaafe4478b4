"""SVG crease pattern in Origami Simulator's conventions (DESIGN.md).

Outline black #000000, mountain red #FF0000, valley blue #0000FF, cut green
#00FF00, rulings yellow #FFFF00 (facet lines, fold angle 0); creases carry
``stroke-opacity = |fold angle| / 180``. Origami Simulator ignores the viewBox
and merges vertices closer than 3 user units, so the physical size goes in
``width``/``height`` (mm) and the geometry in a viewBox of 10 user units per
millimetre. The drawing is the sheet seen from the top (+y up on the page).
"""

from __future__ import annotations

import numpy as np
import svgwrite

from ._common import finite_mesh, model_name

UNITS_PER_MM = 10.0
COLOURS = {"B": "#000000", "M": "#FF0000", "V": "#0000FF", "C": "#00FF00", "F": "#FFFF00"}
STROKE_WIDTH = 2.0  # user units (0.2 mm)


#: darker colours for the filmstrip, which is for people (yellow vanishes on white)
FILM_COLOURS = {"B": "#000000", "M": "#FF0000", "V": "#0000FF", "C": "#00FF00", "F": "#B8960B"}


def _lines(dwg, mesh, transform, width, colours=COLOURS, opacity=True):
    """Line elements of a mesh's edges, grouped by assignment."""
    groups = {}
    p = transform(mesh.vertices_2d)
    for key, label in (("F", "rulings"), ("B", "outline"), ("M", "mountain"), ("V", "valley")):
        groups[key] = dwg.g(class_=label, fill="none", stroke=colours[key], stroke_width=width,
                            stroke_linecap="round")
    for (a, b), assign, angle in zip(mesh.edges, mesh.edge_assignment, mesh.edge_fold_angle):
        attrs = {}
        if opacity and assign in ("M", "V"):
            attrs["stroke_opacity"] = f"{min(abs(angle) / 180.0, 1.0):.6g}"
        groups[assign].add(dwg.line(start=(round(float(p[a, 0]), 4), round(float(p[a, 1]), 4)),
                                    end=(round(float(p[b, 0]), 4), round(float(p[b, 1]), 4)), **attrs))
    return list(groups.values())


def filmstrip(motion, *, columns: int = 5, gap_mm: float = 10.0) -> bytes:
    """The 2D crease pattern with the rulings of every frame, in a grid (figure 1-3, bottom)."""
    meshes = [finite_mesh(m) for m in motion.meshes]
    xmin, ymin, xmax, ymax = motion.paper.bounds
    w, h = xmax - xmin, ymax - ymin
    cols = min(columns, len(meshes))
    rows = -(-len(meshes) // cols)
    label_mm = 8.0
    cell_w, cell_h = w + gap_mm, h + gap_mm + label_mm
    total_w, total_h = cols * cell_w - gap_mm, rows * cell_h - gap_mm
    s = UNITS_PER_MM
    dwg = svgwrite.Drawing(size=(f"{total_w:g}mm", f"{total_h:g}mm"), profile="full",
                           viewBox=f"0 0 {total_w * s:.6g} {total_h * s:.6g}")
    dwg.set_desc(title=f"{model_name(motion)} motion", desc="crease pattern and rulings per frame")
    for f, (mesh, report) in enumerate(zip(meshes, motion.reports())):
        ox, oy = (f % cols) * cell_w, (f // cols) * cell_h

        def transform(v, ox=ox, oy=oy):
            return np.c_[(v[:, 0] - xmin + ox) * s, (ymax - v[:, 1] + oy + label_mm) * s]

        frame = dwg.g(id=f"frame{f}")
        frame.add(dwg.text(f"frame {f}: alpha {report.alpha_min_deg:.1f}-{report.alpha_max_deg:.1f} deg",
                           insert=(ox * s, (oy + label_mm * 0.7) * s), font_size=f"{5 * s:g}",
                           font_family="sans-serif", fill="#000000"))
        for g in _lines(dwg, mesh, transform, STROKE_WIDTH, FILM_COLOURS, opacity=False):
            frame.add(g)
        dwg.add(frame)
    return dwg.tostring().encode()


def to_bytes(model) -> bytes:
    if hasattr(model, "meshes") and hasattr(model, "frames"):
        return filmstrip(model)
    mesh = finite_mesh(model)
    xmin, ymin, xmax, ymax = model.paper.bounds
    w, h = xmax - xmin, ymax - ymin
    s = UNITS_PER_MM
    dwg = svgwrite.Drawing(size=(f"{w:g}mm", f"{h:g}mm"), profile="full",
                           viewBox=f"0 0 {w * s:.6g} {h * s:.6g}")
    dwg.set_desc(title=model_name(model), desc="curvedfold crease pattern; 10 user units per mm")

    def transform(v):
        return np.c_[(v[:, 0] - xmin) * s, (ymax - v[:, 1]) * s]

    for g in _lines(dwg, mesh, transform, STROKE_WIDTH):
        dwg.add(g)
    return dwg.tostring().encode()
