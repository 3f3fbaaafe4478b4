"""Fold and unfold motions with moving rulings (thesis 6.2.3), batched over frames.

Unfolding interpolates alpha and tau linearly from the design to zero with
k2d fixed; folding interpolates alpha from the design towards ``alpha_max``
(below 90 degrees) with k2d and tau fixed. Every other quantity (k by 2.7,
the 3D crease, the rulings and their lengths, the mesh) is recomputed for each
frame, for all frames at once through a leading frame axis
(:meth:`curvedfold.crease.Crease.states`). So the rulings move: their 2D
pattern differs from frame to frame, which is what a fixed-ruling model
(thesis chapter 4) gets wrong; :attr:`FoldMotion.ruling_transition` measures
it.

At the flat end (alpha = 0 everywhere) the rulings of (2.8, 2.9) are 0/0; the
motion uses their limit along the path,
``cot beta_L -> (tau - alpha') / (k2d alpha)`` and likewise for beta_R, so the
pattern is continuous up to and including the flat frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from .collision import self_intersections
from .developability import DevelopabilityReport
from .errors import GeometryError
from .mesh import Mesh

if TYPE_CHECKING:
    from .contracts import Model
    from .model import FoldModel

__all__ = ["FoldMotion", "fold_motion"]


@dataclass(frozen=True, eq=False)
class FoldMotion:
    """The frames of a fold motion: ``model`` is the design, ``frames`` a batched FoldModel.

    ``t (F,)`` runs from 0 (the design) to 1 (flat, or ``alpha_max``).
    """

    model: Model        #: the design: a FoldModel, or a Sheet for a SheetMotion
    frames: FoldModel   #: every frame, batched
    t: np.ndarray
    to: str
    alpha_max: float

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def paper(self):
        return self.model.paper

    @property
    def n_frames(self) -> int:
        return len(self.t)

    def mesh(self, frame: int) -> Mesh:
        """The compact mesh of one frame."""
        return self.meshes[int(frame)]

    @cached_property
    def meshes(self) -> list[Mesh]:
        """Compact meshes of all frames (one compaction per distinct topology)."""
        return self.frames.strips.meshes()

    @cached_property
    def constant_topology(self) -> bool:
        """All frames have the same faces (so a glTF can morph between them)."""
        m0 = self.meshes[0]
        return all(len(m.face_indices) == len(m0.face_indices)
                   and np.array_equal(m.face_indices, m0.face_indices)
                   and np.array_equal(m.face_offsets, m0.face_offsets) for m in self.meshes[1:])

    def reports(self) -> list[DevelopabilityReport]:
        """The developability report of every frame (without collisions)."""
        return self._reports

    @cached_property
    def _reports(self):
        return self.frames.reports()

    @cached_property
    def ruling_transition(self) -> np.ndarray:
        """Largest change of beta_L and beta_R against the design frame, degrees, (F, 2)."""
        left, right = self.frames.rulings
        design_l, design_r = self.model.rulings
        st = self.frames.strips
        k = np.arange(self.frames.crease.samples)
        on = (k >= st.a[:, None]) & (k <= st.b[:, None])
        on0 = np.broadcast_to(self.model.rulings[0].inside, on.shape)
        use = on & on0
        out = []
        for r, d in ((left, design_l), (right, design_r)):
            diff = np.degrees(np.abs(r.beta - d.beta))
            out.append(np.where(use, diff, 0.0).max(-1))
        return np.stack(out, axis=-1)

    @cached_property
    def _collision_cache(self) -> dict:
        return {}

    def collisions_of(self, frame: int) -> np.ndarray:
        """Colliding face pairs of one frame (see :func:`curvedfold.collision.self_intersections`)."""
        cache = self._collision_cache
        if frame not in cache:
            cache[frame] = self_intersections(self.meshes[frame])
        return cache[frame]

    @property
    def collisions(self) -> list[np.ndarray]:
        """Colliding face pairs of every frame."""
        return [self.collisions_of(f) for f in range(self.n_frames)]

    @property
    def first_crossing_frame(self) -> int | None:
        """First frame whose rulings cross, or None."""
        hit = [i for i, r in enumerate(self.reports()) if r.crossings or r.rulings_across_crease]
        return hit[0] if hit else None

    @property
    def first_collision_frame(self) -> int | None:
        """First frame whose faces pass through each other, or None."""
        hit = [i for i, c in enumerate(self.collisions) if len(c)]
        return hit[0] if hit else None

    def frame_rows(self, *, collisions: bool = True) -> list[dict]:
        """Per-frame table: the report figures, transition, and collision count."""
        rows = []
        trans = self.ruling_transition
        for i, r in enumerate(self.reports()):
            d = r.to_dict()
            d.pop("tolerance")
            row = {"frame": i, "t": float(self.t[i]), **d,
                   "transition_left_deg": float(trans[i, 0]),
                   "transition_right_deg": float(trans[i, 1])}
            if collisions:
                row["collisions"] = int(len(self.collisions[i]))
            rows.append(row)
        return rows

    def summary(self, *, collisions: bool = True) -> dict:
        """JSON-ready description of the motion and every frame."""
        out = {
            "name": self.name, "frames": self.n_frames, "to": self.to,
            "alpha_max_deg": float(np.degrees(self.alpha_max)),
            "first_crossing_frame": self.first_crossing_frame,
            "constant_topology": self.constant_topology,
            "ok": all(r.ok for r in self.reports()),
            "tolerance": self.reports()[0].to_dict()["tolerance"],
        }
        if collisions:
            out["first_collision_frame"] = self.first_collision_frame
            out["ok"] = out["ok"] and out["first_collision_frame"] is None
        out["frame_reports"] = self.frame_rows(collisions=collisions)
        return out


def _flat_limit(crease) -> tuple[np.ndarray, np.ndarray]:
    """Ruling angles at the flat end of an unfolding: the limit of (2.8), (2.9) as alpha -> 0."""
    from .rulings import angles_from_cotangent

    p = crease.params
    return angles_from_cotangent(p["k2d"] * p["alpha"], p["tau"], p["dalpha"])


def fold_motion(model, *, frames: int = 20, to: str = "flat", alpha_max: float = np.radians(89.0)):
    """The motion of ``model`` from its design (frame 0) to flat or towards ``alpha_max``."""
    if int(frames) != frames or frames < 2:
        raise GeometryError(f"expected at least 2 frames, got {frames}", field="frames")
    if to not in ("flat", "folded"):
        raise GeometryError(f"expected 'flat' or 'folded', got {to!r}", field="to")
    if not (0.0 < alpha_max < np.pi / 2):
        raise GeometryError(f"expected 0 < alpha_max < 90 degrees, got {np.degrees(alpha_max):.6g}",
                            field="alpha_max")
    crease = model.crease
    if model.batch_shape:
        raise GeometryError("a motion needs one design, got a batch", field="crease")
    t = np.linspace(0.0, 1.0, int(frames))
    rectify = None
    design = crease
    if crease.mode == "rectified":  # rectify every frame of the original crease (chapter 7)
        rectify = crease.rectification.settings
        crease = crease.base
    if to == "flat":
        states = crease.states(alpha_scale=1.0 - t, alpha_shift=np.zeros_like(t), tau_scale=1.0 - t)
        flat_beta = _flat_limit(design)
    else:
        if np.any(crease.alpha >= alpha_max):
            raise GeometryError("alpha_max must exceed the design's largest folding angle "
                                f"({np.degrees(crease.alpha.max()):.4g} degrees)",
                                field="motion.alpha_max_deg")
        states = crease.states(alpha_scale=1.0 - t, alpha_shift=t * alpha_max,
                               tau_scale=np.ones_like(t))
        flat_beta = model.flat_beta
    if rectify is not None:
        states = states.rectified(rectify)
    batch = model.replace(creases=(states,), flat_beta=flat_beta)
    return FoldMotion(model=model, frames=batch, t=t, to=to, alpha_max=float(alpha_max))
