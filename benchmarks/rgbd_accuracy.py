"""Accuracy of the RGBD pipeline on synthetic captures, through the documented path (thesis chapter 5).

    python benchmarks/rgbd_accuracy.py [--rows normal|degraded|all] [--quick] [--true-camera]

The documented path: the cameras are calibrated first from 20 synthetic checkerboard views
(`rgbd calibrate`), and that calibrated camera file reconstructs and fits; the captures are
rendered by the true rig (`Rig.default()`, Table 5-1). ``--true-camera`` fits with the true
rig instead (the old table's optimistic path).

Normal rows: three bundled designs at three folding states (the design; half way to flat;
folded further, to alpha = 45 deg at the crease's largest), depth noise sigma = 2 mm.
Degraded rows: one-crease's design seen at 50 and 60 deg tilt, in 0.3x light, with 3 px
blur, with 5 mm depth noise, and on a hexagonal sheet (not a rectangle).

Per capture: the dots visible in the colour image and the share of them named, the wrongly
named dots (the blob's centre lies on another printed dot of the true surface), the ruling
directions' errors against the model's, and every ruling's true error beside its reported
error bound (the validation of ``error_deg``), the fitted model's RMS distance to the true
surface (same sheet point, over the whole sheet), the same after a rigid alignment (the
shape alone), its largest alpha error along the crease inside the sheet against the fit's
alpha standard error, and the quality figures with the warnings they raise.
"""

from __future__ import annotations

import argparse
import sys
import time
from importlib import resources

import numpy as np

from curvedfold.rgbd import synth
from curvedfold.rgbd.camera import Rig
from curvedfold.rgbd.fit import fit_model, kabsch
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
    """Every estimated ruling: ``(true error deg or NaN, reported error_deg)``. The true error is
    the angle to the true model's ruling through its middle (``flat``: the captured state's
    mesh, whose pattern carries that state's rulings); NaN where the middle lies in a flat
    face of the truth (there every direction is straight) or outside the sheet."""
    edges = flat.edges[flat.edge_kind == "ruling"]
    a, b = flat.vertices_2d[edges[:, 0]], flat.vertices_2d[edges[:, 1]]
    d = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    length = np.linalg.norm(b - a, axis=1)
    out = []
    for est in rec.rulings:
        if est is None:
            continue
        for seg, bound in zip(est.segments, est.error_deg):
            mid = seg.mean(axis=0)
            which, _ = locate(mid[None], flat.vertices_2d[flat.triangles])
            if which[0] < 0 or flat.face_kind[flat.triangle_face[which[0]]] != "ruled":
                out.append((float("nan"), float(bound)))
                continue
            w = mid - a
            dist = np.abs(d[:, 0] * w[:, 1] - d[:, 1] * w[:, 0])
            along = np.einsum("ij,ij->i", w, d)
            dist = np.where((along >= 0) & (along <= length), dist, np.inf)
            u = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
            out.append((float(np.degrees(np.arccos(min(1.0, abs(float(u @ d[np.argmin(dist)])))))), float(bound)))
    return np.array(out).reshape(-1, 2)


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


HEXAGON = [[100.0 + 100.0 * np.cos(t), 100.0 + 100.0 * np.sin(t)] for t in np.radians(np.arange(0, 360, 60) + 30)]

#: degraded rows: label -> (design, synthetic capture settings, paper override)
DEGRADED = {
    "tilt-50": ("one-crease", {"tilt_deg": 50.0}, None),
    "tilt-60": ("one-crease", {"tilt_deg": 60.0}, None),
    "light-0.3": ("one-crease", {"light": 0.3}, None),
    "blur-3px": ("one-crease", {"blur_px": 3.0}, None),
    "depth-noise-5": ("one-crease", {"depth_noise_mm": 5.0}, None),
    "hexagon": ("one-crease", {}, {"polygon": HEXAGON}),
    # milder ones, not looked at when the thresholds were set (their validation)
    "tilt-40": ("one-crease", {"tilt_deg": 40.0}, None),
    "light-0.5": ("one-crease", {"light": 0.5}, None),
    "blur-2px": ("one-crease", {"blur_px": 2.0}, None),
    "depth-noise-3.5": ("one-crease", {"depth_noise_mm": 3.5}, None),
}


