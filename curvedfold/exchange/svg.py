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


def to_bytes(model) -> bytes:
    mesh = finite_mesh(model)
    xmin, ymin, xmax, ymax = model.paper.bounds
    w, h = xmax - xmin, ymax - ymin
    s = UNITS_PER_MM
    dwg = svgwrite.Drawing(size=(f"{w:g}mm", f"{h:g}mm"), profile="full",
                           viewBox=f"0 0 {w * s:.6g} {h * s:.6g}")
    dwg.set_desc(title=model_name(model), desc="curvedfold crease pattern; 10 user units per mm")
    p = np.c_[(mesh.vertices_2d[:, 0] - xmin) * s, (ymax - mesh.vertices_2d[:, 1]) * s]
    layers = {}
    for key, label in (("F", "rulings"), ("B", "outline"), ("M", "mountain"), ("V", "valley")):
        layers[key] = dwg.add(dwg.g(id=label, fill="none", stroke=COLOURS[key],
                                    stroke_width=STROKE_WIDTH, stroke_linecap="round"))
    for (a, b), assign, angle in zip(mesh.edges, mesh.edge_assignment, mesh.edge_fold_angle):
        attrs = {}
        if assign in ("M", "V"):
            attrs["stroke_opacity"] = f"{min(abs(angle) / 180.0, 1.0):.6g}"
        layers[assign].add(dwg.line(start=(round(float(p[a, 0]), 4), round(float(p[a, 1]), 4)),
                                    end=(round(float(p[b, 0]), 4), round(float(p[b, 1]), 4)), **attrs))
    return dwg.tostring().encode()
