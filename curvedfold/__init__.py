"""curvedfold: computing curved-crease origami with the ruling-based model.

The method is the one of Watanabe's thesis (Tsukuba 2019): from a crease's 2D
curvature, 3D curvature and torsion, and folding angle, the Fuchs-Tabachnikov
relations give the rulings on both sides; the two developable quad strips are
the folded sheet.

Data flow: spec -> :class:`Crease` -> :class:`Ruling` (left, right) ->
:class:`FoldModel` -> :class:`Mesh` -> report / exporters. Several creases on
one sheet: a :class:`Sheet` holds the primary's FoldModel, :class:`AddedCrease`
B-splines on its surfaces and :class:`Trim` curves, and gives one Mesh.

Notation (thesis symbols; lengths mm, curvature and torsion 1/mm, radians):

===========  =================================================================
``s``        arc length along the crease, (..., N)
``k2d``      signed 2D curvature; > 0 turning clockwise seen from the top
``k``        signed curvature of the 3D crease, ``k2d = k cos(alpha)``, Eq. (2.7)
``tau``      torsion of the 3D crease (mountain form)
``alpha``    folding angle, in (0, pi/2); the dihedral angle is ``pi - 2 alpha``
``dalpha``   ``d alpha / ds``
``beta_L``,  ruling angles from T in the 2D pattern, in (0, pi), Eqs. (2.8), (2.9)
``beta_R``
``T, N, B``  top-side Frenet frame: N to the right of T seen from the top,
             ``B = T x N`` to the back of the sheet (-z when flat)
``X2d, X``   2D and 3D crease polylines, (..., N, 2) and (..., N, 3)
===========  =================================================================

Conventions: the sheet lies in z = 0 seen from the top; ``alpha > 0`` folds both
sides towards B, so the crease is a mountain seen from the front; a valley is
the mirror image through z = 0 (its 3D torsion is ``-tau``).

Layout (docs/architecture.md): the core of one crease (``geometry`` with the one
rotation kernel and the one rigid fit, ``segments``, ``crease``, ``rulings``,
``paper``, ``strips``, ``mesh``, ``developability`` with the one Cost_A kernel and
the report model, ``model``, ``motion``, ``exact``, ``rectify``, ``collision``);
the chapters as subpackages (``multicrease`` for chapter 8: bspline, design,
geometry, costs, assembly, optimise, sheet, report, motion; ``rotational`` for
chapter 9: gap, state, design, search, motion; ``rgbd`` for chapter 5); the
declared contracts of models and motions (``contracts``); ``spec`` and
``exchange``, the only code that touches files; the CLI (``curvedfold.cli``).
Every thesis equation used and its function: docs/equations.md.
"""

__version__ = "0.1.0"

# Names are imported on first use (PEP 562), so that `import curvedfold.cli` and
# `curvedfold --help` do not pay for numpy, scipy and shapely.
_EXPORTS = {
    "Crease": "crease", "Ruling": "rulings", "FoldModel": "model", "Paper": "paper",
    "Mesh": "mesh", "Tolerance": "developability", "DevelopabilityReport": "developability",
    "FoldMotion": "motion", "Spec": "spec", "load_spec": "spec", "read_spec": "spec",
    "spec_from_dict": "spec", "export": "exchange", "to_bytes": "exchange",
    "CurvedFoldError": "errors", "SpecError": "errors", "GeometryError": "errors",
    "ExportError": "errors", "Sheet": "multicrease", "AddedCrease": "multicrease",
    "Trim": "multicrease",
}
__all__ = [*_EXPORTS, "__version__"]


def __getattr__(name: str):
    if name in _EXPORTS:
        from importlib import import_module

        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'curvedfold' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
