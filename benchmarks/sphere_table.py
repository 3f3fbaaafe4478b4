"""The issue-19 table from the files `curvedfold rotational` wrote: python benchmarks/sphere_table.py OUT_DIR...

Independent of the library's own metric: reads NAME.fold (frame 0 = the folded state, every
vertex of the whole model) and NAME.gap.json (per-frame gaps, boundary folds) with json only, and
fits a least-squares sphere (centre free) through every vertex.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def lsq_sphere(p):
    a = np.c_[2 * p, np.ones(len(p))]
    sol = np.linalg.lstsq(a, (p * p).sum(1), rcond=None)[0]
    c = sol[:3]
    r = np.sqrt(sol[3] + c @ c)
    for _ in range(30):   # Gauss-Newton on the geometric distances
        d = p - c
        n = np.linalg.norm(d, axis=1)
        jac = np.c_[-d / n[:, None], -np.ones(len(p))]
        step = np.linalg.lstsq(jac, -(n - r), rcond=None)[0]
        c, r = c + step[:3], r + step[3]
    res = np.linalg.norm(p - c, axis=1) - r
    return c, r, float(np.sqrt(np.mean(res ** 2)))


def row(folder: Path, name: str) -> dict:
    fold = json.loads((folder / f"{name}.fold").read_text())
    p = np.array(fold["file_frames"][0]["vertices_coords"], dtype=float)
    gap = json.loads((folder / f"{name}.gap.json").read_text())
    c, r, rms = lsq_sphere(p)
    rows = gap["frame_reports"]
    width = 2 * np.hypot(p[:, 0], p[:, 1]).max()
    out = {"design": name, "fit_R": r, "rms_over_R": rms / r, "height": float(np.ptp(p[:, 2])), "width": width,
           "boundary_fold_max": rows[0]["boundary_fold_max_deg"],
           "worst_mean_gap": max(x["gap_mean"] for x in rows),
           "gaps": [round(x["gap_mean"], 3) for x in rows]}
    sphere = gap.get("sphere")
    if sphere:
        out.update({k: sphere[k] for k in ("target_radius_mm", "rms_rel", "max_rel")})
    return out


def main(folders):
    print(f"{'design':<16} {'fit R [mm]':>10} {'RMS/R':>6} {'height/width':>13} {'bdry fold':>9} {'worst gap':>9}"
          f" {'target R':>8} {'vis RMS/R':>9} {'vis max/R':>9}")
    for folder in map(Path, folders):
        for fold in sorted(folder.glob("*.gap.json")):
            name = fold.name[: -len(".gap.json")]
            r = row(folder, name)
            tgt = (f" {r['target_radius_mm']:>8.1f} {r['rms_rel']:>9.4f} {r['max_rel']:>9.4f}"
                   if "target_radius_mm" in r else "")
            print(f"{name:<16} {r['fit_R']:>10.1f} {r['rms_over_R']:>6.3f} {r['height']:>6.0f} / {r['width']:<4.0f}"
                  f" {r['boundary_fold_max']:>8.1f}° {r['worst_mean_gap']:>7.3f} mm{tgt}")
            print(f"{'':<16} mean gap per frame [mm]: {r['gaps']}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["out"])
