"""curvedfold motion SPEC -o DIR: the fold or unfold motion with moving rulings."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ._common import (check_targets, format_list, frames_option, library_errors, load_spec_file, model_of,
                      make_folder, method_option, min_edge_option, motion_collisions, outputs, overwrite_option, say,
                      spec_argument, to_option)

#: --format name -> file suffix
OUTPUTS = {"glb": ".motion.glb", "fold": ".motion.fold", "svg": ".motion.svg",
           "json": ".motion.json", "csv": ".motion.csv"}


#: formats that carry the frames' meshes: a failing frame is left out of them
MESH_FORMATS = ("glb", "fold", "svg")


def frames_subset(motion, keep):
    """The motion with only the frames ``keep`` (indices, in order)."""
    from dataclasses import replace

    import numpy as np

    keep = np.asarray(keep, dtype=int)
    changes = {"frames": motion.frames[keep], "t": motion.t[keep]}
    if getattr(motion, "primary", None) is not None:
        changes["primary"] = frames_subset(motion.primary, keep)
    return replace(motion, **changes)


def _left_out_note(blob: bytes, key: str, bad) -> bytes:
    """A JSON output (FOLD, the motion report) with the frames left out and why under ``key``."""
    import json

    data = json.loads(blob)
    data[key] = [{"frame": f, "reason": why} for f, why in bad]
    return (json.dumps(data, indent=1, allow_nan=False) + "\n").encode()


def write_motion(motion, out_dir: Path, formats, overwrite: bool, min_edge=None):
    """Judge every frame (tolerances, crossings, collisions: curvedfold.verdict.frame_failures),
    make every output in memory, then write them all. A failing frame is never written as a
    mesh: the GLB, FOLD and SVG outputs hold the passing frames only (the FOLD file and the
    JSON report list the frames left out and why; the JSON and CSV reports keep every
    frame's figures). Returns the paths written and the failing ``(frame, reason)``."""
    from curvedfold.exchange import format_for, to_bytes, write_atomic
    from curvedfold.verdict import frame_failures

    targets = outputs(out_dir, motion.name, [OUTPUTS[f] for f in formats])
    check_targets(targets, overwrite)
    with library_errors():
        motion_collisions(motion)
        bad = frame_failures(motion)
        failing = {f for f, _ in bad}
        keep = [f for f in range(motion.n_frames) if f not in failing]
        shown = motion if not bad else frames_subset(motion, keep) if keep else None
        blobs = {}
        for f, t in zip(formats, targets):
            if f in MESH_FORMATS and shown is None:
                continue  # every frame fails: no mesh file at all
            blob = to_bytes(shown if f in MESH_FORMATS else motion, format_for(t), min_edge_mm=min_edge)
            if bad and f in ("fold", "json"):
                blob = _left_out_note(blob, "curvedfold:frames_left_out", bad)
            blobs[t] = blob
    make_folder(out_dir)
    with library_errors():
        for t, blob in blobs.items():
            write_atomic(t, blob)
    return list(blobs), bad


def summary_line(motion) -> str:
    s = motion.summary()
    crossing = s["first_crossing_frame"]
    collision = s["first_collision_frame"]
    worst = max(r.isometry_max for r in motion.reports())
    trans = motion.ruling_transition.max(axis=0)
    return (f"{motion.name}: {motion.n_frames} frames to {motion.to}; worst isometry {worst:.3e} mm;"
            f" ruling transition up to {trans[0]:.2f} / {trans[1]:.2f} deg (left / right);"
            f" first crossing frame {crossing if crossing is not None else 'none'};"
            f" first collision frame {collision if collision is not None else 'none'}"
            f"; {'ok' if s['ok'] else 'FAIL'}")


@click.command("motion")
@spec_argument
@click.option("-o", "--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder.")
@frames_option
@to_option
@click.option("--alpha-max-deg", type=click.FloatRange(0, 90, min_open=True, max_open=True),
              default=None, help="Largest folding angle of --to folded, below 90 [spec or 89].")
@click.option("--format", "formats", default=",".join(OUTPUTS), show_default=True,
              callback=format_list(OUTPUTS), help="Outputs to write, comma-separated.")
@overwrite_option
@method_option
@min_edge_option
def command(spec, out_dir, frames, to, alpha_max_deg, formats, overwrite, method, min_edge):
    """Compute the motion of SPEC from its design to flat (or further folded) and
    write DIR/NAME.motion.{glb,fold,svg,json,csv}: an animated glTF, every frame in
    FOLD, a filmstrip of the crease pattern with the rulings of each frame, and the
    per-frame report. Exit 0 when every frame passes; 1 when a frame breaks a tolerance,
    has crossing rulings or collides (named; such frames are left out of the GLB, FOLD and
    SVG outputs, and the FOLD and JSON outputs list them) or the model cannot be built; 2
    on bad input."""
    parsed = load_spec_file(spec, method)
    model_of(parsed)  # built first: an added crease's optimisation shows its progress
    with library_errors(spec):
        motion = parsed.fold_motion(frames=frames, to=to,
                                    alpha_max=None if alpha_max_deg is None else math.radians(alpha_max_deg))
    targets, bad = write_motion(motion, out_dir, formats, overwrite, min_edge=min_edge)
    click.echo(summary_line(motion))
    say("wrote " + ", ".join(str(t) for t in targets))
    if bad:
        frames = [f for f, _ in bad]
        say(f"{spec}: FAIL: {bad[0][1]}; {len(bad)} of {motion.n_frames} frames fail"
            f" ({', '.join(map(str, frames[:10]))}{' ...' if len(frames) > 10 else ''}) and are left out"
            " of the GLB, FOLD and SVG outputs")
        raise SystemExit(1)
