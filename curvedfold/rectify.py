"""Rectification of creases with inflection points (thesis chapter 7).

Where the crease is (nearly) straight, ``|k2d| < threshold``, the rulings of
(2.8, 2.9) are 0/0 or run along the crease: a straight fold with torsion or a
changing folding angle is not developable (figure 7-2). Rectification keeps the
curvature and changes the folding angle and the torsion (7.1.1, 7.1.2):

* section (i): where ``|k2d| < threshold`` (or, with ``width_i``, a fixed
  half-width around each inflection): alpha is constant (its value at the
  inflection) and tau = 0, so ``tau -+ alpha' = 0`` and the rulings are
  perpendicular to the crease, the limit of (2.8, 2.9);
* section (ii), on each side of (i): from the end of (i) to the first of (a) a
  local extremum of the original graph, (b) the midpoint to the next section
  (i), (c) the end of the crease (at most ``width_ii`` long). There alpha, and
  tau / k, follow a cubic Bezier that leaves the (i) value with slope 0 and
  meets the original graph with its value and slope (C1 at both ends); the
  handles are ``bezier`` times the section's length (1/3: the cubic Hermite).
  The ends of (ii) are found on alpha for alpha and on tau / k for tau;
* tau is then rescaled so that the total torsion over the crease is unchanged.

The default threshold, 2e-4 / mm, keeps the crease within about 1e-3 mm of a
straight line over a section (i) of a typical 200 mm design (sagitta
``k L^2 / 8`` with ``k < 2e-4``, ``L < 8 mm`` where k2d changes by 1e-4 / mm per
mm), so treating (i) as straight costs less than the ruling model's own error.
With ``eliminate``, the rulings inside (i) are removed and the sheet between
the remaining ones is one flat face per side (figure 7-3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import GeometryError

__all__ = ["Rectify", "Rectification", "plan"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True)
class Rectify:
    """Which steps of the rectification to apply, and their parameters."""

    alpha: bool = True
    tau: bool = True
    eliminate: bool = True
    threshold: float = 2e-4           #: 1/mm: |k2d| below it is section (i)
    bezier: float = 1.0 / 3.0         #: Bezier handle length / section (ii) length, in (0, 1/2)
    width_i: float | None = None      #: mm: half-width of section (i) around each inflection
    width_ii: float | None = None     #: mm: longest section (ii)
    resolution: int = 4001            #: points of the grid on which the sections are found

    def __post_init__(self) -> None:
        if not self.threshold > 0:
            raise GeometryError(f"expected a threshold > 0, got {self.threshold!r}", field="rectify.threshold")
        if not 0 < self.bezier < 0.5:
            raise GeometryError(f"expected a Bezier handle in (0, 0.5), got {self.bezier!r}",
                                field="rectify.bezier")
        for name in ("width_i", "width_ii"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise GeometryError(f"expected a width > 0 mm, got {v!r}", field=f"rectify.{name}")


@dataclass(frozen=True)
class _Blend:
    """A C1 cubic Bezier from (s0, y0, slope d0) to (s1, y1, slope d1), as a function of s."""

    s0: float
    s1: float
    y0: float
    d0: float
    y1: float
    d1: float
    handle: float

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        length = self.s1 - self.s0
        h = self.handle * length
        px = np.array([self.s0, self.s0 + h, self.s1 - h, self.s1])
        py = np.array([self.y0, self.y0 + h * self.d0, self.y1 - h * self.d1, self.y1])
        t = np.clip((s - self.s0) / length, 0.0, 1.0)
        for _ in range(30):  # x(t) is monotone for handles below 1/2: Newton
            x, dx = _bezier(px, t)
            t = np.clip(t - (x - s) / dx, 0.0, 1.0)
        y, dy = _bezier(py, t)
        _, dx = _bezier(px, t)
        return y, dy / dx


def _bezier(p, t):
    u = 1.0 - t
    value = u**3 * p[0] + 3 * u**2 * t * p[1] + 3 * u * t**2 * p[2] + t**3 * p[3]
    slope = 3 * (u**2 * (p[1] - p[0]) + 2 * u * t * (p[2] - p[1]) + t**2 * (p[3] - p[2]))
    return value, slope


@dataclass
class _MemberPlan:
    sections: list = field(default_factory=list)        # (s0, s1, alpha_c) of sections (i)
    alpha_blends: list = field(default_factory=list)    # _Blend of alpha
    g_blends: list = field(default_factory=list)        # _Blend of tau / k
    tau_scale: float = 1.0


@dataclass(frozen=True, eq=False)
class Rectification:
    """The sections and blends of every member of a crease, and how to apply them."""

    settings: Rectify
    members: dict  # batch index -> _MemberPlan
    length: np.ndarray

    def sections(self, index=()) -> list[tuple[float, float]]:
        """Sections (i) of one member, (s0, s1) in mm."""
        return [(a, b) for a, b, _ in self.members[index].sections]

    def section_ii(self, index=()) -> list[tuple[float, float, str]]:
        """Sections (ii) of one member: (s0, s1, "alpha" or "tau")."""
        m = self.members[index]
        return ([(b.s0, b.s1, "alpha") for b in m.alpha_blends]
                + [(b.s0, b.s1, "tau") for b in m.g_blends])

    def inside_i(self, s: np.ndarray) -> np.ndarray:
        """Whether positions ``s (..., M)`` (mm) lie in a section (i) of their member."""
        s = np.asarray(s)
        out = np.zeros(s.shape, dtype=bool)
        for index, m in self.members.items():
            si = s[index] if s.ndim > 1 else s
            hit = np.zeros(si.shape, dtype=bool)
            for a, b, _ in m.sections:
                hit |= (si >= a) & (si <= b)
            if s.ndim > 1:
                out[index] = hit
            else:
                out |= hit
        return out

    def apply(self, base, at, *, scaled: bool = True) -> dict[str, np.ndarray]:
        """The base crease's parameters at ``at`` with alpha and tau rectified."""
        p = {k: np.array(np.broadcast_to(v, np.broadcast_shapes(*(w.shape for w in base._params(at).values()))))
             for k, v in base._params(at).items()}
        u = _positions(base, at)
        s = u * np.asarray(self.length)[..., None]
        s = np.broadcast_to(s, p["alpha"].shape)
        cfg = self.settings
        for index, m in self.members.items():
            alpha, dalpha, tau, k = (p[n][index] for n in ("alpha", "dalpha", "tau", "k"))
            si = s[index]
            for blend in m.alpha_blends if cfg.alpha else []:
                sel = (si >= blend.s0) & (si <= blend.s1)
                if sel.any():
                    alpha[sel], dalpha[sel] = blend(si[sel])
            if base.mode in ("2d", "frames"):  # k follows the new alpha (2.7); tau / k uses it
                k[...] = p["k2d"][index] / np.cos(alpha)
            for blend in m.g_blends if cfg.tau else []:
                sel = (si >= blend.s0) & (si <= blend.s1)
                if sel.any():
                    tau[sel] = blend(si[sel])[0] * k[sel]
            for a, b, alpha_c in m.sections:
                sel = (si >= a) & (si <= b)
                if cfg.alpha:
                    alpha[sel], dalpha[sel] = alpha_c, 0.0
                if cfg.tau:
                    tau[sel] = 0.0
            if cfg.tau and scaled:
                tau *= m.tau_scale
        p["k"] = p["k2d"] / np.cos(p["alpha"]) if base.mode in ("2d", "frames") else p["k"]
        if base.mode == "3d":  # k is given there: the 2D curvature follows the new alpha
            p["k2d"] = p["k"] * np.cos(p["alpha"])
        return p


