"""SVG crease pattern in Origami Simulator's conventions (DESIGN.md).

Outline black #000000, mountain red #FF0000, valley blue #0000FF, cut green
#00FF00, rulings yellow #FFFF00 (facet lines, fold angle 0); creases carry
``stroke-opacity = |fold angle| / 180``. Origami Simulator ignores the viewBox
and merges vertices closer than 3 user units, so the physical size goes in
``width``/``height`` (mm) and the geometry in a viewBox of 10 user units per
millimetre. The drawing is the sheet seen from the top (+y up on the page).
"""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np
import svgwrite

from ._common import finite_mesh, is_motion, model_name

UNITS_PER_MM = 10.0
COLOURS = {"B": "#000000", "M": "#FF0000", "V": "#0000FF", "C": "#00FF00", "F": "#FFFF00"}
STROKE_WIDTH = 2.0  # user units (0.2 mm)


#: darker colours for the filmstrip, which is for people (yellow vanishes on white)
FILM_COLOURS = {"B": "#000000", "M": "#FF0000", "V": "#0000FF", "C": "#00FF00", "F": "#B8960B"}


def _lines(mesh, transform, width, colours=COLOURS, opacity=True) -> str:
    """``<g>`` groups of ``<line>`` elements of a mesh's edges, one group per assignment.

    Written as text: thousands of lines through svgwrite's element objects cost
    more than the whole model."""
    p = np.round(transform(mesh.vertices_2d), 4)
    out = []
    for key, label in (("F", "rulings"), ("B", "outline"), ("M", "mountain"), ("V", "valley")):
        sel = np.flatnonzero(mesh.edge_assignment == key)
        out.append(f'<g class="{label}" fill="none" stroke="{colours[key]}" stroke-width="{width:g}" '
                   'stroke-linecap="round">')
        for e in sel:
            a, b = mesh.edges[e]
            extra = ""
            if opacity and key in "MV":
                extra = f' stroke-opacity="{min(abs(mesh.edge_fold_angle[e]) / 180.0, 1.0):.6g}"'
            out.append(f'<line x1="{p[a, 0]:.4f}" y1="{p[a, 1]:.4f}" x2="{p[b, 0]:.4f}" y2="{p[b, 1]:.4f}"{extra}/>')
        out.append("</g>")
    return "\n".join(out)


