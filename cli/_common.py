"""Options and error handling shared by the commands."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

import click

from curvedfold.errors import CurvedFoldError, OutputError, SpecError

specs_argument = click.argument(
    "specs", nargs=-1, required=True, type=click.Path(dir_okay=False, path_type=Path))
overwrite_option = click.option("--overwrite", is_flag=True, help="Replace existing output files.")
spec_argument = click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
frames_option = click.option(
    "--frames", type=click.IntRange(min=2), default=None,
    help="Frames of the fold motion, design and end included [spec's [motion] or 20].")
to_option = click.option(
    "--to", "to", type=click.Choice(["flat", "folded"]), default=None,
    help="Unfold to flat, or fold further towards --alpha-max-deg [spec or flat].")
method_option = click.option(
    "--method", type=click.Choice(["analytic", "exact"]), default=None,
    help="Mesh construction, overriding the spec's [mesh] method (default analytic).")


def format_list(choices, *, allow_empty: bool = False):
    """A click callback for ``--format a,b,c`` restricted to ``choices``."""
    def parse(ctx, param, value):
        names = [v.strip() for v in value.split(",") if v.strip()]
        if any(n not in choices for n in names) or (not names and not allow_empty):
            raise click.BadParameter(
                f"expected a comma-separated list of {', '.join(choices)}, got {value!r}")
        return names
    return parse


class BadInput(click.ClickException):
    """A user's mistake: one line on stderr, exit 2."""

    exit_code = 2


def fail_input(message: str) -> None:
    raise BadInput(message)


@contextmanager
def library_errors(source=None):
    """Turn library errors into one-line messages: SpecError and OutputError (bad input, an
    output that cannot be written where asked) exit 2, others (a design that cannot be
    built) exit 1. ``source``, the spec file, starts a message that does not name it."""
    def named(err):
        text = str(err)
        return text if source is None or text.startswith(str(source)) else f"{source}: {text}"

    try:
        yield
    except SpecError as err:
        raise BadInput(str(err)) from None
    except OutputError as err:
        raise BadInput(str(err)) from None
    except CurvedFoldError as err:
        raise click.ClickException(named(err)) from None


def require_opencv() -> None:
    """A one-line error (exit 1) when OpenCV, the rgbd extra, is not installed."""
    try:
        import cv2  # noqa: F401
    except ImportError:
        raise click.ClickException("this needs OpenCV: pip install 'curvedfold[rgbd]' "
                                   "(opencv-contrib-python-headless)") from None


def say(message: str) -> None:
    """A message for people, on stderr."""
    click.echo(message, err=True)


def progress(items, label: str):
    """A progress bar on a terminal (stderr); the plain iterable when piped."""
    items = list(items)
    if sys.stderr.isatty() and len(items) > 1:
        return click.progressbar(items, label=label, file=sys.stderr)
    return _Plain(items)


class _Plain:
    def __init__(self, items):
        self.items = items

    def __enter__(self):
        return iter(self.items)

    def __exit__(self, *exc):
        return False


def load(path: Path, method: str | None = None):
    """Read a spec file and build its model (see :func:`model_of`); errors name the file and field."""
    return model_of(load_spec_file(path, method))


def model_of(spec):
    """The spec's model, built; an added crease's optimisation shows its evaluations on a
    terminal; errors as one line (exit 2 naming the field, 1 for a design that fails)."""
    with library_errors(spec.source), optimisation_progress(Path(spec.source)) as hook:
        return spec.model(progress=hook)


def load_spec_file(path: Path, method: str | None = None):
    """Read and check a spec file (a :class:`curvedfold.spec.Spec`); ``method`` overrides [mesh].

    An added crease that optimises when the spec is loaded shows its evaluations on a
    terminal."""
    from dataclasses import replace

    from curvedfold.spec import read_spec

    from curvedfold.spec import RotationalSpec

    with library_errors():
        spec = read_spec(path)
    if isinstance(spec, RotationalSpec):
        raise BadInput(f"{path}: rotational: a rotational design; build it with `curvedfold rotational`")
    return spec if method is None else replace(spec, method=method)


@contextmanager
def optimisation_progress(path: Path):
    """A progress hook for an added crease's optimisation, showing it on stderr when that
    is a terminal (None otherwise); the line is cleared at the end."""
    if not sys.stderr.isatty():
        yield None
        return

    def hook(crease, done, limit):
        click.echo(f"\r{path.name}: optimising crease[{crease}]: {done} evaluations (at most"
                   f" {limit})", nl=False, err=True)

    try:
        yield hook
    finally:
        click.echo("\r\033[K", nl=False, err=True)


def outputs(out_dir: Path, name: str, suffixes, *, source=None) -> list[Path]:
    """``out_dir/NAME+suffix`` for each suffix, checked to lie in ``out_dir`` (exit 2 naming the
    spec's ``name`` otherwise)."""
    from curvedfold.exchange import output_path

    try:
        return [output_path(out_dir, name, s) for s in suffixes]
    except SpecError as err:
        raise BadInput(f"{source}: {err.path}: {err.detail}" if source else str(err)) from None


def make_folder(folder: Path) -> Path:
    """Create an output folder when something is about to be written into it (exit 2 when it
    cannot be: a parent is a file, no permission)."""
    from curvedfold.exchange import make_folder as make

    with library_errors():
        return make(folder)


def check_targets(targets, overwrite: bool) -> None:
    """Refuse (exit 2) when an output exists and --overwrite is not given."""
    existing = [t for t in targets if t.exists()]
    if existing and not overwrite:
        raise BadInput(f"{existing[0]} exists; use --overwrite to replace it")


def motion_collisions(motion, label: str = "collisions") -> None:
    """Check every frame of a motion for self-collision, with a progress bar on a terminal."""
    with progress(range(motion.n_frames), label) as frames:
        for f in frames:
            motion.collisions_of(f)


def min_edge_option(f):
    """``--min-edge MM``: the shortest edge of the SVG and FOLD crease patterns (mesh hygiene)."""
    return click.option("--min-edge", "min_edge", type=click.FloatRange(min=0.0), default=0.5,
                        show_default=True,
                        help="Shortest edge of the SVG/FOLD crease patterns, mm: shorter edges are"
                             " merged (docs/origami-simulator.md).")(f)
