"""curvedfold check SPEC...: the developability gate for CI."""

from __future__ import annotations

import json

import click

from ._common import (library_errors, load_spec_file, method_option, motion_collisions, progress,
                      say, specs_argument)


@click.command("check")
@specs_argument
@click.option("--json", "as_json", is_flag=True, help="Print the reports as one JSON list.")
@method_option
def command(specs, as_json, method):
    """Print each SPEC's developability table; exit 0 when every tolerance
    holds and no faces pass through each other, 1 when one does not, 2 when a
    spec is invalid or unreadable. A spec with a [motion] table is checked on
    every frame of its motion too."""
    status = 0
    reports = []
    with progress(specs, "checking") as bar:
        for path in bar:
            try:
                spec = load_spec_file(path, method)
                with library_errors():
                    report = spec.model().report(collisions=True)
                    motion = spec.fold_motion() if spec.motion is not None else None
                    if motion is not None:
                        motion_collisions(motion, "motion frames")
            except click.ClickException as err:
                say(f"error: {err.format_message()}")
                status = max(status, err.exit_code)
                continue
            reports.append(report)
            if not as_json:
                click.echo(report.to_text())
            if not report.ok:
                say(f"{path}: FAIL: " + "; ".join(report.failures))
                status = max(status, 1)
            if motion is not None:
                from .motion import summary_line

                line = summary_line(motion)
                if not as_json:
                    click.echo(line)
                if not motion.summary()["ok"]:
                    bad = [i for i, r in enumerate(motion.frame_rows()) if not r["ok"] or r["collisions"]]
                    say(f"{path}: FAIL: motion frames {bad[:10]}{' ...' if len(bad) > 10 else ''}"
                        " break a tolerance or collide")
                    status = max(status, 1)
    if as_json:
        click.echo(json.dumps([r.to_dict() for r in reports], indent=2, allow_nan=False))
    raise SystemExit(status)
