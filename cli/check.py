"""curvedfold check SPEC...: the developability gate for CI."""

from __future__ import annotations

import json
import time
from pathlib import Path

import click

from curvedfold.verdict import judge_model

from ._common import library_errors, load_spec_file, method_option, model_of, progress, say, specs_argument


@click.command("check")
@specs_argument
@click.option("--json", "as_json", is_flag=True, help="Print the reports as one JSON list.")
@click.option("--junit", "junit", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write a JUnit XML report (one test case per design) to this file.")
@method_option
def command(specs, as_json, junit, method):
    """Print each SPEC's developability table; exit 0 when every tolerance
    holds and no faces pass through each other, 1 when one does not, 2 when a
    spec is invalid or unreadable. A spec with a [motion] table is checked on
    every frame of its motion too."""
    status = 0
    reports = []
    cases = []
    with progress(specs, "checking") as bar:
        for path in bar:
            t0 = time.perf_counter()
            case = {"name": path.name.split(".")[0], "file": str(path)}
            cases.append(case)
            try:
                spec = load_spec_file(path, method)
                with library_errors(path):
                    model = model_of(spec)
                    motion = spec.fold_motion() if spec.motion is not None else None
                    with progress(range(motion.n_frames if motion else 0), "motion frames") as frames:
                        ticks = iter(frames)
                        verdict = judge_model(model, motion=motion, progress=lambda f: next(ticks, None))
                    report = verdict.report
            except click.ClickException as err:
                say(f"error: {err.format_message()}")
                status = max(status, err.exit_code)
                case.update(error=err.format_message(), seconds=time.perf_counter() - t0)
                continue
            case["name"] = report.name
            reports.append(report)
            if not as_json:
                click.echo(report.to_text())
            failures = list(verdict.failures)
            if motion is not None and not as_json:
                from .motion import summary_line

                click.echo(summary_line(motion))
            if not verdict.ok:
                say(f"{path}: FAIL: " + "; ".join(failures))
                status = max(status, 1)
            case["seconds"] = time.perf_counter() - t0
            if failures:
                case["failure"] = "\n".join(failures) + "\n\n" + report.to_text()
    if as_json:
        click.echo(json.dumps([r.to_dict() for r in reports], indent=2, allow_nan=False))
    if junit is not None:
        from curvedfold.exchange import make_folder, write_atomic
        from curvedfold.exchange.report import junit_bytes

        with library_errors():
            make_folder(junit.parent)
            write_atomic(junit, junit_bytes(cases))
    raise SystemExit(status)
