"""Folded states and keyframes of a rotational design, computed (9.1.3, 9.2.4): :func:`folded_state`, :func:`optimise_keyframes`."""

from __future__ import annotations

import math
from typing import NamedTuple
from dataclasses import replace

import numpy as np
from scipy.optimize import least_squares

from ..errors import GeometryError
from .design import RotationalDesign
from .state import State


#: the fraction of the gap bound a computed frame's mean gap must stay under (frames are
#: kept clear of the bound rather than just under it): :func:`folded_state`'s default
#: target and :func:`optimise_keyframes`' default margin
GAP_MARGIN = 0.6
#: the fold scales :func:`folded_state` tries, from the meridian's alpha down
FOLD_SCALES = np.arange(1.0, 0.24, -0.05)
#: the ruling slants cot(beta) = tau / (k2d tan alpha) :func:`folded_state` tries at each scale
SLANT_LADDER = (0.0, 1.0, -1.0, 2.0, -2.0, 2.5, 3.0, -3.0, 4.0)
#: the factors of the ruling-keeping torsion a keyframe is started from (:func:`_keyframe`)
KEEP_FACTORS = (1.0, 0.85, 1.2, 0.7, 1.4)
#: how many of :func:`_keyframe`'s starting states are optimised, best first, when the
#: optimised state does not lie between its neighbouring keyframes (height, boundary fold)
MONOTONE_TRIES = 3
#: slack of the monotone test: mm of height, degrees of boundary fold
MONOTONE_SLACK = (1e-3, 1e-3)


class Shape(NamedTuple):
    """What the unfolding must change monotonically (frame 0 folded .. F flat): the whole
    model's height (its z extent, mm) and the boundary creases' largest fold (degrees)."""

    height_mm: float
    boundary_fold_deg: float


def shape_of(design: RotationalDesign, state: State, *, samples: int | None = None,
             mesh=None) -> Shape:
    """:class:`Shape` of a state (segment 0's ``mesh`` in it when at hand): the segments
    are segment 0 turned about the vertical axis, so segment 0 placed by the pose has the
    whole model's height; the boundary fold is the whole model's (its boundary edges)."""
    if not np.any(state.alpha):
        return Shape(0.0, 0.0)
    mesh = mesh if mesh is not None else design.segment(state, samples).mesh()
    z = design.place(mesh.vertices_3d, state.pose, 0)[:, 2]
    ri, li = design.boundary_vertices(mesh)
    folds = np.abs(design._boundary_angles(mesh, state, ri, li))
    return Shape(float(z.max() - z.min()), float(folds.max(initial=0.0)))


def span_breaks(design: RotationalDesign, before: int, after: int, *, samples: int | None = None) -> list[str]:
    """The steps of frames ``before`` .. ``after`` (keyframes, or F the flat sheet) of a
    design's motion where the height or the boundary fold rises (:func:`monotone_breaks`),
    described: interpolated frames are linear in alpha, tau and the pose, their height and
    fold are not, so a keyframe between its neighbours can still leave a frame beside it
    out of order."""
    states = design.states()
    shapes = [shape_of(design, states[f], samples=samples) for f in range(before, after + 1)]
    return [f"frame {before + b['frame']} {b['quantity']} {b['from']:.4g} -> {b['to']:.4g}"
            for b in monotone_breaks(shapes)]


def monotone_breaks(shapes) -> list[dict]:
    """Frames (0 folded .. F flat) whose height or boundary fold rises on the way to the
    flat sheet: ``{"frame", "quantity", "from", "to"}`` for each step f-1 -> f that grows."""
    out = []
    for f in range(1, len(shapes)):
        for name, slack in zip(Shape._fields, MONOTONE_SLACK):
            a, b = getattr(shapes[f - 1], name), getattr(shapes[f], name)
            if b > a + slack:
                out.append({"frame": f, "quantity": name, "from": a, "to": b})
    return out


