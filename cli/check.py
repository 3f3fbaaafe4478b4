"""curvedfold check SPEC...: the developability gate for CI."""

from __future__ import annotations

import json

import click

from ._common import library_errors, load, progress, say, specs_argument


@click.command("check")
@specs_argument
@click.option("--json", "as_json", is_flag=True, help="Print the reports as one JSON list.")
def command(specs, as_json):
    """Print each SPEC's developability table; exit 0 when every tolerance
    holds, 1 when one does not, 2 when a spec is invalid or unreadable."""
    status = 0
    reports = []
    with progress(specs, "checking") as bar:
        for path in bar:
            try:
                model = load(path)
                with library_errors():
                    report = model.report()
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
    if as_json:
        click.echo(json.dumps([r.to_dict() for r in reports], indent=2, allow_nan=False))
    raise SystemExit(status)
