"""Accuracy of the RGBD pipeline on synthetic captures (issue: thesis chapter 5).

    python benchmarks/rgbd_accuracy.py [--quick]

For three bundled designs at three folding states (the design; half way to flat;
folded further, to alpha = 45 deg at the crease's largest), each rendered with
depth noise sigma = 2 mm by the default Table 5-1 rig, it prints per capture:
the dots visible in the colour image and the share of them named, the wrongly
named dots (the blob's centre lies on another printed dot of the true surface),
the ruling directions' errors against the model's on faces with at least 20
points, and the fitted model's RMS distance to the true surface (same sheet point,
over the whole sheet) and its largest alpha error along the crease inside the sheet.
"""

from __future__ import annotations

import argparse
import sys
import time
from importlib import resources

import numpy as np

from curvedfold.rgbd import synth
from curvedfold.rgbd.camera import Rig
from curvedfold.rgbd.fit import fit_model
from curvedfold.rgbd.locate import locate, on_mesh
from curvedfold.rgbd.pattern import DotPattern
from curvedfold.rgbd.reconstruct import reconstruct
from curvedfold.rgbd.render import cast, cells_for
from curvedfold.spec import read_spec

DESIGNS = ("one-crease", "s-crease", "one-crease-rulings")


def states(spec):
    """(label, mesh, alpha along the crease in degrees) of the three folding states."""
    model = spec.model()
    yield "design", model.mesh(), np.degrees(model.creases[0].params["alpha"])
    flat = model.motion(frames=5, to="flat")
    yield "half-flat", flat.mesh(2), np.degrees(flat.frames.creases[0].params["alpha"][2])
    folded = model.motion(frames=2, to="folded", alpha_max=np.radians(45.0))
    yield "folded-45", folded.mesh(1), np.degrees(folded.frames.creases[0].params["alpha"][1])


def dot_under(truth, mesh, rig, pattern, xy):
    """Pattern index of the printed dot under each colour pixel on the true surface, -1 none."""
    R = np.array(truth["colour_pose"]["rotation"])
    t = np.array(truth["colour_pose"]["translation_mm"])
    tri = (mesh.vertices_3d @ R.T + t)[mesh.triangles]
    hits = cast(tri, rig.colour.rays(xy), cells=cells_for(rig.colour, 4))
    uv = np.einsum("pi,pij->pj", hits.barycentric, mesh.vertices_2d[mesh.triangles[np.maximum(hits.triangle, 0)]])
    rc = np.rint((uv - pattern.origin) / pattern.pitch).astype(int)[:, ::-1]
    centre = pattern.origin + pattern.pitch * rc[:, ::-1]
    ok = (hits.triangle >= 0) & (np.linalg.norm(uv - centre, axis=1) < 1.2 * pattern.radius) & (hits.cos_incidence > 0)
    return np.where(ok, rc[:, 0] * pattern.shape[1] + rc[:, 1], -1)


def ruling_errors(rec, flat):
    """Angle (deg) between each estimated ruling and the true model's ruling through its middle
    (``flat``: the captured state's mesh, whose pattern carries that state's rulings), for
    rulings that bound a face with at least 20 points and lie in a ruled face."""
    edges = flat.edges[flat.edge_kind == "ruling"]
    a, b = flat.vertices_2d[edges[:, 0]], flat.vertices_2d[edges[:, 1]]
    d = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    length = np.linalg.norm(b - a, axis=1)
    out = []
    for est in rec.rulings:
        if est is None:
            continue
        for seg in est.segments:
            faces = [n for poly, _, n in est.faces if _touches(poly, seg)]
            if not faces or max(faces) < 20:
                continue
            mid = seg.mean(axis=0)
            which, _ = locate(mid[None], flat.vertices_2d[flat.triangles])
            if which[0] < 0 or flat.face_kind[flat.triangle_face[which[0]]] != "ruled":
                continue
            w = mid - a
            dist = np.abs(d[:, 0] * w[:, 1] - d[:, 1] * w[:, 0])
            along = np.einsum("ij,ij->i", w, d)
            dist = np.where((along >= 0) & (along <= length), dist, np.inf)
            u = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
            out.append(np.degrees(np.arccos(min(1.0, abs(float(u @ d[np.argmin(dist)]))))))
    return np.array(out)