class StateCheck(NamedTuple):
    """What :func:`check_state` finds: the mean and largest gap (mm, at the reference points
    of 9.2.2) and how many things make the state no folded sheet (``inadmissible``)."""

    gap_mean: float
    gap_max: float
    inadmissible: int


def check_state(design: RotationalDesign, state: State, *, samples: int | None = None,
                model=None) -> StateCheck:
    """``(mean gap, largest gap, inadmissible)`` of a state: the gap (mm, 9.2.2) with the
    state's own pose, and how many things make it no folded sheet: the segment's ruling
    crossings (pairs that cross inside the paper, rulings across the crease) plus the
    boundary-crease edges folded through 180 degrees (the neighbouring segments have
    passed through each other: the boundary folds the other way from the flat start).
    ``model``: the segment's FoldModel for the state's alpha and tau when it is at hand."""
    if not np.any(state.alpha):
        return StateCheck(0.0, 0.0, 0)
    try:
        fm = model if model is not None else design.segment(state, samples)
        mesh = fm.mesh()
    except GeometryError:
        return StateCheck(math.inf, math.inf, 1 << 30)
    d = design.gap(mesh, state.pose)
    st = fm.strips    # the report's crossings and rulings across the crease, without its other figures
    return StateCheck(float(d.mean()), float(d.max()), int(st.crossings + st.stray)
                      + design.overfolded(mesh, state))


def keep_rulings(reference: State, alpha: np.ndarray) -> np.ndarray:
    """Torsion control values that keep the rulings' angles of ``reference`` at the fold
    angles ``alpha``: by Eqs. (2.8), (2.9) with k sin(alpha) = k2d tan(alpha) (case B),
    cot(beta) stays as it is when tau scales with tan(alpha)."""
    ref = np.tan(np.clip(reference.alpha, 1e-9, None))
    return reference.tau * np.tan(alpha) / ref


