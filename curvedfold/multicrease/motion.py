"""The fold motion of a whole sheet: :class:`SheetMotion`."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..errors import GeometryError
from ..motion import FoldMotion

if TYPE_CHECKING:
    from .sheet import Sheet


@dataclass(frozen=True, eq=False)
class SheetMotion(FoldMotion):
    """The fold motion of a whole sheet: ``frames`` are the primary's frames (a batched
    FoldModel), :attr:`sheets` the whole sheet in every frame."""

    primary: FoldMotion | None = None

    @cached_property
    def _flat_limits(self) -> tuple:
        """The outer rulings' limit at a flat frame: those of the sheet folded by a
        thousandth of the design (the ratio 2 tau / (k sin alpha) has a finite limit)."""
        c = self.model.model.crease
        if c.mode == "rectified":
            return ()
        near = c.states(alpha_scale=np.array([1e-3]), alpha_shift=np.zeros(1), tau_scale=np.array([1e-3]))
        sheet = replace(self.model, model=self.model.model.replace(creases=(near[0],)))
        try:
            return tuple(g.flat_ratio for g in sheet.geometries)
        except GeometryError:
            return ()

    @cached_property
    def sheets(self) -> list[Sheet]:
        out = []
        for f in range(len(self.t)):
            try:
                frame = self.frames[f]
                flat = bool(np.all(np.asarray(frame.crease.alpha) == 0.0))
                out.append(replace(self.model, model=frame,
                                   flat_limits=self._flat_limits if flat else ()))
                out[-1].build()  # now, so that an error names the frame that fails
            except GeometryError as err:
                raise GeometryError(f"frame {f} (t = {self.t[f]:.3g}): {err.detail}",
                                    field=err.field) from err
        return out

    @cached_property
    def meshes(self) -> list:
        return [s.mesh() for s in self.sheets]

    @cached_property
    def _reports(self):
        return [s.report() for s in self.sheets]

    @cached_property
    def ruling_transition(self) -> np.ndarray:
        """Largest change of the primary's beta_L and beta_R against the design, degrees, (F, 2)."""
        return self.primary.ruling_transition

    def summary(self, *, collisions: bool = True) -> dict:
        out = super().summary(collisions=collisions)
        first = {}
        for c in range(1, len(self.model.added) + 1):
            hit = [f for f, r in enumerate(self.reports()) if r.creases[c]["crossings"]]
            first[f"crease[{c}]"] = hit[0] if hit else None
        out["first_crossing_frame_of_added"] = first
        return out