def model_ruling_errors(truth_mesh, fitted_mesh):
    """Angle (deg) between each true ruling (in the pattern) and the fitted model's ruling
    through its middle."""
    def rulings(mesh):
        e = mesh.edges[mesh.edge_kind == "ruling"]
        a, b = mesh.vertices_2d[e[:, 0]], mesh.vertices_2d[e[:, 1]]
        return a, b

    ta, tb = rulings(truth_mesh)
    fa, fb = rulings(fitted_mesh)
    fd = (fb - fa) / np.linalg.norm(fb - fa, axis=1, keepdims=True)
    flen = np.linalg.norm(fb - fa, axis=1)
    out = []
    for a, b in zip(ta, tb):
        mid, u = (a + b) / 2, (b - a) / np.linalg.norm(b - a)
        w = mid - fa
        dist = np.abs(fd[:, 0] * w[:, 1] - fd[:, 1] * w[:, 0])
        along = np.einsum("ij,ij->i", w, fd)
        dist = np.where((along >= 0) & (along <= flen), dist, np.inf)
        if np.isfinite(dist.min()) and dist.min() < 2.0:
            out.append(np.degrees(np.arccos(min(1.0, abs(float(u @ fd[np.argmin(dist)]))))))
    return np.array(out)


def _touches(poly, seg) -> bool:
    """Whether both ends of the segment are vertices of the face polygon."""
    return all(np.min(np.linalg.norm(poly - p, axis=1)) < 1e-3 for p in seg)


def measure(name: str, label: str, mesh, alpha_true, *, rulings: bool = True, seed: int = 0) -> dict:
    spec = read_spec(resources.files("curvedfold") / "examples" / f"{name}.toml")
    model = spec.model()
    rig = Rig.default()
    pattern = DotPattern.over(model.paper, seed=seed)
    t0 = time.perf_counter()
    cap = synth.capture(model, pattern, rig, mesh=mesh, settings=synth.Settings(seed=seed))
    t1 = time.perf_counter()
    rec = reconstruct(cap.rgb, cap.depth, rig, model, pattern, rulings=rulings)
    t2 = time.perf_counter()
    d = rec.dots
    fit = fit_model(model, d["uv"], d["xyz"], rec.surface_cloud.uv, rec.surface_cloud.points)
    t3 = time.perf_counter()
    truth = cap.truth
    visible = np.array(truth["dots"]["visible"])
    index = d["row"] * pattern.shape[1] + d["col"]
    named = np.zeros(visible.size, dtype=bool)
    named[index] = True
    wrong = int(np.sum(dot_under(truth, mesh, rig, pattern, d["pixel"]) != index))
    R = np.array(truth["colour_pose"]["rotation"])
    t = np.array(truth["colour_pose"]["translation_mm"])
    xmin, ymin, xmax, ymax = model.paper.bounds
    g = np.stack(np.meshgrid(np.linspace(xmin, xmax, 81), np.linspace(ymin, ymax, 81)), -1).reshape(-1, 2)
    xt, _, _ = on_mesh(mesh, g)
    xf, _, _ = on_mesh(fit.model.mesh(), g)
    dist = np.linalg.norm((xt @ R.T + t) - (xf @ fit.R.T + fit.t), axis=1)
    inside = model.paper.contains(model.creases[0].X2d)
    alpha_fit = np.degrees(fit.model.creases[0].params["alpha"])
    errors = ruling_errors(rec, mesh) if rulings else np.zeros(0)
    fitted_errors = model_ruling_errors(mesh, fit.model.mesh())
    return {"design": name, "state": label, "visible": int(visible.sum()),
            "named_visible_pct": 100.0 * float((named & visible).sum()) / max(int(visible.sum()), 1),
            "wrong": wrong, "rulings": int(errors.size),
            "ruling_err_median_deg": float(np.median(errors)) if errors.size else float("nan"),
            "ruling_err_max_deg": float(errors.max()) if errors.size else float("nan"),
            "fit_rms_mm": float(np.sqrt(np.nanmean(dist ** 2))),
            "fit_ruling_err_max_deg": float(fitted_errors.max()) if fitted_errors.size else float("nan"),
            "fit_ruling_err_median_deg": float(np.median(fitted_errors)) if fitted_errors.size else float("nan"),
            "alpha_err_deg": float(np.max(np.abs(alpha_fit - alpha_true)[inside])),
            "seconds": {"capture": t1 - t0, "reconstruct": t2 - t1, "fit": t3 - t2}}


