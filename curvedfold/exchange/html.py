"""One self-contained HTML file to look at a model or a motion in a browser.

The folded model in 3D (three.js, vendored in ``curvedfold/viewer/`` with its licence
and bundled into the file: orbit with the left mouse button, zoom with the wheel, pan
with the right), the crease pattern in 2D beside it, for a motion a slider over the
frames (the rulings move in both views), and a panel with the frame's developability
report. Nothing is fetched when the file is opened: the scripts and the data are
inside it, and its Content-Security-Policy forbids any network access.
"""

from __future__ import annotations

import json
import math
from importlib import resources

import numpy as np

from ._common import finite_mesh, is_motion, model_name

__all__ = ["to_bytes", "page"]

#: viewer colours: the picture's (curvedfold.picture), as CSS
_LINES = {"F": ("#78603a", 1.0, 0.55), "B": ("#2d2d2d", 1.5, 1.0), "C": ("#00963c", 2.0, 1.0),
          "V": ("#1f5fbf", 2.5, 1.0), "M": ("#d62728", 2.5, 1.0)}
COLOURS = {"front": "#eee4cc", "back": "#bacee8",
           "lines": {k: {"rgb": c, "width": w, "opacity": o} for k, (c, w, o) in _LINES.items()}}


def _asset(name: str) -> str:
    return (resources.files("curvedfold") / "viewer" / name).read_text(encoding="utf-8")


def _topology(mesh) -> dict:
    edges = {k: mesh.edges[mesh.edge_assignment == k].ravel().tolist() for k in _LINES}
    return {"triangles": mesh.triangles.ravel().tolist(), "edges": edges}


def _rows(report) -> list:
    """The report's scalar figures as ``[name, value]`` rows, a verdict row first."""
    d = report.to_dict()
    ok = d.get("ok")
    rows = [["verdict", "ok" if ok else "FAIL"]] if ok is not None else []
    if d.get("failures"):
        rows.append(["failures", "; ".join(str(f) for f in d["failures"])])

    def add(prefix, value):
        if isinstance(value, bool) or value is None:
            if value is not None:
                rows.append([prefix, value])
        elif isinstance(value, (int, float, np.integer, np.floating)):
            v = float(value)
            if math.isfinite(v):
                rows.append([prefix, int(value) if isinstance(value, (int, np.integer)) else v])
        elif isinstance(value, str):
            if value:
                rows.append([prefix, value])
        elif isinstance(value, dict):
            for k, v in value.items():
                add(f"{prefix}.{k}", v)

    for k, v in d.items():
        if k not in ("ok", "failures", "name"):
            add(k, v)
    return rows[:80]


def _label(f: int, n: int, report) -> str:
    lo, hi = getattr(report, "alpha_min_deg", None), getattr(report, "alpha_max_deg", None)
    alpha = "" if lo is None else (f", alpha {lo:.1f}-{hi:.1f} deg" if abs(hi - lo) >= 0.05 else f", alpha {lo:.1f} deg")
    return f"frame {f} of {n - 1}{alpha}" if n > 1 else f"folded state{alpha}"


def data(obj) -> dict:
    """The viewer's data for a model (one frame) or a motion (every frame)."""
    if is_motion(obj):
        meshes = [finite_mesh(m) for m in obj.meshes]
        reports = obj.reports()
        constant = getattr(obj, "constant_topology", False)
    else:
        meshes = [finite_mesh(obj)]
        reports = [obj.report()]
        constant = True
    frames = []
    for f, (mesh, report) in enumerate(zip(meshes, reports)):
        frame = {"positions": np.round(mesh.vertices_3d, 3).ravel().tolist(),
                 "pattern": np.round(mesh.vertices_2d, 3).ravel().tolist(),
                 "label": _label(f, len(meshes), report), "report": _rows(report)}
        if f == 0 or not constant:
            frame["topology"] = _topology(mesh)
        frames.append(frame)
    v3 = np.concatenate([m.vertices_3d for m in meshes])
    v2 = np.concatenate([m.vertices_2d for m in meshes])
    lo, hi = v3.min(axis=0), v3.max(axis=0)
    return {"name": model_name(obj), "frames": frames, "colours": COLOURS,
            "bounds": np.r_[lo, hi].tolist(), "bounds2d": np.r_[v2.min(axis=0), v2.max(axis=0)].tolist(),
            "size": float(np.linalg.norm(hi - lo))}


