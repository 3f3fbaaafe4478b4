"""curvedfold plot SPEC -o FILE.svg: graphs of k, k2d, tau, alpha, beta_L, beta_R along the crease."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import (check_targets, fail_input, frames_option, library_errors, load_spec_file, model_of,
                      make_folder, overwrite_option, say, spec_argument, to_option)


#: series styles: the original graph dashed dark grey under the rectified one in blue; frames orange
BEFORE = {"colour": "#444444", "dash": "5,3"}
AFTER = {"colour": "#1f5fbf"}
FRAME = {"colour": "#d95f02"}


def added_graphs(spec, index: int, frames: int | None, to: str | None) -> bytes:
    """The graphs of added crease ``index`` (8.1.1: the parameter graphs of an added crease),
    with frames, several frames over each other."""
    from curvedfold.exchange.svg import parameter_graphs
    from curvedfold.multicrease import Sheet
    from curvedfold.series import UNITS as units, added_series as series

    sheet = model_of(spec)
    n = len(sheet.geometries) if isinstance(sheet, Sheet) else 0
    if not 1 <= index <= n:
        fail_input(f"{spec.source}: --crease {index}: the spec has creases 0 to {n}")

    states = [("design", sheet.geometries[index - 1], 2.0)]
    if frames:
        motion = spec.fold_motion(frames=frames, to=to)
        for f, frame in enumerate(motion.sheets):
            if f:
                states.append((f"frame {f}" if f in (1, motion.n_frames - 1) else "",
                               frame.geometries[index - 1], 0.6))
    data = [(label, g.s, series(g), w) for label, g, w in states]
    panels = [(name, units[name], [(label, s, v[name], w) for label, s, v, w in data]) for name in units]
    return parameter_graphs(panels, title=f"{spec.name}: added crease[{index}] along its arc length"
                            " (physical frame: alpha < 0 is a valley)")


def graphs(spec, frames: int | None, to: str | None) -> bytes:
    """The SVG: before and after rectification; with frames, several frames over each other."""
    import numpy as np

    from curvedfold.exchange.svg import parameter_graphs
    from curvedfold.series import UNITS as units, crease_series as series

    model = model_of(spec)
    crease = model.crease

    states = []
    if crease.mode == "rectified":
        states.append(("before rectification", crease.base, 1.4, BEFORE))
        states.append(("after rectification", crease, 2.0, AFTER))
    else:
        states.append(("design", crease, 2.0, AFTER))
    sections = []
    if crease.mode == "rectified":
        sections = [(a, b, "i") for a, b in crease.rectification.sections()]
        sections += [(a, b, "ii") for a, b, _ in crease.rectification.section_ii()]
    if frames:
        motion = spec.fold_motion(frames=frames, to=to)
        fc = motion.frames.crease
        for f in range(motion.n_frames):
            if f:
                states.append((f"frame {f}" if f in (1, motion.n_frames - 1) else "", fc[f], 0.6, FRAME))
    data = [(label, np.asarray(c.s), series(c), w, style) for label, c, w, style in states]
    panels = [(name, units[name], [(label, s, v[name], w, style) for label, s, v, w, style in data])
              for name in units]
    title = f"{spec.name}: crease parameters along the arc length"
    if sections:
        title += " (dark grey: section (i), light grey: section (ii))"
    return parameter_graphs(panels, title=title, sections=sections)


@click.command("plot")
@spec_argument
@click.option("-o", "--out", "out_file", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The SVG file to write.")
@frames_option
@to_option
@click.option("--crease", "crease", type=click.IntRange(min=0), default=0, show_default=True,
              help="Which crease: 0 the primary, 1, 2, ... an added crease.")
@overwrite_option
def command(spec, out_file, frames, to, crease, overwrite):
    """Draw k, k2d, tau, alpha, beta_L and beta_R along the crease of SPEC (thesis
    figure 6-5 (c)): before and after rectification with sections (i) and (ii)
    shaded, and with --frames the graphs of several motion frames over each other
    (the design thick). --crease N draws added crease N of a sheet instead."""
    from curvedfold.exchange import write_atomic

    parsed = load_spec_file(spec)
    check_targets([out_file], overwrite)
    if frames is None and parsed.motion is not None:
        frames = parsed.motion["frames"]
    with library_errors():
        data = graphs(parsed, frames, to) if crease == 0 else added_graphs(parsed, crease, frames, to)
    make_folder(out_file.parent)
    with library_errors():
        write_atomic(out_file, data)
    say(f"wrote {out_file}")
