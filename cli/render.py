"""curvedfold render SPEC -o FILE.png: a picture of the folded state (or a motion's frames)."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import (BadInput, check_targets, frames_option, library_errors,
                      method_option, overwrite_option, say, spec_argument, to_option)


def parse_size(ctx, param, value):
    if value is None:
        return None
    try:
        w, h = (int(v) for v in value.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"expected WIDTHxHEIGHT in pixels such as 800x600, got {value!r}") from None
    from curvedfold.picture import MAX_SIDE

    if not (16 <= w <= MAX_SIDE and 16 <= h <= MAX_SIDE):
        raise click.BadParameter(f"expected 16 to {MAX_SIDE} pixels a side, got {value!r}")
    return w, h


view_options = [
    click.option("--view", type=click.Choice(["iso", "top", "front", "side"]), default="iso", show_default=True,
                 help="Direction of view: iso (front right, above), top (+z), front (-y), side (+x)."),
    click.option("--azimuth", type=float, default=None, help="Eye azimuth in degrees from +x towards +y [the view's]."),
    click.option("--elevation", type=click.FloatRange(-90, 90), default=None,
                 help="Eye elevation in degrees above the sheet's plane [the view's]."),
]


def with_view_options(f):
    for option in reversed(view_options):
        f = option(f)
    return f


def load_for_picture(path: Path, method, frames, to, motion_flag, *, default_motion: bool = False):
    """(model, None) or (model or None, motion) of a core, sheet or rotational spec, read once.

    The motion is made with ``frames`` or ``motion_flag``, and with ``default_motion``
    also when the spec has a [motion] table. A rotational design is drawn with the
    keyframes its spec has (`curvedfold rotational` writes them to NAME.keyframes.toml)."""
    from dataclasses import replace

    from curvedfold.spec import RotationalSpec, read_spec

    from ._common import model_of, optimisation_progress

    with library_errors():
        spec = read_spec(path)
    want_motion = bool(frames or motion_flag or (default_motion and getattr(spec, "motion", None)))
    with library_errors():
        if isinstance(spec, RotationalSpec):
            from curvedfold.rotational import RotationalMotion

            motion = RotationalMotion(spec.design)
            return motion.model, (motion if want_motion else None)
        if method is not None:
            spec = replace(spec, method=method)
    if not want_motion:
        return model_of(spec), None
    with library_errors(), optimisation_progress(Path(spec.source)) as hook:
        return None, spec.fold_motion(progress=hook, frames=frames, to=to)


@click.command("render")
@spec_argument
@click.option("-o", "--out", "out_file", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The PNG to write.")
@with_view_options
@click.option("--size", callback=parse_size, default=None,
              help="WIDTHxHEIGHT of the folded view in pixels [800x600; 320x240 a motion frame].")
@click.option("--pattern", is_flag=True, help="Draw the crease pattern beside the folded state.")
@frames_option
@to_option
@click.option("--motion", "motion_flag", is_flag=True,
              help="Render the spec's [motion] (or a rotational design's frames) as a filmstrip.")
@click.option("--animate", is_flag=True, help="With a motion: an animated PNG instead of a filmstrip.")
@click.option("--columns", type=click.IntRange(1, 50), default=5, show_default=True,
              help="Frames per row of a filmstrip.")
@method_option
@overwrite_option
def command(spec, out_file, view, azimuth, elevation, size, pattern, frames, to, motion_flag, animate,
            columns, method, overwrite):
    """Render SPEC's folded state to OUT (PNG): shaded, mountain creases red, valley
    blue, rulings drawn on the surface, from --view or --azimuth/--elevation; --pattern
    puts the crease pattern beside it. With --frames N (or --motion) the fold motion's
    frames in a filmstrip, or with --animate as an animated PNG. Headless: no GPU, no
    display. A rotational spec is drawn with its keyframes (render the NAME.keyframes.toml
    that `curvedfold rotational` writes to see its optimised folded state)."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.png import encode, encode_animation
    from curvedfold.picture import filmstrip, frames as frame_pictures, render

    if out_file.suffix.lower() != ".png":
        raise BadInput(f"{out_file}: expected a .png file name")
    if animate and not (frames or motion_flag):
        raise BadInput("--animate needs a motion: give --frames N or --motion")
    check_targets([out_file], overwrite)
    model, motion = load_for_picture(spec, method, frames, to, motion_flag)
    view_kw = {"view": view, "azimuth": azimuth, "elevation": elevation}
    with library_errors():
        if motion is None:
            data = encode(render(model, size=size or (800, 600), pattern=pattern, **view_kw))
        elif animate:
            data = encode_animation(frame_pictures(motion, size=size or (480, 360), pattern=pattern,
                                                   supersample=2, **view_kw))
        else:
            data = encode(filmstrip(motion, size=size or (320, 240), pattern=pattern, columns=columns,
                                    supersample=2, **view_kw))
    out_file.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out_file, data)
    say(f"wrote {out_file}")
