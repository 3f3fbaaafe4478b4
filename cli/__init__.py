"""The curvedfold command line: a thin shell over the library.

Exit codes: 0 success, 1 a tolerance failed (``check``) or the library could
not build a valid model, 2 bad input (unreadable file, invalid spec, bad
option). Data goes to files or stdout, messages to stderr. Command modules are
imported only when their command runs, so ``curvedfold --help`` stays fast.
"""

from __future__ import annotations

import importlib

import click

_COMMANDS = {
    "build": ("build", "Build specs: write meshes, crease patterns and reports."),
    "check": ("check", "Check specs against their tolerances (exit 0 ok, 1 fail, 2 bad input)."),
    "example": ("example", "Write a bundled example spec."),
    "fit": ("fit", "Fit a design's control values and pose to a target shape (points or mesh)."),
    "study": ("study", "Resolution study: developability against the number of samples."),
    "motion": ("motion", "Fold or unfold motion with moving rulings: animated GLB, FOLD, filmstrip."),
    "plot": ("plot", "Graphs of k, k2d, tau, alpha, beta_L, beta_R along the crease (SVG)."),
    "batch": ("batch", "Build many specs in parallel (processes or Dask) with a summary table."),
    "sweep": ("sweep", "Parameter grid over spec fields, with a summary and a plot."),
    "pattern": ("pattern", "The crease pattern with a colour dot pattern, printable (SVG, PNG)."),
    "rgbd": ("rgbd", "RGBD captures of a printed sheet: synth, calibrate, reconstruct, fit."),
    "render": ("render", "A picture (PNG) of the folded state, or a motion's frames; headless."),
    "view": ("view", "One self-contained HTML viewer: 3D model, crease pattern, frames, report."),
    "rotational": ("rotational", "Origami spheres: keyframes optimised for small gaps, motion, exports."),
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx):
        return sorted(_COMMANDS)

    def get_command(self, ctx, name):
        if name not in _COMMANDS:
            return None
        module = importlib.import_module(f"{__name__}.{_COMMANDS[name][0]}")
        return module.command

    def format_commands(self, ctx, formatter):
        rows = [(name, _COMMANDS[name][1]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="curvedfold", prog_name="curvedfold")
def main() -> None:
    """Curved-crease origami: rulings, developable meshes and exports from spec files."""


__all__ = ["main"]