_CSS = """
html, body { margin: 0; height: 100%; font: 14px/1.35 system-ui, sans-serif; color: #222; background: #fff; }
header { padding: 8px 14px; border-bottom: 1px solid #ddd; display: flex; gap: 18px; align-items: baseline; flex-wrap: wrap; }
header h1 { font-size: 17px; margin: 0; }
.legend span { margin-right: 12px; white-space: nowrap; }
.legend i { display: inline-block; width: 22px; height: 3px; vertical-align: middle; margin-right: 5px; }
main { display: grid; grid-template-columns: minmax(0, 3fr) minmax(0, 2fr) 290px; height: calc(100% - 92px); }
#view3d { position: relative; min-height: 300px; border-right: 1px solid #ddd; }
#view3d canvas { display: block; }
#side2d { display: flex; flex-direction: column; border-right: 1px solid #ddd; min-height: 300px; }
#pattern { flex: 1; width: 100%; background: #fafafa; }
.caption { font-size: 12px; color: #555; padding: 4px 10px; }
#panel { overflow: auto; padding: 6px 10px; }
#panel table { border-collapse: collapse; width: 100%; font-size: 12px; }
#panel th { text-align: left; font-weight: normal; color: #444; padding: 2px 6px 2px 0; word-break: break-all; }
#panel td { text-align: right; font-variant-numeric: tabular-nums; padding: 2px 0; }
td.ok { color: #17823a; font-weight: bold; } td.fail { color: #c0262d; font-weight: bold; }
#frames { padding: 6px 14px; border-top: 1px solid #ddd; display: flex; gap: 12px; align-items: center; }
#frame { flex: 1; }
"""


def page(obj) -> str:
    """The HTML text of the viewer for ``obj`` (a model or a motion)."""
    from html import escape

    d = data(obj)
    payload = json.dumps(d, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    legend = "".join(f'<span><i style="background:{COLOURS["lines"][k]["rgb"]}"></i>{name}</span>'
                     for k, name in (("M", "mountain"), ("V", "valley"), ("F", "ruling"), ("B", "outline")))
    legend += (f'<span><i style="background:{COLOURS["front"]};height:10px"></i>front (+z)</span>'
               f'<span><i style="background:{COLOURS["back"]};height:10px"></i>back</span>')
    kind = f"{len(d['frames'])} frames" if len(d["frames"]) > 1 else "folded state"
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{escape(d['name'])} - curvedfold viewer</title>
<style>{_CSS}</style>
</head>
<body>
<header><h1>{escape(d['name'])}</h1><span class="caption">{kind}; drag to orbit, wheel to zoom, right-drag to pan</span>
<span class="legend">{legend}</span></header>
<main>
<div id="view3d"></div>
<div id="side2d"><div class="caption">crease pattern (seen from the top, mm)</div>
<svg id="pattern" xmlns="http://www.w3.org/2000/svg" preserveAspectRatio="xMidYMid meet"></svg></div>
<div id="panel"><div class="caption">developability report of this frame</div><table id="report"></table></div>
</main>
<div id="frames"><button id="play" type="button">play</button><input id="frame" type="range" min="0" max="0" step="1" value="0" aria-label="frame"><span id="frame-label"></span></div>
<script id="curvedfold-data" type="application/json">{payload}</script>
<script>{_asset("three.min.js")}</script>
<script>{_asset("viewer.js")}</script>
</body>
</html>
"""


def to_bytes(obj) -> bytes:
    return page(obj).encode("utf-8")
