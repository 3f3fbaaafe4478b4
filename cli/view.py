"""curvedfold view SPEC -o FILE.html: one self-contained HTML viewer of a model or a motion."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import (BadInput, check_targets, frames_option, library_errors, method_option,
                      overwrite_option, say, spec_argument, to_option)


@click.command("view")
@spec_argument
@click.option("-o", "--out", "out_file", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The HTML file to write.")
@frames_option
@to_option
@click.option("--motion", "motion_flag", is_flag=True,
              help="Show the spec's [motion] (or a rotational design's frames) with a frame slider.")
@method_option
@overwrite_option
def command(spec, out_file, frames, to, motion_flag, method, overwrite):
    """Write OUT, one HTML file that needs no network when opened: SPEC's folded model in
    3D (drag to orbit, wheel to zoom, right-drag to pan), its crease pattern beside it,
    the developability report, and with --frames N (or --motion, or a spec with a
    [motion] table) a slider over the frames of the fold motion, the rulings moving in
    both views. three.js (MIT) is inside the file."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.html import to_bytes

    from .render import load_for_picture

    if out_file.suffix.lower() not in (".html", ".htm"):
        raise BadInput(f"{out_file}: expected a .html file name")
    check_targets([out_file], overwrite)
    model, motion = load_for_picture(spec, method, frames, to, motion_flag or None, default_motion=True)
    with library_errors():
        data = to_bytes(motion if motion is not None else model)
    out_file.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out_file, data)
    say(f"wrote {out_file} ({len(data) / 1e6:.1f} MB)")
