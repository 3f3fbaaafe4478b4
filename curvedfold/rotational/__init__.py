"""Rotationally symmetric curved folding: origami spheres (thesis chapter 9).

A design of ``n`` segments on a disc (radius ``radius``, a small hole of
``inner_radius`` at the centre, where the segments' tips would meet in one
point): segment 0 is the wedge between two *boundary creases* that leave the
hole radially at the angles -pi/n (right) and +pi/n (left) and run to the rim
with a constant 2D curvature ``boundary_k2d`` (the two are congruent: the left
one is the right one turned by 2 pi/n, so the segments tile the disc, 9.1.2).
The segment holds one curved crease along its bisector, given as in the core by
k2d control values (mode "2d", case B: the 2D crease is fixed; alpha and tau
control values make its 3D shape). Its surfaces end at the boundary creases or
the rim: the segment is a :class:`~curvedfold.model.FoldModel` whose paper is
the wedge.

The crease starts on the bisector inside the hole, heading at half its total turn
so that its chord runs along the bisector.

The whole model is n copies: segment i is segment 0 placed by its *pose* (a
rotation about a horizontal axis, as its rotation vector ``(rx, ry)``, and a
horizontal offset ``(dx, dy)``; a turn about the vertical axis and a vertical
offset are taken up by the symmetry, so leaving them out makes the pose unique)
and then turned by 2 pi i / n about the vertical axis: exact n-fold symmetry.
Neighbouring segments keep their own vertices on a shared boundary crease: the
gap lies between them.

Gap (9.2.2): reference points at equal arc-length intervals on segment 0's
left boundary crease in 3D, the distance of each to the nearest edge of
segment 1's right boundary crease (segment 0's right one turned by 2 pi / n),
averaged (and the largest). Rotational symmetry makes every pair alike.

States and keyframes (9.1.1, 9.1.3): a state is the crease's alpha and tau
control values and the pose. Frame 0 is the folded state, frame F the flat one
(alpha = tau = 0, pose zero: the crease pattern itself); frames between two
keyframes interpolate alpha, tau and pose linearly.

Pose alignment (9.1.3, figures 9-9, 9-10): a line through the segment's centre
(its vertex nearest the disc's centre) is fitted to each boundary crease by
least squares, and the segment is turned so that the two lines lie on two
neighbouring lateral edges of an equilateral pyramid with n edges and its apex
on the vertical axis. :meth:`RotationalDesign.fit_pose` then minimises the gap
over the pose (Levenberg-Marquardt from the aligned pose, the given ones and
zero).

Why gaps can close. A straight 2D crease that is folded (neither flat nor
folded completely) must be a straight line in 3D, a ruling of both surfaces
beside it (9.2.4); with rulings reaching it from the central crease it bends,
and the gap opens (16-22 mm mean at the bundled designs' meridian states). But
where the rulings slant forward (cot beta = (tau -+ alpha') / (k2d tan alpha) > 0
on both sides, tau > 0), they run out to the rim and leave a plane region
beside each boundary crease, which then *is* a straight line through the
segment's centre; the pyramid pose puts neighbouring lines together and the gap
falls to hundredths of a millimetre (the thesis saw the same slant, 9.2.3: "most rulings
end at the edge of the paper instead of the boundary crease"). On the crease's
concave side slanted rulings converge, so the slant has a limit before they
cross; segments with crossing rulings are not surfaces and are never accepted.
A curved boundary crease in plane regions on both sides is a plane curve in two
different planes, so it can close only where it is folded little: those designs
get a less folded final state (below). Folding on, the boundary creases close
towards 180 degrees (the neighbouring segments lie against each other) and would
then pass through each other; the folded state stops before that. The folded
states found are therefore pleated, cone-like forms, not ori-revo's sphere.

The folded state is computed here (the thesis took it from ori-revo):
:func:`folded_state` starts from the meridian guess of the issue (a planar
crease, tau = 0, the 3D curve a meridian of the sphere whose half circumference
is the crease's length, so alpha = arccos(k2d / k), which is case C), tries a
ladder of ruling slants (torsion) with the pose fitted to each, keeps the best
that is admissible (no crossing rulings, no boundary crease folded through 180
degrees), scales the fold down until one is and meets the gap target,
and refines alpha, tau and pose by least squares (:func:`optimise_state`: the
residuals are the gap's distances at the reference points, an anchor holding
alpha near its start so the frame keeps its stage of the fold, and a small
smoothness term on the control values).

:func:`optimise_keyframes` goes on beyond the thesis (9.2.4 asks for it): with
keyframes 0 and F, it takes the frame whose interpolated state is worst (ruling
inadmissible ones first, then the mean gap), starts it either from its interpolated
state or from its alpha with the torsion that keeps the ruling angles of the
keyframe before it (tau proportional to tan alpha, :func:`keep_rulings`: linear
interpolation of tau does not keep them, because k sin alpha = k2d tan alpha),
optimises it and makes it a keyframe, until every frame's mean gap is under 0.6
of the bound and no frame's rulings cross.
"""

from .gap import gap_between, resample
from .state import State
from .design import _BOUNDARY_VERTICES, COLLISION_DEPTH_MM, RotationalDesign, _rotz
from .search import (
    FOLD_SCALES,
    GAP_MARGIN,
    KEEP_FACTORS,
    SLANT_LADDER,
    StateCheck,
    _keyframe,
    check_state,
    folded_state,
    frame_checks,
    keep_rulings,
    optimise_keyframes,
    optimise_state,
)
from .motion import RotationalFrame, RotationalMotion, RotationalReport

__all__ = [
    "RotationalDesign",
    "State",
    "check_state",
    "folded_state",
    "frame_checks",
    "gap_between",
    "keep_rulings",
    "optimise_keyframes",
    "optimise_state",
]
