"""Exactly developable meshes: fold the 2D ruling pattern rigidly (``method="exact"``).

The analytic model is developable only up to its discretisation: its quads
are slightly bent and its corner angles miss 2 pi. This construction keeps
the analytic model's 2D pattern (crease polyline, rulings) and folds *that*
exactly, so every face is planar and congruent to its piece of the sheet.

Each crease vertex with its two rulings is a degree-4 vertex whose four
sector angles are those of the 2D pattern. Given, at vertex i, the two 3D
rulings ``r_L, r_R`` and the incoming crease edge, the outgoing crease edge is
the unit vector ``e`` that makes the 2D angles with both rulings,

.. math:: e \\cdot r_L = \\cos\\theta_L, \\qquad e \\cdot r_R = \\cos\\theta_R,

the intersection of two cones: ``e = a r_L + b r_R + c (r_L x r_R)`` with a, b
from the two linear equations and ``c^2 |r_L x r_R|^2 = 1 - |a r_L + b r_R|^2``;
of the two branches the one nearer the analytic model is taken. The faces
just closed are then planar by construction (they contain the incoming edge,
a ruling and the outgoing edge), and the rulings of vertex i + 1 lie in them
at their 2D angles. Starting at the middle vertex from the analytic model's
rulings, this propagates to both ends; the crease ends' extensions are solved
the same way (the straight extension makes the 2D angles with both end
rulings), and corner polygons follow rigidly from their faces.

Rectified creases: a flat face cannot hold a curved stretch of crease and fold
along it, so the exact construction keeps rulings in rectification's section (i),
as a fan interpolated between the rulings on its two sides (any pattern without
crossings folds exactly).

Conditioning: as alpha goes to 0 the two cones become tangent and
``D = 1 - |a r_L + b r_R|^2`` goes to 0. ``sqrt(D)`` (the sine of the angle of
``e`` out of the rulings' plane) is the *margin*, reported per model; where
rounding or the pattern's own error makes ``D`` negative the tangent solution
(``c = 0``) is taken, which is continuous and exact in the flat state. The
recurrence runs over the samples (it is one) and over all batch members at
once.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["fold_exactly", "cone_intersection"]


def _dot(u, v):
    return np.einsum("...i,...i->...", u, v)


def _unit(u):
    n = np.sqrt(_dot(u, u))
    return u / np.where(n > 0, n, 1.0)[..., None]


def cone_intersection(u, v, cu, cv, guess):
    """Unit vectors ``e`` with ``e . u = cu`` and ``e . v = cv``, nearest ``guess``.

    ``u, v (..., 3)`` unit and not parallel; returns ``e (..., 3)`` and the
    margin ``(...)`` (negative where the cones miss each other and the tangent
    solution was taken).
    """
    e, d = _cone(*np.moveaxis(u, -1, 0), *np.moveaxis(v, -1, 0), cu, cv,
                 *np.moveaxis(guess, -1, 0), sqrt=np.sqrt)
    return np.stack(e, -1), np.sign(d) * np.sqrt(np.abs(d))


# The recurrence is written once, on separate x, y, z components with plain
# arithmetic, so that the same functions run on Python floats (one model: no
# per-call overhead of numpy on 3-vectors) and on numpy arrays (a batch).

def _cone(ux, uy, uz, vx, vy, vz, c1, c2, gx, gy, gz, *, sqrt):
    uv = ux * vx + uy * vy + uz * vz
    den = 1.0 - uv * uv
    # rulings (anti)parallel: the flat state of opposite rulings; every direction on the
    # cone fits, and the analytic model (then the pattern itself) is the answer
    degenerate = den <= 1e-20
    den = den + degenerate
    a = (c1 - c2 * uv) / den
    b = (c2 - c1 * uv) / den
    px, py, pz = a * ux + b * vx, a * uy + b * vy, a * uz + b * vz
    d = 1.0 - (px * px + py * py + pz * pz)
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    c = sqrt(0.5 * (d + abs(d)) / den)
    c = c * (((gx - px) * nx + (gy - py) * ny + (gz - pz) * nz >= 0.0) * 2.0 - 1.0)
    keep = 1.0 - degenerate
    ex = keep * (px + c * nx) + degenerate * gx
    ey = keep * (py + c * ny) + degenerate * gy
    ez = keep * (pz + c * nz) + degenerate * gz
    norm = sqrt(ex * ex + ey * ey + ez * ez)
    return (ex / norm, ey / norm, ez / norm), d * keep


def _transfer(rx, ry, rz, ex, ey, ez, cos_phi, sin_phi, *, sqrt):
    """The ruling at the far end of a face: in the plane of edge ``e`` and ``r``, at angle
    phi from ``e`` (both rulings on the same side of the edge)."""
    k = rx * ex + ry * ey + rz * ez
    wx, wy, wz = rx - k * ex, ry - k * ey, rz - k * ez
    n = sqrt(wx * wx + wy * wy + wz * wz)
    return (cos_phi * ex + sin_phi * wx / n, cos_phi * ey + sin_phi * wy / n,
            cos_phi * ez + sin_phi * wz / n)


def _angles(a2, b2):
    """cos and |sin| of the angle between 2D unit vectors (..., 2)."""
    return _dot(a2, b2), np.abs(a2[..., 0] * b2[..., 1] - a2[..., 1] * b2[..., 0])


def _propagate(x0, rl0, rr0, steps, *, sqrt, sign):
    """Walk from the middle vertex to one end.

    ``steps`` yields per vertex: chord length, the two transfer angle pairs and
    the two cone cosines with the analytic guess of the next edge; ``sign`` is
    +1 going forward (the walked edge is e) and -1 going backward.
    """
    xs, ls, rs, es, ds = [], [], [], [], []
    x, rl, rr = x0, rl0, rr0
    e = None
    for length, cl, sl, cr, sr, c1, c2, guess in steps:
        if e is not None:
            x = tuple(xi + sign * length * ei for xi, ei in zip(x, e))
            back = tuple(-sign * ei for ei in e)  # from the new vertex back along the edge
            rl = _transfer(*rl, *back, cl, sl, sqrt=sqrt)
            rr = _transfer(*rr, *back, cr, sr, sqrt=sqrt)
        d_dir, dd = _cone(*rl, *rr, c1, c2, *guess, sqrt=sqrt)
        e = tuple(sign * di for di in d_dir)
        xs.append(x)
        ls.append(rl)
        rs.append(rr)
        es.append(d_dir)
        ds.append(dd)
    return xs, ls, rs, es, ds


def fold_exactly(x2d, t2d, dl2, dr2, x3, t3, dl3, dr3, middle: int):
    """Rigid folding of the pattern ``(x2d, dl2, dr2)`` that starts from the analytic
    rulings ``dl3, dr3`` at ``middle``.

    Parameters: 2D crease ``x2d (..., N, 2)``, its tangents ``t2d``, unit 2D
    rulings ``dl2, dr2``; the analytic 3D crease ``x3``, tangents ``t3`` and
    rulings ``dl3, dr3 (..., N, 3)``.

    Returns ``x (..., N, 3)``, rulings ``rl, rr (..., N, 3)``, end tangents
    ``t (..., N, 3)`` (only the two ends differ from ``t3``: they are the
    solved extension directions) and the smallest margin ``(...)``.
    """
    shape = np.broadcast_shapes(x3.shape, dl3.shape, dr3.shape)
    n = shape[-2]
    x2d, t2d, dl2, dr2 = (np.broadcast_to(a, shape[:-1] + (2,)) for a in (x2d, t2d, dl2, dr2))
    x3, t3, dl3, dr3 = (np.broadcast_to(a, shape) for a in (x3, t3, dl3, dr3))
    chord = np.diff(x2d, axis=-2)
    length = np.sqrt(_dot(chord, chord))
    e2 = chord / length[..., None]
    fwd2 = np.concatenate([e2, t2d[..., -1:, :]], axis=-2)          # outgoing direction at i
    bwd2 = np.concatenate([-t2d[..., :1, :], -e2], axis=-2)          # backward direction at i
    cos_fl, cos_fr = _dot(fwd2, dl2), _dot(fwd2, dr2)
    cos_bl, cos_br = _dot(bwd2, dl2), _dot(bwd2, dr2)
    # rulings carried across face (i, i+1): angles at i+1 from the back edge, at i from the edge
    cf_l, sf_l = _angles(-e2, dl2[..., 1:, :])
    cf_r, sf_r = _angles(-e2, dr2[..., 1:, :])
    cb_l, sb_l = _angles(e2, dl2[..., :-1, :])
    cb_r, sb_r = _angles(e2, dr2[..., :-1, :])
    chord3 = np.diff(x3, axis=-2)
    guess_f = np.concatenate([chord3, t3[..., -1:, :]], axis=-2)
    guess_b = np.concatenate([-t3[..., :1, :], -chord3], axis=-2)

    m = middle
    flat = int(np.prod(shape[:-2], dtype=int))
    single = flat == 1
    sqrt = math.sqrt if single else np.sqrt

    def cols(a, k=None):
        """Per-vertex values as sequences over the samples: floats or (B,) arrays."""
        a = np.asarray(a).reshape((flat,) + a.shape[len(shape) - 2:])
        if k is not None:  # vectors: tuple of components
            return [tuple(a[0, i].tolist()) if single else tuple(a[:, i, c] for c in range(3))
                    for i in range(a.shape[1])]
        return a[0].tolist() if single else [a[:, i] for i in range(a.shape[1])]

    x3c, dl3c, dr3c = cols(x3, 3), cols(_unit(dl3), 3), cols(_unit(dr3), 3)
    gf, gb = cols(guess_f, 3), cols(guess_b, 3)
    L = cols(length)
    cfl, sfl, cfr, sfr = cols(cf_l), cols(sf_l), cols(cf_r), cols(sf_r)
    cbl, sbl, cbr, sbr = cols(cb_l), cols(sb_l), cols(cb_r), cols(sb_r)
    cos_fl, cos_fr, cos_bl, cos_br = cols(cos_fl), cols(cos_fr), cols(cos_bl), cols(cos_br)
    zero = 0.0
    fwd_steps = [(zero if i == m else L[i - 1],
                  *((zero,) * 4 if i == m else (cfl[i - 1], sfl[i - 1], cfr[i - 1], sfr[i - 1])),
                  cos_fl[i], cos_fr[i], gf[i]) for i in range(m, n)]
    bwd_steps = [(zero if i == m else L[i],
                  *((zero,) * 4 if i == m else (cbl[i], sbl[i], cbr[i], sbr[i])),
                  cos_bl[i], cos_br[i], gb[i]) for i in range(m, -1, -1)]
    fx, fl, fr, fe, fd = _propagate(x3c[m], dl3c[m], dr3c[m], fwd_steps, sqrt=sqrt, sign=1.0)
    bx, bl, br, be, bd = _propagate(x3c[m], dl3c[m], dr3c[m], bwd_steps, sqrt=sqrt, sign=-1.0)

    def assemble(back, front):
        seq = back[::-1][:-1] + front  # samples 0 .. N-1
        arr = np.array(seq, dtype=float)  # (N, 3) or (N, 3, B)
        if not single:
            arr = np.moveaxis(arr, -1, 0)
        return arr.reshape(shape)

    x = assemble(bx, fx)
    rl = assemble(bl, fl)
    rr = assemble(br, fr)
    t = np.array(t3)
    t[..., 0, :] = -np.array(be[-1], dtype=float).T.reshape(shape[:-2] + (3,))
    t[..., -1, :] = np.array(fe[-1], dtype=float).T.reshape(shape[:-2] + (3,))
    d = np.array(fd + bd, dtype=float).reshape(len(fd) + len(bd), -1).T.reshape(shape[:-2] + (-1,))
    margin = (np.sign(d) * np.sqrt(np.abs(d))).min(-1)
    return x, rl, rr, t, margin
