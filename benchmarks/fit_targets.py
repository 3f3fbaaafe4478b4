"""Targets for the curvedfold fit runs of docs/fit.md: python benchmarks/fit_targets.py DIR

Writes DIR/known.csv, DIR/known.truth.json and DIR/cylinder.ply: points on a known design (one-crease, alpha*1.1 + 3 deg, tau + 3e-4),
posed and with 0.5 mm noise (CSV); a cylinder section, radius 150 mm (PLY)."""
import json
import sys
from pathlib import Path

import numpy as np

from curvedfold.spec import read_spec
from curvedfold.fitting import Controls
from curvedfold.target import sample_target
from curvedfold.geometry import rotation_from_vector
out = Path(sys.argv[1] if len(sys.argv) > 1 else '.')
out.mkdir(parents=True, exist_ok=True)
model = read_spec(Path(__file__).resolve().parents[1] / 'curvedfold' / 'examples' / 'one-crease.toml').model()
c = Controls(model); m = 4
truth = c.start.copy(); truth[:m] = 1.1 * truth[:m] + np.radians(3.0); truth[m:] += 3e-4
mesh = c.build(truth).mesh()
R = rotation_from_vector(np.array([0.1, -0.2, 0.3])); t = np.array([20.0, -10.0, 5.0])
pts = sample_target(mesh.vertices_3d, mesh.triangles, 3000, seed=2) @ R.T + t
pts += np.random.default_rng(2).normal(scale=0.5, size=pts.shape)
open(out / 'known.csv', 'w').write('x,y,z\n' + '\n'.join(','.join(repr(v) for v in p) for p in pts.tolist()) + '\n')
json.dump({'alpha_deg': np.degrees(truth[:m]).tolist(), 'tau': truth[m:].tolist(), 'rotvec': [0.1, -0.2, 0.3], 't': t.tolist()}, open(out / 'known.truth.json', 'w'))
rng = np.random.default_rng(0)
s = rng.uniform(-100, 100, 3000); y = rng.uniform(0, 200, 3000); phi = s / 150.0
cyl = np.c_[100 + 150 * np.sin(phi), y, 150 * (np.cos(phi) - 1.0)]
open(out / 'cylinder.ply', 'w').write(f"ply\nformat ascii 1.0\nelement vertex {len(cyl)}\nproperty double x\nproperty double y\nproperty double z\nend_header\n" + ''.join(f"{a!r} {b!r} {c_!r}\n" for a, b, c_ in cyl.tolist()))
