"""Benchmarks: median times of the library against the per-vertex loop baseline.

    python benchmarks/run.py            # the full table
    python benchmarks/run.py --quick    # a smoke run with few repeats
    python benchmarks/run.py --core     # only the table against the C++ core

Prints a table of median wall times measured in this run, and the ratios.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import baseline_loop  # noqa: E402

import curvedfold as cf  # noqa: E402

DESIGN = dict(k2d=[0.00625, 0.00714, 0.00667, 0.00625], alpha_deg=[30.0, 32.0, 34.0, 36.0],
              tau=[0.0, 0.001, 0.0, -0.001], length=260.0, start=(-14.0, 17.0), heading_deg=50.0)
PAPER = cf.Paper.rectangle(200.0, 200.0)
#: The thesis author's C++ core (SingleCrease2 of the CurvedFold GUI, g++ -O2: 2D and 3D crease,
#: rulings, polygons; no isometry or crossing checks), microseconds per model, measured on a
#: quiet run of this project's 2-core machine (issue 17). Not run here: the ratios below
#: compare this run's times with these figures.
CPP_CORE_US = {20: 25.0, 100: 166.0, 1000: 1900.0}


def median_ms(fn, repeats: int) -> float:
    fn()  # warm caches (spline weights)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def best_cpu_ms(fn, repeats: int) -> float:
    """Smallest CPU time (``time.process_time``) of ``repeats`` calls, ms: on a loaded
    machine the least disturbed run, not the time other processes took."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return 1e3 * best


