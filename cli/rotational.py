"""curvedfold rotational SPEC -o DIR: a rotationally symmetric design (thesis chapter 9)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ._common import (
    BadInput,
    check_targets,
    library_errors,
    make_folder,
    min_edge_option,
    outputs,
    overwrite_option,
    say,
    spec_argument,
)

#: outputs, by suffix
OUTPUTS = (".svg", ".fold", ".glb", ".motion.glb", ".motion.fold", ".gap.json", ".gap.svg",
           ".keyframes.toml")


def keyframes_toml(design) -> str:
    """The design's spec with its keyframes (``[[rotational.keyframe]]``), to build again."""
    import numpy as np

    from curvedfold.exchange._common import dumps_toml

    table = {"segments": design.n, "radius": design.radius, "inner_radius": design.inner_radius,
             "boundary_k2d": design.boundary_k2d, "samples": design.samples, "frames": design.frames,
             "gap_bound_mm": design.gap_bound, "k2d": design.k2d,
             "keyframe": [{"frame": frame, "alpha_deg": np.degrees(s.alpha), "tau": s.tau, "pose": s.pose}
                          for frame, s in design.keyframes]}
    return dumps_toml({"version": 1, "name": design.name, "rotational": table})


@click.command("rotational")
@spec_argument
@click.option("-o", "--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder.")
@click.option("--bound", "bound", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Mean gap every frame must stay under, mm [spec's gap_bound_mm or 2.5].")
@click.option("--no-optimise", is_flag=True, help="Use the spec's keyframes as they are.")
@click.option("--target-radius", "target_radius", type=click.FloatRange(min=1.0, max=1e5), default=None,
              help="Radius of the target sphere for the sphere metric, mm [the least-squares sphere].")
@click.option("--monotone", is_flag=True,
              help="Accept only keyframes that keep the unfolding in order (height and boundary fold"
                   " falling frame by frame), where an admissible one is found.")
@click.option("--collisions", is_flag=True,
              help="Also count faces of the whole model passing through each other (slow).")
@overwrite_option
@min_edge_option
def command(spec, out_dir, bound, no_optimise, target_radius, monotone, collisions, overwrite, min_edge):
    """Build the rotational design SPEC: unless it has them (or --no-optimise), compute the
    folded state and add keyframes until every frame's mean gap between segments is under
    the bound; write DIR/NAME.svg and .fold (the whole crease pattern and the folded
    state), .glb, .motion.glb and .motion.fold (frames 0 folded .. F flat), .gap.json and
    .gap.svg (per frame: gap and the segment's developability) and .keyframes.toml (the
    spec with the keyframes found). Exit 0 when every frame is under the bound and
    developable (no ruling crossings, no boundary crease folded through 180 degrees, and
    with --collisions no faces passing through each other deeper than 0.1 mm), 1 when one
    is not, 2 on bad input."""
    from dataclasses import replace

    from curvedfold.exchange import format_for, to_bytes, write_atomic
    from curvedfold.exchange.panels import side_by_side
    from curvedfold.exchange.svg import plot
    from curvedfold.rotational.sphere import motion_sphere_rows
    from curvedfold.rotational import GAP_MARGIN, RotationalMotion, optimise_keyframes
    from curvedfold.spec import RotationalSpec, read_spec

    with library_errors():
        parsed = read_spec(spec)
    if not isinstance(parsed, RotationalSpec):
        raise BadInput(f"{spec}: not a rotational design (expected a [rotational] table)")
    design = parsed.design
    if no_optimise and not design.keyframes:
        raise BadInput(f"{spec}: rotational.keyframe: --no-optimise uses the spec's keyframes as they"
                       " are, and the spec has none (give [[rotational.keyframe]] tables or drop"
                       " --no-optimise)")
    if bound is not None:
        design = replace(design, gap_bound=bound)
    name = design.name
    targets = outputs(out_dir, name, OUTPUTS, source=spec)
    check_targets(targets, overwrite)
    with library_errors():
        if not no_optimise:
            def progress(frame, info):
                why = ", its segments passed through each other" if info.get("collided") else ""
                if info.get("rejected"):
                    say(f"{name}: frame {frame}: not made a keyframe (mean gap {info['before']:.3g} mm"
                        f" interpolated, under the bound): the optimised state left {info['non_monotone']}")
                    return
                if "non_monotone" in info:
                    why += f"; not monotone: {info['non_monotone']}"
                say(f"{name}: keyframe {frame}: mean gap {info['before']:.3g} -> {info['after']:.3g} mm"
                    f" ({info['evaluations']} evaluations{why})")

            say(f"{name}: computing the folded state (frame 0), then keyframes until every frame's"
                f" mean gap is under {GAP_MARGIN * design.gap_bound:.3g} mm")
            design, log = optimise_keyframes(design, progress=progress, monotone=monotone)
        motion = RotationalMotion(design)
        summary = motion.summary(collisions=collisions)
        if no_optimise:
            summary["monotone"]["notes"] = ["keyframes given in the spec (--no-optimise)"]
        else:
            summary["monotone"]["notes"] = [
                f"frame {e['frame']}: not a keyframe (the optimised state left {e['non_monotone']})"
                if e.get("rejected") else
                f"frame {e['frame']}: a keyframe although {e['non_monotone']}, because its interpolated"
                f" state had {e.get('why', 'a gap over the bound')}" for e in log if "non_monotone" in e]
        rows = summary["frame_reports"]
        spheres = motion_sphere_rows(motion, target_radius=target_radius)
        for r, sph in zip(rows, spheres):
            r["sphere"] = sph
        summary["sphere"] = spheres[0]
        gap_svg = plot([("mean gap", [r["frame"] for r in rows], [r["gap_mean"] for r in rows]),
                        ("largest gap", [r["frame"] for r in rows], [r["gap_max"] for r in rows])],
                       xlabel="frame (0 folded, F flat)", ylabel="gap between segments [mm]",
                       title=f"{name}: gap per frame (9.2.2)")
        folded = [(r["frame"], s) for r, s in zip(rows, spheres) if s is not None]
        sphere_svg = plot([("RMS / R [%]", [f for f, _ in folded], [100 * s["rms_rel"] for _, s in folded]),
                           ("max / R [%]", [f for f, _ in folded], [100 * s["max_rel"] for _, s in folded])],
                          xlabel="frame (0 folded, F flat)", ylabel="visible surfaces to the sphere [% of R]",
                          title=f"{name}: distance to the " + (f"target sphere (R {target_radius:g} mm)"
                                                               if target_radius else "least-squares sphere"))
        gap_svg = side_by_side([gap_svg, sphere_svg])
        blobs = {
            ".svg": to_bytes(motion.model, format_for("x.svg"), min_edge_mm=min_edge),
            ".fold": to_bytes(motion.model, format_for("x.fold"), min_edge_mm=min_edge),
            ".glb": to_bytes(motion.model, format_for("x.glb")),
            ".motion.glb": to_bytes(motion, format_for("x.glb")),
            ".motion.fold": to_bytes(motion, format_for("x.fold"), min_edge_mm=min_edge),
            ".gap.json": (json.dumps(summary, indent=2, allow_nan=False) + "\n").encode(),
            ".gap.svg": gap_svg,
            ".keyframes.toml": keyframes_toml(design).encode(),
        }
    make_folder(out_dir)
    with library_errors():
        for t, suffix in zip(targets, OUTPUTS):
            write_atomic(t, blobs[suffix])
    click.echo(f"{name}: {design.n} segments, {motion.n_frames} frames, keyframes {summary['keyframes']}")
    click.echo(f"{'frame':>5}  {'gap mean [mm]':>13}  {'gap max [mm]':>12}  {'angle-sum max [rad]':>19}"
               f"  {'flatness max [mm]':>17}  ok")
    for r in rows:
        click.echo(f"{r['frame']:>5}  {r['gap_mean']:>13.3f}  {r['gap_max']:>12.3f}  {r['angle_sum_max']:>19.3e}"
                   f"  {r['flatness_max']:>17.3e}  {'ok' if r['ok'] else 'FAIL'}")
    sph = summary["sphere"]
    if sph is not None:
        click.echo(f"folded state: least-squares sphere R {sph['fit_radius_mm']:.1f} mm; visible surfaces to"
                   f" the target (R {sph['target_radius_mm']:.1f} mm):"
                   f" RMS {100 * sph['rms_rel']:.2f} % and max {100 * sph['max_rel']:.2f} % of R"
                   f" (its straight rulings alone keep the max >= {100 * sph['ruling_bound_rel']:.2f} %)"
                   f" ({sph['flap_faces']} of {sph['faces']} segment faces are flaps)")
    mono = summary["monotone"]
    if mono["ok"]:
        click.echo("motion: height and boundary fold fall monotonically, folded to flat")
    else:
        steps = ", ".join(f"frame {b['frame']} {b['quantity']} {b['from']:.4g} -> {b['to']:.4g}"
                          for b in mono["breaks"])
        click.echo(f"motion: not monotone: {steps}" + "".join(f"; {n}" for n in mono["notes"]))
    worst = max(r["gap_mean"] for r in rows)
    click.echo(f"worst mean gap {worst:.3f} mm (bound {design.gap_bound:g} mm); {'ok' if summary['ok'] else 'FAIL'}")
    say("wrote " + ", ".join(str(t) for t in targets))
    raise SystemExit(0 if summary["ok"] else 1)