def _positions(base, at) -> np.ndarray:
    from .geometry import gauss_nodes, sample_nodes

    if isinstance(at, str):
        return sample_nodes(base.samples) if at == "samples" else gauss_nodes(base.samples)
    return np.asarray(at, dtype=float)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    return list(zip(np.r_[idx[0], idx[breaks + 1]].tolist(), np.r_[idx[breaks], idx[-1]].tolist()))


def _extremum_after(slope: np.ndarray, start: int, step: int) -> int | None:
    """First grid index past ``start`` (walking by ``step``) where ``slope`` changes sign."""
    i = start
    n = len(slope)
    while 0 <= i + step < n:
        if slope[i] == 0.0 or np.sign(slope[i]) != np.sign(slope[i + step]):
            return i
        i += step
    return None


def plan(base, settings: Rectify) -> Rectification:
    """Find the sections (i) and (ii) of every member of ``base`` (a crease)."""
    if base.mode == "rulings":
        raise GeometryError("rectification needs alpha and tau as inputs; mode 'rulings' derives them",
                            field="rectify")
    if base.mode == "curves" and settings.alpha:
        raise GeometryError("in mode 'curves' alpha follows from k2d and k (2.7) and cannot be"
                            " rectified; set rectify.alpha = false", field="rectify.alpha")
    u = np.linspace(0.0, 1.0, settings.resolution)
    p = base._params(u)
    shape = np.broadcast_shapes(*(v.shape for v in p.values()))
    p = {k: np.broadcast_to(v, shape) for k, v in p.items()}
    length = np.broadcast_to(np.asarray(base.length, dtype=float), shape[:-1])
    members = {}
    for index in np.ndindex(*shape[:-1]):
        members[index] = _plan_member(u * float(length[index]), {k: v[index] for k, v in p.items()},
                                      settings, base, index, float(length[index]))
    rect = Rectification(settings=settings, members=members, length=length)
    if settings.tau:
        _rescale_tau(rect, base)
    return rect