def spec_of(name: str, paper=None):
    from curvedfold.spec import read_spec_data, spec_from_dict

    data, _ = read_spec_data(resources.files("curvedfold") / "examples" / f"{name}.toml")
    if paper is not None:
        data["paper"] = paper
        data["name"] = f"{name}-hexagon"
    return spec_from_dict(data)


def measure(name: str, label: str, mesh, alpha_true, *, rulings: bool = True, seed: int = 0, rig=None,
            settings: dict | None = None, paper=None) -> dict:
    """One capture rendered by the true rig, reconstructed and fitted with ``rig`` (the
    calibrated one; the true one when None)."""
    from curvedfold.rgbd.quality import fit_quality, problems

    model = spec_of(name, paper).model()
    true_rig = Rig.default()
    rig = true_rig if rig is None else rig
    pattern = DotPattern.over(model.paper, seed=seed)
    t0 = time.perf_counter()
    cap = synth.capture(model, pattern, true_rig, mesh=mesh, settings=synth.Settings(seed=seed, **(settings or {})))
    t1 = time.perf_counter()
    rec = reconstruct(cap.rgb, cap.depth, rig, model, pattern, rulings=rulings)
    t2 = time.perf_counter()
    d = rec.dots
    uv, xyz = rec.fit_dots()
    fit = fit_model(model, uv, xyz, rec.surface_cloud.uv, rec.surface_cloud.points)
    t3 = time.perf_counter()
    figures = dict(rec.quality, **fit_quality(fit, rig, pattern, d["uv"], (d["row"], d["col"])))
    truth = cap.truth
    visible = np.array(truth["dots"]["visible"])
    index = d["row"] * pattern.shape[1] + d["col"]
    named = np.zeros(visible.size, dtype=bool)
    named[index] = True
    wrong = int(np.sum(dot_under(truth, mesh, true_rig, pattern, d["pixel"]) != index))
    # how far the dots' 3D positions are from the truth, outliers and the rest
    world = np.array(truth["dots"]["world_mm"])[index]
    R = np.array(truth["colour_pose"]["rotation"])
    t = np.array(truth["colour_pose"]["translation_mm"])
    dot_err = np.linalg.norm(world @ R.T + t - xyz_all(d), axis=1)
    # the dots the fit used: not flagged by their neighbours, not left out by the fit
    used = np.zeros(len(index), dtype=bool)
    used[np.flatnonzero(~d["outlier"])[fit.dots_used]] = True
    xmin, ymin, xmax, ymax = model.paper.bounds
    g = np.stack(np.meshgrid(np.linspace(xmin, xmax, 81), np.linspace(ymin, ymax, 81)), -1).reshape(-1, 2)
    g = g[model.paper.contains(g)]
    xt, wt, _ = on_mesh(mesh, g)
    xf, wf, _ = on_mesh(fit.model.mesh(), g)
    both = (wt >= 0) & (wf >= 0)
    true_pts, fit_pts = xt[both] @ R.T + t, xf[both] @ fit.R.T + fit.t
    dist = np.linalg.norm(true_pts - fit_pts, axis=1)
    Rs, ts = kabsch(fit_pts, true_pts)
    shape = np.linalg.norm(fit_pts @ Rs.T + ts - true_pts, axis=1)
    inside = model.paper.contains(model.creases[0].X2d)
    alpha_fit = np.degrees(fit.model.creases[0].params["alpha"])
    validation = ruling_errors(rec, mesh) if rulings else np.zeros((0, 2))
    errors = validation[np.isfinite(validation[:, 0]), 0]
    fitted_errors = model_ruling_errors(mesh, fit.model.mesh())
    return {"design": name, "state": label, "visible": int(visible.sum()),
            "named_visible_pct": 100.0 * float((named & visible).sum()) / max(int(visible.sum()), 1),
            "wrong": wrong, "rulings": int(len(validation)),
            "ruling_validation": validation.tolist(),
            "ruling_err_median_deg": float(np.median(errors)) if errors.size else float("nan"),
            "ruling_err_max_deg": float(errors.max()) if errors.size else float("nan"),
            "outliers": int(d["outlier"].sum()),
            "worst_kept_dot_err_mm": float(np.nanmax(dot_err[~d["outlier"]])) if (~d["outlier"]).any() else float("nan"),
            "worst_outlier_dot_err_mm": float(np.nanmax(dot_err[d["outlier"]])) if d["outlier"].any() else float("nan"),
            "fit_rms_mm": float(np.sqrt(np.mean(dist ** 2))),
            "shape_rms_mm": float(np.sqrt(np.mean(shape ** 2))),
            "fit_ruling_err_max_deg": float(fitted_errors.max()) if fitted_errors.size else float("nan"),
            "fit_ruling_err_median_deg": float(np.median(fitted_errors)) if fitted_errors.size else float("nan"),
            "alpha_err_deg": float(np.max(np.abs(alpha_fit - alpha_true)[inside])),
            "alpha_se_deg": figures["alpha_se_deg"], "alpha_bound_deg": figures["alpha_bound_deg"],
            "alpha_spread_deg": figures["alpha_spread_deg"], "fit_outliers": figures["fit_outliers"],
            "worst_used_dot_err_mm": float(np.nanmax(dot_err[used])) if used.any() else float("nan"),
            "quality": figures, "problems": problems(figures),
            "seconds": {"capture": t1 - t0, "reconstruct": t2 - t1, "fit": t3 - t2}}


