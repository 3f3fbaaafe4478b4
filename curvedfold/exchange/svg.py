"""SVG crease pattern in Origami Simulator's conventions (DESIGN.md).

Outline black #000000, mountain red #FF0000, valley blue #0000FF, cut green
#00FF00, flat lines yellow #FFFF00 (facet lines, fold angle 0); creases carry
``stroke-opacity = |fold angle| / 180``. The rulings are bent in the folded state (a
fraction of a degree each, :func:`curvedfold.hygiene.bend_angles`), so they are drawn as
mountain or valley lines of that faint opacity, which Origami Simulator folds to their own
angle; the print style (:func:`print_pattern`) draws them as rulings. Origami Simulator ignores the viewBox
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
    # a slit (two B edges of kind "slit" on the same line) is drawn once, as a cut
    assignment = np.where(mesh.edge_kind == "slit", "C", mesh.edge_assignment)
    # a ruling or diagonal bent in the folded state (hygiene.bend_angles) is a faint M/V line in
    # a group of its own: the creases' groups hold the creases only
    bent = np.isin(mesh.edge_kind, ["ruling", "diagonal"]) & np.isin(assignment, ["M", "V"])
    for key, label in (("F", "rulings"), ("M", "rulings-mountain"), ("V", "rulings-valley"), ("B", "outline"),
                       ("M", "mountain"), ("V", "valley"), ("C", "cut")):
        sel = np.flatnonzero((assignment == key) & (bent == label.startswith("rulings-")))
        if key == "C":
            ends = np.round(mesh.vertices_2d[mesh.edges[sel]], 6)
            ends = np.where((ends[:, 0, 0] > ends[:, 1, 0])[:, None, None], ends[:, ::-1], ends)
            sel = sel[np.unique(ends.reshape(-1, 4), axis=0, return_index=True)[1]] if len(sel) else sel
            if not len(sel):
                continue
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


def to_bytes(model, *, min_edge_mm=None) -> bytes:
    """The crease pattern (a motion: the filmstrip). The mesh goes through
    :func:`curvedfold.hygiene.clean` first (``min_edge_mm``, 0.5 mm by default): Origami
    Simulator reads the file's own vertices, edges (the triangulation's as rulings, F) and
    faces, with nothing merged or dropped."""
    if is_motion(model):
        return filmstrip(model)
    from ..hygiene import MIN_EDGE_MM, clean

    mesh = clean(finite_mesh(model), min_edge_mm=MIN_EDGE_MM if min_edge_mm is None else float(min_edge_mm))
    xmin, ymin, xmax, ymax = model.paper.bounds
    s = UNITS_PER_MM

    def transform(v):
        return np.c_[(v[:, 0] - xmin) * s, (ymax - v[:, 1]) * s]

    return _document(xmax - xmin, ymax - ymin, model_name(model),
                     "curvedfold crease pattern; 10 user units per mm",
                     _lines(mesh, transform, STROKE_WIDTH))


#: the print style (for people): full opacity, creases wide, rulings thin and light;
#: assignment -> (colour, width mm, opacity)
PRINT_LINES = {"F": ("#b8a77a", 0.15, 1.0), "B": ("#000000", 0.4, 1.0), "C": ("#00a040", 0.5, 1.0),
               "V": ("#1f5fbf", 0.6, 1.0), "M": ("#d62728", 0.6, 1.0)}
_PRINT_NAMES = {"M": "mountain", "V": "valley", "F": "ruling", "B": "outline", "C": "cut"}


def _scale_bar_mm(width_mm: float) -> float:
    """A round length (1, 2, 5 x 10^k mm) about a quarter of the sheet's width."""
    target = max(width_mm / 4, 1e-3)
    mag = 10.0 ** np.floor(np.log10(target))
    return float(max(m * mag for m in (1.0, 2.0, 5.0) if m * mag <= target))


