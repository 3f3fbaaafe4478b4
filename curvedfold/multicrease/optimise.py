"""Moving an added crease's control points (8.1.1, input modes ii and iii): :func:`try_move` and :func:`optimize`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from ..errors import GeometryError
from .bspline import N_CONTROL
from .costs import COSTS
from .design import AddedCrease, Surface
from .geometry import added_geometry


@dataclass(frozen=True)
class Optimisation:
    """What :func:`optimize` did: costs before and after, evaluations, the new control points."""

    cost: str
    then: str | None
    method: str
    before: float
    after: float
    then_before: float | None
    then_after: float | None
    evaluations: int
    control_points: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        return {"cost": self.cost, "then": self.then, "method": self.method,
                "before": self.before, "after": self.after, "then_before": self.then_before,
                "then_after": self.then_after, "evaluations": self.evaluations,
                "control_points": self.control_points.tolist()}


def _costs_of(crease: AddedCrease, inner: Surface, paper, index: int, names) -> tuple[float, ...]:
    try:
        geo = added_geometry(index, replace(crease, assignment=None), inner, paper)
    except GeometryError:
        return tuple(math.inf for _ in names)
    a = geo.alpha
    if (a.max() > 0 and a.min() < 0) or np.abs(a).max() >= _ALPHA_LIMIT:
        # a fold that changes between mountain and valley (k2d through 0: the rulings are
        # undefined there) or folds flat is not a design the search may move to
        return tuple(math.inf for _ in names)
    return tuple(COSTS[n](geo) for n in names)


def _start_problem(crease: AddedCrease, inner: Surface, paper, index: int) -> str:
    """Which condition of :func:`_costs_of` the crease breaks, in words."""
    try:
        geo = added_geometry(index, replace(crease, assignment=None), inner, paper)
    except GeometryError as err:
        return f"it cannot be built ({err.detail})"
    a = np.degrees(geo.alpha)
    if a.max() > 0 and a.min() < 0:
        return (f"its folding angle changes sign along the crease ({a.min():.3g} to {a.max():.3g}"
                " degrees: k2d passes through 0, the rulings are undefined there); the search"
                " only moves through creases folded one way")
    if np.abs(a).max() >= math.degrees(_ALPHA_LIMIT):
        return (f"it folds {np.abs(a).max():.3g} degrees, at least the"
                f" {math.degrees(_ALPHA_LIMIT):.3g} the search allows")
    return "its cost is not finite"


#: |alpha| an optimisation may not reach (a crease folded nearly flat onto itself)
_ALPHA_LIMIT = math.radians(85.0)


def try_move(crease: AddedCrease, inner: Surface, paper, *, point: int, delta, cost: str = "crossing",
             index: int = 1) -> tuple[AddedCrease, bool]:
    """Input mode (ii) of 8.1.1: move control point ``point`` by ``delta`` only if the cost
    does not increase. Returns the crease (moved or not) and whether it moved."""
    if cost not in COSTS:
        raise GeometryError(f"expected one of {', '.join(COSTS)}, got {cost!r}", field="cost")
    moved = crease.moved(point, delta)
    (before,) = _costs_of(crease, inner, paper, index, (cost,))
    (after,) = _costs_of(moved, inner, paper, index, (cost,))
    if after <= before:
        return moved, True
    return crease, False


#: the eight directions the local search tries for each control point (unit vectors)
_DIRECTIONS = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]],
                       dtype=float)
_DIRECTIONS[4:] /= math.sqrt(2.0)
#: the local search halves its step down to this fraction of the first one
_FINEST_STEP = 1 / 64
#: the first step of the local search, as a fraction of the control points' extent
_FIRST_STEP = 0.02


class _Evaluations:
    """The cost evaluations of one optimisation: counted, with progress now and then."""

    def __init__(self, values, progress, limit: int) -> None:
        self.values, self.progress, self.limit, self.count = values, progress, limit, 0

    def __call__(self, cp):
        self.count += 1
        if self.progress is not None and self.count % 50 == 0:
            self.progress(self.count)
        return self.values(cp)

    @property
    def spent(self) -> bool:
        return self.count >= self.limit


def _local_search(cp, best, objective, evals: _Evaluations, step: float):
    """The thesis's search: each control point in turn tried at ``step`` in eight
    directions, the best move that lowers the objective kept; the step halved when a
    pass finds none, down to :data:`_FINEST_STEP` of the first."""
    h = step
    while h >= step * _FINEST_STEP and not evals.spent and best > 0:
        improved = False
        for k in range(N_CONTROL):
            trials = []
            for d in _DIRECTIONS:
                c2 = cp.copy()
                c2[k] += h * d
                trials.append((objective(c2), c2))
                if evals.spent:
                    break
            value, c2 = min(trials, key=lambda x: x[0])
            if value < best:
                best, cp, improved = value, c2, True
            if evals.spent:
                break
        if not improved:
            h /= 2
    return cp, best


def _scipy_search(cp, best, objective, evals: _Evaluations, step: float, method: str):
    """A scipy.optimize.minimize method on all twelve coordinates; its result is kept
    only where it is no worse than ``best``."""
    def f(x):
        v = objective(x.reshape(N_CONTROL, 2))
        return v if math.isfinite(v) else 1e30

    left = max(1, evals.limit - evals.count)
    options = ({"maxfev": left, "xatol": step * _FINEST_STEP, "fatol": 0.0}
               if method == "Nelder-Mead" else {"maxfev": left})
    res = minimize(f, cp.ravel(), method=method, options=options)
    x = res.x.reshape(N_CONTROL, 2)
    v = objective(x)
    return (x, v) if v <= best else (cp, best)


def optimize(crease: AddedCrease, inner: Surface, paper, *, cost: str = "crossing",
             then: str | None = None, method: str = "local", step: float | None = None,
             max_evaluations: int = 4000, index: int = 1, progress=None) -> Optimisation:
    """Input mode (iii) of 8.1.1: move the control points to lower ``cost``; then, if
    ``then`` is given, lower that cost without raising the first above what it reached.

    A move is admissible only where the crease can be built, keeps one fold direction
    (alpha does not change sign) and folds less than 85 degrees.

    ``method="local"`` is the thesis's search (:func:`_local_search`): each control point
    in turn is tried at ``step`` in eight directions and the best move that lowers the
    cost is kept; when a pass over all points finds none the step is halved, down to 1/64
    of the first. ``method`` may also name a scipy.optimize.minimize method (e.g.
    "Nelder-Mead", "Powell") working on all twelve coordinates. ``progress(evaluations)``
    is called now and then.
    """
    for name in (cost, then):
        if name is not None and name not in COSTS:
            raise GeometryError(f"expected one of {', '.join(COSTS)}, got {name!r}", field="optimize.cost")
    base = replace(crease, assignment=None, optimize=None)
    names = (cost,) + ((then,) if then else ())
    evals = _Evaluations(lambda cp: _costs_of(replace(base, control_points=cp), inner, paper, index, names),
                         progress, max_evaluations)
    if step is None:
        span = np.ptp(base.control_points, axis=0).max()
        step = _FIRST_STEP * float(span)
    start = np.array(base.control_points)
    first = evals(start)
    if not math.isfinite(first[0]):
        problem = _start_problem(base, inner, paper, index)
        raise GeometryError(f"cannot optimise from the crease as given: {problem}",
                            field=f"crease[{index}].optimize")

    def search(cp, objective):
        best = objective(cp)
        if method == "local":
            return _local_search(cp, best, objective, evals, step)
        return _scipy_search(cp, best, objective, evals, step, method)

    cp, after = search(start, lambda c: evals(c)[0])
    then_before = first[1] if then else None
    then_after = None
    if then:
        bound = after

        def second(c):
            a, b = evals(c)
            return b if a <= bound + 1e-12 else math.inf

        cp, then_after = search(cp, second)
        after = evals(cp)[0]
    return Optimisation(cost=cost, then=then, method=method, before=float(first[0]), after=float(after),
                        then_before=None if then_before is None else float(then_before),
                        then_after=None if then_after is None else float(then_after),
                        evaluations=evals.count, control_points=cp)
