"""Resolution study: a design rebuilt at several numbers of crease vertices, its
developability figures per resolution and their observed convergence orders (the
layout of thesis Tables 6-3 and 6-4; DESIGN.md: isometry and flatness fall at second
order when the model is right, first order when a sign is wrong).
"""

from __future__ import annotations

import math
from typing import Sequence

from .developability import DevelopabilityReport
from .model import FoldModel
from .multicrease import Sheet

__all__ = ["at_samples", "resolution_study", "convergence_orders", "study_table"]


def at_samples(model: FoldModel | Sheet, samples: int) -> FoldModel | Sheet:
    """The design with every crease of the primary resampled at ``samples`` vertices (a
    sheet keeps its added creases and trims)."""
    primary = model.model if isinstance(model, Sheet) else model
    m = primary.replace(creases=tuple(c.replace(samples=samples) for c in primary.creases))
    return model.replace(model=m) if isinstance(model, Sheet) else m


def resolution_study(model: FoldModel | Sheet, samples: Sequence[int]) -> list[DevelopabilityReport]:
    """Reports of ``model`` rebuilt at each number of samples."""
    return [at_samples(model, n).report() for n in samples]


def convergence_orders(samples: Sequence[int], values: Sequence[float]) -> list[float]:
    """Observed convergence orders ``log(e0 / e1) / log(h0 / h1)`` between resolutions
    (h = 1 / (samples - 1)); NaN where an error is 0.

    >>> [round(o, 6) for o in convergence_orders([11, 21, 41], [1e-2, 2.5e-3, 6.25e-4])]
    [2.0, 2.0]
    """
    out = []
    for (n0, v0), (n1, v1) in zip(zip(samples, values), zip(samples[1:], values[1:])):
        ok = v0 > 0 and v1 > 0 and n1 != n0
        out.append(math.log(v0 / v1) / math.log((n1 - 1) / (n0 - 1)) if ok else float("nan"))
    return out


def _order_row(samples, values) -> str:
    cells = [""] + [f"{o:.2f}" for o in convergence_orders(samples, values)]
    return "order".ljust(16) + "".join(f"{c:>12}" for c in cells)


#: the study's tables: title (as printed: Eq. (6.19), Eq. (6.20)), average and maximum fields
_TABLES = (
    ("Angle-sum error (6.19) [rad]", "angle_sum_avg", "angle_sum_max"),
    ("Flatness of quads (6.20) [mm]", "flatness_avg", "flatness_max"),
)


def study_table(samples: Sequence[int], reports: Sequence[DevelopabilityReport]) -> str:
    """The study as text: average and maximum per resolution, with observed orders."""
    head = "resolution".ljust(16) + "".join(f"{n:>12d}" for n in samples)
    lines = []
    for title, avg, mx in _TABLES:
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
