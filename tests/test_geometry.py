"""Spline weights, rotations, prefix products and Frenet integration against exact answers."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from curvedfold.geometry import (gauss_nodes, integrate_frenet, prefix_product, rodrigues,
                                 sample_nodes, spline_weights)


@pytest.mark.parametrize("n_ctrl", [2, 3, 4, 7])
@pytest.mark.parametrize("nu", [0, 1])
def test_spline_weights_match_scipy_for_a_batch(n_ctrl, nu):
    rng = np.random.default_rng(n_ctrl)
    ctrl = rng.normal(size=(5, n_ctrl))
    for at, u in (("samples", sample_nodes(30)), ("gauss", gauss_nodes(30))):
        w = spline_weights(n_ctrl, 30, at=at, nu=nu)
        expected = CubicSpline(np.linspace(0, 1, n_ctrl), ctrl, axis=1)(u, nu)
        np.testing.assert_allclose(ctrl @ w, expected, rtol=1e-12, atol=1e-12)


def test_rodrigues_is_scipy_rotation_and_exact_at_zero():
    rng = np.random.default_rng(1)
    omega = rng.normal(size=(1000, 3)) * rng.choice([1e-7, 1e-3, 1.0, 3.0], size=(1000, 1))
    np.testing.assert_allclose(rodrigues(omega), Rotation.from_rotvec(omega).as_matrix(), atol=1e-13)
    assert np.array_equal(rodrigues(np.zeros(3)), np.eye(3))


def test_prefix_product_equals_sequential_product():
    rng = np.random.default_rng(2)
    steps = Rotation.from_rotvec(rng.normal(size=(3, 37, 3))).as_matrix()
    g = prefix_product(steps)
    for b in range(3):
        acc = np.eye(3)
        for j in range(38):
            np.testing.assert_allclose(g[b, j], acc, atol=1e-13)
            if j < 37:
                acc = steps[b, j] @ acc


def _helix_error(samples):
    k, tau, length = 0.02, 0.01, 200.0
    n_gauss = gauss_nodes(samples).size
    frames, chords = integrate_frenet(np.full(n_gauss, k), np.full(n_gauss, tau),
                                      length / (samples - 1), np.full(samples, k))
    x = np.r_[np.zeros((1, 3)), np.cumsum(chords, axis=0)]
    s = np.linspace(0, length, samples)
    w = np.hypot(k, tau)
    a, b = k / w**2, tau / w**2
    exact = np.sqrt(2 * a**2 * (1 - np.cos(w * s)) + (b * w * s) ** 2)
    ortho = np.abs(frames @ np.swapaxes(frames, -1, -2) - np.eye(3)).max()
    return np.abs(np.linalg.norm(x, axis=1) - exact).max(), ortho


def test_frenet_integration_reproduces_a_helix_at_fourth_order():
    e1, o1 = _helix_error(21)
    e2, o2 = _helix_error(41)
    assert e1 < 5e-4 and e2 < e1 / 12  # fourth order: about 16x for half the step
    assert max(o1, o2) < 1e-13


def test_frenet_integration_of_a_planar_curve_stays_planar():
    k = np.linspace(0.001, 0.02, gauss_nodes(50).size)
    frames, chords = integrate_frenet(k, np.zeros_like(k), 3.0, np.linspace(0.001, 0.02, 50))
    assert np.all(chords[:, 2] == 0.0)
    assert np.all(frames[:, 2] == [0.0, 0.0, 1.0])
