"""curvedfold study SPEC --samples 20,40,...: the layout of thesis Tables 6-3 and 6-4."""

from __future__ import annotations

import json
import math

import click

from ._common import library_errors, load, method_option, progress


def _samples(ctx, param, value):
    try:
        out = [int(v) for v in value.split(",") if v.strip()]
    except ValueError:
        raise click.BadParameter(f"expected comma-separated whole numbers, got {value!r}") from None
    if not out or min(out) < 3:
        raise click.BadParameter(f"expected numbers of samples >= 3, got {value!r}")
    return out


def study(model, samples: list[int]):
    """Reports of ``model`` rebuilt at each number of samples."""
    reports = []
    with progress(samples, "resolutions") as bar:
        for n in bar:
            primary = model.model if hasattr(model, "added") else model  # a Sheet: its primary
            m = primary.replace(creases=tuple(c.replace(samples=n) for c in primary.creases))
            if primary is not model:
                m = model.replace(model=m)
            with library_errors():
                reports.append(m.report())
    return reports


def orders(samples, values):
    """Observed convergence orders ``log(e0 / e1) / log(h0 / h1)`` between resolutions."""
    out = []
    for (n0, v0), (n1, v1) in zip(zip(samples, values), zip(samples[1:], values[1:])):
        ok = v0 > 0 and v1 > 0 and n1 != n0
        out.append(math.log(v0 / v1) / math.log((n1 - 1) / (n0 - 1)) if ok else float("nan"))
    return out


def _order_row(samples, values) -> str:
    cells = [""] + [f"{o:.2f}" for o in orders(samples, values)]
    return "order".ljust(16) + "".join(f"{c:>12}" for c in cells)


def table(samples, reports) -> str:
    """The study as text: average and maximum per resolution, with observed orders."""
    rows = [
        ("Angle-sum error (6.19) [rad]", "angle_sum_avg", "angle_sum_max"),
        ("Flatness of quads (6.20) [mm]", "flatness_avg", "flatness_max"),
    ]
    head = "resolution".ljust(16) + "".join(f"{n:>12d}" for n in samples)
    lines = []
    for title, avg, mx in rows:
        lines += [title, head]
        for label, key in (("average", avg), ("maximum", mx)):
            vals = [getattr(r, key) for r in reports]
            lines.append(label.ljust(16) + "".join(f"{v:>12.2e}" for v in vals))
        lines += [_order_row(samples, [getattr(r, mx) for r in reports]), ""]
    iso = [r.isometry_max for r in reports]
    lines += ["Isometry to the 2D pattern (edges and diagonals) [mm]", head,
              "maximum".ljust(16) + "".join(f"{v:>12.2e}" for v in iso),
              _order_row(samples, iso),
              "", "Ruling crossings", head,
              "count".ljust(16) + "".join(f"{r.crossings:>12d}" for r in reports)]
    return "\n".join(lines)


@click.command("study")
@click.argument("spec", type=click.Path(dir_okay=False, path_type=__import__("pathlib").Path))
@click.option("--samples", default="20,40,60,80,100", show_default=True, callback=_samples,
              help="Numbers of crease vertices, comma-separated.")
@click.option("--json", "as_json", is_flag=True, help="Print the reports as JSON instead.")
@method_option
def command(spec, samples, as_json, method):
    """Rebuild SPEC at several resolutions and print the developability figures
    per resolution (average and maximum, as thesis Tables 6-3 and 6-4) with the
    isometry error and its observed convergence order."""
    model = load(spec, method)
    reports = study(model, samples)
    if as_json:
        click.echo(json.dumps([{"samples": n, **r.to_dict()} for n, r in zip(samples, reports)],
                              indent=2, allow_nan=False))
    else:
        click.echo(f"{model.name}: resolution study")
        click.echo(table(samples, reports))