def _plan_member(s, p, cfg: Rectify, base, index, length) -> _MemberPlan:
    k2d, alpha, dalpha, tau, k = p["k2d"], p["alpha"], p["dalpha"], p["tau"], p["k"]
    plan_ = _MemberPlan()
    if cfg.width_i is not None:
        flips = np.flatnonzero(np.sign(k2d[1:]) != np.sign(k2d[:-1]))
        runs = []
        for f in flips:
            z = s[f] - k2d[f] * (s[f + 1] - s[f]) / (k2d[f + 1] - k2d[f])
            if z - cfg.width_i < 0 or z + cfg.width_i > length:
                raise GeometryError(f"section (i) of half-width {cfg.width_i:g} mm around the"
                                    f" inflection at s = {z:.4g} mm overlaps the crease's ends",
                                    field="rectify.width_i")
            runs.append((int(np.searchsorted(s, z - cfg.width_i)),
                         int(np.searchsorted(s, z + cfg.width_i, side="right")) - 1))
    else:
        runs = _runs(np.abs(k2d) < cfg.threshold)
    for i0, i1 in runs:
        centre = i0 + int(np.argmin(np.abs(k2d[i0 : i1 + 1])))
        plan_.sections.append((float(s[i0]), float(s[i1]), float(alpha[centre])))
    if cfg.alpha:
        _blends(plan_.alpha_blends, runs, s, alpha, dalpha, [c for _, _, c in plan_.sections], cfg,
                lambda x: _alpha_value_slope(base, index, x, length))
    # tau / k on the alpha-rectified crease: k follows the new alpha in modes "2d" (2.7)
    k_new = k
    if cfg.alpha and base.mode in ("2d", "frames"):
        a_new = _evaluate_alpha(plan_, s, alpha)
        k_new = k2d / np.cos(a_new)
    g = np.where(k_new != 0, tau / np.where(k_new != 0, k_new, 1.0), 0.0)
    dg = np.gradient(g, s)

    def g_value_slope(x):
        u = np.clip(np.array([x - 1e-4, x, x + 1e-4]) / length, 0.0, 1.0)
        q = _member(base._params(u), index)
        kk = q["k2d"] / np.cos(_evaluate_alpha(plan_, u * length, q["alpha"])) \
            if (cfg.alpha and base.mode in ("2d", "frames")) else q["k"]
        gg = q["tau"] / kk
        return float(gg[1]), float((gg[2] - gg[0]) / ((u[2] - u[0]) * length))

    if cfg.tau:
        _blends(plan_.g_blends, runs, s, g, dg, [0.0] * len(runs), cfg, g_value_slope)
    return plan_


def _member(p: dict, index) -> dict:
    shape = np.broadcast_shapes(*(v.shape for v in p.values()))
    return {k: np.broadcast_to(v, shape)[index] for k, v in p.items()}


