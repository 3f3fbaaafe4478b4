"""curvedfold example NAME -o DIR: write a bundled example spec."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import click

from ._common import fail_input, overwrite_option, say


def bundled() -> dict[str, bytes]:
    """Bundled example specs by name."""
    folder = resources.files("curvedfold") / "examples"
    return {p.name[: -len(".toml")]: p.read_bytes() for p in folder.iterdir()
            if p.name.endswith(".toml")}


@click.command("example")
@click.argument("name", required=False)
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              default=Path("."), show_default=True, help="Folder to write NAME.toml into.")
@click.option("--list", "list_", is_flag=True, help="List the bundled examples.")
@overwrite_option
def command(name, out_dir, list_, overwrite):
    """Write the bundled example spec NAME to OUT/NAME.toml (--list: the names)."""
    examples = bundled()
    if list_ or name is None:
        for n in sorted(examples):
            click.echo(n)
        return
    if name not in examples:
        fail_input(f"unknown example {name!r}; expected one of {', '.join(sorted(examples))}")
    target = out_dir / f"{name}.toml"
    if target.exists() and not overwrite:
        fail_input(f"{target} exists; use --overwrite to replace it")
    from curvedfold.exchange import write_atomic

    from ._common import library_errors, make_folder

    make_folder(out_dir)
    with library_errors():
        write_atomic(target, examples[name])
    say(f"wrote {target}")
