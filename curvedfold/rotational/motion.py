"""A rotational design's frames, reports and motion: what the exporters and the CLI take."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..developability import DevelopabilityReport
from .design import RotationalDesign
from .state import State


@dataclass(frozen=True)
class RotationalReport(DevelopabilityReport):
    """A frame's report: the developability of one segment (the core's figures), the gap
    between neighbouring segments (9.2.2), the boundary creases' largest fold and how many
    boundary edges have folded through 180 degrees, and (when asked for) the face pairs of
    the whole model that pass through each other deeper than ``COLLISION_DEPTH_MM``."""

    frame: int = 0
    gap_mean: float = 0.0
    gap_max: float = 0.0
    gap_bound: float = 2.5
    boundary_fold_max_deg: float = 0.0
    boundary_overfolded: int = 0
    height_mm: float = 0.0

    @property
    def failures(self) -> list[str]:
        out = list(super().failures)
        if self.gap_mean > self.gap_bound:
            out.append(f"mean gap {self.gap_mean:.3g} mm > {self.gap_bound:.3g} mm")
        if self.boundary_overfolded:
            out.append(f"{self.boundary_overfolded} boundary-crease edges folded through 180 degrees")
        return out

    def rows(self):
        return list(super().rows()) + [
            ("gap between segments mean / max [mm]", f"{self.gap_mean:.3e} / {self.gap_max:.3e}",
             f"{self.gap_bound:.3e}", "ok" if self.gap_mean <= self.gap_bound else "FAIL"),
            ("boundary fold max [deg] / edges past 180",
             f"{self.boundary_fold_max_deg:.1f} / {self.boundary_overfolded}", "0",
             "ok" if not self.boundary_overfolded else "FAIL")]


@dataclass(frozen=True, eq=False)
class RotationalFrame:
    """The whole model in one state: what the static exporters take."""

    design: RotationalDesign
    state: State
    frame: int = 0

    @property
    def name(self) -> str:
        return self.design.name

    @property
    def paper(self):
        return self.design.disc

    @cached_property
    def segment(self):
        return self.design.segment(self.state)

    def mesh(self):
        return self._mesh

    @cached_property
    def _mesh(self):
        return self.design.whole_mesh(self.state, segment_mesh=self.segment.mesh())

    def report(self, *, tolerance=None, collisions: bool = False) -> RotationalReport:
        """The frame's report; ``collisions`` also counts the whole model's face pairs that
        pass through each other deeper than ``COLLISION_DEPTH_MM`` (folded frames only: the
        collision test cannot separate the flat frame's coplanar faces)."""
        seg = self.segment
        base = seg.report(tolerance=tolerance)
        folded = bool(np.any(self.state.alpha))
        if folded:
            d = self.design.gap(seg.mesh(), self.state.pose)
            mean, top = float(d.mean()), float(d.max())
        else:
            mean = top = 0.0   # the flat frame is the pattern: the segments tile the disc
        fields = {f: getattr(base, f) for f in base.__dataclass_fields__}
        if collisions:
            fields["collisions"] = self.design.collisions(self.state, mesh=self.mesh())
        whole = self.mesh()
        folds = np.abs(whole.edge_fold_angle[whole.edge_kind == "boundary"])
        return RotationalReport(**fields, frame=self.frame, gap_mean=mean, gap_max=top,
                                gap_bound=self.design.gap_bound,
                                boundary_fold_max_deg=float(folds.max(initial=0.0)),
                                boundary_overfolded=self.design.overfolded(seg.mesh(), self.state),
                                height_mm=float(np.ptp(whole.vertices_3d[:, 2])))


@dataclass(frozen=True, eq=False)
class RotationalMotion:
    """Frames 0 (folded) .. F (flat) of a design: meshes, reports, for the motion exporters."""

    design: RotationalDesign

    @property
    def name(self) -> str:
        return self.design.name

    @property
    def paper(self):
        return self.design.disc

    @cached_property
    def frames(self) -> list[RotationalFrame]:
        return [RotationalFrame(self.design, s, f) for f, s in enumerate(self.design.states())]

    @property
    def model(self) -> RotationalFrame:
        """The folded state (frame 0)."""
        return self.frames[0]

    @property
    def n_frames(self) -> int:
        return len(self.frames)

    @cached_property
    def t(self) -> np.ndarray:
        return np.linspace(0.0, 1.0, self.n_frames)

    @cached_property
    def meshes(self) -> list:
        return [f.mesh() for f in self.frames]

    @cached_property
    def constant_topology(self) -> bool:
        m0 = self.meshes[0]
        return all(np.array_equal(m.face_indices, m0.face_indices)
                   and np.array_equal(m.face_offsets, m0.face_offsets) for m in self.meshes[1:])

    def reports(self, *, collisions: bool = False) -> list[RotationalReport]:
        if collisions not in self._reports:
            self._reports[collisions] = [f.report(collisions=collisions) for f in self.frames]
        return self._reports[collisions]

    @cached_property
    def _reports(self) -> dict:
        return {}

    def frame_rows(self, *, collisions: bool = False) -> list[dict]:
        keys = set(dict(self.design.keyframes)) | {self.design.frames}
        rows = []
        for r in self.reports(collisions=collisions):
            d = r.to_dict()
            d.pop("tolerance")
            rows.append({"frame": r.frame, "t": float(self.t[r.frame]), "keyframe": r.frame in keys, **d})
        return rows

    def monotone_breaks(self, *, collisions: bool = False) -> list[dict]:
        """Steps f-1 -> f (0 folded .. F flat) where the height or the boundary fold rises
        (:func:`curvedfold.rotational.search.monotone_breaks`)."""
        from .search import Shape, monotone_breaks

        return monotone_breaks([Shape(r.height_mm, r.boundary_fold_max_deg)
                                for r in self.reports(collisions=collisions)])

    def summary(self, *, collisions: bool = False) -> dict:
        """The gap JSON's content; ``monotone``: whether height and boundary fold fall frame
        by frame to the flat sheet, and the steps where they rise (``breaks``)."""
        rows = self.frame_rows(collisions=collisions)
        breaks = self.monotone_breaks(collisions=collisions)
        return {"name": self.name, "segments": self.design.n, "frames": self.n_frames,
                "gap_bound_mm": self.design.gap_bound,
                "keyframes": sorted(set(dict(self.design.keyframes)) | {self.design.frames}),
                "gap_mean_max_mm": max(r["gap_mean"] for r in rows),
                "ok": all(r["ok"] for r in rows), "monotone": {"ok": not breaks, "breaks": breaks},
                "frame_reports": rows}
