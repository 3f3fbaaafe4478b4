"""curvedfold motion SPEC -o DIR: the fold or unfold motion with moving rulings."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ._common import (check_targets, format_list, frames_option, library_errors, load_spec_file, model_of,
                      make_folder, method_option, motion_collisions, outputs, overwrite_option, say,
                      spec_argument, to_option)

#: --format name -> file suffix
OUTPUTS = {"glb": ".motion.glb", "fold": ".motion.fold", "svg": ".motion.svg",
           "json": ".motion.json", "csv": ".motion.csv"}


def write_motion(motion, out_dir: Path, formats, overwrite: bool) -> list[Path]:
    """Check collisions, make every output in memory, then write them all."""
    from curvedfold.exchange import format_for, to_bytes, write_atomic

    targets = outputs(out_dir, motion.name, [OUTPUTS[f] for f in formats])
    check_targets(targets, overwrite)
    with library_errors():
        motion_collisions(motion)
        blobs = [to_bytes(motion, format_for(t)) for t in targets]
    make_folder(out_dir)
    with library_errors():
        for t, blob in zip(targets, blobs):
            write_atomic(t, blob)
    return targets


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
def command(spec, out_dir, frames, to, alpha_max_deg, formats, overwrite, method):
    """Compute the motion of SPEC from its design to flat (or further folded) and
    write DIR/NAME.motion.{glb,fold,svg,json,csv}: an animated glTF, every frame in
    FOLD, a filmstrip of the crease pattern with the rulings of each frame, and the
    per-frame report. Exit 0 when written (1 if the model cannot be built, 2 on bad input)."""
    parsed = load_spec_file(spec, method)
    model_of(parsed)  # built first: an added crease's optimisation shows its progress
    with library_errors():
        motion = parsed.fold_motion(frames=frames, to=to,
                                    alpha_max=None if alpha_max_deg is None else math.radians(alpha_max_deg))
    targets = write_motion(motion, out_dir, formats, overwrite)
    click.echo(summary_line(motion))
    say("wrote " + ", ".join(str(t) for t in targets))
