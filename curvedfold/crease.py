"""Crease: control-point parameters -> sampled k, tau, alpha, k2d -> 2D and 3D curves.

The four design modes of thesis 2.3.2 and 6.2.4:

========  ===============================  =====================================
mode      given (cubic splines)            derived
========  ===============================  =====================================
"2d"      k2d, alpha, tau      (case B)    k = k2d / cos(alpha)          (2.7)
"3d"      k, tau, alpha        (case A)    k2d = k cos(alpha)            (2.7)
"curves"  k2d, k, tau          (case C)    alpha = arccos(k2d / k)       (2.7)
"rulings" k2d, beta_L, beta_R, alpha_mid   alpha, tau from (6.14), (6.15)
========  ===============================  =====================================

Control values are evenly spaced along the arc length [0, L] and interpolated
by not-a-knot cubic splines (6.1.2 step 1); alpha' is the spline's derivative.
In mode "rulings" the relations (2.8), (2.9) give

.. math::

    \\frac{(\\ln \\sin\\alpha)'}{1} = \\frac{\\alpha'}{\\tan\\alpha}
        = \\tfrac12 k_{2D} (\\cot\\beta_R - \\cot\\beta_L), \\qquad
    \\frac{\\tau}{\\tan\\alpha} = \\tfrac12 k_{2D} (\\cot\\beta_L + \\cot\\beta_R),

so ``sin(alpha(s)) = sin(alpha_mid) exp(int_{s_m}^s g)`` in closed form instead
of the thesis's sequential update (6.16)-(6.18). (The thesis prints (6.15)
with ``cot beta_L - cot beta_R``; with its own (2.8), (2.9) the sum is right.)

Both curves are rebuilt by :func:`curvedfold.geometry.integrate_frenet`: the 2D
curve from k2d with tau = 0 from ``start`` and ``heading``; the 3D curve from k
and tau, pinned at the middle vertex ``m = (N - 1) // 2`` (DESIGN.md, Pose):
``X_m = (X2d_m, 0)``, ``T_m = (T2d_m, 0)``, ``B_m = -z``. A valley is the mirror
image of the mountain through z = 0; its 3D curve has torsion -tau.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Mapping

import numpy as np

from .errors import GeometryError
from .geometry import (
    _STEP_GAUSS,
    as_shape,
    integrate_frenet,
    spline_weights,
    spline_weights_at,
)

if TYPE_CHECKING:
    from .rectify import Rectification

__all__ = ["Crease", "MODES", "MODE_FIELDS"]

#: Control-value fields of each mode, in the order of the constructors.
MODE_FIELDS: dict[str, tuple[str, ...]] = {
    "2d": ("k2d", "alpha", "tau"),
    "3d": ("k", "tau", "alpha"),
    "curves": ("k2d", "k", "tau"),
    "rulings": ("k2d", "beta_left", "beta_right"),
}
MODES = tuple(MODE_FIELDS)
_EPS_KSIN = 1e-12


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _ranges(mask: np.ndarray) -> list[tuple[int, int]]:
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    return list(zip(starts.tolist(), ends.tolist()))


@dataclass(frozen=True, eq=False)
class Crease:
    """One curved crease: its mode, control values and placement on the sheet.

    Build one with :meth:`from_2d`, :meth:`from_3d`, :meth:`from_curves` or
    :meth:`from_ruling_angles`; angles are radians, lengths mm. Control arrays
    may carry leading batch axes ``(..., C)``; every derived array then has
    them too (``k (..., N)``, ``X (..., N, 3)``).

    Examples
    --------
    >>> import curvedfold as cf
    >>> c = cf.Crease.from_2d(k2d=[0.01, 0.01], alpha=[0.5, 0.5], tau=[0.0, 0.0],
    ...                       length=100.0, samples=11)
    >>> round(float(c.k[0]), 6)   # k = k2d / cos(alpha)
    0.011395
    """

    mode: str
    controls: Mapping[str, np.ndarray]
    length: np.ndarray
    samples: int
    start: np.ndarray
    heading: np.ndarray
    assignment: str = "mountain"
    alpha_mid: np.ndarray | None = None
    base: "Crease | None" = None   #: the design a "frames" or "rectified" crease is derived from
    rectification: Rectification | None = None   #: the sections and blends of a "rectified" crease

    # -- constructors -------------------------------------------------------------
    @classmethod
    def _make(cls, mode, controls, *, length, samples, start, heading, assignment, alpha_mid=None):
        if mode not in MODE_FIELDS:
            raise GeometryError(f"expected mode one of {', '.join(MODES)}, got {mode!r}", field="mode")
        if assignment not in ("mountain", "valley"):
            raise GeometryError(
                f"expected 'mountain' or 'valley', got {assignment!r}", field="assignment"
            )
        samples = int(samples)
        if samples < 3:
            raise GeometryError(f"expected at least 3 samples, got {samples}", field="samples")
        ctrl = {}
        for name in MODE_FIELDS[mode]:
            a = _readonly(controls[name])
            if a.ndim == 0 or a.shape[-1] < 2:
                raise GeometryError(
                    f"expected at least 2 control values, got shape {a.shape}", field=name
                )
            if not np.isfinite(a).all():
                raise GeometryError("expected finite numbers, got NaN or infinity", field=name)
            ctrl[name] = a
        length = _readonly(length)
        if not (length > 0).all() or not np.isfinite(length).all():
            raise GeometryError(f"expected a positive length in mm, got {length}", field="length")
        start = _readonly(start)
        if start.shape[-1:] != (2,):
            raise GeometryError(f"expected start of shape (..., 2), got {start.shape}", field="start")
        heading = _readonly(heading)
        if alpha_mid is not None:
            alpha_mid = _readonly(alpha_mid)
        crease = cls(mode, ctrl, length, samples, start, heading, assignment, alpha_mid)
        crease._check()
        return crease

    @classmethod
    def from_2d(cls, *, k2d, alpha, tau, length, samples=100, start=(0.0, 0.0), heading=0.0,
                assignment="mountain") -> "Crease":
        """Case B: 2D curvature k2d (1/mm), folding angle alpha (rad), torsion tau (1/mm)."""
        return cls._make("2d", {"k2d": k2d, "alpha": alpha, "tau": tau}, length=length,
                         samples=samples, start=start, heading=heading, assignment=assignment)

    @classmethod
    def from_3d(cls, *, k, tau, alpha, length, samples=100, start=(0.0, 0.0), heading=0.0,
                assignment="mountain") -> "Crease":
        """Case A: 3D curvature k and torsion tau (1/mm), folding angle alpha (rad)."""
        return cls._make("3d", {"k": k, "tau": tau, "alpha": alpha}, length=length,
                         samples=samples, start=start, heading=heading, assignment=assignment)

    @classmethod
    def from_curves(cls, *, k2d, k, tau, length, samples=100, start=(0.0, 0.0), heading=0.0,
                    assignment="mountain") -> "Crease":
        """Case C: both curves (k2d; k and tau); alpha = arccos(k2d / k)."""
        return cls._make("curves", {"k2d": k2d, "k": k, "tau": tau}, length=length,
                         samples=samples, start=start, heading=heading, assignment=assignment)

    @classmethod
    def from_ruling_angles(cls, *, k2d, beta_left, beta_right, alpha_mid, length, samples=100,
                           start=(0.0, 0.0), heading=0.0, assignment="mountain") -> "Crease":
        """Design from ruling angles (6.2.4): k2d, beta_L, beta_R (rad) and alpha at the middle vertex."""
        return cls._make("rulings", {"k2d": k2d, "beta_left": beta_left, "beta_right": beta_right},
                         length=length, samples=samples, start=start, heading=heading,
                         assignment=assignment, alpha_mid=alpha_mid)

    def replace(self, **changes) -> "Crease":
        """A copy with some fields changed, checked like a new crease."""
        if self.mode == "rectified":
            return self.base.replace(**changes).rectified(self.rectification.settings)
        if self.mode == "frames":
            c = self.controls
            return self.base.replace(**changes).states(
                alpha_scale=c["alpha_scale"], alpha_shift=c["alpha_shift"], tau_scale=c["tau_scale"])
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                  if f.name not in ("base", "rectification")}
        fields.update(changes)
        return Crease._make(fields.pop("mode"), fields.pop("controls"), **fields)

    def rectified(self, settings=None) -> "Crease":
        """This crease with alpha and tau rectified at its inflections (thesis chapter 7).

        ``settings`` is a :class:`curvedfold.rectify.Rectify` (default: all steps).
        """
        from .rectify import Rectify, plan

        settings = settings or Rectify()
        crease = Crease("rectified", {}, self.length, self.samples, self.start, self.heading,
                        self.assignment, None, self, plan(self, settings))
        crease._check()
        return crease

    def states(self, *, alpha_scale, alpha_shift, tau_scale) -> "Crease":
        """States of this crease along a fold motion, one per frame (thesis 6.2.3).

        With the design's alpha(s), tau(s) and k2d(s) fixed, frame f has
        ``alpha_f = alpha_scale[f] alpha + alpha_shift[f]`` and
        ``tau_f = tau_scale[f] tau``; k follows from (2.7) and everything else
        is recomputed. Arrays (F,); the frame axis leads the batch axes.
        """
        if self.batch_shape:
            raise GeometryError("a motion needs one design, got a batch", field="crease")
        controls = {"alpha_scale": _readonly(alpha_scale), "alpha_shift": _readonly(alpha_shift),
                    "tau_scale": _readonly(tau_scale)}
        crease = Crease("frames", controls, self.length, self.samples, self.start, self.heading,
                        self.assignment, None, self)
        crease._check()
        return crease

    # -- shapes -------------------------------------------------------------------
    @cached_property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading batch axes shared by all inputs."""
        if self.mode == "rectified":
            return self.base.batch_shape
        tail = 0 if self.mode == "frames" else 1  # frames carry one value per frame
        shapes = [a.shape[: a.ndim - tail] for a in self.controls.values()]
        shapes += [self.length.shape, self.start.shape[:-1], self.heading.shape]
        if self.alpha_mid is not None:
            shapes.append(self.alpha_mid.shape)
        return np.broadcast_shapes(*shapes)

    @property
    def middle(self) -> int:
        """Index of the middle vertex, where the 3D pose is pinned."""
        return (self.samples - 1) // 2

    @cached_property
    def step(self) -> np.ndarray:
        """Arc length between samples, ``L / (N - 1)``, shape (...)."""
        return as_shape(self.length / (self.samples - 1), self.batch_shape)

    @property
    def _h(self) -> np.ndarray:
        return self.length / (self.samples - 1)

    @cached_property
    def s(self) -> np.ndarray:
        """Arc length of the samples, (..., N)."""
        return self.step[..., None] * np.arange(self.samples)

    # -- sampled parameters -------------------------------------------------------
    def _spline(self, name: str, at, nu: int = 0) -> np.ndarray:
        ctrl = self.controls[name]
        if isinstance(at, str):
            w = spline_weights(ctrl.shape[-1], self.samples, at=at, nu=nu)
        else:
            w = spline_weights_at(ctrl.shape[-1], at, nu)
        values = ctrl @ w
        if nu:
            values = values / np.asarray(self.length)[..., None] ** nu
        return values

    def _params(self, at: str) -> dict[str, np.ndarray]:
        """k2d, k, tau, alpha (and alpha' at the samples) at ``at`` points."""
        mode = self.mode
        if mode == "rectified":
            return self.rectification.apply(self.base, at)
        if mode == "frames":
            if isinstance(at, str):
                p = self.base.params if at == "samples" else self.base._gauss
            else:
                p = self.base._params(at)
            c = {n: v[..., None] for n, v in self.controls.items()}
            alpha = c["alpha_scale"] * p["alpha"] + c["alpha_shift"]
            return {"k2d": p["k2d"], "k": p["k2d"] / np.cos(alpha), "tau": c["tau_scale"] * p["tau"],
                    "alpha": alpha, "dalpha": c["alpha_scale"] * p["dalpha"]}
        if mode == "2d":
            k2d, alpha, tau = (self._spline(n, at) for n in ("k2d", "alpha", "tau"))
            k = k2d / np.cos(alpha)
            dalpha = self._spline("alpha", at, 1)
        elif mode == "3d":
            k, tau, alpha = (self._spline(n, at) for n in ("k", "tau", "alpha"))
            k2d = k * np.cos(alpha)
            dalpha = self._spline("alpha", at, 1)
        elif mode == "curves":
            k2d, k, tau = (self._spline(n, at) for n in ("k2d", "k", "tau"))
            dk2d, dk = self._spline("k2d", at, 1), self._spline("k", at, 1)
            with np.errstate(divide="ignore", invalid="ignore"):
                c = k2d / k
                dc = (dk2d * k - k2d * dk) / k**2
                # At an inflection k2d and k vanish together and k2d / k is 0/0: within rounding
                # of zero (the sign of either is then the machine's, not the design's) take the
                # limit, c = k2d' / k' and c' = (k2d'' k' - k2d' k'') / (2 k'^2) (l'Hopital).
                scale = np.max(np.abs(self.controls["k"]), axis=-1, keepdims=True)
                zero = np.abs(k) <= 1e-9 * scale
                if np.any(zero):
                    d2k2d, d2k = self._spline("k2d", at, 2), self._spline("k", at, 2)
                    c = np.where(zero, dk2d / dk, c)
                    dc = np.where(zero, (d2k2d * dk - dk2d * d2k) / (2.0 * dk**2), dc)
                alpha = np.arccos(np.clip(c, -1.0, 1.0))
                dalpha = -dc / np.sin(alpha)
            bad = ~((c > 0) & (c < 1)) | ~np.isfinite(dalpha)
            if bad.any():
                raise GeometryError(
                    "expected 0 < k2d / k < 1 (2.7: k2d = k cos(alpha), 0 < alpha < 90 degrees)"
                    f" at every sample, got k2d / k = {float(np.nan_to_num(c[bad].flat[0])):.6g}"
                    f" at s = {self._where(bad)}",
                    field="k",
                )
        else:
            if not isinstance(at, str):
                raise GeometryError("mode 'rulings' is evaluated at its samples only (no"
                                    " rectification)", field="mode")
            k2d, alpha, tau, dalpha = self._from_rulings(at)
            k = k2d / np.cos(alpha)
        return {"k2d": k2d, "k": k, "tau": tau, "alpha": alpha, "dalpha": dalpha}

    def params_at(self, u) -> dict[str, np.ndarray]:
        """k2d, k, tau, alpha, dalpha at normalised arc lengths ``u = s / L`` (M,), each (..., M)."""
        return self._params(np.asarray(u, dtype=float))

    def _from_rulings(self, at: str):
        k2d_s = self._spline("k2d", "samples")
        cot_l = 1.0 / np.tan(self._spline("beta_left", "samples"))
        cot_r = 1.0 / np.tan(self._spline("beta_right", "samples"))
        g = 0.5 * k2d_s * (cot_r - cot_l)
        gg = 0.5 * self._spline("k2d", "gauss") * (
            1.0 / np.tan(self._spline("beta_right", "gauss"))
            - 1.0 / np.tan(self._spline("beta_left", "gauss"))
        )
        h = self.step[..., None]
        # composite two-point Gauss on half steps: int g over each sample interval
        inc = gg.reshape(gg.shape[:-1] + (-1, 2)).sum(-1) * h / 2.0  # two-point Gauss
        big_g = np.concatenate([np.zeros(inc.shape[:-1] + (1,)), np.cumsum(inc, -1)], -1)
        big_g = big_g - big_g[..., self.middle : self.middle + 1]
        if at == "gauss":  # cubic Hermite between the samples
            t = _STEP_GAUSS
            h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
            h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
            g0, g1 = big_g[..., :-1, None], big_g[..., 1:, None]
            d0, d1 = (g[..., :-1, None] * h[..., None]), (g[..., 1:, None] * h[..., None])
            big_g = (h00 * g0 + h10 * d0 + h01 * g1 + h11 * d1).reshape(g0.shape[:-2] + (-1,))
            k2d = self._spline("k2d", "gauss")
            cot_l = 1.0 / np.tan(self._spline("beta_left", "gauss"))
            cot_r = 1.0 / np.tan(self._spline("beta_right", "gauss"))
            g = gg
        else:
            k2d = k2d_s
        sin_a = np.sin(np.asarray(self.alpha_mid))[..., None] * np.exp(big_g)
        if (sin_a >= 1.0).any() or (sin_a <= 0.0).any():
            bad = (sin_a >= 1.0) | (sin_a <= 0.0)
            raise GeometryError(
                "the ruling angles drive the folding angle to 90 degrees (6.14) at s = "
                f"{self._where(bad) if at == 'samples' else 'between samples'}",
                field="beta_left_deg",
            )
        alpha = np.arcsin(sin_a)
        tan_a = np.tan(alpha)
        tau = 0.5 * k2d * tan_a * (cot_l + cot_r)
        dalpha = g * tan_a
        return k2d, alpha, tau, dalpha

    def _where(self, bad: np.ndarray) -> str:
        mask = np.any(bad.reshape(-1, bad.shape[-1]), axis=0)
        s = np.asarray(self.s).reshape(-1, self.samples)[0]
        if mask.size != self.samples:
            return "(between samples)"
        parts = [f"{s[a]:.4g} mm" if a == b else f"{s[a]:.4g}-{s[b]:.4g} mm" for a, b in _ranges(mask)]
        return ", ".join(parts[:3]) + (" ..." if len(parts) > 3 else "")

    @cached_property
    def flat(self) -> np.ndarray:
        """Members whose folding angle is zero at every sample: the flat sheet, (...)."""
        return np.all(self.params["alpha"] == 0.0, axis=-1)

    def _check(self) -> None:
        p = self.params
        alpha_field = {"2d": "alpha", "3d": "alpha", "frames": "alpha", "curves": "k"}.get(self.mode, "alpha_mid")
        folded = as_shape(~self.flat[..., None], p["alpha"].shape)
        if (self.flat[..., None] & (p["tau"] != 0.0)).any():
            raise GeometryError("a flat sheet (alpha = 0 everywhere) must have tau = 0", field="tau")
        bad = ~((p["alpha"] > 0) & (p["alpha"] < np.pi / 2)) & folded
        if bad.any():
            raise GeometryError(
                "expected 0 < alpha < 90 degrees at every sample (a valley is assignment = "
                f"'valley', not a negative alpha), got {np.degrees(p['alpha'][bad].flat[0]):.6g}"
                f" degrees at s = {self._where(bad)}",
                field=alpha_field,
            )
        for name, value in p.items():
            if not np.isfinite(value).all():
                raise GeometryError(f"{name} is not finite at s = {self._where(~np.isfinite(value))}")
        g = self._gauss
        outside = (np.abs(g["alpha"] - np.pi / 4) >= np.pi / 4) & ~self.flat[..., None]
        if not all(np.isfinite(v).all() for v in g.values()) or outside.any():
            raise GeometryError(
                "alpha leaves (0, 90) degrees between samples; use more samples or smoother"
                " control values",
                field=alpha_field,
            )

    @cached_property
    def undefined(self) -> np.ndarray:
        """Samples where the rulings of (2.8, 2.9) are undefined or run along the crease, (..., N).

        That is where ``k sin(alpha) = 0`` with ``tau -+ alpha'`` not zero, or where a
        ruling angle is within 1 degree of the crease: the model is not developable there
        (rectify the crease, thesis chapter 7). Where the samples step over an inflection,
        the rulings on its two sides tilt opposite ways and cross: the crossing count
        shows it.
        """
        p = self.params
        ksin = p["k"] * np.sin(p["alpha"])
        folded = as_shape(~self.flat[..., None], ksin.shape)
        small = np.abs(ksin) <= _EPS_KSIN
        moving = (np.abs(p["tau"] - p["dalpha"]) > 0) | (np.abs(p["tau"] + p["dalpha"]) > 0)
        bad = small & moving
        from .rulings import ruling_angles

        bl, br = ruling_angles(p["k"], p["tau"], p["alpha"], p["dalpha"])
        limit = np.radians(1.0)
        bad |= (np.minimum(bl, np.pi - bl) < limit) | (np.minimum(br, np.pi - br) < limit)
        return bad & folded & ~self.eliminated

    @cached_property
    def eliminated(self) -> np.ndarray:
        """Samples whose rulings rectification removes (section (i), figure 7-3), (..., N)."""
        if self.mode != "rectified" or not self.rectification.settings.eliminate:
            return np.zeros(self.batch_shape + (self.samples,), dtype=bool)
        return self.rectification.inside_i(np.broadcast_to(self.s, self.batch_shape + (self.samples,)))

    def where_undefined(self, index=()) -> str:
        """The stretches of :attr:`undefined` as text, e.g. ``"41.1-60.2 mm"`` ("" when none)."""
        bad = np.broadcast_to(self.undefined, self.batch_shape + (self.samples,))[index]
        if not bad.any():
            return ""
        s = np.broadcast_to(self.s, self.batch_shape + (self.samples,))[index]
        parts = [f"{s[a]:.4g} mm" if a == b else f"{s[a]:.4g}-{s[b]:.4g} mm" for a, b in _ranges(bad)]
        return ", ".join(parts[:5]) + (" ..." if len(parts) > 5 else "")

    @cached_property
    def params(self) -> dict[str, np.ndarray]:
        """k2d, k, tau, alpha, dalpha at the samples, each (..., N), read-only."""
        out = self._params("samples")
        for v in out.values():
            v.setflags(write=False)
        return out

    @cached_property
    def _gauss(self) -> dict[str, np.ndarray]:
        return self._params("gauss")

    k2d = property(lambda self: self.params["k2d"], doc="2D curvature (..., N), 1/mm.")
    k = property(lambda self: self.params["k"], doc="3D curvature (..., N), 1/mm (mountain form).")
    tau = property(lambda self: self.params["tau"], doc="Torsion (..., N), 1/mm (mountain form).")
    alpha = property(lambda self: self.params["alpha"], doc="Folding angle (..., N), rad.")
    dalpha = property(lambda self: self.params["dalpha"], doc="d alpha / ds (..., N), rad/mm.")

    # -- curves -------------------------------------------------------------------
    @cached_property
    def _curve2d(self):
        if self.mode == "frames" or (self.mode == "rectified" and self.base.mode != "3d"):
            return self.base._curve2d  # k2d is unchanged: the design's pattern
        g = self._gauss
        frames, chords = integrate_frenet(g["k2d"], np.zeros_like(g["k2d"]), self._h,
                                          self.params["k2d"])
        c, s = np.cos(self.heading), np.sin(self.heading)
        z = np.zeros_like(c)
        f0 = np.stack([np.stack([c, s, z], -1), np.stack([s, -c, z], -1),
                       np.stack([z, z, z - 1.0], -1)], -2)  # rows T, N, B of sample 0
        world = frames @ f0[..., None, :, :]
        d = np.einsum("...ni,...ij->...nj", chords, f0)[..., :2]
        x = np.concatenate([np.zeros(d.shape[:-2] + (1, 2)), np.cumsum(d, -2)], -2)
        x = x + self.start[..., None, :]
        return x, world[..., 0, :2], world[..., 1, :2]

    @property
    def X2d(self) -> np.ndarray:
        """2D crease polyline (..., N, 2), mm."""
        return self._curve2d[0]

    @property
    def T2d(self) -> np.ndarray:
        """2D unit tangents (..., N, 2)."""
        return self._curve2d[1]

    @property
    def N2d(self) -> np.ndarray:
        """2D unit normals (..., N, 2), to the right of T2d seen from the top."""
        return self._curve2d[2]

    @cached_property
    def _curve3d(self):
        g = self._gauss
        frames, chords = integrate_frenet(g["k"], g["tau"], self._h, self.params["k"])
        m = self.middle
        t2, n2 = self.T2d[..., m, :], self.N2d[..., m, :]
        z = np.zeros(t2.shape[:-1] + (1,))
        fm = np.stack([np.concatenate([t2, z], -1), np.concatenate([n2, z], -1),
                       np.concatenate([z, z, z - 1.0], -1)], -2)
        f0 = np.swapaxes(frames[..., m, :, :], -1, -2) @ fm  # G_m^T F_m
        world = frames @ f0[..., None, :, :]
        d = np.einsum("...ni,...ij->...nj", chords, f0)
        x = np.concatenate([np.zeros(d.shape[:-2] + (1, 3)), np.cumsum(d, -2)], -2)
        xm = np.concatenate([self.X2d[..., m, :], z], -1)
        x = x - x[..., m : m + 1, :] + xm[..., None, :]
        if self.assignment == "valley":
            x = x * np.array([1.0, 1.0, -1.0])
            world = world * np.array([1.0, 1.0, -1.0])
        return x, world

    @property
    def X(self) -> np.ndarray:
        """3D crease polyline (..., N, 3), mm (mirrored through z = 0 for a valley)."""
        return self._curve3d[0]

    @property
    def frames(self) -> np.ndarray:
        """Rows T, N, B of the 3D Frenet frame (..., N, 3, 3) (mirrored for a valley)."""
        return self._curve3d[1]

    T = property(lambda self: self.frames[..., 0, :], doc="3D unit tangents (..., N, 3).")
    N = property(lambda self: self.frames[..., 1, :], doc="3D principal normals (..., N, 3).")
    B = property(lambda self: self.frames[..., 2, :], doc="3D binormals (..., N, 3).")

    def __getitem__(self, index) -> "Crease":
        """One member (or a sub-batch) of a batched crease."""
        shape = self.batch_shape

        def pick(a, tail):
            return np.broadcast_to(a, shape + a.shape[a.ndim - tail:])[index]

        if self.mode == "frames":
            c = {n: pick(a, 0) for n, a in self.controls.items()}
            return self.base.states(**c)
        if self.mode == "rectified":
            return self.base[index].rectified(self.rectification.settings)

        controls = {n: pick(a, 1) for n, a in self.controls.items()}
        return Crease._make(
            self.mode, controls, length=pick(self.length, 0), samples=self.samples,
            start=pick(self.start, 1), heading=pick(self.heading, 0), assignment=self.assignment,
            alpha_mid=None if self.alpha_mid is None else pick(self.alpha_mid, 0),
        )
