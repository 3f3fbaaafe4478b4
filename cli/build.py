"""curvedfold build SPEC... -o DIR: write DIR/NAME.{obj,glb,svg,fold,report.json}."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import (check_targets, format_list, library_errors, load_spec_file, model_of, make_folder,
                      method_option, min_edge_option, outputs, overwrite_option, progress, say, specs_argument)

#: --format name -> file suffix
OUTPUTS = {"obj": ".obj", "glb": ".glb", "svg": ".svg", "fold": ".fold", "json": ".report.json"}


def build_one(path: Path, out_dir: Path, formats: list[str], overwrite: bool, method=None,
              style: str = "import", min_edge=None) -> tuple[object, list[Path]]:
    """Build one spec and write its outputs; every output is made before any is written."""
    from curvedfold.exchange import format_for, to_bytes, write_atomic
    from curvedfold.exchange.svg import print_pattern

    from .motion import OUTPUTS as MOTION_OUTPUTS, write_motion

    spec = load_spec_file(path, method)
    model = model_of(spec)
    targets = outputs(out_dir, model.name, [OUTPUTS[f] for f in formats], source=path)
    motion_formats = [f for f in formats if f in MOTION_OUTPUTS]
    check_targets(targets + outputs(out_dir, model.name, [MOTION_OUTPUTS[f] for f in motion_formats
                                                          if spec.motion is not None], source=path),
                  overwrite)
    with library_errors(path):
        report = model.report(collisions=True)
        blobs = [print_pattern(model) if style == "print" and format_for(t) == "svg" else
                 to_bytes(model, format_for(t), min_edge_mm=min_edge) for t in targets]
        motion = spec.fold_motion() if spec.motion is not None else None
    make_folder(out_dir)
    with library_errors():
        for t, blob in zip(targets, blobs):
            write_atomic(t, blob)
    if motion is not None:
        written, bad = write_motion(motion, out_dir, motion_formats, overwrite,
                                     min_edge=min_edge)
        targets += written
        if bad:
            say(f"{path}: motion: {len(bad)} of {motion.n_frames} frames fail and are left out of the"
                f" motion's GLB, FOLD and SVG ({bad[0][1]}); `curvedfold check` gates on them")
    return report, targets


@click.command("build")
@specs_argument
@click.option("-o", "--out", "out_dir", required=True,
              type=click.Path(file_okay=False, path_type=Path), help="Output folder.")
@click.option("--format", "formats", default=",".join(OUTPUTS), show_default=True,
              callback=format_list(OUTPUTS), help="Outputs to write, comma-separated.")
@overwrite_option
@method_option
@click.option("--style", type=click.Choice(["import", "print"]), default="import", show_default=True,
              help="NAME.svg: import (Origami Simulator's colours, opacity = fold angle / 180) or"
                   " print (for people: wide opaque creases, thin light rulings, legend, scale bar).")
@min_edge_option
@click.option("-q", "--quiet", is_flag=True, help="Do not print the report tables.")
def command(specs, out_dir, formats, overwrite, method, style, min_edge, quiet):
    """Build each SPEC (TOML or JSON) and write its outputs into OUT.

    Prints each model's developability table. A spec with a [motion] table
    also gets NAME.motion.{glb,fold,svg,json} (see `curvedfold motion`). Exits 2
    if a spec is invalid or an output exists without --overwrite, 1 if a model
    cannot be built, else 0 (use `curvedfold check` to gate on the tolerances).
    """
    status = 0
    with progress(specs, "building") as bar:
        for path in bar:
            try:
                report, targets = build_one(path, out_dir, formats, overwrite, method, style, min_edge)
            except click.ClickException as err:
                say(f"error: {err.format_message()}")
                status = max(status, err.exit_code)
                continue
            if not quiet:
                click.echo(report.to_text())
            say("wrote " + ", ".join(str(t) for t in targets))
    raise SystemExit(status)