def print_pattern(model) -> bytes:
    """The crease pattern for printing and looking (``curvedfold build --style print``).

    At scale (``width``/``height`` in mm, 10 user units per mm: print at 100 %), creases
    at full opacity and 0.6 mm wide (mountain red, valley blue), the outline black,
    rulings 0.15 mm in a light brown, and below the sheet a legend and a scale bar.
    Not for Origami Simulator: :func:`to_bytes` writes the importable pattern.
    """
    from ..hygiene import cut_slits, merge_short_edges, weld

    # the import style's sheet (welded, slits cut, no edge under 0.5 mm), not triangulated
    mesh = merge_short_edges(cut_slits(weld(finite_mesh(model))))
    xmin, ymin, xmax, ymax = model.paper.bounds if hasattr(model, "paper") else (
        *mesh.vertices_2d.min(axis=0), *mesh.vertices_2d.max(axis=0))
    w, h = xmax - xmin, ymax - ymin
    s = UNITS_PER_MM
    margin = max(0.04 * max(w, h), 4.0)
    font = max(3.0, 0.025 * max(w, h))  # mm
    footer = 3.2 * font
    total_w, total_h = w + 2 * margin, h + 2 * margin + footer

    def transform(v):
        return np.c_[(v[:, 0] - xmin + margin) * s, (ymax - v[:, 1] + margin) * s]

    p = np.round(transform(mesh.vertices_2d), 3)
    out = [f'<rect x="0" y="0" width="{total_w * s:.6g}" height="{total_h * s:.6g}" fill="#ffffff"/>']
    present = []
    for key in ("F", "B", "C", "V", "M"):
        sel = np.flatnonzero(mesh.edge_assignment == key)
        if not sel.size:
            continue
        present.append(key)
        colour, width, opacity = PRINT_LINES[key]
        out.append(f'<g class="{_PRINT_NAMES[key]}" fill="none" stroke="{colour}" stroke-width="{width * s:g}" '
                   f'stroke-opacity="{opacity:g}" stroke-linecap="round">')
        for e in sel:
            a, b = mesh.edges[e]
            out.append(f'<line x1="{p[a, 0]:.3f}" y1="{p[a, 1]:.3f}" x2="{p[b, 0]:.3f}" y2="{p[b, 1]:.3f}"/>')
        out.append("</g>")
    # legend and scale bar under the sheet
    y = (h + 2 * margin + 1.2 * font) * s
    x = margin * s
    legend = ['<g class="legend" font-family="sans-serif" font-size="%g" fill="#000000">' % (font * s)]
    for key in ("M", "V", "C", "F", "B"):
        if key not in present:
            continue
        colour, width, _ = PRINT_LINES[key]
        legend.append(f'<line x1="{x:.1f}" y1="{y - 0.35 * font * s:.1f}" x2="{x + 2.5 * font * s:.1f}" '
                      f'y2="{y - 0.35 * font * s:.1f}" stroke="{colour}" stroke-width="{max(width, 0.3) * s:g}"/>')
        label = _PRINT_NAMES[key]
        legend.append(f'<text x="{x + 3 * font * s:.1f}" y="{y:.1f}">{label}</text>')
        x += (3.6 + 0.62 * len(label)) * font * s
    legend.append("</g>")
    bar = _scale_bar_mm(w)
    bx, by = margin * s, (h + 2 * margin + 2.6 * font) * s
    tick = 0.5 * font * s
    legend.append(f'<g class="scale-bar" stroke="#000000" stroke-width="{0.3 * s:g}" fill="none">'
                  f'<line x1="{bx:.1f}" y1="{by:.1f}" x2="{bx + bar * s:.1f}" y2="{by:.1f}"/>'
                  f'<line x1="{bx:.1f}" y1="{by - tick:.1f}" x2="{bx:.1f}" y2="{by:.1f}"/>'
                  f'<line x1="{bx + bar * s:.1f}" y1="{by - tick:.1f}" x2="{bx + bar * s:.1f}" y2="{by:.1f}"/></g>')
    legend.append(f'<text class="scale-label" x="{bx + bar * s + font * s * 0.6:.1f}" y="{by:.1f}" '
                  f'font-family="sans-serif" font-size="{font * s:g}">{bar:g} mm (print at 100 %)</text>')
    legend.append(f'<text x="{(total_w - margin) * s:.1f}" y="{by:.1f}" text-anchor="end" font-family="sans-serif" '
                  f'font-size="{font * s:g}">{escape(model_name(model))}, {w:g} x {h:g} mm</text>')
    return _document(total_w, total_h, f"{model_name(model)} (print)",
                     "curvedfold crease pattern, print style; 10 user units per mm",
                     "\n".join(out + legend))


PALETTE = ("#1f5fbf", "#d95f02", "#1b9e77", "#7570b3", "#e7298a", "#66a61e", "#e6ab02",
           "#a6761d", "#666666", "#000000")