def optimise_state(design: RotationalDesign, start: State, *, samples: int | None = None,
                   anchor: float = 0.5, smooth: float = 0.05, tau_max: float = 0.05,
                   max_evaluations: int = 40) -> tuple[State, dict]:
    """Lower the gap over the alpha and tau control values and the pose, from ``start``
    (least squares, scipy's Levenberg-Marquardt: the gap's nearest-edge distances are only
    piecewise smooth, where it converges far better than the trust-region methods; alpha
    within 0.2-88 degrees and |tau| <= ``tau_max`` are checked afterwards). The residuals
    are the gap's distances at its reference points (mm), ``anchor`` times the change of
    alpha from ``start`` (degrees: the frame stays at its stage of the fold instead of
    drifting to the trivially gapless flat sheet) and ``smooth`` times the steps between
    neighbouring alpha (degrees) and tau (1e-3/mm) control values. A result less admissible
    than the start (:func:`check_state`) or with a larger gap is pulled back along the way
    from the start until it is not. ``max_evaluations`` is scipy's ``max_nfev``. Returns the
    state and ``{"before", "after", "max", "inadmissible", "evaluations"}`` (mean and
    largest gaps, mm; the count of :func:`check_state`)."""
    m = design.control_count
    count = [0]
    ref = 50
    a0 = np.degrees(start.alpha)

    def extra(x):
        alpha = np.degrees(x[:m])
        return np.r_[anchor * (alpha - a0), smooth * np.diff(alpha), smooth * 1e3 * np.diff(x[m:2 * m])]

    def gap_of(x):
        state = State(x[:m], x[m:2 * m], x[2 * m:])
        try:
            mesh = design.segment(state, samples).mesh()
        except GeometryError:
            return None, np.full(ref, 1e3)
        return mesh, design.gap(mesh, state.pose, count=ref)

    def residuals(x):
        count[0] += 1
        return np.r_[gap_of(x)[1], extra(x)]

    def jacobian(x):
        """Forward differences with scipy's steps (relative ``diff_step``), the 2m shapes
        built as one batch of segments and the 4 poses placed on one mesh."""
        count[0] += len(x)
        sign = np.where(x >= 0, 1.0, -1.0)
        h = 1e-6 * sign * np.abs(x)
        h = np.where((x + h) - x == 0, np.sqrt(np.finfo(float).eps) * sign * np.maximum(1.0, np.abs(x)), h)
        steps = x + np.diag(h)
        dx = np.diag(steps) - x
        mesh, d0 = gap_of(x)
        rows = []
        shapes = steps[:2 * m]
        try:
            batch = design.segments(shapes[:, :m], shapes[:, m:2 * m], samples)
            meshes = batch.strips.meshes()
            rows += [design.gap(mk, x[2 * m:], count=ref) for mk in meshes]
        except GeometryError:
            rows += [gap_of(xk)[1] for xk in shapes]
        if mesh is not None:
            rows += list(design.gaps(mesh, steps[2 * m:, 2 * m:], count=ref))
        else:
            rows += [np.full(ref, 1e3)] * (len(x) - 2 * m)
        f0 = np.r_[d0, extra(x)]
        values = np.stack([np.r_[r, extra(xk)] for r, xk in zip(rows, steps)])
        return ((values - f0) / dx[:, None]).T

    lo = np.r_[np.full(m, math.radians(0.2)), np.full(m, -tau_max), np.full(2, -math.pi),
               np.full(2, -design.radius)]
    hi = np.r_[np.full(m, math.radians(88.0)), np.full(m, tau_max), np.full(2, math.pi),
               np.full(2, design.radius)]
    x0 = np.clip(start.vector, lo + 1e-12, hi - 1e-12)
    start = State(x0[:m], x0[m:2 * m], x0[2 * m:])
    before, _, crossed0 = check_state(design, start, samples=samples)
    res = least_squares(residuals, x0, jac=jacobian, method="lm", max_nfev=max_evaluations)
    x = res.x
    for _ in range(12):
        state = State(x[:m], x[m:2 * m], x[2 * m:])
        mean, top, crossed = check_state(design, state, samples=samples)
        if crossed <= crossed0 and mean <= before and np.all((x >= lo) & (x <= hi)):
            break
        x = 0.5 * (x + x0)
    else:
        state, (mean, top, crossed) = start, check_state(design, start, samples=samples)
    return state, {"before": before, "after": mean, "max": top, "inadmissible": crossed,
                   "evaluations": count[0]}


def folded_state(design: RotationalDesign, *, target: float | None = None,
                 samples: int | None = None) -> tuple[State, dict]:
    """The folded state (frame 0), computed. From :meth:`RotationalDesign.meridian_guess`
    (alpha of the meridian, tau = 0), torsion is tried at a ladder of ruling slants
    (cot beta = tau / (k2d tan alpha) in 0, +-1, +-2, 2.5, +-3, 4, the pose fitted to each)
    and the best admissible one is kept (:func:`check_state`: no crossing rulings, no
    boundary crease folded through 180 degrees). Where none is admissible, even the best
    leaves a mean gap over ``target`` (mm; 0.6 of the design's bound by default) or the
    whole model's faces pass through each other (:meth:`RotationalDesign.collisions`), the
    fold is scaled down (alpha times 0.95, 0.9, ...) until none of that holds: the most
    folded state that can meet the bound (the meridian's alpha folds the boundary creases through
    each other; a curved boundary crease can only close where it is folded little, see
    the module docstring). :func:`optimise_state` refines the result."""
    target = GAP_MARGIN * design.gap_bound if target is None else target
    guess = design.meridian_guess(samples=samples)
    k2d = np.abs(design.control_k2d)
    for scale in FOLD_SCALES:
        alpha = scale * guess.alpha
        best = None
        for cot in SLANT_LADDER:
            tau = cot * k2d * np.tan(alpha)
            trial = State(alpha, tau, guess.pose)
            try:
                fm = design.segment(trial, samples)
                mesh = fm.mesh()
            except GeometryError:
                continue
            trial = replace(trial, pose=design.fit_pose(mesh, guess.pose, design.aligned_pose(mesh)))
            mean, _, crossed = check_state(design, trial, samples=samples, model=fm)
            if best is None or (crossed > 0, mean) < best[0]:
                best = ((crossed > 0, mean), trial)
        if (best is not None and not best[0][0] and best[0][1] <= target
                and not design.collisions(best[1])):
            break
    if best is None:
        raise GeometryError("no folded state could be built for this crease pattern", field="k2d")
    state, info = optimise_state(design, best[1], samples=samples)
    if design.collisions(state):    # the refinement moved alpha into a collision
        state = best[1]
        info.update(zip(("after", "max", "inadmissible"), check_state(design, state, samples=samples)))
    info["start"] = float(check_state(design, guess, samples=samples)[0])
    info["scale"] = float(scale)
    return state, info


