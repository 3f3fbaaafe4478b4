"""curvedfold fit SPEC --target FILE -o OUT.toml: fit a design to a target shape."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from ._common import BadInput, check_targets, library_errors, overwrite_option, say, spec_argument


def fitted_spec(spec_path: Path, result) -> str:
    """The spec file with crease[0]'s free control values replaced by the fit's."""
    from curvedfold.exchange._common import dumps_toml
    from curvedfold.spec import read_spec_data

    data, _ = read_spec_data(spec_path)
    crease = data["crease"][0]
    names = {"alpha": "alpha_deg", "beta_left": "beta_left_deg", "beta_right": "beta_right_deg",
             "alpha_mid": "alpha_deg"}
    controls = result.fitted.creases[0]
    base = controls.base if controls.mode == "rectified" else controls
    for field in {n.split("[")[0] for n in result.names}:
        v = np.asarray(base.alpha_mid if field == "alpha_mid" else base.controls[field], dtype=float)
        key = names.get(field, field)
        v = np.degrees(v) if key.endswith("_deg") else v
        crease[key] = v.tolist() if v.ndim else float(v)
    return _header(result) + dumps_toml(data)


def _header(result) -> str:
    from curvedfold.fitting import rotation_vector

    rv = np.degrees(rotation_vector(result.R))
    return (f"# fitted by curvedfold fit: {result.points} target points, RMS {result.rms_mm:.3f} mm,"
            f" max {result.max_mm:.3f} mm (from RMS {result.start_rms_mm:.3f} mm)\n"
            f"# pose model -> target: rotation vector {np.round(rv, 4).tolist()} deg,"
            f" translation {np.round(result.t, 4).tolist()} mm\n")


@click.command("fit")
@spec_argument
@click.option("--target", "target", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Points (PLY, CSV, OBJ vertices) or a mesh (OBJ, PLY, GLB in metres), mm.")
@click.option("-o", "--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The fitted spec to write (TOML).")
@click.option("--report", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the distances, control changes, pose and developability (JSON).")
@click.option("--max-points", type=click.IntRange(3, 20_000), default=2000, show_default=True,
              help="Target points used (drawn at random; a mesh is sampled by area).")
@click.option("--sigma", type=click.FloatRange(min=0.01, max=100.0), default=1.0, show_default=True,
              help="Expected distance noise, mm (the soft-L1 loss bends at twice it).")
@click.option("--max-evaluations", type=click.IntRange(1, 5000), default=400, show_default=True,
              help="Model evaluations of the least squares at most.")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Seed of the drawn points.")
@overwrite_option
def command(spec, target, out, report, max_points, sigma, max_evaluations, seed, overwrite):
    """Fit SPEC's free control values (those that keep the crease pattern: alpha and tau in
    mode 2d; a rotational design's folded state and segment pose) and its pose to the target
    FILE by robust least squares from the spec; write the fitted spec to OUT and print the
    distance (RMS, max), each control value's change and the developability. Exit 0, 1 when
    the fitted design fails its tolerances (e.g. crossing rulings: the fit does not constrain
    them), 2 on bad input."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.points import read_target
    from curvedfold.spec import RotationalSpec, read_spec
    from curvedfold.target import fit_target

    check_targets([out] + ([report] if report else []), overwrite)
    with library_errors():
        parsed = read_spec(spec)
        points, triangles = read_target(target)
        model = parsed.design if isinstance(parsed, RotationalSpec) else parsed.model()
        result = fit_target(model, points, triangles=triangles, max_points=max_points, sigma=sigma,
                            seed=seed, max_evaluations=max_evaluations)
    if isinstance(parsed, RotationalSpec):
        from .rotational import keyframes_toml

        text = _header(result) + keyframes_toml(result.fitted)
    else:
        text = fitted_spec(spec, result)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, text.encode())
    if report:
        write_atomic(report, (json.dumps(result.to_dict(), indent=2, allow_nan=False) + "\n").encode())
    click.echo(f"fit: {result.points} points, {result.evaluations} evaluations; RMS {result.start_rms_mm:.3f}"
               f" -> {result.rms_mm:.3f} mm, max {result.max_mm:.3f} mm")
    for name, c in result.changes.items():
        angle = name.startswith(("alpha", "beta", "pose.r"))
        f = np.degrees if angle else float
        unit = " deg" if angle else (" mm" if name.startswith("pose.d") else " /mm")
        click.echo(f"  {name:<14} {f(c['start']):>12.6g} -> {f(c['fitted']):>12.6g}  (change {f(c['change']):+.4g}{unit})")
    rep = result.report
    click.echo(f"developability: angle-sum max {rep.angle_sum_max:.3e} rad, flatness max {rep.flatness_max:.3e} mm,"
               f" isometry max {rep.isometry_max:.3e} mm, crossings {rep.crossings}; {'ok' if rep.ok else 'FAIL'}")
    say(f"wrote {out}" + (f", {report}" if report else ""))
    if not np.isfinite(result.rms_mm):
        raise BadInput(f"{target}: no target point could be matched")
    raise SystemExit(0 if rep.ok else 1)
