"""Time of `rgbd reconstruct` on the nine synthetic captures of the bundled designs (issue 17).

    python benchmarks/rgbd_speed.py [--only DESIGN:STATE] [--profile N]

The captures are benchmarks/rgbd_accuracy.py's normal rows (one-crease, s-crease and
one-crease-rulings at the design, half way to flat and folded to 45 deg; the true rig,
2 mm depth noise), rendered first and not timed. Each is reconstructed with rulings
(`reconstruct`, what the command runs after reading the files), and the time is printed
per stage: CPU seconds (``time.process_time``, all threads; what to compare on a loaded
machine) and wall seconds (meaningful only on a quiet machine, e.g. under
``flock /tmp/cf-cpu.lock``). ``--profile N``: the N functions of most own time (cProfile)
over all the captures.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rgbd_accuracy  # noqa: E402

from curvedfold.rgbd import synth  # noqa: E402
from curvedfold.rgbd.camera import Rig  # noqa: E402
from curvedfold.rgbd.pattern import DotPattern  # noqa: E402
from curvedfold.rgbd.reconstruct import reconstruct  # noqa: E402


def captures(only=None):
    for name in rgbd_accuracy.DESIGNS:
        spec = rgbd_accuracy.spec_of(name)
        model = spec.model()
        for label, mesh, _ in rgbd_accuracy.states(spec):
            if only and only != f"{name}:{label}":
                continue
            pattern = DotPattern.over(model.paper, seed=0)
            cap = synth.capture(model, pattern, Rig.default(), mesh=mesh, settings=synth.Settings(seed=0))
            yield name, label, model, pattern, cap


class Clock:
    """CPU and wall seconds per stage, told by reconstruct's ``progress``."""

    def __init__(self):
        self.stages = {}
        self.current = None

    def __call__(self, stage):
        self.stop()
        self.current = ("rulings" if stage.startswith("rulings") else stage, time.process_time(), time.perf_counter())

    def stop(self):
        if self.current is not None:
            name, c, w = self.current
            cpu, wall = self.stages.get(name, (0.0, 0.0))
            self.stages[name] = (cpu + time.process_time() - c, wall + time.perf_counter() - w)
            self.current = None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default=None, help="DESIGN:STATE")
    parser.add_argument("--profile", type=int, default=0, metavar="N")
    args = parser.parse_args(argv)
    profiler = None
    if args.profile:
        import cProfile

        profiler = cProfile.Profile()
    totals = []
    for name, label, model, pattern, cap in captures(args.only):
        clock = Clock()
        c0, w0 = time.process_time(), time.perf_counter()
        if profiler:
            profiler.enable()
        rec = reconstruct(cap.rgb, cap.depth, Rig.default(), model, pattern, progress=clock)
        if profiler:
            profiler.disable()
        clock.stop()
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        totals.append((cpu, wall))
        parts = ", ".join(f"{k} {c:.2f}" for k, (c, _) in clock.stages.items())
        print(f"{name:18s} {label:9s} reconstruct CPU {cpu:5.2f} s (wall {wall:5.2f} s; {parts}); "
              f"{rec.quality['rulings']} rulings", flush=True)
    if totals:
        t = np.array(totals)
        print(f"{len(t)} captures: CPU per reconstruct median {np.median(t[:, 0]):.2f} s, max {t[:, 0].max():.2f} s; "
              f"wall median {np.median(t[:, 1]):.2f} s, max {t[:, 1].max():.2f} s")
    if profiler:
        import pstats

        pstats.Stats(profiler).sort_stats("tottime").print_stats(args.profile)
    return 0


if __name__ == "__main__":
    sys.exit(main())