def frame_checks(design: RotationalDesign, states=None, *, samples: int | None = None) -> list[tuple]:
    """:func:`check_state` of every frame 0..F."""
    return [check_state(design, s, samples=samples) for s in (states or design.states())]


def _keyframe(design: RotationalDesign, frame: int, states, *, samples,
              monotone: bool = True) -> tuple[State, dict]:
    """Frame ``frame`` optimised as a keyframe: started from its interpolated state or
    from its alpha with the torsion that keeps the rulings of the keyframe before it
    (times 0.7-1.4), whichever is admissible with the smallest gap once its pose is fitted.
    The frames from the keyframe before it to the one after it must then unfold
    monotonically (:func:`span_breaks`: height and boundary fold fall frame by frame,
    the interpolated frames included); when they do not, the next best
    starts are optimised (:data:`MONOTONE_TRIES` in all) and the first that does, and is
    no less admissible (:func:`check_state`) than the best start's result, is taken; else
    the best start's, its ``info["non_monotone"]`` saying what breaks."""
    keys = dict(design.keyframes)
    before = max(k for k in keys if k < frame)
    interp = states[frame]
    kept = keep_rulings(keys[before], interp.alpha)
    starts = [interp] + [State(interp.alpha, f * kept, interp.pose) for f in KEEP_FACTORS]
    ranked = []
    for st in starts:
        try:
            fm = design.segment(st, samples)
            mesh = fm.mesh()
        except GeometryError:
            continue
        st = replace(st, pose=design.fit_pose(mesh, st.pose, design.aligned_pose(mesh)))
        mean, _, crossed = check_state(design, st, samples=samples, model=fm)
        ranked.append(((crossed > 0, mean), len(ranked), st))
    if not ranked:
        raise GeometryError(f"keyframe {frame}: no segment can be built from any of the"
                            f" {len(starts)} starting states (the interpolated state and the"
                            " torsions that keep the rulings of keyframe"
                            f" {before})", field="rotational.keyframe")
    ranked.sort(key=lambda r: r[:2])
    after = min((k for k in keys if k > frame), default=design.frames)     # F: the flat sheet
    if not monotone:
        return optimise_state(design, ranked[0][2], samples=samples)
    tried = []
    for _, _, st in ranked[:MONOTONE_TRIES]:
        state, info = optimise_state(design, st, samples=samples)
        breaks = span_breaks(design.with_keyframe(frame, state), before, after, samples=samples)
        # in order, and no less admissible than the best start's result: a frame that needed a
        # keyframe is not traded for an inadmissible one
        if not breaks and (not tried or info["inadmissible"] <= tried[0][4]["inadmissible"]):
            return state, {**info, "tries": len(tried) + 1}
        tried.append((info["inadmissible"] > 0, info["after"], len(tried), state,
                      {**info, "non_monotone": "; ".join(breaks) + f" (keyframes {before} and {after})"}))
    # none unfolds in order: the first (the best start's, what the search took before the
    # monotone test) is kept
    _, _, n, state, info = tried[0]
    return state, {**info, "tries": len(tried)}


