"""curvedfold study SPEC --samples 20,40,...: the layout of thesis Tables 6-3 and 6-4."""

from __future__ import annotations

import json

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
    """Reports of ``model`` rebuilt at each number of samples, with a progress bar."""
    from curvedfold.study import at_samples

    reports = []
    with progress(samples, "resolutions") as bar:
        for n in bar:
            with library_errors():
                reports.append(at_samples(model, n).report())
    return reports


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
        from curvedfold.study import study_table

        click.echo(study_table(samples, reports))