def xyz_all(d):
    return np.where(np.isfinite(d["xyz"]), d["xyz"], np.nan)


def calibration(views: int = 20):
    """Calibrate the default rig from synthetic checkerboards (what `rgbd calibrate` does);
    print the errors and return the calibrated rig."""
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
    return got


def row_line(r) -> str:
    return (f"{r['design']:18s} {r['state']:13s} visible {r['visible']:3d} named {r['named_visible_pct']:5.1f} % "
            f"wrong {r['wrong']} outliers {r['outliers']} | rulings {r['rulings']:2d} err median "
            f"{r['ruling_err_median_deg']:5.2f} max {r['ruling_err_max_deg']:5.2f} deg | fit RMS {r['fit_rms_mm']:.3f} mm "
            f"shape {r['shape_rms_mm']:.3f} mm alpha err {r['alpha_err_deg']:.2f} deg (estimate {r['alpha_bound_deg']:.2f}) "
            f"| {r['seconds']['reconstruct']:.1f} + {r['seconds']['fit']:.1f} s")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", choices=["normal", "degraded", "all"], default="all")
    parser.add_argument("--quick", action="store_true", help="one design (or degraded row) only, no rulings")
    parser.add_argument("--true-camera", action="store_true", help="fit with the true rig, not the calibrated one")
    parser.add_argument("--only", default=None, help="a degraded row's label, or DESIGN:STATE")
    args = parser.parse_args(argv)
    rig = None if args.true_camera else calibration()
    print(f"camera: {'the true rig' if args.true_camera else 'calibrated from the checkerboard views (documented path)'}")
    rows = []
    jobs = []
    if args.rows in ("normal", "all"):
        for name in DESIGNS[:1] if args.quick else DESIGNS:
            for label, mesh, alpha in states(spec_of(name)):
                jobs.append((name, label, mesh, alpha, {}, None))
    if args.rows in ("degraded", "all"):
        for label, (name, settings, paper) in list(DEGRADED.items())[:1] if args.quick else DEGRADED.items():
            spec = spec_of(name, paper)
            _, mesh, alpha = next(states(spec))
            jobs.append((name, label, mesh, alpha, settings, paper))
    for name, label, mesh, alpha, settings, paper in jobs:
        if args.only and args.only not in (label, f"{name}:{label}"):
            continue
        r = measure(name, label, mesh, alpha, rulings=not args.quick, rig=rig, settings=settings, paper=paper)
        rows.append(r)
        print(row_line(r), flush=True)
        q = r["quality"]
        print(f"    quality: named {100 * q['named_fraction']:.1f} % of dot-like blobs, spacing {q['spacing_ratio']:.3f}, "
              f"dot residual {q['dot_residual_mm']:.2f} mm, reprojection {q['reprojection_px']:.2f} px, "
              f"fit dot RMS {q['dot_rms_mm']:.2f} cloud RMS {q['cloud_rms_mm']:.2f} mm, alpha se {q['alpha_se_deg']:.2f} "
              f"spread {q['alpha_spread_deg']:.2f} estimate {q['alpha_bound_deg']:.2f} deg, {q['fit_outliers']} dot(s) left out by the fit, "
              f"named {100 * q['seen_named_fraction']:.1f} % of {q['seen_dots']} dots the fit shows; "
              f"outlier dots' worst true error {r['worst_outlier_dot_err_mm']:.1f} mm, used dots' {r['worst_used_dot_err_mm']:.1f} mm")
        for p in r["problems"]:
            print(f"    warning: {p}")
        if not r["problems"]:
            print("    no warning")
        if r["ruling_validation"]:
            pairs = ", ".join(f"{e:.2f}<={b:.2f}" if np.isfinite(e) else f"(flat)<={b:.2f}"
                              for e, b in r["ruling_validation"])
            print(f"    rulings, true error <= reported bound (deg): {pairs}")
    if not rows:
        return 0
    v = np.array([p for r in rows for p in r["ruling_validation"]]).reshape(-1, 2)
    v = v[np.isfinite(v[:, 0])]
    held = int(np.sum(v[:, 0] <= v[:, 1]))
    print(f"ruling error bounds: {held} of {len(v)} rulings' true errors within their reported bound"
          + (f"; worst true error {v[:, 0].max():.2f} deg, worst ratio true/bound {np.max(v[:, 0] / v[:, 1]):.2f}"
             if len(v) else ""))
    from curvedfold.rgbd.quality import Thresholds

    limit = Thresholds().max_alpha_bound_deg
    print(f"alpha's error estimate, every capture (true error <= estimate; warned: the estimate passes {limit} deg):")
    for r in rows:
        alpha_warned = any("alpha may be off" in p for p in r["problems"])
        print(f"    {r['design']:18s} {r['state']:15s} true {r['alpha_err_deg']:.2f} estimate {r['alpha_bound_deg']:.2f} "
              f"(se {r['alpha_se_deg']:.2f} spread {r['alpha_spread_deg']:.2f}) "
              f"{'within' if r['alpha_err_deg'] <= r['alpha_bound_deg'] else 'EXCEEDED'}; "
              f"{'warned' if alpha_warned else 'not warned'}; {len(r['problems'])} warning(s) in all")
    within = sum(r["alpha_err_deg"] <= r["alpha_bound_deg"] for r in rows)
    big = [r for r in rows if r["alpha_err_deg"] > limit]
    missed = [r for r in big if not any("alpha may be off" in p for p in r["problems"])]
    print(f"alpha error estimates: {within} of {len(rows)} true errors within their estimate; {len(big)} capture(s) "
          f"with a true error over {limit} deg, {len(missed)} of them not warned")
    normal = [r for r in rows if r["state"] in ("design", "half-flat", "folded-45")]
    if normal:
        print(f"normal rows: worst named {min(r['named_visible_pct'] for r in normal):.1f} %, wrong "
              f"{sum(r['wrong'] for r in normal)}, fit RMS {min(r['fit_rms_mm'] for r in normal):.3f}-"
              f"{max(r['fit_rms_mm'] for r in normal):.3f} mm, shape RMS {min(r['shape_rms_mm'] for r in normal):.3f}-"
              f"{max(r['shape_rms_mm'] for r in normal):.3f} mm, alpha error up to "
              f"{max(r['alpha_err_deg'] for r in normal):.2f} deg, warned {sum(bool(r['problems']) for r in normal)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
