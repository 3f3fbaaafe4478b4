"""Baseline: the same equations as the library, one vertex at a time in plain Python.

What a straightforward implementation looks like: a spline evaluated per
sample, the Frenet frame integrated step by step with the same fourth-order
Magnus rotation, the rulings (2.8)-(2.11) and their lengths to a rectangular
outline per vertex, and the figures of the quads between rulings (6.19, 6.20,
isometry) per face. It skips what the library adds on top (crease ends, corner
polygons, crossing tests, the compact mesh), so ratios against it are
conservative.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline

G = math.sqrt(3.0) / 6.0


def _rot(w, h):
    """exp([w]x h) as nested lists (Rodrigues)."""
    x, y, z = (c * h for c in w)
    t = math.sqrt(x * x + y * y + z * z)
    if t < 1e-12:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(t) / t, (1 - math.cos(t)) / t**2
    k = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    k2 = [[sum(k[i][m] * k[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
    return [[(1.0 if i == j else 0.0) + a * k[i][j] + b * k2[i][j] for j in range(3)] for i in range(3)]


def _mul(r, f):
    return [[sum(r[i][m] * f[m][j] for m in range(3)) for j in range(3)] for i in range(3)]


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _dot(u, v):
    return sum(a * b for a, b in zip(u, v))


def _sub(u, v):
    return [a - b for a, b in zip(u, v)]


def _norm(u):
    return math.sqrt(_dot(u, u))


def _integrate(kf, tf, length, n, f0):
    """Frames at the samples and positions, one Magnus half step at a time."""
    h = length / (n - 1)
    frames, pos = [f0], [[0.0, 0.0, 0.0]]
    f = f0
    for i in range(n - 1):
        ts = []
        for half in (0, 1):
            s0 = (i + 0.5 * half) * h
            w1 = [-tf(s0 + (0.25 - G / 2) * h), 0.0, -kf(s0 + (0.25 - G / 2) * h)]
            w2 = [-tf(s0 + (0.25 + G / 2) * h), 0.0, -kf(s0 + (0.25 + G / 2) * h)]
            c = _cross(w2, w1)
            hs = h / 2
            om = [hs / 2 * (a + b) + math.sqrt(3) / 12 * hs * hs * cc for a, b, cc in zip(w1, w2, c)]
            ts.append(f[0])
            f = _mul(_rot(om, 1.0), f)
        ts.append(f[0])
        step = [h / 6 * (a + 4 * b + c) for a, b, c in zip(*ts)]
        pos.append([p + d for p, d in zip(pos[-1], step)])
        frames.append(f)
    return frames, pos


def build(k2d_ctrl, alpha_ctrl, tau_ctrl, *, length, samples, start, heading, width, height):
    """Report figures of a mode-"2d" crease on a width x height sheet, per vertex."""
    u = lambda c: CubicSpline(np.linspace(0, length, len(c)), c)  # noqa: E731
    k2d_s, alpha_s, tau_s = u(k2d_ctrl), u(alpha_ctrl), u(tau_ctrl)
    dalpha_s = alpha_s.derivative()
    k2d = lambda s: float(k2d_s(s))  # noqa: E731
    k3 = lambda s: float(k2d_s(s)) / math.cos(float(alpha_s(s)))  # noqa: E731
    tau = lambda s: float(tau_s(s))  # noqa: E731
    zero = lambda s: 0.0  # noqa: E731
    c, sn = math.cos(heading), math.sin(heading)
    f2, p2 = _integrate(k2d, zero, length, samples, [[c, sn, 0], [sn, -c, 0], [0, 0, -1]])
    m = (samples - 1) // 2
    f3, p3 = _integrate(k3, tau, length, samples, [[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    # pin the 3D pose at the middle vertex: F0 = Gm^T Fm
    gm = f3[m]
    fm = [f2[m][0], f2[m][1], [0, 0, -1]]
    f0 = [[sum(gm[k][i] * fm[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    x2 = [[start[0] + p[0], start[1] + p[1]] for p in p2]
    frames, x3 = [], []
    for i in range(samples):
        frames.append(_mul(f3[i], f0))
        d = [_dot([p3[i][k] - p3[m][k] for k in range(3)], [f0[k][j] for k in range(3)]) for j in range(3)]
        x3.append([x2[m][0] + d[0], x2[m][1] + d[1], d[2]])
    h = length / (samples - 1)
    ends = {"L": [], "R": []}
    inside = []
    for i in range(samples):
        s = i * h
        a, da = float(alpha_s(s)), float(dalpha_s(s))
        k = k3(s)
        t = tau(s)
        y = k * math.sin(a)
        inside.append(0 < x2[i][0] < width and 0 < x2[i][1] < height)
        t2, n2 = f2[i][0], f2[i][1]
        T, N, B = frames[i]
        for side, sign, num in (("L", -1.0, t - da), ("R", 1.0, t + da)):
            beta = math.atan2(abs(y), num if y >= 0 else -num)
            r2 = [math.cos(beta) * t2[j] + sign * math.sin(beta) * n2[j] for j in range(2)]
            r3 = [math.cos(beta) * T[j] + sign * math.sin(beta) * math.cos(a) * N[j]
                  + math.sin(beta) * math.sin(a) * B[j] for j in range(3)]
            ln = math.inf
            for (ax, ay, ex, ey) in ((0, 0, width, 0), (width, 0, 0, height),
                                     (width, height, -width, 0), (0, height, 0, -height)):
                den = r2[0] * ey - r2[1] * ex
                if abs(den) < 1e-300:
                    continue
                wx, wy = ax - x2[i][0], ay - x2[i][1]
                tt = (wx * ey - wy * ex) / den
                uu = (wx * r2[1] - wy * r2[0]) / den
                if tt > 1e-9 and -1e-12 <= uu <= 1 + 1e-12:
                    ln = min(ln, tt)
            ends[side].append(([x2[i][0] + ln * r2[0], x2[i][1] + ln * r2[1], 0.0],
                               [x3[i][j] + ln * r3[j] for j in range(3)]))
    idx = [i for i in range(samples) if inside[i]]
    flat, iso, ang = 0.0, 0.0, 0.0
    for side in "LR":
        for i, j in zip(idx[:-1], idx[1:]):
            q2 = [x2[i] + [0.0], x2[j] + [0.0], ends[side][j][0], ends[side][i][0]]
            q3 = [x3[i], x3[j], ends[side][j][1], ends[side][i][1]]
            n = _cross(_sub(q3[1], q3[0]), _sub(q3[3], q3[0]))
            flat = max(flat, abs(_dot(_sub(q3[2], q3[0]), n)) / _norm(n))
            for p, q in ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)):
                iso = max(iso, abs(_norm(_sub(q3[p], q3[q])) - _norm(_sub(q2[p], q2[q]))))
    for i in idx[1:-1]:
        total = 0.0
        for side in "LR":
            e = ends[side][i][1]
            for nb in (i - 1, i + 1):
                u_, v_ = _sub(x3[nb], x3[i]), _sub(e, x3[i])
                total += math.atan2(_norm(_cross(u_, v_)), _dot(u_, v_))
        ang = max(ang, abs(2 * math.pi - total))
    return {"angle_sum_max": ang, "flatness_max": flat, "isometry_max": iso}