FAILED = "#d62728"


def nice_ticks(lo: float, hi: float, n: int = 5) -> np.ndarray:
    """About ``n`` round tick values (1, 2, 2.5 or 5 times a power of ten) within ``[lo, hi]``."""
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        return np.array([lo])
    raw = (hi - lo) / max(n - 1, 1)
    mag = 10.0 ** np.floor(np.log10(raw))
    step = mag * min((1.0, 2.0, 2.5, 5.0, 10.0), key=lambda m: abs(np.log(m * mag / raw)))
    first = np.ceil(lo / step - 1e-9) * step
    ticks = np.arange(first, hi + step * 1e-9, step)
    return np.where(np.abs(ticks) < step * 1e-9, 0.0, ticks)


def _tick_label(v: float, ticks: np.ndarray) -> str:
    step = float(np.min(np.diff(ticks))) if ticks.size > 1 else 0.0
    if step > 0:
        v = round(v / step) * step
    return "0" if v == 0 else f"{v:.4g}"


def _marker_x(dwg, group, p, r, colour, cls):
    x, y = p
    g = dwg.g(class_=cls, stroke=colour, stroke_width=2)
    g.add(dwg.line((x - r, y - r), (x + r, y + r)))
    g.add(dwg.line((x - r, y + r), (x + r, y - r)))
    group.add(g)


def plot(series, *, xlabel: str, ylabel: str, title: str = "") -> bytes:
    """Line plot (SVG) of ``series``: a list of ``(label, xs, ys)`` or ``(label, xs, ys, failed)``.

    Ticks with round values and a light grid on both axes. Points where ``failed`` is true
    (designs that fail their tolerances, or cannot be built: y NaN, drawn on the x axis)
    get a red cross, and the legend says so.
    """
    series = [(t[0], np.asarray(t[1], dtype=float), np.asarray(t[2], dtype=float),
               np.asarray(t[3], dtype=bool) if len(t) > 3 else np.zeros(len(t[1]), dtype=bool))
              for t in series]
    w, h, m, legend = 860.0, 440.0, 78.0, 230.0
    dwg = svgwrite.Drawing(debug=False, size=(f"{w:g}px", f"{h:g}px"), profile="full", viewBox=f"0 0 {w:g} {h:g}")
    dwg.add(dwg.rect((0, 0), (w, h), fill="#ffffff"))
    allx = np.concatenate([x[np.isfinite(x)] for _, x, _, _ in series] or [np.zeros(0)])
    ally = np.concatenate([y[np.isfinite(x) & np.isfinite(y)] for _, x, y, _ in series] or [np.zeros(0)])
    x0, x1 = (float(allx.min()), float(allx.max())) if allx.size else (0.0, 1.0)
    y0, y1 = (float(ally.min()), float(ally.max())) if ally.size else (0.0, 1.0)
    x1 = x1 if x1 > x0 else x0 + 1.0
    y1 = y1 if y1 > y0 else y0 + 1.0
    pad = 0.04 * (y1 - y0)
    y0, y1 = y0 - pad, y1 + pad
    right = w - legend - 0.3 * m

    def px(x):
        return m + (x - x0) / (x1 - x0) * (right - m)

    def py(y):
        return h - m - (y - y0) / (y1 - y0) * (h - 1.7 * m)

    grid = dwg.g(class_="grid", stroke="#e3e3e3", stroke_width=1)
    text = dwg.g(font_family="sans-serif", font_size="12px", fill="#000000")
    ticks_g = dwg.g(class_="ticks", stroke="#000000", stroke_width=1)
    xt = nice_ticks(x0, x1, 6)
    for v in xt:
        grid.add(dwg.line((px(v), h - m), (px(v), 0.7 * m)))
        ticks_g.add(dwg.line((px(v), h - m), (px(v), h - m + 5)))
        text.add(dwg.text(_tick_label(v, xt), insert=(px(v), h - m + 19), text_anchor="middle"))
    yt = nice_ticks(y0, y1, 5)
    for v in yt:
        grid.add(dwg.line((m, py(v)), (right, py(v))))
        ticks_g.add(dwg.line((m - 5, py(v)), (m, py(v))))
        text.add(dwg.text(_tick_label(v, yt), insert=(m - 8, py(v) + 4), text_anchor="end"))
    dwg.add(grid)
    axes = dwg.g(stroke="#000000", stroke_width=1, fill="none")
    axes.add(dwg.line((m, h - m), (right, h - m)))
    axes.add(dwg.line((m, h - m), (m, 0.7 * m)))
    dwg.add(axes)
    dwg.add(ticks_g)
    text.add(dwg.text(xlabel, insert=((m + right) / 2, h - 22), text_anchor="middle"))
    text.add(dwg.text(ylabel, insert=(m, 0.55 * m)))
    if title:
        text.add(dwg.text(title, insert=(m, 20), font_size="14px"))
    dwg.add(text)
    any_failed = False
    for k, (label, xs, ys, failed) in enumerate(series):
        colour = PALETTE[k % len(PALETTE)]
        ok = np.isfinite(xs) & np.isfinite(ys)
        order = np.argsort(xs[ok], kind="stable")
        pts = [(round(px(x), 3), round(py(y), 3)) for x, y in zip(xs[ok][order], ys[ok][order])]
        bad = failed[ok][order]
        group = dwg.g(class_="series", fill=colour, stroke=colour)
        if len(pts) > 1:
            group.add(dwg.polyline(pts, stroke_width=1.5, fill="none"))
        for p_, b in zip(pts, bad):
            if b:
                _marker_x(dwg, group, p_, 5, FAILED, "failed")
            else:
                group.add(dwg.circle(p_, r=3))
        for x in xs[np.isfinite(xs) & ~np.isfinite(ys)]:
            _marker_x(dwg, group, (round(px(x), 3), h - m), 5, FAILED, "failed")
            any_failed = True
        any_failed |= bool(bad.any())
        if label:
            group.add(dwg.text(label, insert=(w - legend + 10, 0.8 * m + 16 * k), font_family="sans-serif",
                               font_size="11px", stroke="none"))
        dwg.add(group)
    if any_failed:
        y = 0.8 * m + 16 * len(series) + 6
        key = dwg.g(class_="legend-failed")
        _marker_x(dwg, key, (w - legend + 14, y - 4), 4, FAILED, "failed-key")
        key.add(dwg.text("failed design (on the axis: not built)", insert=(w - legend + 24, y),
                         font_family="sans-serif", font_size="11px", fill=FAILED))
        dwg.add(key)
    return dwg.tostring().encode()


