"""Discrete curve geometry: spline weights, frame integration, curve reconstruction.

Pure array functions, batched over leading axes ``...``; the sample axis comes
next and coordinates last: ``X (..., N, 3)``, ``k (..., N)``.

The crease parameters (k, tau, alpha, k2d) are cubic splines through control
values evenly spaced along the arc length (thesis 6.1.2 step 1). A spline
through fixed knots is linear in its control values, so evaluating it at fixed
points is one matrix product, ``values = ctrl @ W.T``, and the same matrix
serves any batch of control values (:func:`spline_weights`).

Curves are rebuilt from curvature and torsion by integrating the Frenet-Serret
system with exact rotations instead of the thesis's leapfrog (6.7, 6.8): each
half step is a fourth-order Magnus step

.. math::

    F_{j+1} = \\exp([\\omega_j]_\\times) F_j, \\qquad
    \\omega_j = \\tfrac{h}{2}(w_1 + w_2) + \\tfrac{\\sqrt3}{12} h^2 \\, w_2 \\times w_1,

with ``w = (-tau, 0, -k)`` at the two Gauss points of the step (the rows of
``F`` are T, N, B). The rotations are chained by a parallel prefix product, so
there is no Python loop over the samples, and the positions are Simpson's rule
on T over each sample interval. Local errors are O(h^5), far below the
discretisation error of the ruling model itself (O(h^3) per face).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = [
    "as_shape",
    "cross",
    "rotation_from_vector",
    "rigid_fit",
    "spline_weights",
    "spline_weights_at",
    "gauss_nodes",
    "sample_nodes",
    "rodrigues",
    "prefix_product",
    "integrate_frenet",
]

_G = np.sqrt(3.0) / 6.0
#: The two Gauss points of a sample interval, as fractions of it.
_STEP_GAUSS = np.array([0.5 - _G, 0.5 + _G])


def as_shape(a, shape: tuple) -> np.ndarray:
    """``a`` broadcast to ``shape`` (read-only where it is a broadcast view); ``a`` itself
    when it already has that shape (``np.broadcast_to`` costs microseconds even then)."""
    a = np.asarray(a)
    return a if a.shape == shape else np.broadcast_to(a, shape)


def sample_nodes(samples: int) -> np.ndarray:
    """Normalised arc length u = s / L of the ``samples`` crease vertices, shape (N,)."""
    return np.linspace(0.0, 1.0, samples)


def gauss_nodes(samples: int) -> np.ndarray:
    """Normalised arc length of the integrator's Gauss points, shape (2 (N-1),).

    The two Gauss-Legendre points of every sample interval, in order.
    """
    i = np.arange(samples - 1)[:, None]
    return ((i + _STEP_GAUSS[None, :]) / (samples - 1)).ravel()


def _basis_weights(n_ctrl: int, u: np.ndarray, nu: int, *, chunk: int = 64) -> np.ndarray:
    """``W (C, M)``: row j is the spline through the unit vector e_j at ``u`` (its ``nu``-th
    derivative, or antiderivative from 0 for ``nu < 0``). The unit vectors go to scipy
    ``chunk`` at a time, so memory is C x (M + chunk), never a (C, C) identity."""
    x = np.linspace(0.0, 1.0, n_ctrl)
    out = np.empty((n_ctrl, len(u)))
    for start in range(0, n_ctrl, chunk):
        stop = min(start + chunk, n_ctrl)
        y = np.zeros((n_ctrl, stop - start))
        y[np.arange(start, stop), np.arange(stop - start)] = 1.0
        spline = CubicSpline(x, y, axis=0)
        w = spline(u, nu) if nu >= 0 else spline.antiderivative(-nu)(u)  # (M, chunk)
        out[start:stop] = w.T
    return out


@lru_cache(maxsize=256)
def _weights(n_ctrl: int, kind: str, samples: int, nu: int) -> np.ndarray:
    u = sample_nodes(samples) if kind == "samples" else gauss_nodes(samples)
    w = _basis_weights(n_ctrl, u, nu)  # (C, M): values = ctrl @ w
    w.setflags(write=False)
    return w


def spline_weights_at(n_ctrl: int, u: np.ndarray, nu: int = 0) -> np.ndarray:
    """Like :func:`spline_weights` at arbitrary normalised positions ``u (M,)`` (not cached)."""
    return _basis_weights(n_ctrl, np.asarray(u, dtype=float), nu)


def spline_weights(n_ctrl: int, samples: int, *, at: str = "samples", nu: int = 0) -> np.ndarray:
    """Matrix ``W (C, M)`` with ``spline(u) = ctrl @ W`` for ``ctrl (..., C)``.

    The spline is scipy's not-a-knot cubic through ``n_ctrl`` values at
    ``u = linspace(0, 1, n_ctrl)`` (a straight line for two values); ``nu`` is
    the derivative order with respect to u (negative: antiderivative).
    ``at`` picks the evaluation points: ``"samples"`` (:func:`sample_nodes`) or
    ``"gauss"`` (:func:`gauss_nodes`).
    """
    return _weights(int(n_ctrl), at, int(samples), int(nu))


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross products of (..., 3) arrays (broadcasting), by components."""
    u0, u1, u2 = u[..., 0], u[..., 1], u[..., 2]
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    return np.stack([u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0], axis=-1)


