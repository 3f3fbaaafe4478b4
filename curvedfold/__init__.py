"""curvedfold: computing curved-crease origami with the ruling-based model.

The method is the one of Watanabe's thesis (Tsukuba 2019): from a crease's 2D
curvature, 3D curvature and torsion, and folding angle, the Fuchs-Tabachnikov
relations give the rulings on both sides; the two developable quad strips are
the folded sheet.

Data flow: spec -> :class:`Crease` -> :class:`Ruling` (left, right) ->
:class:`FoldModel` -> :class:`Mesh` -> report / exporters.

Notation (thesis symbols; lengths mm, curvature and torsion 1/mm, radians):

===========  =================================================================
``s``        arc length along the crease, (..., N)
``k2d``      signed 2D curvature; > 0 turning clockwise seen from the top
``k``        signed curvature of the 3D crease, ``k2d = k cos(alpha)`` (2.7)
``tau``      torsion of the 3D crease (mountain form)
``alpha``    folding angle, in (0, pi/2); the dihedral angle is ``pi - 2 alpha``
``dalpha``   ``d alpha / ds``
``beta_L``,  ruling angles from T in the 2D pattern, in (0, pi) (2.8, 2.9)
``beta_R``
``T, N, B``  top-side Frenet frame: N to the right of T seen from the top,
             ``B = T x N`` to the back of the sheet (-z when flat)
``X2d, X``   2D and 3D crease polylines, (..., N, 2) and (..., N, 3)
===========  =================================================================

Conventions: the sheet lies in z = 0 seen from the top; ``alpha > 0`` folds both
sides towards B, so the crease is a mountain seen from the front; a valley is
the mirror image through z = 0 (its 3D torsion is ``-tau``).
"""

__version__ = "0.1.0"

from .crease import Crease
from .developability import DevelopabilityReport, Tolerance
from .errors import CurvedFoldError, ExportError, GeometryError, SpecError
from .exchange import export, to_bytes
from .mesh import Mesh
from .model import FoldModel
from .paper import Paper
from .rulings import Ruling
from .spec import Spec, load_spec, read_spec, spec_from_dict

__all__ = [
    "Crease", "Ruling", "FoldModel", "Paper", "Mesh", "Tolerance", "DevelopabilityReport",
    "Spec", "load_spec", "read_spec", "spec_from_dict", "export", "to_bytes",
    "CurvedFoldError", "SpecError", "GeometryError", "ExportError", "__version__",
]
