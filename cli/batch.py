"""curvedfold batch SPEC... -o DIR: many designs, in parallel, with a summary table."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ._common import format_list, library_errors, make_folder, overwrite_option, say, specs_argument
from ._executors import executor_for, with_executor_options

FORMATS = ("obj", "glb", "svg", "fold", "json")


def run_with_progress(items, out_dir, formats, executor, overwrite, label="designs", **kw):
    """curvedfold.batch.run with a progress bar on a terminal."""
    from curvedfold.batch import run

    items = list(items)
    if sys.stderr.isatty() and len(items) > 1:
        with click.progressbar(length=len(items), label=label, file=sys.stderr) as bar:
            return run(items, out_dir, formats=formats, executor=executor, overwrite=overwrite,
                       progress=bar.update, **kw)
    return run(items, out_dir, formats=formats, executor=executor, overwrite=overwrite, **kw)


def write_summary(rows, out_dir: Path, stem: str = "summary") -> list[Path]:
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.report import summary_bytes

    paths = []
    for fmt in ("json", "csv"):
        path = out_dir / f"{stem}.{fmt}"
        with library_errors():
            write_atomic(path, summary_bytes(rows, fmt))
        paths.append(path)
    return paths


def print_table(rows) -> None:
    head = ("design", "status", "angle max", "flatness max", "isometry", "crossings", "s")
    lines = [head]
    for r in rows:
        def f(v, fmt):
            return "-" if v is None else format(v, fmt)
        lines.append((r["design"], r["status"], f(r["angle_sum_max"], ".2e"), f(r["flatness_max"], ".2e"),
                      f(r["isometry_max"], ".2e"), f(r["crossings"], "d"), f"{r['seconds']:.3f}"))
    widths = [max(len(l[i]) for l in lines) for i in range(len(head))]
    for l in lines:
        click.echo("  ".join(c.ljust(w) for c, w in zip(l, widths)).rstrip())


def exit_status(rows) -> int:
    """The exit code of a batch or sweep (:func:`curvedfold.verdict.exit_status`)."""
    from curvedfold.verdict import exit_status as status

    return status(rows)


@click.command("batch")
@specs_argument
@click.option("-o", "--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder (also gets summary.json and summary.csv).")
@click.option("--format", "formats", default=",".join(FORMATS), show_default=True,
              callback=format_list(FORMATS, allow_empty=True),
              help="Outputs per design, comma-separated; empty for reports only.")
@click.option("--report-only", is_flag=True, help="Write no model files, only the summary.")
@overwrite_option
@with_executor_options
@click.option("-q", "--quiet", is_flag=True, help="Do not print the summary table.")
def command(specs, out_dir, formats, report_only, overwrite, jobs, scheduler, dask_local, quiet):
    """Build every SPEC; a failing or invalid one does not stop the others.

    Writes each design's outputs atomically (a re-run skips designs whose
    outputs are newer than their spec, unless --overwrite) and DIR/summary.json
    and DIR/summary.csv. Exit 0 when every design passes its tolerances, 1 when
    one fails or cannot be built, 2 when a spec is invalid.
    """
    formats = [] if report_only else formats
    make_folder(out_dir)
    with executor_for(jobs, scheduler, dask_local) as executor, library_errors():
        rows = [r.as_dict() for r in run_with_progress(specs, out_dir, formats, executor, overwrite)]
    for r in rows:
        if r["error"]:
            say(f"{r['status']}: {r['error']}")
    if not quiet:
        print_table(rows)
    write_summary(rows, out_dir)
    n_bad = sum(r["status"] in ("error", "invalid") or r["ok"] is False for r in rows)
    say(f"{len(rows)} designs, {n_bad} not ok; summary in {out_dir / 'summary.json'}")
    raise SystemExit(exit_status(rows))