def rodrigues(omega: np.ndarray) -> np.ndarray:
    """Rotation matrices ``exp([omega]x)``, shape (..., 3, 3), for rotation vectors (..., 3):
    the library's one rotation kernel (:func:`rotation_from_vector` and the rotational
    designs' turns use it; tests/test_geometry.py holds it to scipy's ``Rotation`` at
    1e-13). It is kept rather than ``Rotation.from_rotvec(...).as_matrix()`` because
    scipy's quaternion form rounds differently (the diagonal of a turn about z is not
    exactly 1), which moved the bundled examples' vertices by up to 6e-8 mm and changed
    the topology of one motion frame at a rounding tie.

    .. math:: R = I + \\frac{\\sin\\theta}{\\theta} K + \\frac{1 - \\cos\\theta}{\\theta^2} K^2,
        \\qquad K^2 = \\omega \\omega^T - \\theta^2 I

    with series for small ``theta = |omega|``, so ``omega = 0`` gives exactly I.
    """
    x, y, z = omega[..., 0], omega[..., 1], omega[..., 2]
    theta2 = x * x + y * y + z * z
    small = theta2 < 1e-8
    safe = np.sqrt(np.where(small, 1.0, theta2))
    a = np.where(small, 1.0 - theta2 / 6.0 + theta2**2 / 120.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta2 / 24.0 + theta2**2 / 720.0, (1.0 - np.cos(safe)) / safe**2)
    c = 1.0 - b * theta2
    out = np.empty(omega.shape[:-1] + (3, 3))
    out[..., 0, 0] = c + b * x * x
    out[..., 1, 1] = c + b * y * y
    out[..., 2, 2] = c + b * z * z
    bxy, bxz, byz = b * x * y, b * x * z, b * y * z
    out[..., 0, 1] = bxy - a * z
    out[..., 1, 0] = bxy + a * z
    out[..., 0, 2] = bxz + a * y
    out[..., 2, 0] = bxz - a * y
    out[..., 1, 2] = byz - a * x
    out[..., 2, 1] = byz + a * x
    return out


