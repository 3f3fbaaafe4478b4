"""curvedfold plot SPEC -o FILE.svg: graphs of k, k2d, tau, alpha, beta_L, beta_R along the crease."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import (check_targets, frames_option, library_errors, load_spec_file, overwrite_option,
                      say, spec_argument, to_option)


def graphs(spec, frames: int | None, to: str | None) -> bytes:
    """The SVG: before and after rectification; with frames, several frames over each other."""
    import numpy as np

    from curvedfold.exchange.svg import parameter_graphs
    from curvedfold.rulings import ruling_angles

    model = spec.model()
    crease = model.crease

    def series(c):
        p = c.params
        bl, br = ruling_angles(p["k"], p["tau"], p["alpha"], p["dalpha"])
        return {"k": p["k"], "k2d": p["k2d"], "tau": p["tau"], "alpha": np.degrees(p["alpha"]),
                "beta_L": np.degrees(bl), "beta_R": np.degrees(br)}

    states = []
    if crease.mode == "rectified":
        states.append(("before rectification", crease.base, 1.0))
        states.append(("after rectification", crease, 2.0))
    else:
        states.append(("design", crease, 2.0))
    sections = []
    if crease.mode == "rectified":
        sections = [(a, b, "i") for a, b in crease.rectification.sections()]
        sections += [(a, b, "ii") for a, b, _ in crease.rectification.section_ii()]
    if frames:
        motion = spec.fold_motion(frames=frames, to=to)
        fc = motion.frames.crease
        for f in range(motion.n_frames):
            if f:
                states.append((f"frame {f}" if f in (1, motion.n_frames - 1) else "", fc[f], 0.6))
    units = {"k": "1/mm", "k2d": "1/mm", "tau": "1/mm", "alpha": "deg", "beta_L": "deg", "beta_R": "deg"}
    data = [(label, np.asarray(c.s), series(c), w) for label, c, w in states]
    panels = [(name, units[name], [(label, s, v[name], w) for label, s, v, w in data]) for name in units]
    title = f"{spec.name}: crease parameters along the arc length"
    if sections:
        title += " (yellow: section (i), blue: section (ii))"
    return parameter_graphs(panels, title=title, sections=sections)


@click.command("plot")
@spec_argument
@click.option("-o", "--out", "out_file", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The SVG file to write.")
@frames_option
@to_option
@overwrite_option
def command(spec, out_file, frames, to, overwrite):
    """Draw k, k2d, tau, alpha, beta_L and beta_R along the crease of SPEC (thesis
    figure 6-5 (c)): before and after rectification with sections (i) and (ii)
    shaded, and with --frames the graphs of several motion frames over each other
    (the design thick)."""
    from curvedfold.exchange import write_atomic

    parsed = load_spec_file(spec)
    check_targets([out_file], overwrite)
    if frames is None and parsed.motion is not None:
        frames = parsed.motion["frames"]
    with library_errors():
        data = graphs(parsed, frames, to)
    out_file.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out_file, data)
    say(f"wrote {out_file}")
