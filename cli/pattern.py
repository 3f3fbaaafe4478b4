"""curvedfold pattern SPEC -o FILE.svg: the crease pattern with the dot pattern, printable."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ._common import (check_targets, library_errors, load, make_folder, overwrite_option, say,
                      spec_argument)

dots_option = click.option("--dots", default="20x20", show_default=True,
                           help="Rows x columns of the dot pattern.")
dot_seed_option = click.option("--dot-seed", type=int, default=0, show_default=True,
                               help="Seed of the dot pattern's colours.")
pitch_option = click.option("--pitch-mm", type=click.FloatRange(min=0, min_open=True), default=None,
                            help="Dot spacing [fills the sheet's bounding box].")


def parse_dots(value: str) -> tuple[int, int]:
    try:
        rows, cols = (int(v) for v in value.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"expected ROWSxCOLS such as 20x20, got {value!r}") from None
    if rows < 3 or cols < 3:
        raise click.BadParameter(f"expected at least 3x3 dots, got {value!r}")
    return rows, cols


def make_pattern(model, dots: str, seed: int, pitch):
    from curvedfold.rgbd.pattern import DotPattern

    rows, cols = parse_dots(dots)
    with library_errors():
        return DotPattern.over(model.paper, rows=rows, cols=cols, seed=seed, pitch=pitch)


@click.command("pattern")
@spec_argument
@click.option("-o", "--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The SVG to write; a PNG (--png-px-per-mm) and a JSON of the pattern go beside it.")
@dots_option
@dot_seed_option
@pitch_option
@click.option("--png-px-per-mm", type=click.FloatRange(min=0), default=12.0, show_default=True,
              help="Resolution of the PNG; 0 writes none.")
@overwrite_option
def command(spec, out, dots, dot_seed, pitch_mm, png_px_per_mm, overwrite):
    """Write SPEC's crease pattern with a pseudo-random colour dot pattern over it (thesis 5.1.3):
    OUT (SVG at scale), OUT with .png, and OUT with .json (the pattern, for `rgbd reconstruct`).

    Every 3 x 3 window of dot colours occurs once in the pattern (checked)."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.capture import write_image
    from curvedfold.exchange.svg import with_dots
    from curvedfold.rgbd.pattern import texture

    if png_px_per_mm > 0:
        from ._common import require_opencv

        require_opencv()
    model = load(spec)
    pattern = make_pattern(model, dots, dot_seed, pitch_mm)
    targets = [out, out.with_suffix(".json")] + ([out.with_suffix(".png")] if png_px_per_mm > 0 else [])
    check_targets(targets, overwrite)
    with library_errors():
        mesh = model.mesh()
        svg = with_dots(model, pattern)
    make_folder(out.parent)
    with library_errors():
        write_atomic(out, svg)
        write_atomic(targets[1], (json.dumps(pattern.to_dict(), indent=1) + "\n").encode())
        if png_px_per_mm > 0:
            image, _ = texture(pattern, mesh, model.paper, px_per_mm=png_px_per_mm)
            write_image(targets[2], image.round().astype("uint8"))
    say("wrote " + ", ".join(str(t) for t in targets))