def prefix_product(steps: np.ndarray) -> np.ndarray:
    """``G_j = E_{j-1} ... E_1 E_0`` for steps ``E (..., M, 3, 3)``; returns (..., M+1, 3, 3).

    A blocked scan: the M steps are cut into about sqrt(M) blocks of about
    sqrt(M) steps; products inside all blocks advance together, then the
    block totals are chained and applied, so about 2 sqrt(M) batched matrix
    products replace M sequential ones. ``G_0`` is the identity.
    """
    shape = steps.shape[:-3]
    m = steps.shape[-3]
    if m == 0:
        return np.array(np.broadcast_to(np.eye(3), shape + (1, 3, 3)))
    k = max(1, int(np.ceil(np.sqrt(m))))
    nb = -(-m // k)
    pad = nb * k - m
    if pad:
        steps = np.concatenate([steps, np.broadcast_to(np.eye(3), shape + (pad, 3, 3))], axis=-3)
    blocks = steps.reshape(shape + (nb, k, 3, 3))
    local = np.empty_like(blocks)
    acc = blocks[..., 0, :, :]
    local[..., 0, :, :] = acc
    for j in range(1, k):
        acc = blocks[..., j, :, :] @ acc
        local[..., j, :, :] = acc
    carry = np.empty(shape + (nb, 3, 3))
    carry[..., 0, :, :] = np.eye(3)
    for j in range(1, nb):
        carry[..., j, :, :] = local[..., j - 1, k - 1, :, :] @ carry[..., j - 1, :, :]
    out = np.empty(shape + (nb * k + 1, 3, 3))
    out[..., 0, :, :] = np.eye(3)
    np.matmul(local, carry[..., :, None, :, :], out=out[..., 1:, :, :].reshape(shape + (nb, k, 3, 3)))
    return out[..., : m + 1, :, :]


def integrate_frenet(
    k_gauss: np.ndarray, tau_gauss: np.ndarray, step: np.ndarray, k_samples: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Frenet frames and chords of the curve with curvature k and torsion tau.

    Parameters
    ----------
    k_gauss, tau_gauss : (..., 2 (N-1))
        Curvature and torsion at :func:`gauss_nodes`.
    step : (...,)
        Arc length between consecutive samples, ``L / (N - 1)``.
    k_samples : (..., N)
        Curvature at the samples (for the chords, below).

    Returns
    -------
    frames : (..., N, 3, 3)
        Rows T, N, B at the samples, relative to the frame of sample 0 (= I).
    chords : (..., N-1, 3)
        ``X_{i+1} - X_i`` in the same coordinates: the integral of T over each
        interval by the corrected trapezoid rule
        ``h/2 (T_0 + T_1) + h^2/12 (T'_0 - T'_1)`` with ``T' = k N``, O(h^5) per step.
    """
    k_gauss, tau_gauss = np.broadcast_arrays(k_gauss, tau_gauss)
    h = np.asarray(step, dtype=float)[..., None]
    shape = np.broadcast_shapes(k_gauss.shape[:-1], h.shape[:-1], np.shape(k_samples)[:-1])
    k = as_shape(k_gauss, shape + k_gauss.shape[-1:]).reshape(shape + (-1, 2))
    t = as_shape(tau_gauss, shape + tau_gauss.shape[-1:]).reshape(shape + (-1, 2))
    w1 = np.stack([-t[..., 0], np.zeros_like(t[..., 0]), -k[..., 0]], axis=-1)
    w2 = np.stack([-t[..., 1], np.zeros_like(t[..., 1]), -k[..., 1]], axis=-1)
    hh = h[..., None]
    omega = hh / 2.0 * (w1 + w2) + (np.sqrt(3.0) / 12.0) * hh**2 * cross(w2, w1)
    frames = prefix_product(rodrigues(omega))  # (..., N, 3, 3)
    tangent = frames[..., 0, :]
    slope = np.asarray(k_samples)[..., None] * frames[..., 1, :]  # T' = k N
    chords = (hh / 2.0 * (tangent[..., :-1, :] + tangent[..., 1:, :])
              + hh**2 / 12.0 * (slope[..., :-1, :] - slope[..., 1:, :]))
    return frames, chords


def rotation_from_vector(v) -> np.ndarray:
    """Rotation matrix (3, 3) of one rotation vector (radians): :func:`rodrigues`.

    >>> np.round(rotation_from_vector([0.0, 0.0, np.pi / 2]), 12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    return rodrigues(np.asarray(v, dtype=float).reshape(3))


def rigid_fit(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rigid maps ``dst ~ src @ R^T + t`` (Kabsch, no reflection), batched:
    the library's one rigid fit.

    ``src, dst (..., n, 3)`` with n >= 3 points not all on one line; returns
    ``R (..., 3, 3)`` and ``t (..., 3)``.

    >>> src = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0], [0, 0, 3]])
    >>> turn = rotation_from_vector([0.0, 0.0, np.pi / 2])
    >>> R, t = rigid_fit(src, src @ turn.T + [1.0, 2.0, 3.0])
    >>> bool(np.allclose(R, turn)), np.round(t, 12).tolist()
    (True, [1.0, 2.0, 3.0])
    """
    cs, cd = src.mean(-2), dst.mean(-2)
    h = np.swapaxes(src - cs[..., None, :], -1, -2) @ (dst - cd[..., None, :])
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.swapaxes(vt, -1, -2) @ np.swapaxes(u, -1, -2)))
    d = np.where(d == 0, 1.0, d)
    diag = np.ones(d.shape + (3,))
    diag[..., 2] = d
    r = np.swapaxes(vt, -1, -2) @ (diag[..., :, None] * np.swapaxes(u, -1, -2))
    return r, cd - np.einsum("...j,...ij->...i", cs, r)
