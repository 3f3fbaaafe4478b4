"""curvedfold sweep SPEC --set PATH=start:stop:step ... -o DIR: a parameter grid."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import click

from ._common import BadInput, library_errors, make_folder, overwrite_option, say
from ._executors import executor_for, with_executor_options
from .batch import FORMATS, exit_status, print_table, run_with_progress, write_summary

FIGURES = ("angle_sum_max", "angle_sum_avg", "flatness_max", "flatness_avg", "isometry_max",
           "crossings")


@click.command("sweep")
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--set", "sets", multiple=True, required=True, metavar="PATH=start:stop:step",
              help="A numeric spec field and its values (start:stop:step, stop included, or a,b,c);"
                   " repeat for a grid.")
@click.option("-o", "--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path))
@click.option("--format", "formats", default="", help="Outputs per design (obj,glb,svg,fold,json); none by default.")
@click.option("--plot", "figure", type=click.Choice(FIGURES), default="isometry_max", show_default=True,
              help="Report figure to plot against the first swept field (sweep.svg).")
@click.option("--write-specs", is_flag=True, help="Also write each design's spec as JSON into DIR/specs.")
@click.option("--one-at-a-time", is_flag=True,
              help="Build each design separately even where the batch axis could take the sweep.")
@overwrite_option
@with_executor_options
@click.option("-q", "--quiet", is_flag=True, help="Do not print the summary table.")
def command(spec, sets, out_dir, formats, figure, write_specs, one_at_a_time, overwrite, jobs,
            scheduler, dask_local, quiet):
    """One design per combination of the --set values, named by its values, with
    DIR/sweep.json, DIR/sweep.csv and a plot DIR/sweep.svg of a report figure
    against the first swept field. A sweep over crease[0]'s control values with
    no per-design outputs goes through the batch axis in chunks."""
    from curvedfold.batch import batchable, parse_set, sweep_grid, sweep_reports
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.svg import plot
    from curvedfold.spec import read_spec_data, spec_from_dict
    from curvedfold.verdict import judge_report, summary_row

    fmts = [f.strip() for f in formats.split(",") if f.strip()]
    if any(f not in FORMATS for f in fmts):
        raise BadInput(f"--format: expected a comma-separated list of {', '.join(FORMATS)}, got {formats!r}")
    with library_errors():
        data, source = read_spec_data(spec)
        base = spec_from_dict(data, source=source)
        parsed = [parse_set(s) for s in sets]
        grid = sweep_grid(data, parsed, base=base.name, source=source)
    make_folder(out_dir)
    t0 = time.perf_counter()
    if not fmts and batchable(parsed) and not one_at_a_time and base.motion is None:
        with library_errors():
            if sys.stderr.isatty() and len(grid) > 1:
                with click.progressbar(length=len(grid), label="designs", file=sys.stderr) as bar:
                    reports = sweep_reports(data, grid, source=source, progress=bar.update)
            else:
                reports = sweep_reports(data, grid, source=source)
        rows = []
        for (name, _, values), r in zip(grid, reports):
            verdict = r if isinstance(r, Exception) else judge_report(r)
            extra = {} if isinstance(r, Exception) else {"angle_sum_avg": r.angle_sum_avg,
                                                         "flatness_avg": r.flatness_avg}
            rows.append({**summary_row(name, verdict, source=source),
                         "angle_sum_avg": None, "flatness_avg": None, **extra, **values})
    else:
        with executor_for(jobs, scheduler, dask_local) as executor:
            built = run_with_progress([(name, d) for name, d, _ in grid], out_dir, fmts, executor,
                                      overwrite)
        rows = [{**r.as_dict(), **values} for r, (_, _, values) in zip(built, grid)]
    elapsed = time.perf_counter() - t0
    if write_specs:
        from curvedfold.exchange import output_path

        make_folder(out_dir / "specs")
        with library_errors():
            for name, d, _ in grid:
                write_atomic(output_path(out_dir / "specs", name, ".json"),
                             (json.dumps(d, indent=2) + "\n").encode())
    if not quiet:
        print_table(rows)
    write_summary(rows, out_dir, stem="sweep")
    first = parsed[0][0]
    others = [p for p, _ in parsed[1:]]
    groups: dict = {}
    for r in rows:
        key = tuple(r[p] for p in others)
        groups.setdefault(key, []).append(r)
    series = [(", ".join(f"{p}={v:g}" for p, v in zip(others, key)),
               [r[first] for r in g], [float("nan") if r.get(figure) is None else r[figure] for r in g],
               [r.get("ok") is not True for r in g])
              for key, g in list(groups.items())[:10]]
    with library_errors():
        write_atomic(out_dir / "sweep.svg", plot(series, xlabel=first, ylabel=figure,
                                                 title=f"{base.name}: {figure} against {first}"))
    say(f"{len(rows)} designs in {elapsed:.2f} s; summary in {out_dir / 'sweep.json'}, plot in {out_dir / 'sweep.svg'}")
    raise SystemExit(exit_status(rows))
