"""The Dormand–Prince pair and its dense output against exact solutions."""

from __future__ import annotations

import numpy as np

from vsdyn import integrate as rk


def test_dense_output_weights_reduce_to_the_step_weights() -> None:
    # at theta = 1 the interpolant must give the 5th-order solution itself
    np.testing.assert_allclose(rk.P.sum(axis=1)[:-1], rk.B, atol=1e-15)


def test_step_and_dense_output_on_exponential() -> None:
    def f(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([y[0], -2.0 * y[1]])

    y0 = np.array([1.0, 1.0])
    h = 0.1
    y1, f1, K = rk.rk_step(f, 0.0, y0, f(0.0, y0), h)
    np.testing.assert_allclose(
        y1, [np.exp(h), np.exp(-2 * h)], rtol=1e-7
    )  # local error ~ (2h)^6/720
    step = rk.Step(0.0, h, y0, y1, f1, K)
    for x in (0.0, 0.3, 0.5, 0.9, 1.0):
        np.testing.assert_allclose(step(x * h), [np.exp(x * h), np.exp(-2 * x * h)], rtol=1e-6)


def test_error_estimate_shrinks_like_h5() -> None:
    def f(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([np.cos(t) * y[0]])

    errs = []
    for h in (0.2, 0.1):
        y0 = np.array([1.0])
        _, _, K = rk.rk_step(f, 0.0, y0, f(0.0, y0), h)
        errs.append(abs(float(h * (K.T @ rk.E)[0])))
    assert 20 < errs[0] / errs[1] < 64
