"""Embedded Runge–Kutta pair with dense output: Dormand–Prince 5(4).

The method is data: its Butcher tableau, error weights and the Shampine dense-output
matrix are taken from :class:`scipy.integrate.RK45` (the same pair), so nothing here is
a hand-typed constant. The stepping loop and the event location live in
:mod:`vsdyn.simulate`; this module only steps and interpolates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import RK45

FloatArray = NDArray[np.float64]
Rhs = Callable[[float, FloatArray], FloatArray]

C: FloatArray = np.asarray(RK45.C, dtype=float)
A: FloatArray = np.asarray(RK45.A, dtype=float)
B: FloatArray = np.asarray(RK45.B, dtype=float)
E: FloatArray = np.asarray(RK45.E, dtype=float)
P: FloatArray = np.asarray(RK45.P, dtype=float)
N_STAGES = 6
ERROR_EXPONENT = -1.0 / 5.0  # 1 / (error estimator order + 1)
SAFETY = 0.9  # step-size safety factor
MIN_FACTOR = 0.2  # largest step decrease per try
MAX_FACTOR = 10.0  # largest step increase per step


@dataclass
class Step:
    """One accepted step from t0 to t1 with its stages (for dense output)."""

    t0: float
    t1: float
    y0: FloatArray
    y1: FloatArray
    f1: FloatArray
    K: FloatArray  # (N_STAGES + 1, size)

    def __call__(self, t: float) -> FloatArray:
        """Dense output: 4th-order interpolant (Shampine) at t in [t0, t1]."""
        h = self.t1 - self.t0
        if h == 0.0:
            return self.y1.copy()
        x = (t - self.t0) / h
        Qc = self.K.T @ P  # (size, 4)
        out: FloatArray = self.y0 + h * (Qc @ np.array([x, x * x, x**3, x**4]))
        return out


def rk_step(
    fun: Rhs, t: float, y: FloatArray, f: FloatArray, h: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One Dormand–Prince step: (y_new, f_new, K)."""
    K = np.empty((N_STAGES + 1, y.size))
    K[0] = f
    for s in range(1, N_STAGES):
        dy = K[:s].T @ A[s, :s] * h
        K[s] = fun(t + C[s] * h, y + dy)
    y_new = y + h * (K[:-1].T @ B)
    f_new = fun(t + h, y_new)
    K[-1] = f_new
    return y_new, f_new, K


def error_norm(
    K: FloatArray, h: float, y0: FloatArray, y1: FloatArray, rtol: float, atol: float
) -> float:
    scale = atol + rtol * np.maximum(np.abs(y0), np.abs(y1))
    err = h * (K.T @ E) / scale
    return float(np.sqrt(np.mean(err * err))) if err.size else 0.0


def initial_step(
    fun: Rhs, t: float, y: FloatArray, f: FloatArray, rtol: float, atol: float, max_step: float
) -> float:
    """Hairer, Nørsett & Wanner's starting step for an order-5 method."""
    scale = atol + np.abs(y) * rtol
    d0 = float(np.sqrt(np.mean((y / scale) ** 2)))
    d1 = float(np.sqrt(np.mean((f / scale) ** 2)))
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = max(min(h0, max_step), 1e-14 * max(1.0, abs(t)))
    f1 = fun(t + h0, y + h0 * f)
    d2 = float(np.sqrt(np.mean(((f1 - f) / scale) ** 2))) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100 * h0, h1, max_step)


def step_factor(err: float) -> float:
    if err == 0.0:
        return MAX_FACTOR
    return float(min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT)))