def _document(width_mm: float, height_mm: float, title: str, desc: str, body: str) -> bytes:
    s = UNITS_PER_MM
    return (f'<?xml version="1.0" encoding="utf-8" ?>\n'
            f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width_mm:g}mm" '
            f'height="{height_mm:g}mm" viewBox="0 0 {width_mm * s:.6g} {height_mm * s:.6g}">\n'
            f"<title>{escape(title)}</title><desc>{escape(desc)}</desc>\n{body}\n</svg>\n").encode()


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
    body = []
    for f, (mesh, report) in enumerate(zip(meshes, motion.reports())):
        ox, oy = (f % cols) * cell_w, (f // cols) * cell_h

        def transform(v, ox=ox, oy=oy):
            return np.c_[(v[:, 0] - xmin + ox) * s, (ymax - v[:, 1] + oy + label_mm) * s]

        label = f"frame {f}: alpha {report.alpha_min_deg:.1f}-{report.alpha_max_deg:.1f} deg"
        body.append(f'<g id="frame{f}"><text x="{ox * s:g}" y="{(oy + label_mm * 0.7) * s:g}" '
                    f'font-size="{5 * s:g}" font-family="sans-serif" fill="#000000">{escape(label)}</text>')
        body.append(_lines(mesh, transform, STROKE_WIDTH, FILM_COLOURS, opacity=False))
        body.append("</g>")
    return _document(total_w, total_h, f"{model_name(motion)} motion",
                     "crease pattern and rulings per frame", "\n".join(body))


def to_bytes(model) -> bytes:
    if is_motion(model):
        return filmstrip(model)
    mesh = finite_mesh(model)
    xmin, ymin, xmax, ymax = model.paper.bounds
    s = UNITS_PER_MM

    def transform(v):
        return np.c_[(v[:, 0] - xmin) * s, (ymax - v[:, 1]) * s]

    return _document(xmax - xmin, ymax - ymin, model_name(model),
                     "curvedfold crease pattern; 10 user units per mm",
                     _lines(mesh, transform, STROKE_WIDTH))


PALETTE = ("#1f5fbf", "#d95f02", "#1b9e77", "#7570b3", "#e7298a", "#66a61e", "#e6ab02",
           "#a6761d", "#666666", "#000000")


def plot(series, *, xlabel: str, ylabel: str, title: str = "") -> bytes:
    """Line plot (SVG) of ``series``: a list of ``(label, xs, ys)``; for sweep summaries."""
    series = [(lab, np.asarray(x, dtype=float), np.asarray(y, dtype=float)) for lab, x, y in series]
    w, h, m, legend = 860.0, 440.0, 70.0, 220.0
    dwg = svgwrite.Drawing(debug=False, size=(f"{w:g}px", f"{h:g}px"), profile="full", viewBox=f"0 0 {w:g} {h:g}")
    dwg.add(dwg.rect((0, 0), (w, h), fill="#ffffff"))
    allx = np.concatenate([x[np.isfinite(x) & np.isfinite(y)] for _, x, y in series] or [np.zeros(0)])
    ally = np.concatenate([y[np.isfinite(x) & np.isfinite(y)] for _, x, y in series] or [np.zeros(0)])
    x0, x1 = (float(allx.min()), float(allx.max())) if allx.size else (0.0, 1.0)
    y0, y1 = (float(ally.min()), float(ally.max())) if ally.size else (0.0, 1.0)
    x1 = x1 if x1 > x0 else x0 + 1.0
    y1 = y1 if y1 > y0 else y0 + 1.0

    def px(x):
        return m + (x - x0) / (x1 - x0) * (w - legend - 1.5 * m)

    def py(y):
        return h - m - (y - y0) / (y1 - y0) * (h - 1.7 * m)

    axes = dwg.g(stroke="#000000", stroke_width=1, fill="none")
    axes.add(dwg.line((m, h - m), (w - legend - 0.3 * m, h - m)))
    axes.add(dwg.line((m, h - m), (m, 0.7 * m)))
    dwg.add(axes)
    text = dwg.g(font_family="sans-serif", font_size="12px", fill="#000000")
    for v in np.linspace(x0, x1, 5):
        text.add(dwg.text(f"{v:.4g}", insert=(px(v) - 14, h - m + 18)))
    for v in np.linspace(y0, y1, 5):
        text.add(dwg.text(f"{v:.3g}", insert=(4, py(v) + 4)))
    text.add(dwg.text(xlabel, insert=(w / 2 - 80, h - 18)))
    text.add(dwg.text(ylabel, insert=(m, 0.5 * m)))
    if title:
        text.add(dwg.text(title, insert=(m, 18)))
    dwg.add(text)
    for k, (label, xs, ys) in enumerate(series):
        colour = PALETTE[k % len(PALETTE)]
        ok = np.isfinite(xs) & np.isfinite(ys)
        order = np.argsort(xs[ok], kind="stable")
        pts = [(round(px(x), 3), round(py(y), 3)) for x, y in zip(xs[ok][order], ys[ok][order])]
        group = dwg.g(class_="series", fill=colour, stroke=colour)
        if len(pts) > 1:
            group.add(dwg.polyline(pts, stroke_width=1.5, fill="none"))
        for p_ in pts:
            group.add(dwg.circle(p_, r=3))
        if label:
            group.add(dwg.text(label, insert=(w - legend + 10, 0.8 * m + 16 * k), font_family="sans-serif",
                               font_size="11px", stroke="none"))
        dwg.add(group)
    return dwg.tostring().encode()


def parameter_graphs(panels, *, title: str, sections=(), width_px: float = 760.0) -> bytes:
    """Stacked graphs of crease parameters along the arc length (the GUI pane of figure 6-5 (c)).

    ``panels``: ``[(name, unit, [(label, s, values, stroke_width), ...]), ...]``;
    ``sections``: ``[(s0, s1, kind)]`` with kind "i" or "ii" shaded in every panel.
    """
    ph, m, top, legend = 150.0, 60.0, 48.0, 170.0
    h = top + len(panels) * (ph + 30.0)
    dwg = svgwrite.Drawing(debug=False, size=(f"{width_px:g}px", f"{h:g}px"), profile="full",
                           viewBox=f"0 0 {width_px:g} {h:g}")
    dwg.add(dwg.rect((0, 0), (width_px, h), fill="#ffffff"))
    dwg.add(dwg.text(title, insert=(m, 18), font_family="sans-serif", font_size="13px"))
    all_s = np.concatenate([np.asarray(s, dtype=float) for _, _, series in panels for _, s, _, _ in series])
    s0, s1 = float(all_s.min()), float(all_s.max())
    plot_w = width_px - m - legend
    for k, (name, unit, series) in enumerate(panels):
        y_top = top + k * (ph + 30.0)
        vals = np.concatenate([np.asarray(v, dtype=float) for _, _, v, _ in series])
        vals = vals[np.isfinite(vals)]
        v0, v1 = (float(vals.min()), float(vals.max())) if vals.size else (0.0, 1.0)
        if v1 - v0 < 1e-12 * max(1.0, abs(v0)):
            v0, v1 = v0 - 1.0 if v0 == 0 else v0 * 0.9, v1 + 1.0 if v1 == 0 else v1 * 1.1
        v0, v1 = min(v0, v1), max(v0, v1)

        def px(s):
            return m + (np.asarray(s) - s0) / (s1 - s0) * plot_w

        def py(v, y_top=y_top, v0=v0, v1=v1):
            return y_top + ph - (np.asarray(v) - v0) / (v1 - v0) * ph

        g = dwg.g(class_=f"panel {name}")
        for a, b, kind in sections:
            g.add(dwg.rect((float(px(a)), y_top), (max(float(px(b) - px(a)), 0.5), ph),
                           fill="#f4c542" if kind == "i" else "#bcd9f5", fill_opacity=0.5,
                           class_=f"section-{kind}"))
        g.add(dwg.rect((m, y_top), (plot_w, ph), fill="none", stroke="#000000", stroke_width=0.8))
        if v0 < 0 < v1:
            g.add(dwg.line((m, float(py(0.0))), (m + plot_w, float(py(0.0))), stroke="#999999",
                           stroke_width=0.5))
        for j, (label, s, v, sw) in enumerate(series):
            colour = PALETTE[j % len(PALETTE)]
            s, v = np.asarray(s, dtype=float), np.asarray(v, dtype=float)
            ok = np.isfinite(v)
            pts = list(zip(np.round(px(s[ok]), 2).tolist(), np.round(py(v[ok]), 2).tolist()))
            if len(pts) > 1:
                g.add(dwg.polyline(pts, fill="none", stroke=colour, stroke_width=sw))
            if label:
                g.add(dwg.text(label, insert=(m + plot_w + 10, y_top + 14 + 14 * j), fill=colour,
                               font_family="sans-serif", font_size="11px"))
        g.add(dwg.text(f"{name} [{unit}]", insert=(m, y_top - 6), font_family="sans-serif",
                       font_size="12px"))
        g.add(dwg.text(f"{v1:.3g}", insert=(2, y_top + 10), font_family="sans-serif", font_size="10px"))
        g.add(dwg.text(f"{v0:.3g}", insert=(2, y_top + ph), font_family="sans-serif", font_size="10px"))
        dwg.add(g)
    dwg.add(dwg.text(f"arc length s [mm], {s0:g} to {s1:g}", insert=(m, h - 8),
                     font_family="sans-serif", font_size="12px"))
    return dwg.tostring().encode()


def with_dots(model, pattern) -> bytes:
    """The crease pattern with the dot pattern printed over it (thesis 5.1.3, figure 5-1 (b)).

    Dots outside the outline are left out; colours are the printed ones of
    :data:`curvedfold.rgbd.pattern.PRINT_RGB`. The drawing is at scale (mm), to be printed
    at 100 %.
    """
    from ..rgbd.pattern import PRINT_RGB

    mesh = finite_mesh(model)
    xmin, ymin, xmax, ymax = model.paper.bounds
    s = UNITS_PER_MM

    def transform(v):
        return np.c_[(v[:, 0] - xmin) * s, (ymax - v[:, 1]) * s]

    pos = pattern.positions.reshape(-1, 2)
    inside = model.paper.contains(pos)
    centres = np.round(transform(pos), 4)
    colours = ["#%02X%02X%02X" % tuple(int(v) for v in PRINT_RGB[c]) for c in pattern.colours.ravel()]
    dots = [f'<circle cx="{x:.4f}" cy="{y:.4f}" r="{pattern.radius * s:.4f}" fill="{col}"/>'
            for (x, y), col, ok in zip(centres, colours, inside) if ok]
    printed = dict(COLOURS, F="none")  # rulings are not printed
    body = ('<g class="dots" stroke="none">\n' + "\n".join(dots) + "\n</g>\n"
            + _lines(mesh, transform, STROKE_WIDTH, printed))
    rows, cols = pattern.shape
    return _document(xmax - xmin, ymax - ymin, f"{model_name(model)} with dot pattern",
                     f"curvedfold crease pattern and {rows} x {cols} dot pattern (seed {pattern.seed}, "
                     f"pitch {pattern.pitch:g} mm); 10 user units per mm", body)