def calibration(views: int = 20) -> None:
    """Calibrate the default rig from synthetic checkerboards and print the errors."""
    from curvedfold.rgbd.calibrate import calibrate_rig, find_corners

    rig = Rig.default()
    boards = synth.checkerboards(rig, views=views, seed=0)
    cal = calibrate_rig([find_corners(c) for c, _, _ in boards], [find_corners(d) for _, d, _ in boards],
                        colour_size=(rig.colour.width, rig.colour.height),
                        depth_size=(rig.depth.width, rig.depth.height))
    got = cal.rig
    print(f"calibration from {views} synthetic views ({cal.views} seen by both cameras): focal lengths "
          f"colour {100 * (got.colour.fx / rig.colour.fx - 1):+.3f} % / {100 * (got.colour.fy / rig.colour.fy - 1):+.3f} %, "
          f"depth {100 * (got.depth.fx / rig.depth.fx - 1):+.3f} % / {100 * (got.depth.fy / rig.depth.fy - 1):+.3f} %; "
          f"depth-to-colour translation off by {np.linalg.norm(got.t - rig.t):.2f} mm; "
          f"RMS reprojection {cal.colour_rms:.3f} / {cal.depth_rms:.3f} / {cal.stereo_rms:.3f} px", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one design only, no rulings")
    args = parser.parse_args(argv)
    if not args.quick:
        calibration()
    rows = []
    for name in DESIGNS[:1] if args.quick else DESIGNS:
        spec = read_spec(resources.files("curvedfold") / "examples" / f"{name}.toml")
        for label, mesh, alpha in states(spec):
            r = measure(name, label, mesh, alpha, rulings=not args.quick)
            rows.append(r)
            print(f"{name:18s} {label:9s} visible {r['visible']:3d} named {r['named_visible_pct']:5.1f} % "
                  f"wrong {r['wrong']} | cloud rulings {r['rulings']:2d} err median {r['ruling_err_median_deg']:5.2f} "
                  f"max {r['ruling_err_max_deg']:5.2f} deg | fit RMS {r['fit_rms_mm']:.3f} mm "
                  f"alpha err {r['alpha_err_deg']:.2f} deg, its rulings err median {r['fit_ruling_err_median_deg']:.2f} "
                  f"max {r['fit_ruling_err_max_deg']:.2f} deg  "
                  f"| {r['seconds']['reconstruct']:.1f} + {r['seconds']['fit']:.1f} s", flush=True)
    worst = {"named_visible_pct": min(r["named_visible_pct"] for r in rows),
             "wrong": sum(r["wrong"] for r in rows), "fit_rms_mm": max(r["fit_rms_mm"] for r in rows),
             "alpha_err_deg": max(r["alpha_err_deg"] for r in rows),
             "fit_ruling_err_max_deg": max(r["fit_ruling_err_max_deg"] for r in rows)}
    errs = [r for r in rows if r["rulings"]]
    print(f"worst: named {worst['named_visible_pct']:.1f} %, wrong {worst['wrong']}, fit RMS "
          f"{worst['fit_rms_mm']:.3f} mm, alpha error {worst['alpha_err_deg']:.2f} deg, fitted model's rulings "
          f"{worst['fit_ruling_err_max_deg']:.2f} deg; rulings from the cloud alone: "
          f"{sum(r['rulings'] for r in errs)} in {len(errs)} captures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