def optimise_keyframes(design: RotationalDesign, *, bound: float | None = None,
                       margin: float = GAP_MARGIN, collisions: bool = True, samples: int | None = None,
                       progress=None, max_keyframes: int | None = None, monotone: bool = False):
    """The folded state (keyframe 0, from :func:`folded_state` unless the design has one)
    and further keyframes until every frame's mean gap is under ``margin`` times ``bound``
    (the design's ``gap_bound`` by default; the margin keeps frames clear of the bound
    rather than just under it) and every frame is admissible (:func:`check_state`). Each
    round takes the worst frame (inadmissible first, then the gap), optimises it as a
    keyframe (:func:`_keyframe`, :func:`optimise_state`) and interpolates again. Then, with
    ``collisions``, every other frame whose whole model passes through itself
    (:meth:`RotationalDesign.collisions`; typically neighbours crossing within a gap of an
    interpolated frame) is made a keyframe the same way. With ``monotone`` (off by default:
    on sphere-n6-skew the keyframes it chooses leave frame 19 inadmissible, exit 1, where the
    search without it leaves the boundary fold rising at frames 15-18 but every frame
    admissible), a keyframe that leaves the
    frames from its neighbouring keyframe before to the one after it out of order in
    height or boundary fold (:func:`span_breaks`; :func:`_keyframe` tries
    :data:`MONOTONE_TRIES` starts) is not added when the interpolated frame is
    admissible and under the design's bound (its log entry has ``"rejected": True``); else
    it is added and its log entry's ``"non_monotone"`` says what breaks (and ``"why"`` why
    the frame needed a keyframe). Returns the design
    with its keyframes and a log of what was done; ``progress(frame, info)`` is called
    after each keyframe (and each rejected one)."""
    bound = (design.gap_bound if bound is None else bound) * margin
    log = []

    def add(frame, state, info):
        nonlocal design
        design = design.with_keyframe(frame, state)
        log.append({"frame": frame, **info})
        if progress:
            progress(frame, info)

    if 0 not in dict(design.keyframes):
        add(0, *folded_state(design, target=bound, samples=samples))
    limit = max_keyframes if max_keyframes is not None else design.frames
    tried = set()
    while len(dict(design.keyframes)) < limit:
        states = design.states()
        checks = frame_checks(design, states, samples=samples)
        keyset = set(dict(design.keyframes)) | {design.frames}
        bad = [f for f in range(design.frames + 1) if f not in keyset and f not in tried
               and (checks[f].inadmissible > 0 or checks[f].gap_mean >= bound)]
        if not bad:
            break
        worst = max(bad, key=lambda f: (checks[f][2] > 0, checks[f][0]))
        tried.add(worst)
        state, info = _keyframe(design, worst, states, samples=samples, monotone=monotone)
        info["before"] = float(checks[worst][0])
        info["why"] = (f"{checks[worst].inadmissible} inadmissible (crossing rulings or boundary"
                       " creases folded through 180 degrees)" if checks[worst].inadmissible
                       else f"mean gap {checks[worst].gap_mean:.3g} mm")
        if ("non_monotone" in info and checks[worst].inadmissible == 0
                and checks[worst].gap_mean <= design.gap_bound):
            # the interpolated frame is under the design's bound: keep the motion monotone
            log.append({"frame": worst, **info, "rejected": True})
            if progress:
                progress(worst, log[-1])
            continue
        add(worst, state, info)
    while collisions and len(dict(design.keyframes)) < limit:
        states = design.states()
        keyset = set(dict(design.keyframes)) | {design.frames}
        hit = next((f for f in range(design.frames + 1) if f not in keyset | tried
                    and design.collisions(states[f])), None)
        if hit is None:
            break
        tried.add(hit)
        state, info = _keyframe(design, hit, states, samples=samples, monotone=monotone)
        add(hit, state, {**info, "before": float(check_state(design, states[hit], samples=samples)[0]),
                         "collided": True, "why": "its segments passed through each other"})
    return design, log