#: shading of the rectification sections in the parameter graphs: neutral greys, so that no
#: series colour is drawn over a shading of its own colour
SECTION_FILL = {"i": "#cfcfcf", "ii": "#ececec"}


def parameter_graphs(panels, *, title: str, sections=(), width_px: float = 760.0) -> bytes:
    """Stacked graphs of crease parameters along the arc length (the GUI pane of figure 6-5 (c)).

    ``panels``: ``[(name, unit, [(label, s, values, stroke_width[, style]), ...]), ...]`` where
    ``style`` is ``{"colour": ..., "dash": "5,3"}`` (default: the palette in order);
    ``sections``: ``[(s0, s1, kind)]`` with kind "i" or "ii" shaded in every panel
    (:data:`SECTION_FILL`). Every panel has round ticks on both axes and a light grid.
    """
    ph, m, top, legend = 150.0, 66.0, 52.0, 190.0
    h = top + len(panels) * (ph + 34.0) + 18.0
    dwg = svgwrite.Drawing(debug=False, size=(f"{width_px:g}px", f"{h:g}px"), profile="full",
                           viewBox=f"0 0 {width_px:g} {h:g}")
    dwg.add(dwg.rect((0, 0), (width_px, h), fill="#ffffff"))
    dwg.add(dwg.text(title, insert=(m, 18), font_family="sans-serif", font_size="13px"))
    all_s = np.concatenate([np.asarray(t[1], dtype=float) for _, _, series in panels for t in series])
    s0, s1 = float(all_s.min()), float(all_s.max())
    plot_w = width_px - m - legend
    st = nice_ticks(s0, s1, 7)
    for k, (name, unit, series) in enumerate(panels):
        y_top = top + k * (ph + 34.0)
        vals = np.concatenate([np.asarray(t[2], dtype=float) for t in series])
        vals = vals[np.isfinite(vals)]
        v0, v1 = (float(vals.min()), float(vals.max())) if vals.size else (0.0, 1.0)
        if v1 - v0 < 1e-12 * max(1.0, abs(v0)):
            v0, v1 = v0 - 1.0 if v0 == 0 else v0 * 0.9, v1 + 1.0 if v1 == 0 else v1 * 1.1
        v0, v1 = min(v0, v1), max(v0, v1)
        pad = 0.05 * (v1 - v0)
        v0, v1 = v0 - pad, v1 + pad

        def px(s):
            return m + (np.asarray(s) - s0) / (s1 - s0) * plot_w

        def py(v, y_top=y_top, v0=v0, v1=v1):
            return y_top + ph - (np.asarray(v) - v0) / (v1 - v0) * ph

        g = dwg.g(class_=f"panel {name}")
        for a, b, kind in sections:
            g.add(dwg.rect((float(px(a)), y_top), (max(float(px(b) - px(a)), 0.5), ph),
                           fill=SECTION_FILL[kind], class_=f"section-{kind}"))
            if k == 0:
                g.add(dwg.text(f"({kind})", insert=(float(px((a + b) / 2)), y_top + 11), text_anchor="middle",
                               font_family="sans-serif", font_size="10px", fill="#555555"))
        grid = dwg.g(class_="grid", stroke="#e0e0e0", stroke_width=0.6)
        ticks = dwg.g(class_="ticks", stroke="#000000", stroke_width=0.8)
        labels = dwg.g(font_family="sans-serif", font_size="10px", fill="#000000")
        for v in st:
            grid.add(dwg.line((float(px(v)), y_top), (float(px(v)), y_top + ph)))
            ticks.add(dwg.line((float(px(v)), y_top + ph), (float(px(v)), y_top + ph + 4)))
            labels.add(dwg.text(_tick_label(v, st), insert=(float(px(v)), y_top + ph + 14), text_anchor="middle"))
        vt = nice_ticks(v0, v1, 4)
        for v in vt:
            grid.add(dwg.line((m, float(py(v))), (m + plot_w, float(py(v)))))
            ticks.add(dwg.line((m - 4, float(py(v))), (m, float(py(v)))))
            labels.add(dwg.text(_tick_label(v, vt), insert=(m - 6, float(py(v)) + 3), text_anchor="end"))
        g.add(grid)
        if v0 < 0 < v1:
            g.add(dwg.line((m, float(py(0.0))), (m + plot_w, float(py(0.0))), stroke="#999999",
                           stroke_width=0.6))
        g.add(dwg.rect((m, y_top), (plot_w, ph), fill="none", stroke="#000000", stroke_width=0.8))
        g.add(ticks)
        g.add(labels)
        for j, entry in enumerate(series):
            label, s, v, sw = entry[:4]
            style = entry[4] if len(entry) > 4 else {}
            colour = style.get("colour", PALETTE[j % len(PALETTE)])
            extra = {"stroke_dasharray": style["dash"]} if style.get("dash") else {}
            s, v = np.asarray(s, dtype=float), np.asarray(v, dtype=float)
            ok = np.isfinite(v)
            pts = list(zip(np.round(px(s[ok]), 2).tolist(), np.round(py(v[ok]), 2).tolist()))
            if len(pts) > 1:
                g.add(dwg.polyline(pts, fill="none", stroke=colour, stroke_width=sw, **extra))
            if label:
                yl = y_top + 12 + 15 * sum(1 for e in series[:j] if e[0])
                g.add(dwg.line((m + plot_w + 10, yl - 4), (m + plot_w + 32, yl - 4), stroke=colour,
                               stroke_width=max(sw, 1.0), **extra))
                g.add(dwg.text(label, insert=(m + plot_w + 37, yl), fill="#000000",
                               font_family="sans-serif", font_size="11px"))
        g.add(dwg.text(f"{name} [{unit}]", insert=(m, y_top - 6), font_family="sans-serif",
                       font_size="12px"))
        dwg.add(g)
    dwg.add(dwg.text("arc length s [mm]", insert=(m + plot_w / 2, h - 8), text_anchor="middle",
                     font_family="sans-serif", font_size="12px"))
    return dwg.tostring().encode()


def with_dots(model, pattern) -> bytes:
    """The crease pattern with the dot pattern printed over it (thesis 5.1.3, figure 5-1 (b)).

    Dots outside the outline are left out; colours are the printed ones of
    :data:`curvedfold.palette.PRINT_RGB`. The drawing is at scale (mm), to be printed
    at 100 %.
    """
    from ..palette import PRINT_RGB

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
