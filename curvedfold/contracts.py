"""What a model and a motion offer the exporters and the CLI: declared contracts.

Three kinds of model share one contract, :class:`Model`: a
:class:`~curvedfold.model.FoldModel` (one or more creases, chapters 2 and 6),
a :class:`~curvedfold.multicrease.Sheet` (added creases and trims, chapter 8)
and a :class:`~curvedfold.rotational.RotationalFrame` (the whole origami sphere
in one state, chapter 9). Their motions (:class:`~curvedfold.motion.FoldMotion`,
:class:`~curvedfold.multicrease.SheetMotion`,
:class:`~curvedfold.rotational.RotationalMotion`) share :class:`Motion`. A
report (:class:`~curvedfold.developability.DevelopabilityReport` and the
reports that extend it) is :class:`Report`.

The exporters take a model, a motion or a bare :class:`~curvedfold.mesh.Mesh`
and tell them apart with :func:`is_motion` and ``isinstance(obj, Mesh)``, never by
probing for attributes. The protocols are for type checkers and readers; the
classes above are checked against them in ``tests/test_contracts.py`` (a
runtime-checkable protocol would evaluate every property it probes, which for a
motion means building all its frames).

>>> import curvedfold as cf
>>> model = cf.FoldModel(cf.Paper.rectangle(100.0, 100.0),
...                      (cf.Crease.from_2d(k2d=[0.01] * 2, alpha=[0.3] * 2, tau=[0.0] * 2,
...                                         length=90.0, samples=20, start=(5.0, 50.0)),))
>>> is_motion(model), is_motion(model.motion(frames=2))
(False, True)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from .motion import FoldMotion
from .rotational import RotationalMotion

if TYPE_CHECKING:
    import numpy as np

    from .developability import Tolerance
    from .mesh import Mesh
    from .paper import Paper

__all__ = ["Report", "Model", "Motion", "is_motion"]


class Report(Protocol):
    """A developability report: figures, tolerances, a verdict, a table and a JSON form."""

    name: str
    tolerance: Tolerance

    @property
    def ok(self) -> bool: ...

    @property
    def failures(self) -> list[str]: ...

    def rows(self) -> list[tuple]: ...

    def to_dict(self) -> dict: ...

    def to_text(self) -> str: ...


class Model(Protocol):
    """A design in one state: what the static exporters (OBJ, glTF, SVG, FOLD, report) take."""

    @property
    def name(self) -> str: ...

    @property
    def paper(self) -> Paper: ...

    def mesh(self) -> Mesh: ...

    def report(self, *, tolerance: Tolerance | None = None, collisions: bool = False) -> Report: ...


class Motion(Protocol):
    """Frames of a fold motion: what the motion exporters (animated glTF, FOLD frames, SVG
    filmstrip, per-frame JSON and CSV) take."""

    @property
    def name(self) -> str: ...

    @property
    def paper(self) -> Paper: ...

    @property
    def model(self) -> Model: ...

    @property
    def n_frames(self) -> int: ...

    @property
    def t(self) -> np.ndarray: ...

    @property
    def meshes(self) -> list[Mesh]: ...

    @property
    def constant_topology(self) -> bool: ...

    def reports(self) -> list: ...

    def frame_rows(self, *, collisions: bool = ...) -> list[dict]: ...

    def summary(self, *, collisions: bool = ...) -> dict: ...


def is_motion(obj) -> bool:
    """Whether ``obj`` is a :class:`Motion` (its frames go to one animated or multi-frame
    file): a fold motion of a model or a sheet, or a rotational design's motion."""
    return isinstance(obj, MOTIONS)


#: the classes that keep the :class:`Motion` contract (SheetMotion extends FoldMotion)
MOTIONS = (FoldMotion, RotationalMotion)
