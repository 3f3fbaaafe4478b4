"""The bundled rotational designs (thesis Table 9-1) after automatic optimisation.

    python benchmarks/rotational_examples.py [NAME ...]

For each of sphere-n6, sphere-n6-k1, sphere-n5, sphere-n8 and sphere-n6-skew (or the
names given) it runs what ``curvedfold rotational`` runs (the folded state, then
keyframes until every frame's mean gap is under 0.6 of the 2.5 mm bound and no rulings
cross) and prints one row: the keyframes, the folded state's alpha range, the worst
frame's mean and largest gap (9.2.2), the worst per-segment angle-sum and flatness
errors over the 21 frames (Table 9-2 measures), the largest boundary-crease fold angle,
ruling crossings, face pairs of the whole model that pass through each other deeper
than 0.1 mm in the folded frames (shallower contacts occur along the boundary creases,
where neighbouring segments meet within the gap; the flat frame is left out because the
collision test cannot separate coplanar faces, and its segments tile the disc; counted by
the design's symmetry, RotationalDesign.collisions), and the CPU time the optimisation took
(time.process_time: the machine is shared, so wall time says little).
"""

from __future__ import annotations

import sys
import time
from importlib import resources

import numpy as np

import curvedfold as cf
from curvedfold.rotational import RotationalMotion, optimise_keyframes

NAMES = ("sphere-n6", "sphere-n6-k1", "sphere-n5", "sphere-n8", "sphere-n6-skew")
#: Table 9-2's largest values over the five models
TABLE_9_2 = {"angle_sum_max_rad": 4.92e-4, "flatness_max_mm": 0.119}


def main(argv=None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or NAMES
    print(f"curvedfold {cf.__version__}; bounds: mean gap < 2.5 mm every frame, angle sum <="
          f" {TABLE_9_2['angle_sum_max_rad']:.3g} rad, flatness <= {TABLE_9_2['flatness_max_mm']:.3g} mm")
    print(f"{'design':<16}{'N':>3}{'keyframes':>10}{'alpha0 [deg]':>15}{'gap mean max':>14}{'gap max':>9}"
          f"{'angle-sum max':>15}{'flatness max':>14}{'boundary fold':>15}{'crossings':>11}{'collisions':>12}"
          f"{'CPU [s]':>10}  ok")
    ok_all = True
    for name in names:
        design = cf.read_spec(resources.files("curvedfold") / "examples" / f"{name}.toml").design
        t = time.process_time()
        design, _ = optimise_keyframes(design)
        took = time.process_time() - t
        motion = RotationalMotion(design)
        rows = motion.frame_rows()
        collide = sum(design.collisions(f.state, mesh=m, segment_mesh=f.segment.mesh())
                      for f, m in zip(motion.frames, motion.meshes) if np.any(f.state.alpha))
        folds = max(float(np.abs(m.edge_fold_angle[m.edge_kind == "boundary"]).max(initial=0.0))
                    for m in motion.meshes)
        a0 = np.degrees(dict(design.keyframes)[0].alpha)
        gap = max(r["gap_mean"] for r in rows)
        top = max(r["gap_max"] for r in rows)
        asum = max(r["angle_sum_max"] for r in rows)
        flat = max(r["flatness_max"] for r in rows)
        cross = sum(r["crossings"] for r in rows)
        ok = (gap < 2.5 and asum <= TABLE_9_2["angle_sum_max_rad"] and flat <= TABLE_9_2["flatness_max_mm"]
              and cross == 0 and collide == 0 and all(r["ok"] for r in rows))
        ok_all &= ok
        print(f"{name:<16}{design.n:>3}{len(design.keyframes) + 1:>10}{f'{a0.min():.1f}-{a0.max():.1f}':>15}"
              f"{gap:>14.3f}{top:>9.3f}{asum:>15.2e}{flat:>14.2e}{folds:>14.1f}°{cross:>11}{collide:>12}"
              f"{took:>10.1f}  {'ok' if ok else 'FAIL'}",
              flush=True)
    return 0 if ok_all else 1


if __name__ == "__main__":
    raise SystemExit(main())
