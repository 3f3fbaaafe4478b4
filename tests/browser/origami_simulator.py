"""Origami Simulator (../shared/origami-simulator, served from where it is) folding curvedfold's
files through its own File > Import path, and the figures the real-client tier checks.

:func:`fold_in_simulator` imports one SVG or FOLD file through ``#fileSelector`` (and
``#doSVGImport`` for SVG), pauses the app's animation loop, raises the fold percent in steps and
steps the solver in chunks until the shape stops changing or the step budget ends, watching for
NaN after every chunk. :func:`compare` turns the answer into the figures: the simulator's
vertex/edge/face counts against the file's, NaN, the largest axial strain of any edge, the RMS
distance to curvedfold's folded state after a rigid fit (no reflection), and the creases that
fold to the other side than curvedfold's 3D.

Also a script: ``python tests/browser/origami_simulator.py FILE.fold|FILE.svg ...`` prints one
row per file (the table of issue 16); each SVG is compared with the FOLD file of the same name
beside it (curvedfold's folded state).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]

#: the solver's answer is read every CHUNK steps (NaN watch, settle test)
CHUNK = 500


def simulator_folder() -> Path | None:
    """Origami Simulator's folder: ``CURVEDFOLD_ORIGAMI_SIMULATOR``, else ``shared/origami-simulator``
    beside the repository (or beside the worktrees' folder)."""
    env = os.environ.get("CURVEDFOLD_ORIGAMI_SIMULATOR")
    candidates = [Path(env)] if env else []
    candidates += [p / "shared" / "origami-simulator" for p in ROOT.parents]
    for c in candidates:
        if (c / "index.html").is_file() and (c / "js" / "pattern.js").is_file():
            return c
    return None


_SETUP = r"""
window.__cf = {
  state() {
    const m = globals.model;
    const nodes = m.getNodes(), edges = m.getEdges();
    return {
      nodes: nodes.length, edges: edges.length, faces: m.getFaces().length, creases: m.getCreases().length,
      raw_vertices: (globals.pattern.getFoldData(true).vertices_coords || []).length,
      raw_edges: (globals.pattern.getFoldData(true).edges_vertices || []).length,
      raw_faces: (globals.pattern.getFoldData(true).faces_vertices || []).length,
    };
  },
  positions() { return Array.from(globals.model.getPositionsArray()); },
  original() {
    const out = [];
    for (const n of globals.model.getNodes()) { const p = n.getOriginalPosition(); out.push(p.x, p.y, p.z); }
    return out;
  },
  beams() { return globals.model.getEdges().map(b => [b.nodes[0].index, b.nodes[1].index]); },
  strain(pos, orig, beams) {
    let worst = 0;
    for (const [a, b] of beams) {
      const l = Math.hypot(pos[3*a]-pos[3*b], pos[3*a+1]-pos[3*b+1], pos[3*a+2]-pos[3*b+2]);
      const l0 = Math.hypot(orig[3*a]-orig[3*b], orig[3*a+1]-orig[3*b+1], orig[3*a+2]-orig[3*b+2]);
      worst = Math.max(worst, Math.abs(l / l0 - 1));
    }
    return worst;
  },
  async settle(plan) {
    // plan: {percents: [...], steps_per_percent, budget, tol, settings} ; tol is a displacement per
    // CHUNK steps; settings: the app's simulation settings (globals, as its sliders set them)
    for (const [k, v] of Object.entries(plan.settings || {})) globals[k] = v;
    globals.materialHasChanged = true; globals.creaseMaterialHasChanged = true;
    const orig = this.original(), beams = this.beams();
    const size = Math.max(...orig) - Math.min(...orig);
    let prev = this.positions(), steps = 0, nan_at = null, moved = null, history = [];
    const finite = (a) => a.every(Number.isFinite);
    for (let k = 0; k < plan.percents.length && nan_at === null; k++) {
      const last = k === plan.percents.length - 1;
      globals.creasePercent = plan.percents[k];
      globals.shouldChangeCreasePercent = true;
      let here = 0;
      while (nan_at === null && steps < plan.budget) {
        globals.model.step(plan.chunk);
        steps += plan.chunk; here += plan.chunk;
        const pos = this.positions();
        if (!finite(pos)) { nan_at = steps; break; }
        moved = 0;
        for (let i = 0; i < pos.length; i++) moved = Math.max(moved, Math.abs(pos[i] - prev[i]));
        prev = pos;
        if (steps % (plan.chunk * 10) === 0) history.push([steps, plan.percents[k], moved / size, this.strain(pos, orig, beams)]);
        if (!last && here >= plan.steps_per_percent) break;
        if (last && moved < plan.tol * size) break;
        await new Promise(r => setTimeout(r, 0));
      }
    }
    return {steps, nan_at, moved: moved === null ? null : moved / size, history,
            strain: nan_at === null ? this.strain(prev, orig, beams) : null,
            positions: prev, original: orig, beams, percent: globals.creasePercent};
  },
};
return true;
"""


def _import_steps(path: Path) -> list[dict]:
    steps = [
        {"wait": "window.globals && globals.model && globals.model.getNodes().length > 0 && !globals.needsSync"
                 " && !globals.simNeedsSync", "timeout_ms": 120000},
        {"eval": "globals.model.pause(); window.__old = globals.model.getNodes(); return true"},
        {"upload": "#fileSelector", "file": str(path)},
    ]
    if path.suffix == ".svg":
        steps.append({"click": "#doSVGImport"})
    steps += [
        {"wait": "globals.model.getNodes() !== window.__old && !globals.needsSync && !globals.simNeedsSync",
         "timeout_ms": 120000},
        {"eval": _SETUP},
        {"eval": "return __cf.state()", "name": "counts"},
        {"eval": "return Array.from(document.querySelectorAll('#warningMessage')).map(e => e.innerText).join(' ')",
         "name": "warnings"},
    ]
    return steps


#: the app's Damping slider (``globals.percentDamping``, 0.01-0.5, default 0.45) for the tier.
#: Origami Simulator damps every beam at that fraction of its axial critical damping, and the
#: damping acts on any relative velocity of a beam's ends, so a flap turning rigidly about a
#: crease is damped too: at 0.45 the fold creeps towards its rest state with a time constant
#: of about 3e4 steps on a 200 mm sheet (one-crease: 22 mm RMS after 12,000 steps, 10 mm after
#: 60,000). The rest state (every force zero) does not depend on the damping; at 0.03 the same
#: file reaches it in 15,000-20,000 steps (docs/origami-simulator.md).
DAMPING = 0.03


def fold_in_simulator(browser, base_url: str, path: Path, *, percents=(0.25, 0.5, 0.75, 1.0),
                      steps_per_percent: int = 2000, budget: int = 40000, tol: float = 2e-6,
                      damping: float | None = DAMPING, screenshot: Path | None = None) -> dict:
    """Import ``path`` into the app at ``base_url`` and fold it (see the module docstring).

    ``tol``: settled when no vertex moved more than ``tol`` x the sheet's size over CHUNK steps
    at the last fold percent; ``damping``: the app's Damping setting (None: the app's default).
    Returns the harness's answer with ``results["counts"]`` and ``results["run"]`` (steps,
    nan_at, strain, positions, original positions, beams, history)."""
    path = Path(path).resolve()
    plan = {"percents": list(percents), "steps_per_percent": steps_per_percent, "budget": budget,
            "tol": tol, "chunk": CHUNK, "settings": {} if damping is None else {"percentDamping": damping}}
    steps = _import_steps(path) + [{"eval": f"return await __cf.settle({json.dumps(plan)})", "name": "run",
                                    "timeout_ms": 3_600_000}]
    if screenshot is not None:
        steps.append({"eval": "globals.threeView.render && globals.threeView.render(); return true"})
        steps.append({"screenshot": str(screenshot)})
    return browser.run(f"{base_url}/index.html", steps, timeout_s=3600, step_timeout_ms=120000,
                       viewport=(900, 700))


@dataclass
class FileCounts:
    vertices: int
    edges: int
    faces: int


def file_counts(path: Path) -> FileCounts:
    """Vertex, edge and face counts of a curvedfold FOLD file (faces as written) or SVG (vertices =
    distinct line ends, edges = lines, faces = bounded faces of the planar graph, V - E + F = 1)."""
    path = Path(path)
    if path.suffix == ".fold":
        d = json.loads(path.read_text())
        return FileCounts(len(d["vertices_coords"]), len(d["edges_vertices"]), len(d["faces_vertices"]))
    p, e = svg_lines(path)
    v = len(np.unique(np.round(p.reshape(-1, 2), 3), axis=0))
    return FileCounts(v, len(e), len(e) - v + 1)


def svg_lines(path: Path) -> tuple[np.ndarray, list[str]]:
    """``(L, 2, 2)`` line ends (user units) and the colour of each line."""
    import xml.etree.ElementTree as ET

    ns = "{http://www.w3.org/2000/svg}"
    pts, colours = [], []
    for g in ET.parse(path).getroot().iter(f"{ns}g"):
        for line in g.iter(f"{ns}line"):
            pts.append([[float(line.get("x1")), float(line.get("y1"))], [float(line.get("x2")), float(line.get("y2"))]])
            colours.append(line.get("stroke") or g.get("stroke"))
    return np.array(pts).reshape(-1, 2, 2), colours


def _kabsch(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """``src`` moved onto ``dst`` by the least-squares rotation (no reflection) and translation."""
    cs, cd = src.mean(0), dst.mean(0)
    u, _, vt = np.linalg.svd((src - cs).T @ (dst - cd))
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return (src - cs) @ r.T + cd


def _similarity_2d(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """``src (n, 3)`` (a flat sheet in the simulator's frame) mapped into the plane z = 0 onto
    ``dst (n, 2)`` by a rotation, a uniform scale and a translation (reflection allowed: the
    simulator's frame may be left-handed against the pattern's). Returns the (4, 4) affine map
    as a function of 3D points, applied later to the folded positions."""
    cs, cd = src.mean(0), np.r_[dst.mean(0), 0.0]
    a, b = src - cs, np.c_[dst, np.zeros(len(dst))] - cd
    u, s, vt = np.linalg.svd(a.T @ b)
    r = vt.T @ u.T  # orthogonal, det +-1
    scale = s.sum() / (a ** 2).sum()
    m = np.eye(4)
    m[:3, :3] = scale * r
    m[:3, 3] = cd - scale * r @ cs
    return m


def compare(answer: dict, fold_path: Path, file_path: Path | None = None) -> dict:
    """The real-client figures of one import (see the module docstring).

    ``fold_path``: curvedfold's FOLD file (its key frame, triangles and folded state are the
    reference); ``file_path``: the file imported (the FOLD itself or the SVG)."""
    file_path = Path(file_path or fold_path)
    doc = json.loads(Path(fold_path).read_text())
    p2 = np.asarray(doc["vertices_coords"], dtype=float)
    p3 = np.asarray(doc["file_frames"][0]["vertices_coords"], dtype=float)
    faces = doc["faces_vertices"]
    counts = answer["results"].get("counts", {})
    want = file_counts(file_path)
    out = {"file": file_path.name, "ok": answer["ok"], "error": answer.get("error"),
           "file_counts": [want.vertices, want.edges, want.faces],
           "sim_counts": [counts.get("nodes"), counts.get("edges"), counts.get("faces")],
           "raw_counts": [counts.get("raw_vertices"), counts.get("raw_edges"), counts.get("raw_faces")],
           "page_errors": answer.get("page_errors", [])}
    out["counts_equal"] = out["file_counts"] == out["sim_counts"]
    run = answer["results"].get("run")
    if not run:
        return out
    out.update(steps=run["steps"], nan_at=run["nan_at"], strain=run["strain"], moved=run["moved"],
               percent=run["percent"], history=run["history"])
    if run["nan_at"] is not None:
        return out
    orig = np.asarray(run["original"], dtype=float).reshape(-1, 3)
    pos = np.asarray(run["positions"], dtype=float).reshape(-1, 3)
    if len(orig) != len(p2):
        out["rms_mm"] = None
        return out
    # vertex i of the simulator <-> vertex of the FOLD key frame, by the flat positions
    from scipy.spatial import cKDTree

    if file_path.suffix == ".fold":
        match = np.arange(len(p2))
    else:  # SVG: another vertex order; the page's axes, scaled by the app: by bounding boxes
        tree = cKDTree(p2)
        flat_axis = int(np.argmin(np.ptp(orig, axis=0)))
        i, j = [k for k in range(3) if k != flat_axis]
        best = None
        for u, w in ((i, j), (j, i)):
            for su in (1, -1):
                for sw in (1, -1):
                    q = np.c_[su * orig[:, u], sw * orig[:, w]]
                    q = (q - q.min(0)) / np.ptp(q, axis=0) * np.ptp(p2, axis=0) + p2.min(0)
                    d, idx = tree.query(q)
                    if best is None or d.mean() < best[0]:
                        best = (d.mean(), idx)
        match = best[1]
    m = _similarity_2d(orig, p2[match])
    flat = orig @ m[:3, :3].T + m[:3, 3]
    out["flat_match_mm"] = float(np.abs(flat[:, :2] - p2[match]).max())
    out["scale"] = float(np.cbrt(abs(np.linalg.det(m[:3, :3]))))
    folded = pos @ m[:3, :3].T + m[:3, 3]
    if np.linalg.det(m[:3, :3]) < 0:
        # the flat map reflects (an SVG's page y axis points down): the same map on the plane
        # with the sheet's normal kept, a rotation, is the reflection through z = 0 after it
        folded[:, 2] *= -1
    ref = p3[match]
    fitted = _kabsch(folded, ref)
    mirrored = _kabsch(folded * [1, 1, -1], ref)
    out["rms_mm"] = float(np.sqrt(((fitted - ref) ** 2).sum(1).mean()))
    out["rms_mirror_mm"] = float(np.sqrt(((mirrored - ref) ** 2).sum(1).mean()))
    # sides: for every M/V edge of the key frame with two faces, the sign of the dihedral (face
    # normals in the key frame's counter-clockwise order) in curvedfold's 3D and in the simulator's
    inv = np.empty(len(p2), dtype=int)
    inv[match] = np.arange(len(match))
    sim3 = np.empty_like(p3)
    sim3[match] = fitted
    out["wrong_side"], out["creases_checked"] = _wrong_sides(doc, sim3, p3)
    return out


def _wrong_sides(doc, sim3, ref3) -> tuple[int, int]:
    faces = doc["faces_vertices"]
    where: dict[tuple[int, int], list[int]] = {}
    for f, ring in enumerate(faces):
        for a, b in zip(ring, ring[1:] + ring[:1]):
            where.setdefault((a, b), []).append(f)

    def normal(p, ring):
        q = p[ring]
        return np.cross(q[1] - q[0], q[2] - q[0]) if len(q) == 3 else sum(
            np.cross(q[i] - q[0], q[i + 1] - q[0]) for i in range(1, len(q) - 1))

    wrong = checked = 0
    for (a, b), asg, ang in zip(doc["edges_vertices"], doc["edges_assignment"], doc["edges_foldAngle"]):
        if asg not in "MV" or abs(ang) < 1.0 or (a, b) not in where or (b, a) not in where:
            continue
        f1, f2 = where[(a, b)][0], where[(b, a)][0]
        signs = []
        for p in (ref3, sim3):
            s = np.dot(np.cross(normal(p, faces[f1]), normal(p, faces[f2])), p[b] - p[a])
            signs.append(np.sign(s))
        checked += 1
        wrong += signs[0] != signs[1]
    return int(wrong), checked


def _main(argv: list[str]) -> int:
    import argparse

    from browser.harness import Browser, FolderServer, chromium_path, missing_tools, node_modules_with

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--budget", type=int, default=40000)
    ap.add_argument("--percents", default="0.25,0.5,0.75,1.0")
    ap.add_argument("--steps-per-percent", type=int, default=2000)
    ap.add_argument("--damping", type=float, default=DAMPING,
                    help=f"the app's Damping setting (default {DAMPING}; the app's own: 0.45)")
    ap.add_argument("--json", type=Path, help="write every row (with the history) here")
    args = ap.parse_args(argv)
    reason = missing_tools()
    if reason or simulator_folder() is None:
        print(reason or "Origami Simulator's folder not found")
        return 2
    browser = Browser(chromium_path(), node_modules_with("puppeteer-core"))
    server = FolderServer(simulator_folder())
    rows = []
    try:
        print(f"{'file':34s} {'counts file':>18s} {'counts sim':>18s} eq  {'NaN at':>7s} {'steps':>6s} "
              f"{'strain %':>8s} {'RMS mm':>7s} wrong-side")
        for f in args.files:
            ans = fold_in_simulator(browser, server.url, f, budget=args.budget,
                                    steps_per_percent=args.steps_per_percent, damping=args.damping,
                                    percents=[float(p) for p in args.percents.split(",")])
            row = compare(ans, f.with_suffix(".fold"), f)
            rows.append(row)
            fmt = lambda x, spec: "-" if x is None else format(x, spec)  # noqa: E731
            print(f"{f.name:34s} {str(row['file_counts']):>18s} {str(row['sim_counts']):>18s} "
                  f"{'y' if row['counts_equal'] else 'n':2s}  {fmt(row.get('nan_at'), '7d')} "
                  f"{fmt(row.get('steps'), '6d')} {fmt(row.get('strain') and 100 * row['strain'], '8.3f')} "
                  f"{fmt(row.get('rms_mm'), '7.2f')} {row.get('wrong_side', '-')}/{row.get('creases_checked', '-')}"
                  f"{'  ' + row['error'] if row.get('error') else ''}", flush=True)
            if args.json:
                args.json.write_text(json.dumps(rows, indent=1))
    finally:
        server.close()
    return 0


if __name__ == "__main__":
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    raise SystemExit(_main(sys.argv[1:]))