def core_rows(rep: int) -> list[tuple]:
    """(samples, single build median wall ms, best CPU ms, batch-of-100 per model median wall
    ms, best CPU ms) for the table against the C++ core."""
    out = []
    for n in CPP_CORE_US:
        members = batch_members(100, n)
        reps = max(3, rep // 3) if n < 1000 else max(3, rep // 6)
        out.append((n, median_ms(lambda n=n: full_build(n), rep), best_cpu_ms(lambda n=n: full_build(n), rep),
                    median_ms(lambda m=members: batched_reports(*m), reps) / 100,
                    best_cpu_ms(lambda m=members: batched_reports(*m), reps) / 100))
    return out


def print_core(rows) -> None:
    print("against the C++ core (issue 17's figures; target: single build <= 5x at N=100 and <= 1.5x at"
          " N=1000, batch per model <= 1x); median wall time, and in brackets the best CPU time")
    print(f"{'samples':>7}  {'C++ [us]':>9}  {'single build [us]':>24}  {'ratio':>13}  "
          f"{'batch of 100, per model [us]':>28}  {'ratio':>13}")
    for n, single, single_cpu, per_model, per_model_cpu in rows:
        c = CPP_CORE_US[n]
        print(f"{n:>7}  {c:>9.0f}  {1e3 * single:>13.0f} ({1e3 * single_cpu:>7.0f})"
              f"  {1e3 * single / c:>5.2f}x ({1e3 * single_cpu / c:>4.2f}x)"
              f"  {1e3 * per_model:>17.0f} ({1e3 * per_model_cpu:>7.0f})"
              f"  {1e3 * per_model / c:>5.2f}x ({1e3 * per_model_cpu / c:>4.2f}x)")


def crease(samples, k2d=None, alpha_deg=None):
    d = DESIGN
    return cf.Crease.from_2d(
        k2d=d["k2d"] if k2d is None else k2d,
        alpha=np.radians(d["alpha_deg"] if alpha_deg is None else alpha_deg),
        tau=d["tau"], length=d["length"], samples=samples, start=d["start"],
        heading=np.radians(d["heading_deg"]))


def full_build(samples, method="analytic"):
    model = cf.FoldModel(PAPER, (crease(samples),), method=method)
    model.mesh()
    return model.report()


def baseline(samples):
    d = DESIGN
    return baseline_loop.build(d["k2d"], np.radians(d["alpha_deg"]), d["tau"], length=d["length"],
                               samples=samples, start=d["start"], heading=np.radians(d["heading_deg"]),
                               width=200.0, height=200.0)


def batch_members(n_members: int, samples: int):
    rng = np.random.default_rng(0)
    alpha = np.asarray(DESIGN["alpha_deg"]) + rng.uniform(-1.0, 1.0, (n_members, 4))
    return alpha, samples


def batched_reports(alpha, samples):
    model = cf.FoldModel(PAPER, (crease(samples, alpha_deg=alpha),))
    return model.reports()


def looped_reports(alpha, samples):
    return [cf.FoldModel(PAPER, (crease(samples, alpha_deg=a),)).report() for a in alpha]


def whole_motion(frames, samples, method="analytic"):
    motion = cf.FoldModel(PAPER, (crease(samples),), method=method).motion(frames=frames, to="flat")
    _ = motion.meshes
    return motion.reports()


def motion_by_static_builds(frames, samples):
    out = []
    for t in np.linspace(0.0, 1.0, frames):
        d = DESIGN
        c = cf.Crease.from_2d(k2d=d["k2d"], alpha=(1 - t) * np.radians(d["alpha_deg"]),
                              tau=(1 - t) * np.asarray(d["tau"]), length=d["length"], samples=samples,
                              start=d["start"], heading=np.radians(d["heading_deg"]))
        m = cf.FoldModel(PAPER, (c,))
        m.mesh()
        out.append(m.report())
    return out


def batch_throughput(n_designs: int, jobs: int, formats, folder: Path) -> float:
    """Designs per second of curvedfold.batch.run over bundled-style specs."""
    from concurrent.futures import ProcessPoolExecutor

    from curvedfold import batch

    text = (Path(cf.__file__).parent / "examples" / "one-crease.toml").read_text()
    specs = []
    for i in range(n_designs):
        p = folder / f"d{i:04d}.toml"
        p.write_text(text.replace('name = "one-crease"', f'name = "d{i:04d}"')
                     .replace("alpha_deg = [30.0, 32.0, 34.0, 36.0]",
                              f"alpha_deg = [30.0, {31 + (i % 7) * 0.3:.2f}, 34.0, 36.0]"))
        specs.append(p)
    out = folder / f"out-{jobs}-{len(formats)}"
    t = time.perf_counter()
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            batch.run(specs, out, formats=formats, executor=pool, overwrite=True, chunk=10)
    else:
        batch.run(specs, out, formats=formats, overwrite=True)
    return n_designs / (time.perf_counter() - t)


def sweep_rates(n_alpha: int, n_tau: int) -> tuple[float, float]:
    """Seconds for a sweep through the batch axis, and one model at a time."""
    import tomllib

    from curvedfold import batch
    from curvedfold.spec import spec_from_dict

    data = tomllib.loads((Path(cf.__file__).parent / "examples" / "one-crease.toml").read_text())
    sets = [("crease[0].alpha_deg[1]", list(np.linspace(28, 36, n_alpha))),
            ("crease[0].tau[2]", list(np.linspace(-0.001, 0.001, n_tau)))]
    grid = batch.sweep_grid(data, sets, base="s")
    t = time.perf_counter()
    batch.sweep_reports(data, grid)
    chunked = time.perf_counter() - t
    t = time.perf_counter()
    for _, d, _ in grid:
        spec_from_dict(d).model().report()
    return chunked, time.perf_counter() - t


def three_creases_spec():
    from importlib import resources

    return cf.read_spec(resources.files("curvedfold") / "examples" / "three-creases.toml")


def three_creases_build(spec):
    from curvedfold.multicrease import Sheet

    sheet = Sheet(spec.model().model, spec.added, spec.trims)
    sheet.mesh()
    return sheet.report()


def optimisation_case():
    from importlib import resources

    spec = cf.read_spec(resources.files("curvedfold") / "examples" / "added-optimize.toml")
    return spec, spec.model().optimisations[0].evaluations


def optimisation_run(spec):
    from curvedfold.multicrease import _primary_surfaces, optimize

    added = spec.added[0]
    settings = dict(added.optimize)
    inner = _primary_surfaces(spec.model().model)[(0, added.side)]
    return optimize(added, inner, spec.paper, index=1, cost=settings.pop("cost"), **settings)


def rgbd_case():
    """A synthetic capture of the bundled one-crease design (None without OpenCV)."""
    try:
        import cv2  # noqa: F401
    except ImportError:
        return None, None, None, None
    from importlib import resources

    from curvedfold.rgbd import DotPattern, Rig, capture

    model = cf.load_spec(resources.files("curvedfold") / "examples" / "one-crease.toml")
    pattern = DotPattern.over(model.paper, seed=1)
    rig = Rig.default()
    return capture(model, pattern, rig), rig, model, pattern


def rotational_case(quick: bool = False):
    """The bundled sphere-n6 with keyframes found once (for the motion row), and the
    design without them with its folded state (for the one-keyframe row); with ``quick``
    (a smoke run) 6 frames at 50 samples."""
    from dataclasses import replace
    from importlib import resources

    from curvedfold.rotational import folded_state, optimise_keyframes

    design = cf.read_spec(resources.files("curvedfold") / "examples" / "sphere-n6.toml").design
    if quick:
        design = replace(design, frames=6, samples=50)
    keyed, _ = optimise_keyframes(design)
    folded, _ = folded_state(design)
    return keyed, design.with_keyframe(0, folded)


def rotational_motion(design):
    from curvedfold.rotational import RotationalMotion

    motion = RotationalMotion(design)
    return motion.meshes, motion.reports()


def rotational_keyframe(design):
    """Optimise the worst interpolated frame of a design with keyframe 0 only, as
    optimise_keyframes does for each keyframe it adds."""
    from curvedfold.rotational import optimise_keyframes

    return optimise_keyframes(design, max_keyframes=2)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few repeats, for a smoke test")
    ap.add_argument("--core", action="store_true", help="only the table against the C++ core")
    args = ap.parse_args(argv)
    rep = 3 if args.quick else 31
    if args.core:
        print(f"curvedfold {cf.__version__}, Python {platform.python_version()}, numpy {np.__version__},"
              f" {platform.machine()}")
        print_core(core_rows(rep))
        return 0
    rows = []
    for n in (20, 100, 1000):
        lib = median_ms(lambda n=n: full_build(n), rep)
        base = median_ms(lambda n=n: baseline(n), max(3, rep // 10))
        rows.append((f"full build (crease+rulings+mesh+report), N={n}", lib, base))
    alpha, samples = batch_members(100, 100)
    lib = median_ms(lambda: batched_reports(alpha, samples), max(3, rep // 3))
    loop = median_ms(lambda: looped_reports(alpha, samples), max(3, rep // 10))
    rows.append(("100 designs, N=100: reports() via the batch axis (vs one model at a time)", lib, loop))
    lib = median_ms(lambda: whole_motion(100, 100), max(3, rep // 3))
    loop = median_ms(lambda: motion_by_static_builds(100, 100), max(3, rep // 10))
    rows.append(("motion, 100 frames x N=100: meshes + reports (vs a static build per frame)", lib, loop))
    for n in (100, 1000):
        rows.append((f"exact construction, N={n} (vs the analytic build)",
                     median_ms(lambda n=n: full_build(n, "exact"), rep),
                     median_ms(lambda n=n: full_build(n), rep)))
    rows.append(("exact construction, motion of 100 frames x N=100 (vs analytic)",
                 median_ms(lambda: whole_motion(100, 100, "exact"), max(3, rep // 3)),
                 median_ms(lambda: whole_motion(100, 100), max(3, rep // 3))))
    from curvedfold.collision import self_intersections

    mesh = cf.FoldModel(PAPER, (crease(100),)).mesh()
    rows.append(("self-collision check of one N=100 frame", median_ms(lambda: self_intersections(mesh), rep),
                 float("nan")))
    three = three_creases_spec()
    rows.append(("three creases (bundled example), N=100: sheet mesh + report",
                 median_ms(lambda: three_creases_build(three), max(3, rep // 3)), float("nan")))
    opt_spec, evaluations = optimisation_case()
    rows.append((f"optimisation of bundled added-optimize ({evaluations} evaluations, local search)",
                 median_ms(lambda: optimisation_run(opt_spec), max(1, rep // 10)), float("nan")))
    keyed, folded = rotational_case(args.quick)
    rows.append((f"rotational sphere-n6: whole {keyed.frames + 1}-frame motion at {keyed.samples} samples"
                 " (meshes + reports)", median_ms(lambda: rotational_motion(keyed), max(3, rep // 10)),
                 float("nan")))
    rows.append(("rotational sphere-n6: automatic optimisation of one keyframe",
                 median_ms(lambda: rotational_keyframe(folded), max(1, rep // 10)), float("nan")))
    cap, rig, model, pattern = rgbd_case()
    if cap is not None:
        from curvedfold.rgbd import detect, fit_model, reconstruct

        rows.append(("rgbd: dot detection + naming, one 1280 x 720 image (target <= 200 ms)",
                     median_ms(lambda: detect.identify(detect.detect_blobs(cap.rgb), pattern), rep), float("nan")))
        rec = reconstruct(cap.rgb, cap.depth, rig, model, pattern)
        rows.append(("rgbd: whole reconstruction of one capture (dots, cloud, 3D dots, rulings)",
                     median_ms(lambda: reconstruct(cap.rgb, cap.depth, rig, model, pattern), max(1, rep // 10)),
                     float("nan")))
        d, sc = rec.dots, rec.surface_cloud
        rows.append(("rgbd: fit of one-crease's alpha, tau and pose to that capture",
                     median_ms(lambda: fit_model(model, d["uv"], d["xyz"], sc.uv, sc.points), max(1, rep // 10)),
                     float("nan")))

    cpp_rows = core_rows(rep)

    import subprocess
    import tempfile

    # from another folder: in the repository's root, `python -m` would find the source tree first
    away = tempfile.gettempdir()
    subprocess.run([sys.executable, "-m", "curvedfold.cli", "--help"], capture_output=True, cwd=away)
    times = []
    for _ in range(3 if args.quick else 7):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "curvedfold.cli", "--help"], capture_output=True, check=True,
                       cwd=away)
        times.append(time.perf_counter() - t)
    n_batch = 40 if args.quick else 200
    with tempfile.TemporaryDirectory() as tmp:
        rates = {(j, f): batch_throughput(n_batch, j, fm, Path(tmp))
                 for j in (1, 2) for f, fm in (("report", []), ("all", ["obj", "glb", "svg", "fold", "json"]))}
    chunked, single = sweep_rates(10 if args.quick else 40, 10 if args.quick else 25)

    # agreement check: the baseline computes the same figures
    r, b = full_build(100), baseline(100)
    print(f"curvedfold {cf.__version__}, Python {platform.python_version()}, numpy {np.__version__},"
          f" {platform.machine()}")
    print(f"figures at N=100, library vs baseline: isometry {r.isometry_max:.3e} / {b['isometry_max']:.3e} mm,"
          f" angle-sum max {r.angle_sum_max:.3e} / {b['angle_sum_max']:.3e} rad")
    width = max(len(r[0]) for r in rows)
    print(f"{'case'.ljust(width)}  {'library [ms]':>13}  {'baseline [ms]':>13}  {'speed-up':>9}")
    print("(for the exact rows the baseline column is the analytic build: a ratio below 1 is its cost)")
    print()
    print(f"curvedfold --help (python -m curvedfold.cli --help, whole process): median "
          f"{1e3 * statistics.median(times):.0f} ms")
    for f in ("report", "all"):
        print(f"batch of {n_batch} one-crease designs, {'report only' if f == 'report' else 'all exports'}:"
              f" -j 1 {rates[1, f]:.0f} designs/s, -j 2 {rates[2, f]:.0f} designs/s"
              f" ({rates[2, f] / rates[1, f]:.2f}x)")
    n_sweep = (10 * 10) if args.quick else (40 * 25)
    print(f"sweep of {n_sweep} designs over crease[0] control values: batch axis {chunked:.2f} s,"
          f" one model at a time {single:.2f} s ({single / chunked:.1f}x)")
    print()
    print_core(cpp_rows)
    print()
    for name, lib, base in rows:
        if np.isnan(base):
            print(f"{name.ljust(width)}  {lib:>13.3f}  {'-':>13}  {'-':>9}")
        else:
            print(f"{name.ljust(width)}  {lib:>13.3f}  {base:>13.3f}  {base / lib:>8.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