def _evaluate_alpha(plan_: _MemberPlan, s: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """alpha of one member with its alpha rectification applied, at positions ``s``."""
    out = np.array(alpha, dtype=float)
    for blend in plan_.alpha_blends:
        sel = (s >= blend.s0) & (s <= blend.s1)
        if sel.any():
            out[sel] = blend(s[sel])[0]
    for a, b, alpha_c in plan_.sections:
        out[(s >= a) & (s <= b)] = alpha_c
    return out


def _alpha_value_slope(base, index, x, length):
    q = _member(base._params(np.array([x]) / length), index)
    return float(q["alpha"][0]), float(q["dalpha"][0])


def _blends(out, runs, s, f, df, centre_values, cfg, value_slope):
    """Sections (ii) of graph ``f`` on both sides of every section (i), as blends."""
    for n, (i0, i1) in enumerate(runs):
        prev_end = runs[n - 1][1] if n > 0 else None
        next_start = runs[n + 1][0] if n + 1 < len(runs) else None
        y_c = centre_values[n]
        for side in (+1, -1):
            edge = i1 if side > 0 else i0
            if (side > 0 and edge >= len(s) - 1) or (side < 0 and edge <= 0):
                continue
            limits = [len(s) - 1 if side > 0 else 0]
            stop = _extremum_after(df, edge + side, side)
            if stop is not None:
                limits.append(stop)
            other = next_start if side > 0 else prev_end
            if other is not None:
                limits.append((edge + other) // 2)
            if cfg.width_ii is not None:
                target = s[edge] + side * cfg.width_ii
                limits.append(int(np.clip(np.searchsorted(s, target), 0, len(s) - 1)))
            far = min(limits) if side > 0 else max(limits)
            if far == edge:
                continue
            y_far, d_far = value_slope(float(s[far]))
            if side > 0:
                out.append(_Blend(float(s[edge]), float(s[far]), y_c, 0.0, y_far, d_far, cfg.bezier))
            else:
                out.append(_Blend(float(s[far]), float(s[edge]), y_far, d_far, y_c, 0.0, cfg.bezier))


def _integral(rect: Rectification, base, index, which: str) -> float:
    """Total torsion of one member, exact to rounding: Gauss-Legendre on the smooth pieces."""
    m = rect.members[index]
    length = float(rect.length[index])
    cuts = {0.0, length}
    for a, b, _ in m.sections:
        cuts |= {a, b}
    for bl in m.alpha_blends + m.g_blends:
        cuts |= {bl.s0, bl.s1}
    cuts = np.array(sorted(c for c in cuts if 0.0 <= c <= length))
    fine = np.concatenate([np.linspace(a, b, 65)[:-1] for a, b in zip(cuts[:-1], cuts[1:])] + [cuts[-1:]])
    lo, hi = fine[:-1], fine[1:]
    nodes = (0.5 * (hi - lo))[:, None] * _GL_X[None, :] + (0.5 * (hi + lo))[:, None]
    weights = (0.5 * (hi - lo))[:, None] * _GL_W[None, :]
    u = nodes.ravel() / length
    if which == "original":
        tau = base._params(u)["tau"]
    else:
        tau = rect.apply(base, u, scaled=False)["tau"]
    tau = np.broadcast_to(tau, np.broadcast_shapes(np.shape(tau), rect.length.shape + (u.size,)))[index]
    return float(np.sum(tau.reshape(nodes.shape) * weights))


def _rescale_tau(rect: Rectification, base) -> None:
    for index, m in rect.members.items():
        if not (m.sections or m.g_blends):
            continue
        before = _integral(rect, base, index, "original")
        after = _integral(rect, base, index, "rectified")
        m.tau_scale = before / after if abs(after) > 1e-15 else 1.0


def total_torsion(crease, index=()) -> float:
    """Total torsion int tau ds of one member of a crease (rectified or not), mm^0."""
    if crease.mode == "rectified":
        rect = crease.rectification
        unscaled = _integral(rect, crease.base, index, "rectified")
        return unscaled * rect.members[index].tau_scale
    # an empty plan: the quadrature over the whole crease, with nothing replaced
    length = np.broadcast_to(np.asarray(crease.length, dtype=float), crease.batch_shape)
    return _integral(Rectification(Rectify(), {index: _MemberPlan()}, length), crease, index, "original")
